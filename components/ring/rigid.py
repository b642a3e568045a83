"""The rigid ring: the same annulus as a rigid body with six coordinates, on the same end springs.

Mass and inertia of the annulus R0…R1 = γR0, width B, density ρ (centre c on the axis at mid-width):

    m = ρπR0²(γ² − 1)B,   I_zz = ½ m (R0² + R1²),   I_xx = I_yy = m [(R0² + R1²)/4 + B²/12].

The distributed end springs of :mod:`components.ring.energy` (k_t = K_t/2A, k_x = K_a/2A on both faces),
integrated over the rigid motion u = u_c + θ × (P − c), give a diagonal support about c:

    V = ½ [K_t (x² + y²) + K_a z² + (K_a (R0² + R1²)/4 + K_t B²/4)(θ_x² + θ_y²) + K_t (R0² + R1²)/2 · θ_z²]

— the flexible ring with E → ∞ (tests/test_ring_supports.py checks both). With the printed measure of eq. (4)
(``support_measure = "printed"``, K_t and K_a then the densities k_t, k_x) the same form holds with the total
translational stiffnesses 4πh k and the mean square radius R0² + R0 h + h²/3 in place of K and (R0² + R1²)/2
(:mod:`components.ring.end_springs`). Same parameters as the flexible
ring (γ, B, ρ, K_t, K_a). Coordinates x, y, z [m], theta_x, theta_y, theta_z [rad] (global axes).
Ports: :meth:`port`, :meth:`site_port` give u_c + θ × (P − c) at a point or the mean of a segment.
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np

from components.ring.base import RingBase
from components.ring.end_springs import DEFAULT_MEASURE, end_spring_measure
from components.ring.parameters import ring_parameter_values
from components.ring.sites import RingSite
from gearsym import Energy, Parameter, ca

AXES = ("x", "y", "z")


class RigidRing(RingBase):
    """A rigid ring gear (annulus R0…γR0, width B) on the distributed end springs of the flexible ring."""

    def __init__(
        self,
        name: str = "ring",
        *,
        inner_radius: float,
        face_width: float | Parameter,
        gamma: float | Parameter = 1.1,
        support_transverse: float | Parameter = 18e10,
        support_axial: float | Parameter = 6e10,
        material: Mapping[str, float | Parameter] | None = None,
        front_face: float = 0.0,
        support_measure: str = DEFAULT_MEASURE,
        group: str | None = None,
        source: str = "",
    ) -> None:
        parameters = ring_parameter_values(gamma, face_width, material, support_transverse, support_axial,
                                           elastic=False)
        super().__init__(name, inner_radius=inner_radius, parameters=parameters, front_face=front_face,
                         group=group, source=source, support_measure=support_measure)
        self.support_measure = end_spring_measure(support_measure)
        self.translations = [self.coordinate(a, "m", f"translation of {name} along {a}", kind="translation", axis=a)
                             for a in AXES]
        self.rotations = [self.coordinate(f"theta_{a}", "rad", f"rotation of {name} about {a}", kind="rotation", axis=a)
                          for a in AXES]

    # ------------------------------------------------------------------ properties of the annulus
    def support_stiffness(self) -> tuple[ca.SX, ...]:
        """(k_x, k_y, k_z [N/m], κ_x, κ_y, κ_z [N·m/rad]) of the end springs about the centre.

        K_t, K_a the translational stiffnesses, ρ² the face's mean square radius under the measure:
        κ_z = K_t ρ², κ_x = κ_y = K_a ρ²/2 + K_t B²/4 (:mod:`components.ring.end_springs`).
        """
        s, springs, h = self.symbol, self.support_measure, self.inner_radius * (self.symbol["gamma"] - 1)
        kt = springs.translational_stiffness(s["support_transverse"], h)
        ka = springs.translational_stiffness(s["support_axial"], h)
        radius_squared = springs.mean_square_radius(self.inner_radius, h)
        tilt = ka * radius_squared / 2 + kt * s["face_width"] ** 2 / 4
        return kt, kt, ka, tilt, tilt, kt * radius_squared

    # ------------------------------------------------------------------ energies
    def kinetic_energy(self) -> Energy:
        m, inertia = self.mass(), self.inertia()
        return 0.5 * m * sum(c.v**2 for c in self.translations) + 0.5 * sum(
            i * c.v**2 for i, c in zip(inertia, self.rotations)
        )

    def potential_energy(self) -> Energy:
        coordinates = self.translations + self.rotations
        return 0.5 * sum(k * c.q**2 for k, c in zip(self.support_stiffness(), coordinates))

    # ------------------------------------------------------------------ ports
    def site_vectors(self, site: RingSite) -> tuple[ca.SX, ca.SX]:
        x, theta, w = self.site_samples(site)
        r = self.inner_radius + site.rbar
        zeta = w @ (x / self.face_width())
        arm = ca.vertcat(w @ (r * np.cos(theta)), w @ (r * np.sin(theta)), (zeta - 0.5) * self.symbol["face_width"])
        u_c = ca.vertcat(*[c.q for c in self.translations])
        rotation = ca.vertcat(*[c.q for c in self.rotations])
        return u_c + ca.cross(rotation, arm), rotation
