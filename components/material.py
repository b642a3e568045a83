"""The isotropic elastic material shared by the sun shaft and the ring: a typed, validated ``[material]`` table.

    [material]
    youngs_modulus = 206e9     # Pa, E > 0
    poisson_ratio = 0.3        # 1, −1 < ν ≤ 0.499 (an isotropic solid; λ → ∞ as ν → ½)
    density = 7850.0           # kg/m^3, ρ > 0

A ring built without a material takes the steel of :data:`components.ring.parameters.STEEL`.
"""

from __future__ import annotations

from gearsym.spec import REQUIRED, Number, RuleBroken, Spec, specification


class _PoissonRatio(Number):
    """ν of an isotropic solid, −1 < ν ≤ 0.499: the elastic ring's λ = Eν/((1 + ν)(1 − 2ν)) diverges at ½."""

    def valid(self, value, owner, key):  # noqa: ANN001, ANN201 - the Number rule with an open lower bound
        value = super().valid(value, owner, key)
        if not -1.0 < value <= 0.499:
            raise RuleBroken(f"must be in (−1, 0.499] (an isotropic solid; λ → ∞ as ν → ½), got {value:g}")
        return value


@specification
class MaterialSpec(Spec):
    """Young's modulus E [Pa], Poisson's ratio ν [1], density ρ [kg/m³] (module docstring)."""

    youngs_modulus: float = REQUIRED
    poisson_ratio: float = REQUIRED
    density: float = REQUIRED

    RULES = {
        "youngs_modulus": Number("Pa", positive=True),
        "poisson_ratio": _PoissonRatio("1"),
        "density": Number("kg/m^3", positive=True),
    }
    DEFAULT_PATH = "material"

    def as_dict(self) -> dict[str, float]:
        """{youngs_modulus, poisson_ratio, density}: the material mapping the ring and shaft components take."""
        return {"youngs_modulus": self.youngs_modulus, "poisson_ratio": self.poisson_ratio, "density": self.density}
