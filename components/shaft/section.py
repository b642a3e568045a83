"""Hollow circular cross-section: area, second and polar moments of area, shear coefficient.

For outer diameter D and inner diameter d (d = 0: solid):

    A = π (D² − d²) / 4,    I = π (D⁴ − d⁴) / 64,    J = 2 I = π (D⁴ − d⁴) / 32.

J is the polar moment of area; for a circular (hollow) section it is also the torsion constant.

Shear coefficient κ of the Timoshenko beam, hollow circle, radius ratio m = d / D, Poisson ratio ν:

* ``"cowper"`` — Cowper (1966), J. Appl. Mech. 33:335–340:
      κ = 6 (1 + ν)(1 + m²)² / [(7 + 6ν)(1 + m²)² + (20 + 12ν) m²]
* ``"hutchinson"`` — Hutchinson (2001), J. Appl. Mech. 68:87–92, doi:10.1115/1.1349417, with a = D/2,
  b = d/2:
      κ = 6 (a² + b²)² (1 + ν)² / [7a⁴ + 34a²b² + 7b⁴ + ν (12a⁴ + 48a²b² + 12b⁴) + ν² (4a⁴ + 16a²b² + 4b⁴)]

Both reduce to their solid-circle values at m = 0 (Cowper 6(1+ν)/(7+6ν), Hutchinson
6(1+ν)²/(7+12ν+4ν²)); formulas and their provenance: docs/validation.md, §5.2. Every function takes
floats or CasADi SX, so diameters and ν can stay symbolic.
"""

from __future__ import annotations

import math

from gearsym import ModelError, ca

Scalar = float | ca.SX

#: The shear-coefficient rules this module knows.
SHEAR_RULES = ("cowper", "hutchinson")


def area(outer_diameter: Scalar, inner_diameter: Scalar) -> Scalar:
    """A = π (D² − d²) / 4 [m²]."""
    return math.pi * (outer_diameter**2 - inner_diameter**2) / 4


def second_moment_of_area(outer_diameter: Scalar, inner_diameter: Scalar) -> Scalar:
    """I = π (D⁴ − d⁴) / 64 [m⁴], about any diameter."""
    return math.pi * (outer_diameter**4 - inner_diameter**4) / 64


def polar_moment_of_area(outer_diameter: Scalar, inner_diameter: Scalar) -> Scalar:
    """J = π (D⁴ − d⁴) / 32 [m⁴]; the torsion constant of a circular section."""
    return math.pi * (outer_diameter**4 - inner_diameter**4) / 32


def shear_coefficient(rule: str, poisson_ratio: Scalar, outer_diameter: Scalar, inner_diameter: Scalar) -> Scalar:
    """The shear coefficient κ of a hollow circle by ``rule`` ("cowper" or "hutchinson")."""
    nu = poisson_ratio
    if rule == "cowper":
        m2 = (inner_diameter / outer_diameter) ** 2
        s = (1 + m2) ** 2
        return 6 * (1 + nu) * s / ((7 + 6 * nu) * s + (20 + 12 * nu) * m2)
    if rule == "hutchinson":
        a2, b2 = (outer_diameter / 2) ** 2, (inner_diameter / 2) ** 2
        a4, b4, ab = a2**2, b2**2, a2 * b2
        denominator = (
            7 * a4 + 34 * ab + 7 * b4
            + nu * (12 * a4 + 48 * ab + 12 * b4)
            + nu**2 * (4 * a4 + 16 * ab + 4 * b4)
        )
        return 6 * (a2 + b2) ** 2 * (1 + nu) ** 2 / denominator
    raise ModelError(f"shear_coefficient: unknown rule {rule!r}; the allowed rules are {list(SHEAR_RULES)}")
