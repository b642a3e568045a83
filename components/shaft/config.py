"""Read a shaft from a TOML table: the ``[shaft]`` table becomes a :class:`~components.shaft.spec.ShaftSpec`.

Format (SI units; segments are numbered from 1 in messages, like the nodes)::

    [material]                       # shared; or pass ``material=`` explicitly
    youngs_modulus = 206e9           # Pa
    poisson_ratio = 0.3              # 1
    density = 7850.0                 # kg/m^3

    [shaft]
    name = "sun_shaft"               # optional: element name (default: the key's last part)
    shear_coefficient = "hutchinson" # "cowper" | "hutchinson" | "rigid" (no shear deformation)
    rotary_inertia = true            # optional, default true
    mass = "consistent"              # optional: "consistent" | "blended" (default: the component's rule, consistent)
    z0 = 0.0                         # optional: axial position of node 1 [m]
    axis_position = [0.0, 0.0]       # optional: (x, y) of the axis [m]
    spin_speed = 4.91                # optional: Ω [rad/s], adds the gyroscopic term
    mass_damping = 0.0               # optional: Rayleigh α [1/s]
    stiffness_damping = 0.0          # optional: Rayleigh β [s]
    sun_node = 2                     # any "<label>_node": a named node (TimoshenkoShaft.node_labels)
    [[shaft.segments]]
    length = 0.2                     # m, > 0
    outer_diameter = 0.4             # m, > 0
    inner_diameter = 0.1             # m, ≥ 0 and < outer_diameter
    elements = 1                     # optional, integer ≥ 1

The rules are those of :class:`~components.shaft.spec.ShaftSpec` and :class:`~components.material.MaterialSpec`:
every violation raises :class:`gearsym.ConfigError` naming the full key and the rule, e.g.
``shaft.segments[2].inner_diameter: must be < outer_diameter = 0.4 m, got 0.5 m``, and unknown keys of
[shaft], its segments and [material] are rejected.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from components.material import MaterialSpec
from components.shaft.shaft import TimoshenkoShaft
from components.shaft.spec import ShaftSpec, build_shaft
from gearsym import ConfigError


def _table(document: Mapping[str, Any], key: str) -> Any:
    table: Any = document
    parts = key.split(".")
    for i, part in enumerate(parts):
        if not isinstance(table, Mapping) or part not in table:
            raise ConfigError(f"{'.'.join(parts[: i + 1])}: missing table")
        table = table[part]
    return table


def shaft_from_config(document: Mapping[str, Any], key: str = "shaft", material: Mapping[str, Any] | None = None) -> TimoshenkoShaft:
    """The shaft of ``document[key]`` (``key`` may be dotted); material from ``material`` or ``document["material"]``."""
    shaft = ShaftSpec.from_mapping(_table(document, key), key)
    if material is None and "material" not in document:
        raise ConfigError("material: missing table (youngs_modulus, poisson_ratio, density); "
                          "or pass material= to shaft_from_config")
    steel = MaterialSpec.from_mapping(document["material"] if material is None else material, "material")
    return build_shaft(shaft, steel)
