"""Lamé: a free thick cylinder under internal pressure — bore displacement and von Mises stress.

Source: Timoshenko & Goodier, *Theory of Elasticity* (1970), §28 (Lamé's thick cylinder). With free
ends the stress is plane (σ_x = 0, ε_x = −2νA/E uniform, u_x linear in x — representable, the problem
is exact in 3-D): A = pR0²/(R1² − R0²), C = pR0²R1²/(R1² − R0²), σ_r = A − C/r², σ_θ = A + C/r²,
u_r(r) = [(1 − ν)A r + (1 + ν)C/r]/E. At the bore σ_r = −p, σ_θ = A + C/R0², σ_v = √(σ_r² + σ_θ² − σ_rσ_θ).

The load is the pressure's work on the bore (a SurfaceTraction, t_r = +p over x = 0…B, θ = 0…2π)
as the generalized force; the axial rigid translation it does not excite is removed by a least-squares
solve. Cylinder: R0 = 1 m, R1 = 1.5 m, B = 0.5 m, E = 200 GPa, ν = 0.3, p = 100 MPa; G = 2, Q = 4, n = 0.
The required accuracy is 1 %; the test holds 1e-4 on u_r and 1e-3 on σ_v (a boundary value of a derivative,
the slowest to converge).
"""

from __future__ import annotations

import numpy as np
import scipy.linalg as la

from components.ring import FlexibleRing, RingRecovery, RingSite, SurfaceTraction
from gearsym import System

R0, R1, WIDTH, E, NU, PRESSURE = 1.0, 1.5, 0.5, 200e9, 0.3, 100e6


def test_ring_lame_internal_pressure_bore_displacement_and_von_mises():
    """u_r and σ_v at the bore, at three places across the width, match Lamé."""
    ring = FlexibleRing("cylinder", inner_radius=R0, gamma=R1 / R0, face_width=WIDTH, axial_order=2, radial_order=4,
                        max_wave=0, support_transverse=0.0, support_axial=0.0,
                        material={"youngs_modulus": E, "poisson_ratio": NU, "density": 7800.0})
    bore = RingSite((0.0, np.pi), 0.0, (WIDTH, np.pi), 2 * np.pi)
    pressure = SurfaceTraction("pressure", ring, bore, (PRESSURE, 0.0, 0.0))
    system = System()
    system.add(ring, pressure)
    matrices = system.assemble().static_matrices()
    q = la.lstsq(matrices.K.toarray(), matrices.F)[0]

    a = PRESSURE * R0**2 / (R1**2 - R0**2)
    c = a * R1**2
    u_bore = ((1 - NU) * a * R0 + (1 + NU) * c / R0) / E
    s_r, s_theta = -PRESSURE, a + c / R0**2
    von_mises = np.sqrt(s_r**2 + s_theta**2 - s_r * s_theta)

    recovery = RingRecovery(ring, np.array([0.1, 0.5, 0.9]) * WIDTH, 0.3, 0.0)
    np.testing.assert_allclose(recovery.displacements(q)["u_r"], u_bore, rtol=1e-4)
    np.testing.assert_allclose(recovery.von_mises(q), von_mises, rtol=1e-3)
    np.testing.assert_allclose(recovery.stresses(q)["s_theta"], s_theta, rtol=1e-3)
