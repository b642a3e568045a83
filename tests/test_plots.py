"""The figure functions: each returns its figure, draws into given axes, and files are written whole (PNG, SVG, GIF).

What is drawn is checked on the drawing data (tests/test_mode_shapes.py); here the contracts of the plotting layer.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from matplotlib.figure import Figure

from components.planetary.drawing import StageKinematics
from components.planetary.mode_shapes import mode_shapes
from components.planetary.plots import animate_mode, new_figure, plot_mode_shape, plot_mode_sheet, write_figure
from components.planetary.spectra import amplitude_spectrum
from components.planetary.spectrum_plots import (
    plot_ring_deformation, plot_sensor_signal, plot_sensor_spectrum, plot_spectrum,
)
from components.planetary.vibration_signal import sensor_signal
from gearsym import AnalysisError, modal_analysis
import components.planetary as planetary

from conftest import CONFIGS


@pytest.fixture(scope="module")
def lin_parker():
    loaded = planetary.load(CONFIGS / "lin_parker_1999.toml", {"stage.planets": 4})
    stage, model = loaded.stage, loaded.model
    modes = modal_analysis(model)
    return stage, model, mode_shapes(stage, model, modes), modes


@pytest.fixture(scope="module")
def sensor():
    angles = 2 * np.pi * np.arange(5) / 5
    speed, teeth = 2.0, 91
    period = 2 * np.pi / (teeth * speed)
    t = np.arange(32) * period / 32
    forces = 1e3 + 50 * np.cos(2 * np.pi * (t[:, None] / period + np.mod(teeth * angles / (2 * np.pi), 1)))
    return sensor_signal(t, forces, angles, speed, teeth)


def test_mode_figures_return_their_figure_and_use_given_axes(lin_parker, tmp_path):
    """A mode shape on new or given axes, a sheet of 12 modes: figures with the drawn lines; PNG and SVG files."""
    stage, model, shapes, _ = lin_parker
    figure = plot_mode_shape(shapes[5])
    assert isinstance(figure, Figure) and len(figure.axes) == 1 and figure.axes[0].lines
    mine = new_figure((4, 4))
    ax = mine.add_subplot()
    assert plot_mode_shape(shapes[5], ax) is mine and ax.get_xlabel() == "x [m]"
    sheet = plot_mode_sheet(shapes)
    assert len(sheet.axes) == 12 and shapes[11].title in sheet.axes[11].get_title()
    png, svg = write_figure(figure, tmp_path / "mode.png"), write_figure(figure, tmp_path / "mode.svg")
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert b"<svg" in svg.read_bytes()[:2000]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["mode.png", "mode.svg"]  # no temporary files left
    with pytest.raises(AnalysisError, match="unknown figure format"):
        write_figure(figure, tmp_path / "mode.jpg")


def test_animated_mode_is_a_gif(lin_parker, tmp_path):
    """Two frames of a mode, written atomically as a GIF by matplotlib's Pillow writer."""
    _, _, shapes, _ = lin_parker
    path = animate_mode(shapes[5], tmp_path / "mode.gif", frames=2)
    assert path.read_bytes()[:6] in (b"GIF89a", b"GIF87a")
    with pytest.raises(AnalysisError, match=r"\.gif"):
        animate_mode(shapes[5], tmp_path / "mode.png")


def test_spatial_mode_figure_has_the_axial_view(tmp_path):
    """A 3-D mode (5-MW stage, rigid ring) drawn on a new figure gets the axial/tilt bars beside the plane."""
    loaded = planetary.load(CONFIGS / "five_mw.toml", {"ring.model": "rigid"})
    stage, model = loaded.stage, loaded.model
    shape = mode_shapes(stage, model, modal_analysis(model, count=2), [1])[0]
    figure = plot_mode_shape(shape)
    assert len(figure.axes) == 2 and figure.axes[1].patches  # the bars


def test_spectrum_and_ring_figures(lin_parker):
    """A spectrum with its mesh harmonics marked; the polar ring deformation needs polar axes."""
    t = np.arange(64) / 64 / 10.0
    spectrum = amplitude_spectrum(t, np.column_stack([1 + np.cos(20 * math.pi * t), np.sin(40 * math.pi * t)]),
                                  ["planet1", "planet2"], "N", fundamental=10.0, quantity="mesh force")
    figure = plot_spectrum(spectrum, harmonics=3)
    assert figure.axes[0].get_xlabel() == "frequency [Hz]" and "N" in figure.axes[0].get_ylabel()
    with pytest.raises(AnalysisError, match="channels"):
        plot_spectrum(spectrum, channels=["planet9"])
    stage, model, shapes, _ = lin_parker
    ring = StageKinematics(stage, model).drawing(np.ones(model.size) * 1e-6).member("ring")
    polar = plot_ring_deformation(ring, planet_angles=stage.planet_angles, time=0.0)
    assert polar.axes[0].name == "polar"
    with pytest.raises(AnalysisError, match="polar"):
        plot_ring_deformation(ring, new_figure((3, 3)).add_subplot())


def test_sensor_figures(sensor):
    """The sensor signal with each planet's part, and its spectrum in Hz with carrier orders on a second axis."""
    figure = plot_sensor_signal(sensor)
    assert len(figure.axes[0].lines) == 6
    spectrum_figure = plot_sensor_spectrum(sensor.spectrum(), harmonics=2)
    axes = spectrum_figure.axes[0]
    assert axes.get_xlabel() == "frequency [Hz]" and len(axes.child_axes) == 1  # the carrier orders on top
