"""Static transmission error of a mesh as a CasADi SX expression of the time symbol.

    e(t) = E sin(2π f_m t + 2π γ) + e₀

E [m] the amplitude (the paper's 0.022 mm, seed Table 1), f_m [Hz] the mesh frequency, γ the mesh
phase of :mod:`components.gears.phasing` (the same convention as the stiffness: a mesh with phase γ
runs γ T_m ahead, e_n(t) = e_ref(t + γ_n T_m)), e₀ [m] a constant part (mean). e enters the mesh
deflection as δ = n·(u_central − u_planet) + e(t): a positive e compresses the mesh
(:mod:`components.gears.line_of_action`). Its time mean is e₀ (the static offset for the static
equilibrium: pass it as the spring's ``mean_offset``).

With shared harmonics (:class:`components.gears.harmonics.MeshHarmonics`) the sine is written
sin(Ωt) cos 2πγ + cos(Ωt) sin 2πγ, so the time functions are common to all meshes.

Source: docs/paper-gaps.md, §2 (the project's decision on the transmission-error form); seed
paper, Table 1 (amplitude).
"""

from __future__ import annotations

import math

from components.gears.harmonics import MeshHarmonics
from gearsym import TIME, ModelError, ca

__all__ = ["transmission_error"]


def transmission_error(
    amplitude: ca.SX | float,
    frequency: ca.SX | float | None = None,
    phase: ca.SX | float = 0.0,
    mean: ca.SX | float = 0.0,
    *,
    harmonics: MeshHarmonics | None = None,
    time: ca.SX = TIME,
) -> ca.SX:
    """e(t) = E sin(2π f_m t + 2πγ) + e₀ [m] (module docstring).

    Give either ``frequency`` f_m [Hz] (a sine of its own) or ``harmonics`` (shared time functions;
    its frequency is used). A numeric amplitude must be ≥ 0 (the phase carries the sign).
    """
    if not isinstance(amplitude, ca.SX) and not float(amplitude) >= 0.0:
        raise ModelError(f"transmission error: amplitude = {amplitude!r} m breaks the rule E ≥ 0 (the phase carries the sign)")
    if harmonics is not None:
        if frequency is not None:
            raise ModelError("transmission error: give frequency or harmonics, not both (harmonics carry the frequency)")
        if isinstance(phase, ca.SX):
            c, s = ca.cos(2 * math.pi * phase), ca.sin(2 * math.pi * phase)
        else:
            c, s = math.cos(2 * math.pi * float(phase)), math.sin(2 * math.pi * float(phase))
        return amplitude * (harmonics.sin(1) * c + harmonics.cos(1) * s) + mean
    if frequency is None:
        raise ModelError("transmission error: a frequency f_m [Hz] (or shared harmonics) is needed")
    if not isinstance(frequency, ca.SX) and not float(frequency) > 0.0:
        raise ModelError(f"transmission error: frequency = {frequency!r} Hz breaks the rule f_m > 0")
    return amplitude * ca.sin(2 * math.pi * frequency * time + 2 * math.pi * phase) + mean
