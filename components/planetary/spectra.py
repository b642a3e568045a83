"""Amplitude spectra of periodic histories: mesh forces and ring stresses of the steady state.

A history x_j = x(t₀ + jΔt), j = 0 … n − 1, that covers whole periods of a periodic signal has its
Fourier components exactly on the bins f_k = k/(nΔt) (no leakage, no window needed). The one-sided
amplitude spectrum is

    A_0 = |X_0|/n (the mean),   A_k = 2|X_k|/n (0 < k < n/2),   A_{n/2} = |X_{n/2}|/n (n even),

X_k = Σ_j x_j e^{−2πi jk/n} (numpy's FFT): a component a cos(2πf_k t + φ) has A_k = a. The steady state of
:func:`components.planetary.response.stage_response` spans whole mesh periods, so its lines lie on the
mesh harmonics k f_m. Components above the Nyquist frequency 1/(2Δt) fold back; the sampling is the
caller's (the steady state's outputs per period).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from components.planetary.response import StageResponse, mesh_names
from components.planetary.ring_fields import LINES, RingFields
from components.planetary.stage import PlanetaryStage
from gearsym import AnalysisError

#: Relative tolerance on the uniformity of a history's time steps.
UNIFORM_TOLERANCE = 1e-6


@dataclass(frozen=True)
class AmplitudeSpectrum:
    """One-sided amplitudes (frequencies × channels) of periodic histories, in ``unit``.

    ``fundamental`` [Hz]: the frequency whose harmonics the plots mark (the mesh frequency f_m), or None.
    """

    frequencies: np.ndarray
    amplitudes: np.ndarray
    labels: list[str]
    unit: str
    fundamental: float | None = None
    quantity: str = ""

    def channel(self, label: str) -> np.ndarray:
        """The amplitudes of one channel."""
        return self.amplitudes[:, self.labels.index(label)]

    def at_harmonics(self, count: int) -> np.ndarray:
        """Amplitudes at the harmonics 1 … ``count`` of the fundamental (count × channels)."""
        if self.fundamental is None:
            raise AnalysisError("this spectrum has no fundamental frequency to take harmonics of")
        bins = [int(np.argmin(np.abs(self.frequencies - k * self.fundamental))) for k in range(1, count + 1)]
        return self.amplitudes[bins]

    def records(self, relative_floor: float = 0.0) -> list[dict[str, float | str]]:
        """The lines as plain data: frequency_hz, channel, amplitude (above ``relative_floor`` × the largest non-mean line)."""
        dynamic = self.amplitudes[1:]
        largest = float(dynamic.max()) if dynamic.size else 0.0
        return [
            {"frequency_hz": float(f), "channel": label, "amplitude": float(a), "unit": self.unit}
            for i, f in enumerate(self.frequencies)
            for label, a in zip(self.labels, self.amplitudes[i])
            if i > 0 and a > relative_floor * largest
        ]


def sampling_step(times: np.ndarray) -> float:
    """Δt [s] of uniformly sampled ``times``; :class:`AnalysisError` if the steps are not uniform."""
    times = np.asarray(times, dtype=float)
    if times.ndim != 1 or times.size < 2:
        raise AnalysisError(f"a spectrum needs a 1-D history of at least 2 times, got shape {times.shape}")
    steps = np.diff(times)
    step = float(steps.mean())
    if not step > 0 or np.abs(steps - step).max() > UNIFORM_TOLERANCE * step:
        raise AnalysisError(
            f"a spectrum needs uniformly sampled times: steps range from {steps.min():.6g} s to {steps.max():.6g} s"
        )
    return step


def amplitude_spectrum(
    times: np.ndarray, values: np.ndarray, labels: Sequence[str], unit: str, *, fundamental: float | None = None,
    quantity: str = "",
) -> AmplitudeSpectrum:
    """The one-sided amplitude spectrum (module docstring) of ``values`` (times × channels) over whole periods."""
    step = sampling_step(times)
    values = np.asarray(values, dtype=float)
    if values.ndim == 1:
        values = values[:, None]
    if values.shape != (len(times), len(labels)):
        raise AnalysisError(f"values of shape {values.shape} do not match {len(times)} times × {len(labels)} channels")
    n = len(times)
    transform = np.abs(np.fft.rfft(values, axis=0)) / n
    transform[1:] *= 2.0
    if n % 2 == 0:
        transform[-1] /= 2.0
    return AmplitudeSpectrum(np.fft.rfftfreq(n, step), transform, list(labels), unit, fundamental, quantity)


def mesh_force_spectra(stage: PlanetaryStage, response: StageResponse, values: Mapping[str, float] | None = None
                       ) -> dict[str, AmplitudeSpectrum]:
    """Per mesh type, the amplitude spectra [N] of the planets' mesh forces F(t) of the steady state.

    ``values``: the parameter values of the response (the carrier speed sets f_m); channels: the mesh names.
    """
    names = mesh_names(stage)
    f_m = stage.mesh_frequency(values)
    return {kind: amplitude_spectrum(response.times, response.forces[kind], names[kind], "N", fundamental=f_m,
                                     quantity=f"{kind.replace('_', '–')} mesh force")
            for kind in response.forces}


def ring_stress_spectra(stage: PlanetaryStage, fields: RingFields, values: Mapping[str, float] | None = None,
                        x_index: int | None = None) -> AmplitudeSpectrum:
    """The amplitude spectrum [Pa] of the von Mises stress at the tooth tip, pitch line and root at one place.

    ``x_index``: the point across the face width (default its midpoint x = B/2), at planet 1's mesh;
    ``values``: the parameter values of the response (the carrier speed sets f_m).
    """
    column = fields.x.size // 2 if x_index is None else x_index
    if not 0 <= column < fields.x.size:
        raise AnalysisError(f"x_index = {x_index} is outside the {fields.x.size} points across the face width")
    stresses = np.column_stack([fields.von_mises[line][:, column] for line in LINES])
    return amplitude_spectrum(fields.times, stresses, list(LINES), "Pa", fundamental=stage.mesh_frequency(values),
                              quantity=f"ring von Mises stress at x = {fields.x[column]:.4g} m")

