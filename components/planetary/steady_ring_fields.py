"""Ring stress and deformation at the tooth lines, as CasADi expressions of the harmonic-balance steady state.

The symbolic counterpart of :mod:`components.planetary.ring_fields`: the same points — across the face width at
planet 1's mesh angle, at the tooth tip (the bore R0), pitch line and tooth root — and the same quantities, the
von Mises stress of the 3-D isotropic Hooke's law and the deformation |u| = √(u_r² + u_θ² + u_x²) of the total
state q̄ + x(t) (:mod:`components.ring.recovery` states the formulas). Here every strain and displacement at a
point is a row B(p) over the ring's coordinates that stays symbolic in the ring's parameters — the radial
factors in γ and B (:meth:`components.ring.elastic.ElasticRing.site_field`), the Lamé constants in E and ν — so the
fields, their maxima and their derivatives are exact functions of the model's parameters.

The reduced ring's basis is computed at one parameter set; derivatives with respect to the ring's own
parameters (γ, B, E, ν, supports) are exact derivatives of the reduced model, whose physical meaning holds only
while the basis represents the ring at the new values (a ring reduced over a design box of those parameters).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from components.planetary.ring_fields import LINES
from components.planetary.stage import PlanetaryStage
from components.ring.recovery import DISPLACEMENT_NAMES, STRAIN_NAMES, across_face_width, toothing_radii
from components.ring.sites import RingSite
from gearsym import AnalysisError, Model, ca

FIELD_NAMES = STRAIN_NAMES + DISPLACEMENT_NAMES


@dataclass(frozen=True)
class RingFieldExpressions:
    """von Mises stress [Pa] and deformation [m] at the tooth-line points (points × instants), for one p."""

    von_mises: ca.MX
    deformation: ca.MX
    points: int


class RingLineOperators:
    """The symbolic rows B(p) of strains and displacements at ``points`` per tooth line (module docstring)."""

    def __init__(self, stage: PlanetaryStage, model: Model, points: int = 21) -> None:
        if not stage.flexible_ring:
            raise AnalysisError("ring stress and deformation need the flexible ring (ring.model = 'flexible')")
        ring = stage.ring
        gears = stage.spec.gears
        radii = toothing_radii(gears.ring.pitch_radius, gears.ring.normal_module)
        radii["tip"] = ring.inner_radius  # the bore is the tip circle, as in components.planetary.ring_fields
        fields = []
        for line in LINES:
            x, theta, rbar = across_face_width(ring, radii[line], stage.planet_angles[0], points)
            fields += [ring.site_field(RingSite((float(xk), float(tk)), float(rk)), FIELD_NAMES)
                       for xk, tk, rk in zip(x, theta, rbar)]
        q = ca.vertcat(*[c.q for c in ring.coordinates])
        rows = ca.jacobian(ca.vertcat(*fields), q)
        E, nu = ring.symbol["youngs_modulus"], ring.symbol["poisson_ratio"]
        fixed = model.fixed_parameters
        rows, E, nu = ca.substitute([rows, E, nu], [p.symbol for p in fixed], [ca.SX(p.value) for p in fixed])
        self.count = len(LINES) * points
        self.operator = ca.Function("ring_line_rows", [model.p], [rows, E, nu], ["p"], ["rows", "E", "nu"])
        self.columns = [model.coordinate_index(c.name) for c in ring.coordinates]

    def fields(self, p: ca.MX, harmonics: ca.MX, static: ca.MX, synthesize) -> RingFieldExpressions:
        """Fields at the N instants from the real-stacked harmonics of x (n × (2H + 1)) and q̄ (n), as MX."""
        rows, E, nu = self.operator(p)
        ring_harmonics = harmonics[self.columns, :]
        samples = synthesize(ca.mtimes(rows, ring_harmonics))
        values = samples + ca.repmat(ca.mtimes(rows, static[self.columns]), 1, samples.shape[1])
        width = len(FIELD_NAMES)
        part = {name: values[np.arange(k, width * self.count, width).tolist(), :] for k, name in enumerate(FIELD_NAMES)}
        lam, mu = E * nu / ((1 + nu) * (1 - 2 * nu)), E / (2 * (1 + nu))
        er, et, ex = part["e_r"], part["e_theta"], part["e_x"]
        s_r = (lam + 2 * mu) * er + lam * (et + ex)
        s_t = (lam + 2 * mu) * et + lam * (er + ex)
        s_x = (lam + 2 * mu) * ex + lam * (er + et)
        shear = mu**2 * (part["g_rtheta"] ** 2 + part["g_rx"] ** 2 + part["g_thetax"] ** 2)
        von_mises = ca.sqrt(0.5 * ((s_r - s_t) ** 2 + (s_t - s_x) ** 2 + (s_x - s_r) ** 2) + 3 * shear)
        deformation = ca.sqrt(part["u_r"] ** 2 + part["u_theta"] ** 2 + part["u_x"] ** 2)
        return RingFieldExpressions(von_mises, deformation, self.count)


__all__ = ["RingFieldExpressions", "RingLineOperators"]
