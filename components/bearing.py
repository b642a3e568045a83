"""Spring-damper support or bearing between two ports (or a port and ground), diagonal in a frame.

Potential energy  V = ½ Σ_k k_k (b_kᵀ(u_a − u_b) − e_k)²  + ½ Σ_k κ_k (b_kᵀ(θ_a − θ_b))²
Dissipation       D = ½ Σ_k c_k (b_kᵀ(u̇_a − u̇_b))²      + ½ Σ_k γ_k (b_kᵀ(θ̇_a − θ̇_b))²

b_k are the axes of the bearing frame (the global axes rotated by ``frame_angle`` about z: for a
planet bearing, radial, tangential, axial); e_k is a position error of the bearing seat (a planet
pin offset): at rest the two ports are e apart. Only the directions given a stiffness exist.

Parameters ([N/m], [N·m/rad], [N·s/m], [N·m·s/rad], [m]): k_x, k_y, k_z, kappa_x, kappa_y, kappa_z,
c_x, …, and e_x, e_y, e_z for the directions in use.
Source: Lin & Parker (1999), eq. (3) (planar); the 3-D form of Eritenel & Parker (2009).
"""

from __future__ import annotations

from collections.abc import Mapping

from components.rigid_body import rotation_about_z
from gearsym import Energy, ModelError, Port, TwoPort, ca

TRANSLATIONS = ("x", "y", "z")
ROTATIONS = ("rx", "ry", "rz")


class Bearing(TwoPort):
    """A diagonal spring-damper between ports ``a`` and ``b`` (``b`` None: ground) in a stated frame."""

    def __init__(
        self,
        name: str,
        a: Port,
        b: Port | None = None,
        *,
        stiffness: Mapping[str, float],
        damping: Mapping[str, float] | None = None,
        offset: Mapping[str, float] | None = None,
        frame_angle: float = 0.0,
        group: str | None = None,
        source: str = "",
    ) -> None:
        super().__init__(name, a, b, group=group)
        damping = dict(damping or {})
        offset = dict(offset or {})
        known = TRANSLATIONS + ROTATIONS
        for label, table in (("stiffness", stiffness), ("damping", damping), ("offset", offset)):
            for key in table:
                allowed = TRANSLATIONS if label == "offset" else known
                if key not in allowed:
                    raise ModelError(f"bearing {name}: unknown {label} direction {key!r}; use one of {allowed}")
        for key in damping:
            if key not in stiffness:
                raise ModelError(f"bearing {name}: damping in direction {key!r} needs a stiffness in that direction")
        for key in offset:
            if key not in stiffness:
                raise ModelError(f"bearing {name}: an offset in direction {key!r} needs a stiffness in that direction")
        self.axes = rotation_about_z(frame_angle)
        self.directions: list[tuple[str, ca.SX, ca.SX, ca.SX, ca.SX]] = []
        for key in known:
            if key not in stiffness:
                continue
            rotational = key in ROTATIONS
            axis = key[-1]
            unit_k, unit_c = ("N*m/rad", "N*m*s/rad") if rotational else ("N/m", "N*s/m")
            label = f"kappa_{axis}" if rotational else f"k_{axis}"
            k = self.parameter(label, stiffness[key], unit_k, f"{name} stiffness, {key} of its frame",
                               lower=0.0, source=source)
            c = self.parameter(f"c_{key}", damping.get(key, 0.0), unit_c, f"{name} damping, {key} of its frame",
                               lower=0.0, source=source)
            e = (
                ca.SX(0)
                if rotational
                else self.parameter(f"e_{axis}", offset.get(key, 0.0), "m", f"{name} seat position error along {axis}")
            )
            b_k = ca.DM(self.axes[:, "xyz".index(axis)])
            self.directions.append((key, b_k, k, c, e))

    def _relative(self, rotational: bool, velocity: bool) -> ca.SX:
        if velocity:
            return self.relative_angular_velocity() if rotational else self.relative_velocity()
        return self.relative_rotation if rotational else self.relative_displacement

    def potential_energy(self) -> Energy:
        terms = []
        for key, b_k, k, _, e in self.directions:
            rel = ca.dot(b_k, self._relative(key in ROTATIONS, velocity=False))
            terms.append(0.5 * k * (rel - e) ** 2)
        return terms

    def dissipation(self) -> Energy:
        terms = []
        for key, b_k, _, c, _ in self.directions:
            rel = ca.dot(b_k, self._relative(key in ROTATIONS, velocity=True))
            terms.append(0.5 * c * rel**2)
        return terms
