"""Symbolic geometry: the shaft's diameters stay CasADi parameters through assembly.

A model assembled once with the diameters symbolic, evaluated at two outer diameters, must equal two
models assembled with those numbers substituted before differentiation (gearsym/symbols.py: numbers are substituted only when a model is evaluated); and the
exact derivative dK/dD the symbolic model gives must match central finite differences, as must the
eigenvalue sensitivity dω²/dD = φᵀ(dK/dD − ω² dM/dD)φ (Fox & Kapoor 1968, mass-normalised φ).
"""

from __future__ import annotations

import numpy as np
import pytest

from components.shaft import ShaftMaterial, ShaftSegment, TimoshenkoShaft
from gearsym import System, ca, modal_analysis

STEEL = ShaftMaterial(206e9, 0.3, 7850.0)
OUTER = "shaft.segment_1.outer_diameter"


def _system(outer: float) -> tuple[TimoshenkoShaft, System]:
    shaft = TimoshenkoShaft("shaft", [ShaftSegment(0.6, outer, 0.08, 3), ShaftSegment(0.4, 0.2, 0.08, 2)], STEEL)
    system = System()
    system.add(shaft)
    system.ground(*shaft.node_coordinates(1))  # clamped at node 1: no rigid-body modes
    return shaft, system


@pytest.fixture(scope="module")
def symbolic_model():
    return _system(0.3)[1].assemble()  # every parameter symbolic


def _relative(a, b):
    return np.abs(a - b).max() / np.abs(b).max()


@pytest.mark.parametrize("outer", [0.25, 0.42])
def test_symbolic_diameter_model_equals_models_built_with_numbers(symbolic_model, outer):
    """M, K of the symbolic model at D = 0.25 m and 0.42 m equal those of models built at those D (1e-12)."""
    assert OUTER in [p.name for p in symbolic_model.parameters]
    symbolic = symbolic_model.matrices({OUTER: outer})
    numeric = _system(outer)[1].assemble([]).matrices()
    assert _relative(symbolic.K.toarray(), numeric.K.toarray()) < 1e-12
    assert _relative(symbolic.M.toarray(), numeric.M.toarray()) < 1e-12
    baseline = symbolic_model.matrices()
    assert _relative(symbolic.K.toarray(), baseline.K.toarray()) > 1e-2  # the diameter does change K


def test_exact_stiffness_derivative_and_frequency_sensitivity(symbolic_model):
    """dK/dD (CasADi AD through the section formulas and κ(D)) and dω₁²/dD agree with central differences."""
    model = symbolic_model
    index = [p.name for p in model.parameters].index(OUTER)
    p = ca.MX.sym("p", model.p.shape[0])
    jacobians = ca.Function(
        "dKdM",
        [p],
        [ca.jacobian(ca.vec(ca.densify(model.K(0, p))), p)[:, index],
         ca.jacobian(ca.vec(ca.densify(model.M(p))), p)[:, index]],
    )
    p0 = model.parameter_values()
    n = model.size
    dK, dM = (np.array(ca.DM(x).full()).reshape(n, n, order="F") for x in jacobians(p0))
    h = 1e-6
    plus, minus = model.matrices({OUTER: 0.3 + h}), model.matrices({OUTER: 0.3 - h})
    assert _relative(dK, (plus.K - minus.K).toarray() / (2 * h)) < 1e-6
    assert _relative(dM, (plus.M - minus.M).toarray() / (2 * h)) < 1e-6
    mode = modal_analysis(model)
    phi, omega2 = mode.shapes[:, 0], mode.eigenvalues[0]
    sensitivity = phi @ (dK - omega2 * dM) @ phi
    differences = (modal_analysis(model, {OUTER: 0.3 + h}).eigenvalues[0]
                   - modal_analysis(model, {OUTER: 0.3 - h}).eigenvalues[0]) / (2 * h)
    assert abs(sensitivity / differences - 1) < 1e-5
