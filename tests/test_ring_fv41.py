"""NAFEMS FV41: free thick hollow cylinder, axisymmetric (n = 0) modes, compared by family.

Source: Abbassian, Dawswell & Knowles, *NAFEMS Free Vibration Benchmarks*, Vol. 3 (1987), test FV41:
inner radius 1.8 m, outer 2.2 m, length 10 m, free–free, E = 200 GPa, ν = 0.3, ρ = 8000 kg/m³
(docs/validation.md, §4.1). Reference frequencies: the converged Ritz values recorded there (243.496, 377.385,
394.212, 397.836, 405.322 Hz, within 0.03 % of the NAFEMS targets ≈ 243.53, 377.41, 394.11, 397.72,
405.28 Hz). These are the modes with radial and axial motion — the n = 0 cos family. The n = 0 sin
family is pure torsion, which the axisymmetric benchmark does not contain; its exact free–free
frequencies are f_m = m c_s/(2L), c_s = √(G/ρ) (e.g. Graff, *Wave Motion in Elastic Solids*, §2.2),
and the Ritz basis contains these shapes (v = r cos mπx/L for m ≤ G) exactly.
"""

from __future__ import annotations

import numpy as np
import pytest

from components.ring import FlexibleRing
from gearsym import System, modal_analysis

CONVERGED_HZ = np.array([243.496, 377.385, 394.212, 397.836, 405.322])
NAFEMS_HZ = np.array([243.53, 377.41, 394.11, 397.72, 405.28])
E, NU, RHO, LENGTH = 200e9, 0.3, 8000.0, 10.0


@pytest.fixture(scope="module")
def fv41_modes():
    """Modal analysis of the FV41 cylinder (G = Q = 4, n = 0 only) through the kernel."""
    ring = FlexibleRing("cylinder", inner_radius=1.8, gamma=2.2 / 1.8, face_width=LENGTH, axial_order=4,
                        radial_order=4, max_wave=0, support_transverse=0.0, support_axial=0.0,
                        material={"youngs_modulus": E, "poisson_ratio": NU, "density": RHO})
    system = System()
    system.add(ring)
    model = system.assemble()
    modes = modal_analysis(model)
    family = []
    for k in range(len(modes)):
        family.append(model.coordinates[int(np.argmax(np.abs(modes.shapes[:, k])))].tags["family"])
    family = np.array(family)
    elastic = ~modes.rigid
    return {f: modes.frequencies_hz[elastic & (family == f)] for f in ("cos", "sin")}


def test_ring_nafems_fv41_axisymmetric_modes_within_0p3_percent(fv41_modes):
    """The first five elastic n = 0 cos-family frequencies within 0.3 % of the converged FV41 values (and of NAFEMS)."""
    computed = fv41_modes["cos"][:5]
    np.testing.assert_allclose(computed, CONVERGED_HZ, rtol=3e-3)
    np.testing.assert_allclose(computed, NAFEMS_HZ, rtol=3e-3)


def test_ring_fv41_torsion_family_is_exact(fv41_modes):
    """The n = 0 sin family is pure torsion: f_m = m c_s / 2L for m = 1 … 4 (G = 4), to 1e-8."""
    shear_speed = np.sqrt(E / (2 * (1 + NU)) / RHO)
    exact = np.arange(1, 5) * shear_speed / (2 * LENGTH)
    np.testing.assert_allclose(fv41_modes["sin"][:4], exact, rtol=1e-8)
