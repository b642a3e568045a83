"""The ring's design parameters, declared once and shared by the flexible, reduced and rigid rings.

Parameters (local names; the component prefixes its own name):

    gamma               γ = R1/R0, thickness ratio (outer radius over bore radius) [1], > 1
    face_width          B [m], > 0
    youngs_modulus      E [Pa], > 0                      (elastic rings)
    poisson_ratio       ν [1], −1 < ν ≤ 0.499            (elastic rings; λ → ∞ at ν = ½)
    density             ρ [kg/m³], > 0
    support_transverse  K_t [N/m], ≥ 0: total transverse support stiffness, both faces together
    support_axial       K_a [N/m], ≥ 0: total axial support stiffness, both faces together

(the support stiffnesses as read by the default end-spring measure; under the seed paper's printed measure
they are the spring densities k_t, k_x of its eq. (4) [N/m²], :mod:`components.ring.end_springs`).

The bore (addendum) radius R0 is a fixed number of the toothing, not a parameter. A material entry may
be a number (declared as this ring's parameter) or a shared :class:`gearsym.Parameter`.
Sources: seed paper (γ, Table 4 support stiffnesses); docs/paper-gaps.md, §3 and §6 (steel 206 GPa, 0.3,
7850 kg/m³; Table 4 read as totals of both faces).
"""

from __future__ import annotations

from collections.abc import Mapping

from components.ring.end_springs import DEFAULT_MEASURE, end_spring_measure
from components.ring.energy import RingSymbols
from gearsym import Component, ModelError, Parameter, ca

#: Steel (docs/paper-gaps.md, §3): E [Pa], ν [1], ρ [kg/m³].
STEEL = {"youngs_modulus": 206e9, "poisson_ratio": 0.3, "density": 7850.0}

_SPECS = {
    "gamma": ("1", "thickness ratio γ = R1/R0 of the ring (outer over bore radius)", 1.0, False, float("inf")),
    "face_width": ("m", "face width B of the ring", 0.0, False, float("inf")),
    "youngs_modulus": ("Pa", "Young's modulus E of the ring", 0.0, False, float("inf")),
    "poisson_ratio": ("1", "Poisson's ratio ν of the ring", -1.0, False, 0.499),
    "density": ("kg/m^3", "density ρ of the ring", 0.0, False, float("inf")),
    "support_transverse": (
        "N/m", "total transverse support stiffness K_t of the ring, both faces together (K_t = 2 k_t A)", 0.0, True,
        float("inf"),
    ),
    "support_axial": (
        "N/m", "total axial support stiffness K_a of the ring, both faces together (K_a = 2 k_x A)", 0.0, True,
        float("inf"),
    ),
}


def declare_ring_parameters(
    component: Component, values: Mapping[str, float | Parameter], source: str = "",
    support_measure: str = DEFAULT_MEASURE,
) -> dict[str, Parameter]:
    """Declare (numbers) or share (Parameters) the ring parameters of ``values`` on ``component``; role → Parameter.

    The unit and meaning of the support stiffnesses follow the end springs' ``support_measure``.
    """
    measure = end_spring_measure(support_measure)
    declared = {}
    for role, value in values.items():
        if isinstance(value, Parameter):
            component.share(value)
            declared[role] = value
            continue
        unit, description, lower, inclusive, upper = _SPECS[role]
        if role in ("support_transverse", "support_axial"):
            unit, description = measure.unit, getattr(measure, role.split("_")[1])
        component.parameter(role, value, unit, description, lower=lower, lower_inclusive=inclusive, upper=upper,
                            source=source)
        declared[role] = component.get_parameter(role)
    return declared


def material_values(material: Mapping[str, float | Parameter] | None, elastic: bool) -> dict[str, float | Parameter]:
    """The material entries a ring needs (E, ν, ρ if ``elastic``, else ρ), from ``material`` or :data:`STEEL`."""
    material = dict(STEEL if material is None else material)
    needed = ("youngs_modulus", "poisson_ratio", "density") if elastic else ("density",)
    missing = [key for key in needed if key not in material]
    if missing:
        raise ModelError(f"ring material: missing {missing}; give {list(needed)} (numbers or Parameters)")
    return {key: material[key] for key in needed}


def ring_parameter_values(
    gamma: float | Parameter,
    face_width: float | Parameter,
    material: Mapping[str, float | Parameter] | None,
    support_transverse: float | Parameter,
    support_axial: float | Parameter,
    *,
    elastic: bool,
) -> dict[str, float | Parameter]:
    """role → value of a ring's parameters: γ, B, the material (elastic or only ρ) and the total supports K_t, K_a."""
    return {
        "gamma": gamma,
        "face_width": face_width,
        **material_values(material, elastic=elastic),
        "support_transverse": support_transverse,
        "support_axial": support_axial,
    }


def numeric_values(parameters: Mapping[str, Parameter], overrides: Mapping[str, float] | None) -> dict[str, float]:
    """role → value: each parameter's value, or the override given under its full name (checked against its rule)."""
    overrides = dict(overrides or {})
    by_name = {p.name: role for role, p in parameters.items()}
    unknown = [name for name in overrides if name not in by_name]
    if unknown:
        raise ModelError(f"unknown ring parameter(s) {unknown}; the ring has {sorted(by_name)}")
    values = {role: p.value for role, p in parameters.items()}
    for name, value in overrides.items():
        values[by_name[name]] = parameters[by_name[name]].check(float(value))
    return values


def ring_symbols(inner_radius: float, values: Mapping[str, ca.SX | float]) -> RingSymbols:
    """:class:`RingSymbols` from role → symbol (or number, for numeric evaluation)."""
    return RingSymbols(
        inner_radius,
        values["gamma"],
        values["face_width"],
        values["youngs_modulus"],
        values["poisson_ratio"],
        values["density"],
        values["support_transverse"],
        values["support_axial"],
    )
