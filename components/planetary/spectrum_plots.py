"""Figures of the steady state: amplitude spectra, the ring's deformation over its circumference, the sensor signal.

As in :mod:`components.planetary.plots`: each function draws into ``ax`` (or a new figure) and returns the
figure; SI units (Hz, N, Pa, m, s); mesh harmonics k·f_m are marked as dotted lines.

* :func:`plot_spectrum` — an :class:`components.planetary.spectra.AmplitudeSpectrum` (mesh forces, ring
  stress), a stem per channel, the mean left out by default;
* :func:`plot_ring_deformation` — polar: the ring's drawn circle and r = R + s·u_r(θ) at one instant, the
  planets' meshes marked (from :meth:`components.planetary.drawing.StageKinematics.response_drawing`);
* :func:`plot_sensor_signal`, :func:`plot_sensor_spectrum` — the fixed sensor's signal over the carrier
  revolutions and its spectrum, in Hz with the orders of the carrier frequency on a second axis
  (:mod:`components.planetary.vibration_signal`).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from matplotlib.axes import Axes
from matplotlib.figure import Figure

from components.planetary.drawing import MemberDrawing
from components.planetary.plots import new_figure
from components.planetary.spectra import AmplitudeSpectrum
from components.planetary.vibration_signal import DEFAULT_FLOOR, SensorSignal, SensorSpectrum
from gearsym import AnalysisError

HARMONIC_STYLE = {"color": "0.55", "ls": ":", "lw": 0.9}
#: The largest radial displacement drawn on the polar plot, as a fraction of the ring's radius.
DEFORMATION_FRACTION = 0.15


def mark_harmonics(ax: Axes, fundamental: float, count: int, symbol: str = "f_m", labels: bool = True) -> None:
    """Dotted vertical lines at k·``fundamental``, k = 1 … ``count`` (``labels``: named at the top)."""
    for k in range(1, count + 1):
        ax.axvline(k * fundamental, **HARMONIC_STYLE, label=f"mesh harmonics k·{symbol}" if k == 1 else None)
        if labels:
            ax.text(k * fundamental, 1.0, f"{k}{symbol}", transform=ax.get_xaxis_transform(), ha="center",
                    va="bottom", fontsize=7, color="0.4")


def plot_spectrum(spectrum: AmplitudeSpectrum, ax: Axes | None = None, *, harmonics: int = 8,
                  channels: Sequence[str] | None = None, include_mean: bool = False, log: bool = False) -> Figure:
    """Amplitude against frequency, one stem series per channel (slightly offset), up to ``harmonics`` + ½ of f_m."""
    if ax is None:
        ax = new_figure((8, 4)).add_subplot()
    chosen = list(channels) if channels is not None else spectrum.labels
    unknown = [c for c in chosen if c not in spectrum.labels]
    if unknown:
        raise AnalysisError(f"channels {unknown} are not in the spectrum; it has {spectrum.labels}")
    first = 0 if include_mean else 1
    f = spectrum.frequencies[first:]
    top = (harmonics + 0.5) * spectrum.fundamental if spectrum.fundamental else f[-1]
    shown = f <= top
    spacing = f[1] - f[0] if f.size > 1 else 1.0
    for j, label in enumerate(chosen):
        offset = (j - (len(chosen) - 1) / 2) * 0.1 * spacing
        stems = ax.stem(f[shown] + offset, spectrum.channel(label)[first:][shown], linefmt=f"C{j}-", markerfmt=f"C{j}o",
                        basefmt=" ", label=label)
        stems.markerline.set_markersize(3)
    if spectrum.fundamental:
        mark_harmonics(ax, spectrum.fundamental, harmonics)
    if log:
        ax.set_yscale("log")
    ax.set_xlim(0.0, top)
    ax.set_xlabel("frequency [Hz]")
    ax.set_ylabel(f"amplitude [{spectrum.unit}]")
    ax.set_title(f"{spectrum.quantity} spectrum" + ("" if include_mean else " (mean left out)"), fontsize=10, pad=14)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, ncol=2)
    return ax.figure


def plot_ring_deformation(ring: MemberDrawing, ax: Axes | None = None, *, planet_angles: Sequence[float] = (),
                          scale: float | None = None, time: float | None = None) -> Figure:
    """Polar plot of the ring's radial deformation over its circumference: r = R + ``scale``·u_r(θ) [m].

    ``scale`` default: the largest |u_r| drawn as :data:`DEFORMATION_FRACTION` of R; ``planet_angles`` ψ_n [rad]
    mark the meshes; ``time`` [s] goes into the title.
    """
    if ax is None:
        ax = new_figure((6, 6)).add_subplot(projection="polar")
    if getattr(ax, "name", "") != "polar":
        raise AnalysisError("plot_ring_deformation needs polar axes (projection='polar')")
    radial = ring.radial_displacement
    largest = float(np.abs(radial).max())
    scale = (DEFORMATION_FRACTION * ring.radius / largest if largest > 0 else 1.0) if scale is None else scale
    theta = np.append(ring.rim_angles, ring.rim_angles[0] + 2 * np.pi)
    closed = np.append(radial, radial[0])
    ax.plot(theta, np.full(theta.size, ring.radius), **HARMONIC_STYLE, label=f"drawn circle R = {ring.radius:.4g} m")
    ax.plot(theta, ring.radius + scale * closed, color="C3", lw=1.5, label=f"R + u_r × {scale:.3g}")
    if len(planet_angles):
        ax.plot(planet_angles, np.full(len(planet_angles), ring.radius), "o", color="C1", ms=5, label="planet meshes")
    ax.set_rorigin(0.0)
    ax.set_rlim(0.0, ring.radius * (1.0 + 2 * DEFORMATION_FRACTION))
    when = "" if time is None else f" at t = {time:.4g} s"
    ax.set_title(f"{ring.name}: radial deformation{when}; largest |u_r| = {largest:.3g} m", fontsize=9)
    ax.legend(fontsize=7, loc="lower left", bbox_to_anchor=(-0.1, -0.12))
    return ax.figure


def plot_sensor_signal(signal: SensorSignal, ax: Axes | None = None, *, contributions: bool = True) -> Figure:
    """The sensed signal s(t) [N] over its carrier revolutions, and each planet's windowed force."""
    if ax is None:
        ax = new_figure((9, 3.5)).add_subplot()
    t = signal.times - signal.times[0]
    if contributions:
        for n in range(signal.contributions.shape[1]):
            ax.plot(t, signal.contributions[:, n], lw=0.6, alpha=0.7, label=f"planet {n + 1} (windowed)")
    ax.plot(t, signal.signal, color="k", lw=0.8, label="sensor signal s(t)")
    ax.set_xlabel("time [s]")
    ax.set_ylabel("sensed mesh force [N]")
    ax.set_title(f"sensor at θ = {np.degrees(signal.sensor_angle):.1f}°; carrier period {1 / signal.carrier_frequency:.4g} s",
                 fontsize=10)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, ncol=3)
    return ax.figure


def plot_sensor_spectrum(spectrum: SensorSpectrum, ax: Axes | None = None, *, harmonics: int = 3,
                         relative_floor: float = DEFAULT_FLOOR, log: bool = True) -> Figure:
    """The sensor spectrum's lines above ``relative_floor`` × the largest, up to (``harmonics`` + ½) f_m;
    frequency [Hz] below, orders of the carrier frequency above."""
    if ax is None:
        ax = new_figure((10, 4)).add_subplot()
    top = (harmonics + 0.5) * spectrum.mesh_frequency
    lines = [line for line in spectrum.lines(relative_floor) if line.frequency_hz <= top]
    if lines:
        stems = ax.stem([line.frequency_hz for line in lines], [line.amplitude for line in lines], linefmt="C0-",
                        markerfmt="C0o", basefmt=" ", label="sensor signal")
        stems.markerline.set_markersize(3)
    floor = relative_floor * float(spectrum.amplitudes[1:].max())
    ax.axhline(floor, color="C3", lw=0.8, ls="--", label=f"floor {relative_floor:g} × largest")
    mark_harmonics(ax, spectrum.mesh_frequency, harmonics, labels=False)
    if log:
        ax.set_yscale("log")
    ax.set_xlim(0.0, top)
    ax.set_xlabel("frequency [Hz]")
    ax.set_ylabel("amplitude [N]")
    carrier = spectrum.carrier_frequency
    orders = ax.secondary_xaxis("top", functions=(lambda f: f / carrier, lambda o: o * carrier))
    orders.set_xlabel("order of the carrier frequency [-]", fontsize=8)
    ax.set_title(f"sensor spectrum: f_c = {carrier:.4g} Hz, f_m = {spectrum.mesh_frequency:.4g} Hz, "
                 f"{spectrum.planets} planets, Z_r = {spectrum.ring_teeth}", fontsize=9)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7)
    return ax.figure
