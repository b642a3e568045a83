"""dω/dγ and dω/dK_t of the full and the reduced ring from the symbolic model, against central differences.

Source: Fox & Kapoor, "Rates of change of eigenvalues and eigenvectors", AIAA J. 6(12):2426, 1968:
for a mass-normalised mode, ∂ω/∂p = φᵀ(∂K̄/∂p − ω² ∂M/∂p)φ / 2ω. The derivatives of K̄(p) and M(p) are
CasADi's (reverse mode through the model's Functions ``K_static`` and ``M``), the references central
differences of the frequencies with relative steps 1e-5. At the reduction basis' own parameter values
the kept modes of the reduced ring are exact modes of the full ring, so its derivatives equal the full
ring's (Rayleigh-quotient stationarity). A point-reduced ring refuses any other value of γ or K_t, so the
central differences of a reduced ring are taken on one reduced over a small design box around the point.
"""

from __future__ import annotations

import numpy as np
import pytest

from components.ring import FlexibleRing, ReducedRing
from gearsym import System, ca, modal_analysis

PARAMETERS = ("ring.gamma", "ring.support_transverse")
MODES = range(10)


def _model(component):
    system = System()
    system.add(component)
    return system.assemble()


def _symbolic_derivatives(model) -> np.ndarray:
    """∂ω_k/∂p_j for the lowest modes, from φᵀ(∂K̄/∂p − ω²∂M/∂p)φ/2ω."""
    modes = modal_analysis(model, count=max(MODES) + 1)
    phi, lam = ca.MX.sym("phi", model.size), ca.MX.sym("lam")
    p = ca.MX.sym("p", model.p.shape[0])
    value = ca.bilin(model.K_static(p), phi, phi) - lam * ca.bilin(model.M(p), phi, phi)
    gradient = ca.Function("g", [phi, lam, p], [ca.gradient(value, p)])
    columns = [[prm.name for prm in model.parameters].index(name) for name in PARAMETERS]
    out = np.zeros((len(MODES), len(PARAMETERS)))
    for k in MODES:
        omega = np.sqrt(modes.eigenvalues[k])
        out[k] = np.asarray(gradient(modes.shapes[:, k], modes.eigenvalues[k], modes.parameter_values)).ravel()[columns] / (2 * omega)
    return out


def _finite_differences(model) -> np.ndarray:
    out = np.zeros((len(MODES), len(PARAMETERS)))
    for j, name in enumerate(PARAMETERS):
        value = model.parameter(name).value
        step = 1e-5 * value
        omega = [2 * np.pi * modal_analysis(model, {name: value + s}, count=max(MODES) + 1).frequencies_hz for s in (step, -step)]
        out[:, j] = (omega[0] - omega[1])[list(MODES)] / (2 * step)
    return out


@pytest.fixture(scope="module")
def rings():
    full = FlexibleRing("ring", inner_radius=1.0275, face_width=0.505, axial_order=2, radial_order=2, max_wave=5)
    loads = [full.contact_line(2 * np.pi * i / 5, radius=1.0505) for i in range(5)]
    reduced = ReducedRing(full, cutoff=2500.0, loads=loads)
    box = {name: (0.999 * value, 1.001 * value) for name, value in (("ring.gamma", 1.1), ("ring.support_transverse", 18e10))}
    boxed = ReducedRing(full, cutoff=2500.0, loads=loads, box=box, tolerance=1e-4)
    return _model(full), _model(reduced), _model(boxed)


def test_ring_full_frequency_derivatives_match_central_differences(rings):
    """Full ring: ∂ω/∂γ and ∂ω/∂K_t of the ten lowest modes agree with central differences to 1e-4."""
    full, _, _ = rings
    np.testing.assert_allclose(_symbolic_derivatives(full), _finite_differences(full), rtol=1e-4)


def test_ring_reduced_frequency_derivatives_match_the_full_ring_and_central_differences(rings):
    """Reduced ring (symbolic ΦᵀK(p)Φ): at its point the derivatives equal the full ring's to 1e-8; over a box of
    ±0.1 % (basis tolerance 1e-4: a derivative's error is first order in it) they agree with the box ring's central
    differences to 1e-4 and with the full ring's to 1e-3."""
    full, reduced, boxed = rings
    exact = _symbolic_derivatives(full)
    np.testing.assert_allclose(_symbolic_derivatives(reduced), exact, rtol=1e-8)
    symbolic = _symbolic_derivatives(boxed)
    np.testing.assert_allclose(symbolic, _finite_differences(boxed), rtol=1e-4)
    np.testing.assert_allclose(symbolic, exact, rtol=1e-3)
