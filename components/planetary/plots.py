"""Mode-shape figures of a planetary stage with matplotlib, and the atomic figure writer.

Every plot function draws into the axes it is given (``ax``) or into a new figure, and returns the figure,
like the plotting methods of ROSS and scikit-learn's displays. Figures are made without pyplot (no global
state; a notebook shows the returned figure). Axes are in SI units; drawn displacements are magnified, and
the figure says by how much. :func:`write_figure` saves a figure atomically as PNG or SVG
(:func:`gearsym.results.write_bytes_atomic`); :func:`animate_mode` writes an animated GIF with matplotlib's
Pillow writer (Pillow is a dependency of matplotlib).

A mode-shape figure (:func:`plot_mode_shape`) draws the stage in its plane — reference circles and lines of
action thin and grey, the displaced members in colour: rigid members as their circles moved with their centre
and a radius marker turned with their rotation, an elastic ring as its deformed rim, the meshes as lines of
action between the displaced tangent points (thicker for a larger share of the mode's strain energy) — and,
for a 3-D model, the axial displacement and tilt of every member beside it (:mod:`components.planetary.drawing`).
"""

from __future__ import annotations

import io
import math
import tempfile
import textwrap
from collections.abc import Sequence
from pathlib import Path

import numpy as np
from matplotlib.animation import FuncAnimation, PillowWriter
from matplotlib.axes import Axes
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.collections import LineCollection
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.patches import Patch

from components.planetary.mode_shapes import ModeShape
from gearsym import AnalysisError
from gearsym.results import write_bytes_atomic

#: Formats :func:`write_figure` writes, by file suffix.
FORMATS = {".png": "png", ".svg": "svg"}
#: The largest drawn displacement as a fraction of the stage's extent, by default.
DISPLACEMENT_FRACTION = 0.1
#: Colours of the member kinds and mesh types.
COLOURS = {"sun": "C0", "ring": "C3", "carrier": "C2", "planet": "C1", "sun_planet": "C4", "ring_planet": "C5"}
REFERENCE = {"color": "0.6", "lw": 0.8, "ls": ":"}
#: Height [in] above a mode sheet's first row for its panels' titles (the legend goes above it).
TITLE_SPACE = 0.55
#: Points of a drawn circle.
CIRCLE_POINTS = 97


def write_figure(figure: Figure, path: str | Path, dpi: int = 120) -> Path:
    """Save ``figure`` atomically as PNG or SVG (by the suffix of ``path``); return the path."""
    path = Path(path)
    fmt = FORMATS.get(path.suffix.lower())
    if fmt is None:
        raise AnalysisError(f"{path}: unknown figure format {path.suffix!r}; use one of {sorted(FORMATS)}")
    buffer = io.BytesIO()
    figure.savefig(buffer, format=fmt, dpi=dpi, bbox_inches="tight")
    return write_bytes_atomic(path, buffer.getvalue())


def new_figure(size: tuple[float, float]) -> Figure:
    """A figure with an Agg canvas, outside pyplot."""
    figure = Figure(figsize=size)
    FigureCanvasAgg(figure)
    return figure


def default_scale(shape: ModeShape) -> float:
    """Metres per unit of normalised displacement: the largest drawn displacement is 10 % of the stage's extent."""
    return DISPLACEMENT_FRACTION * shape.drawing.extent


def legend_handles(shape: ModeShape) -> list[Line2D]:
    """Legend entries of a mode-shape picture: the member kinds, the mesh types and the reference."""
    drawing = shape.drawing
    handles = [Line2D([], [], color=COLOURS[k], lw=1.5, label=k) for k in dict.fromkeys(m.kind for m in drawing.members)]
    handles += [Line2D([], [], color=COLOURS[k], lw=2, label=f"{k.replace('_', '–')} line of action")
                for k in dict.fromkeys(mesh.kind for mesh in drawing.meshes)]
    return handles + [Line2D([], [], label="reference", **REFERENCE)]


def _polylines(pieces: Sequence[np.ndarray]) -> np.ndarray:
    """Point arrays (each points × 2) joined into one, a NaN row between them: one artist draws them all."""
    gap = np.full((1, 2), np.nan)
    return np.vstack([part for piece in pieces for part in (piece, gap)][:-1])


def _circle(centre: np.ndarray, radius: float) -> np.ndarray:
    """A circle as a closed polyline of :data:`CIRCLE_POINTS` points (CIRCLE_POINTS × 2) [m]."""
    angle = np.linspace(0.0, 2 * np.pi, CIRCLE_POINTS)
    return np.asarray(centre)[:2] + radius * np.column_stack([np.cos(angle), np.sin(angle)])


def draw_stage_plane(ax: Axes, shape: ModeShape, scale: float, *, ticks: bool = True) -> None:
    """The in-plane picture of ``shape`` magnified by ``scale`` [m per unit] on ``ax`` (reference and displaced);
    ``ticks`` False leaves out the x, y ticks and labels [m] (a mode sheet, an animation: text is most of their
    rendering time; the scale of the displacements is written in the corner either way).

    Drawn with few artists — one line for the reference, one per member kind, one collection for the lines of
    action — since a sheet of 12 modes of a 5-planet stage would otherwise hold some 700 and take seconds to render.
    """
    drawing = shape.drawing
    reference = [_circle(m.centre, m.radius) for m in drawing.members]
    reference += [m.marker(0.0) for m in drawing.members if not m.elastic] + [mesh.ends for mesh in drawing.meshes]
    ax.plot(*_polylines(reference).T, **REFERENCE)
    for kind in dict.fromkeys(m.kind for m in drawing.members):
        members = [m for m in drawing.members if m.kind == kind]
        outlines = []
        for m in members:
            rim = m.drawn_rim(scale) if m.elastic else _circle(m.drawn_centre(scale), m.radius)
            outlines += [np.vstack([rim, rim[:1]])] if m.elastic else [rim, m.marker(scale)]
        ax.plot(*_polylines(outlines).T, color=COLOURS[kind], lw=1.5)
        centres = np.array([m.drawn_centre(scale) for m in members if not m.elastic]).reshape(-1, 2)
        ax.plot(*centres.T, "o", color=COLOURS[kind], ms=3)
    if drawing.meshes:
        shares = [shape.mesh_shares.get(mesh.name, 0.0) for mesh in drawing.meshes]
        widths = [1.0 + 4.0 * (share if math.isfinite(share) else 0.0) for share in shares]
        ax.add_collection(LineCollection([mesh.drawn_ends(scale) for mesh in drawing.meshes], linewidths=widths,
                                         colors=[COLOURS[mesh.kind] for mesh in drawing.meshes]), autolim=False)
    ax.set_aspect("equal")
    limit = 1.08 * drawing.extent + abs(scale)
    ax.set_xlim(-limit, limit)
    ax.set_ylim(-limit, limit)
    if ticks:
        ax.set_xlabel("x [m]")
        ax.set_ylabel("y [m]")
    else:
        ax.set_xticks([])
        ax.set_yticks([])
    ax.text(0.01, 0.01, f"displacements × {abs(scale):.3g} m (largest = 1)", transform=ax.transAxes, fontsize=7)


def caption(shape: ModeShape, width: int = 60) -> str:
    """Title and strain-energy shares of a mode, wrapped to ``width`` characters a line."""
    return "\n".join([shape.title] + textwrap.wrap(shape.shares_text, width))


def draw_axial(ax: Axes, shape: ModeShape, *, legend: bool = True) -> None:
    """The axial displacement and the tilt (× radius) of every member of ``shape`` as bars [-]."""
    members = shape.drawing.members
    positions = np.arange(len(members))
    ax.bar(positions - 0.2, [m.axial for m in members], 0.4, label="axial displacement u_z", color="C0")
    ax.bar(positions + 0.2, [m.tilt for m in members], 0.4, label="tilt × radius", color="C1")
    ax.axhline(0.0, color="0.5", lw=0.6)
    ax.set_xticks(positions, [m.name for m in members], rotation=60, fontsize=7)
    ax.set_ylabel("out of plane [-]", fontsize=8)
    ax.set_ylim(-1.05, 1.05)
    if legend:
        ax.legend(fontsize=7)


def plot_mode_shape(shape: ModeShape, ax: Axes | None = None, *, axial_ax: Axes | None = None,
                    scale: float | None = None) -> Figure:
    """The mode drawn in the stage's plane on ``ax``; for a 3-D mode its axial part on ``axial_ax``.

    Without ``ax`` a figure is made, with the axial part beside the plane for a 3-D model; with ``ax`` the
    axial part is drawn only if ``axial_ax`` is given. ``scale``: metres per unit of displacement
    (default :func:`default_scale`).
    """
    scale = default_scale(shape) if scale is None else scale
    if ax is None:
        figure = new_figure((10, 5.5) if shape.drawing.spatial else (6, 6))
        if shape.drawing.spatial:
            grid = figure.add_gridspec(1, 2, width_ratios=(2, 1))
            ax, axial_ax = figure.add_subplot(grid[0]), figure.add_subplot(grid[1])
        else:
            ax = figure.add_subplot()
    draw_stage_plane(ax, shape, scale)
    ax.set_title(caption(shape, 80), fontsize=9)
    ax.legend(handles=legend_handles(shape), fontsize=7, loc="upper center", bbox_to_anchor=(0.5, -0.1), ncol=4)
    if axial_ax is not None:
        draw_axial(axial_ax, shape)
        axial_ax.set_title("out of plane", fontsize=9)
    return ax.figure


def plot_mode_sheet(shapes: Sequence[ModeShape], *, columns: int = 4, scale: float | None = None) -> Figure:
    """A sheet of mode shapes (e.g. the first 12): the plane drawing of each, with its axial part below for 3-D modes."""
    if not shapes:
        raise AnalysisError("a mode sheet needs at least one mode shape")
    rows = math.ceil(len(shapes) / columns)
    spatial = shapes[0].drawing.spatial
    height = (5.6 if spatial else 4.4) * rows
    figure = new_figure((4.2 * columns, height))
    grid = figure.add_gridspec(rows, columns, hspace=0.45, wspace=0.3, top=1 - TITLE_SPACE / height)
    for k, shape in enumerate(shapes):
        cell = grid[k // columns, k % columns]
        if spatial:
            inner = cell.subgridspec(2, 1, height_ratios=(3, 1), hspace=0.35)
            ax, axial = figure.add_subplot(inner[0]), figure.add_subplot(inner[1])
            draw_axial(axial, shape, legend=False)
        else:
            ax = figure.add_subplot(cell)
        draw_stage_plane(ax, shape, default_scale(shape) if scale is None else scale, ticks=False)
        ax.set_title(caption(shape, 48), fontsize=7)
    handles = legend_handles(shapes[0])
    if spatial:  # the bars' legend beside the lines', not over a panel's bars
        handles += [Patch(color="C0", label="axial displacement u_z"), Patch(color="C1", label="tilt × radius")]
    figure.legend(handles=handles, loc="lower center", bbox_to_anchor=(0.5, 1.0), ncol=10 if spatial else 8, fontsize=8)
    return figure


def animate_mode(shape: ModeShape, path: str | Path, *, frames: int = 24, fps: int = 12,
                 scale: float | None = None) -> Path:
    """An animated GIF of the mode oscillating, x(t) = cos(2πk/frames) φ, written atomically; return the path."""
    path = Path(path)
    if path.suffix.lower() != ".gif":
        raise AnalysisError(f"{path}: an animation is written as .gif")
    if frames < 2:
        raise AnalysisError(f"frames = {frames}: the rule is frames ≥ 2")
    scale = default_scale(shape) if scale is None else scale
    figure = new_figure((6, 6))
    ax = figure.add_subplot()

    def frame(k: int) -> list:
        ax.clear()
        draw_stage_plane(ax, shape, scale * math.cos(2 * math.pi * k / frames), ticks=False)
        ax.set_title(shape.title, fontsize=9)
        return []

    animation = FuncAnimation(figure, frame, frames=frames, blit=False)
    with tempfile.TemporaryDirectory() as folder:
        temporary = Path(folder) / "mode.gif"
        animation.save(temporary, writer=PillowWriter(fps=fps))
        return write_bytes_atomic(path, temporary.read_bytes())
