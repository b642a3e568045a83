"""Gear mesh: a spring-damper along the line of action between the contact points of two gears.

Mesh deflection  δ = n · (u_a(P) − u_b(P)) + e(t)       (n the unit contact normal, a the central member)
Potential energy V = ½ k(t) δ²  (``unilateral``: ½ k(t) max(δ, 0)², no force out of contact)
Dissipation      D = ½ c (n · (u̇_a − u̇_b))²,  mesh force F = k(t) δ + c δ̇.

The ports give each gear's displacement at its contact point (u_c + θ × r for a rigid gear, the
averaged field along the contact line for the flexible ring), so rotations and tilts enter through
θ × r — this gives every term of the seed paper's eq. (8). n comes from the normal pressure and helix
angles (:func:`components.gears.line_of_action.mesh_geometry`; spur: helix 0).

Stiffness k(t) = k̄ S(f_m t + γ) with a shape S of mean 1 (:mod:`components.gears.stiffness`: constant,
rectangular tooth-pair wave, contact-line wave, or their truncated Fourier series), phase γ.
Transmission error e(t) = E sin(2π f_m t + 2πγ) + e₀ (docs/paper-gaps.md, §2 Static transmission error). For statics the
mesh uses k̄ and e₀. Damping: c given, or from a damping ratio ζ and the equivalent mass m_e of the
pair along the line of action, c = 2ζ √(k̄ m_e) (e.g. Kahraman 1994; Lin & Parker 1999's model form).

Parameters: stiffness k̄ [N/m]; damping c [N·s/m] or damping_ratio ζ [1]; te_amplitude E [m],
te_mean e₀ [m] when a transmission error is modelled.
Source: Lin & Parker (1999), deflections δ_sn, δ_rn (appendix); the seed paper, eqs. (8) and (10).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from components.gears.harmonics import MeshHarmonics
from components.gears.stiffness import StiffnessShape, mesh_stiffness, mesh_stiffness_fourier
from components.gears.transmission_error import transmission_error
from gearsym import ModelError, Port, ScalarSpringLaw, TwoPort, ca


class GearMesh(ScalarSpringLaw, TwoPort):
    """A gear mesh between ports ``a`` (central member) and ``b`` (planet) along the unit ``normal``.

    With no ``shape`` the stiffness is constant; with a shape, ``frequency`` (f_m [Hz], a symbol or a
    number) or ``harmonics`` (shared time functions, for the Fourier series of the shape) is needed.
    """

    def __init__(
        self,
        name: str,
        a: Port,
        b: Port,
        normal: Sequence[float],
        *,
        stiffness: float,
        damping: float | None = None,
        damping_ratio: float | None = None,
        equivalent_mass: ca.SX | float | None = None,
        shape: StiffnessShape | None = None,
        phase: float = 0.0,
        frequency: ca.SX | float | None = None,
        harmonics: MeshHarmonics | None = None,
        transmission_error_amplitude: float | None = None,
        transmission_error_mean: float = 0.0,
        unilateral: bool = False,
        group: str | None = None,
        source: str = "",
    ) -> None:
        super().__init__(name, a, b, group=group)
        n = np.asarray(normal, dtype=float).reshape(3)
        self.normal = n / np.linalg.norm(n)
        self.phase = float(phase)
        k_mean = self.parameter("stiffness", stiffness, "N/m", f"mean mesh stiffness of {name}", lower=0.0,
                                source=source)
        if damping is not None and damping_ratio is not None:
            raise ModelError(f"mesh {name}: give damping or damping_ratio, not both")
        if damping_ratio is not None:
            if equivalent_mass is None:
                raise ModelError(f"mesh {name}: a damping ratio needs the equivalent mass of the pair")
            zeta = self.parameter("damping_ratio", damping_ratio, "1", f"mesh damping ratio of {name}", lower=0.0,
                                  source=source)
            c = 2 * zeta * ca.sqrt(k_mean * equivalent_mass)
        else:
            c = self.parameter("damping", damping or 0.0, "N*s/m", f"mesh damping of {name}", lower=0.0, source=source)
        k = k_mean
        if shape is not None:
            if harmonics is not None:
                k = mesh_stiffness_fourier(shape, k_mean, harmonics, phase)
            elif frequency is not None:
                k = mesh_stiffness(shape, k_mean, frequency, phase)
            else:
                raise ModelError(f"mesh {name}: a time-varying stiffness needs the mesh frequency or shared harmonics")
        offset, mean_offset = ca.SX(0), ca.SX(0)
        if transmission_error_amplitude is not None:
            amplitude = self.parameter("te_amplitude", transmission_error_amplitude, "m",
                                       f"static transmission error amplitude of {name}", lower=0.0, source=source)
            mean_offset = self.parameter("te_mean", transmission_error_mean, "m",
                                         f"mean static transmission error of {name}", source=source)
            if harmonics is not None:
                offset = transmission_error(amplitude, phase=phase, mean=mean_offset, harmonics=harmonics)
            elif frequency is not None:
                offset = transmission_error(amplitude, frequency, phase, mean_offset)
            else:
                raise ModelError(f"mesh {name}: a transmission error needs the mesh frequency or shared harmonics")
        self.define_spring(self.projected_deflection(self.normal), self.port_coordinates, k, damping=c, offset=offset,
                           mean_stiffness=k_mean, mean_offset=mean_offset, unilateral=unilateral)
