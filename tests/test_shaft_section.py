"""Hollow circular section properties and shear coefficients (docs/validation.md, §5.2)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from components.shaft import section
from gearsym import ModelError, ca


def test_area_and_moments_of_a_hollow_circle():
    """A = π(D² − d²)/4, I = π(D⁴ − d⁴)/64, J = 2I, checked as the difference of two discs (D = 0.4, d = 0.1)."""
    D, d = 0.4, 0.1
    assert section.area(D, d) == pytest.approx(math.pi * 0.2**2 - math.pi * 0.05**2, rel=1e-14)
    assert section.second_moment_of_area(D, d) == pytest.approx(math.pi / 4 * (0.2**4 - 0.05**4), rel=1e-14)
    assert section.polar_moment_of_area(D, d) == pytest.approx(2 * section.second_moment_of_area(D, d), rel=1e-14)


@pytest.mark.parametrize(
    "rule, solid",
    [
        ("cowper", 6 * 1.3 / (7 + 6 * 0.3)),                   # Cowper (1966): 0.886 at ν = 0.3
        ("hutchinson", 6 * 1.3**2 / (7 + 12 * 0.3 + 4 * 0.09)),  # Hutchinson (2001): 0.925 at ν = 0.3
    ],
)
def test_shear_coefficient_solid_limit(rule, solid):
    """d = 0 gives the published solid-circle values (docs/validation.md, §5.2: Cowper 0.886, Hutchinson 0.925 at ν = 0.3).

    This catches a dropped (1 + ν) factor in the Hutchinson numerator, which would give 0.712.
    """
    kappa = section.shear_coefficient(rule, 0.3, 0.2, 0.0)
    assert kappa == pytest.approx(solid, rel=1e-14)
    assert kappa == pytest.approx({"cowper": 0.886, "hutchinson": 0.925}[rule], abs=5e-4)


@pytest.mark.parametrize(
    "rule, ratio, expected",
    [("cowper", 0.5, 0.620), ("hutchinson", 0.5, 0.657), ("cowper", 0.8, 0.541), ("hutchinson", 0.8, 0.576)],
)
def test_shear_coefficient_hollow_values(rule, ratio, expected):
    """Hollow circles at ν = 0.3, m = d/D = 0.5 and 0.8: the values of docs/validation.md, §5.2 (three digits)."""
    assert section.shear_coefficient(rule, 0.3, 1.0, ratio) == pytest.approx(expected, abs=5e-4)


def test_shear_coefficient_thin_walled_limit():
    """d → D: Cowper's thin-walled tube 2(1 + ν)/(4 + 3ν) (Cowper 1966); Hutchinson's form → (1 + ν)/(2 + ν)."""
    nu = 0.3
    assert section.shear_coefficient("cowper", nu, 1.0, 1.0 - 1e-9) == pytest.approx(2 * 1.3 / (4 + 0.9), rel=1e-8)
    assert section.shear_coefficient("hutchinson", nu, 1.0, 1.0 - 1e-9) == pytest.approx(1.3 / 2.3, rel=1e-8)


def test_section_functions_accept_symbolic_diameters():
    """With CasADi SX diameters and ν the expressions evaluate to the float results (diameters stay symbolic)."""
    D, d, nu = ca.SX.sym("D"), ca.SX.sym("d"), ca.SX.sym("nu")
    expressions = [section.area(D, d), section.second_moment_of_area(D, d), section.polar_moment_of_area(D, d)]
    expressions += [section.shear_coefficient(rule, nu, D, d) for rule in section.SHEAR_RULES]
    f = ca.Function("section", [D, d, nu], [ca.vertcat(*expressions)])
    numbers = [section.area(0.3, 0.12), section.second_moment_of_area(0.3, 0.12), section.polar_moment_of_area(0.3, 0.12)]
    numbers += [section.shear_coefficient(rule, 0.28, 0.3, 0.12) for rule in section.SHEAR_RULES]
    assert np.allclose(np.array(f(0.3, 0.12, 0.28)).ravel(), numbers, rtol=1e-14)


def test_unknown_shear_rule_names_the_rule_and_the_allowed_ones():
    """An unknown rule is a ModelError naming it and the rules of docs/validation.md, §5.2."""
    with pytest.raises(ModelError, match=r"'timoshenko'.*\['cowper', 'hutchinson'\]"):
        section.shear_coefficient("timoshenko", 0.3, 0.2, 0.1)
