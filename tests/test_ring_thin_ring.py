"""Thin-ring limit: in-plane and out-of-plane n = 2, 3, 4 frequencies of a free narrow ring against Hoppe/Blevins.

Source: Blevins, *Formulas for Dynamics, Acoustics and Vibration* (2016), Table 4.16 (docs/validation.md, §4.2):
in-plane (Hoppe 1871, inextensional) f_n = n(n² − 1)/(2πR²√(n² + 1)) · √(EI_z/m);
out-of-plane (bending–torsion) f_n = n(n² − 1)/(2πR²) · √(EI_x/(m(n² + EI_x/GJ))), m = ρA, shear
flexibility and rotary inertia neglected.

Geometry: centroid radius R = 1 m, square section h = B = 20 mm (R0 = 0.99 m, R1 = 1.01 m, R/h = 50),
steel E = 200 GPa, ν = 0.3, ρ = 8000 kg/m³, free (zero springs). I_z = B h³/12 (in-plane bending),
I_x = h B³/12 (out-of-plane), J of the square from the series of Timoshenko & Goodier (§109).
The required accuracy is 2 %; the 3-D model differs from the beam formulas by shear deformation and rotary
inertia, of order (h/R)² n² ≈ 1e-3 here, so the test holds 0.5 %.
"""

from __future__ import annotations

import numpy as np
import pytest

from components.ring import FlexibleRing
from gearsym import System, modal_analysis

R, H, WIDTH = 1.0, 0.02, 0.02
E, NU, RHO = 200e9, 0.3, 8000.0


def _torsion_constant(a: float, b: float) -> float:
    """J of an a × b rectangle (a ≥ b): (ab³/3)[1 − (192/π⁵)(b/a) Σ_{k odd} tanh(kπa/2b)/k⁵]."""
    series = sum(np.tanh(k * np.pi * a / (2 * b)) / k**5 for k in range(1, 200, 2))
    return a * b**3 / 3 * (1 - 192 / np.pi**5 * (b / a) * series)


def _formulas(n: int) -> tuple[float, float]:
    mass = RHO * H * WIDTH
    in_plane = n * (n * n - 1) / (2 * np.pi * R**2 * np.sqrt(n * n + 1)) * np.sqrt(E * WIDTH * H**3 / 12 / mass)
    inertia_x = H * WIDTH**3 / 12
    shear = E / (2 * (1 + NU))
    ratio = E * inertia_x / (shear * _torsion_constant(max(H, WIDTH), min(H, WIDTH)))
    out_of_plane = n * (n * n - 1) / (2 * np.pi * R**2) * np.sqrt(E * inertia_x / (mass * (n * n + ratio)))
    return in_plane, out_of_plane


@pytest.fixture(scope="module")
def ring_modes_by_wave():
    """The lowest in-plane and out-of-plane frequency of each cos-family wave block n = 2, 3, 4."""
    ring = FlexibleRing("thin", inner_radius=R - H / 2, gamma=(R + H / 2) / (R - H / 2), face_width=WIDTH,
                        axial_order=2, radial_order=2, max_wave=4, support_transverse=0.0, support_axial=0.0,
                        material={"youngs_modulus": E, "poisson_ratio": NU, "density": RHO})
    system = System()
    system.add(ring)
    model = system.assemble()
    modes = modal_analysis(model, count=40)  # 6 rigid, then the bending pairs n = 2 … 4
    tags = [c.tags for c in model.coordinates]
    axial = np.array([t["field"] == "u" for t in tags])
    found: dict[tuple[int, str], float] = {}
    for k in np.flatnonzero(~modes.rigid):
        phi = modes.shapes[:, k]
        block = tags[int(np.argmax(np.abs(phi)))]
        if block["family"] != "cos":
            continue
        axial_share = phi[axial] @ (modes.mass_matrix @ phi)[axial]  # kinetic-energy share of u
        found.setdefault((block["wave"], "out" if axial_share > 0.5 else "in"), modes.frequencies_hz[k])
    return found


@pytest.mark.parametrize("n", [2, 3, 4])
def test_ring_thin_ring_matches_hoppe_and_blevins(ring_modes_by_wave, n):
    """In-plane (Hoppe) and out-of-plane (Blevins) frequencies of wave n within 0.5 %."""
    in_plane, out_of_plane = _formulas(n)
    assert ring_modes_by_wave[(n, "in")] == pytest.approx(in_plane, rel=5e-3)
    assert ring_modes_by_wave[(n, "out")] == pytest.approx(out_of_plane, rel=5e-3)
