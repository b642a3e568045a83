"""Read a ring from a TOML ``[ring]`` table: the table becomes a :class:`~components.ring.spec.RingSpec`.

Format (SI units; angles in degrees where the key ends in ``_deg``)::

    [material]                     # shared; or pass material= (youngs_modulus [Pa], poisson_ratio, density [kg/m^3])
    [ring]
    model = "flexible"             # "flexible" | "rigid"
    inner_radius = 1.0275          # m, R0: the bore = tip (addendum) radius, pitch − m_n (5-MW: 1050.5 − 23 mm)
    face_width = 0.505             # m, B (seed Table 1)
    gamma = 1.1                    # R1/R0 > 1 (seed §4)
    support_transverse = 18e10     # N/m, ≥ 0: total transverse support stiffness (seed Table 4, medium)
    support_axial = 6e10           # N/m, ≥ 0: total axial support stiffness (seed Table 4, medium)
    front_face = 0.0               # optional, m: z of the face x = 0
    support_measure = "area"       # optional: "area" (default; r dr̄ dθ, supports as totals [N/m]) or "printed"
                                   # (seed eq. 4's dθ dr̄, supports as spring densities [N/m²]); both ring models
    axial_order = 4                # optional, G ≥ 0 (flexible)
    radial_order = 4               # optional, Q ≥ 0 (flexible)
    max_wave = 40                  # optional, n_max ≥ 0 (flexible): the waves n = 0 … n_max
    waves = [1]                    # optional instead of max_wave (flexible): the waves kept, distinct, ascending
    families = ["cos"]             # optional (flexible): the families kept, "cos" and/or "sin" (default both)
    axial_points = 24              # optional, Gauss points in x ≥ G + 4 (default 2(G + 4) + 8)
    radial_points = 24             # optional, Gauss points in r̄ ≥ Q + 4 (default 2(Q + 4) + 8)
    mass_damping = 0.0             # optional, 1/s: Rayleigh α (flexible)
    stiffness_damping = 0.0        # optional, s: Rayleigh β (flexible)
    cutoff = 5000.0                # optional, Hz > first mode: reduce to the modes below it (flexible)
    mesh_radius = 1.0505           # with cutoff: radius of the mesh contact lines [m] (pitch radius)
    mesh_angles_deg = [0, 72, 144, 216, 288]   # with cutoff: planet angles θ of the contact lines
    helix_angle_deg = 5.0          # optional, with cutoff: inclination of the contact lines (seed Table 1)
    mesh_contact = "line"          # optional, with cutoff: correction loads along the contact lines ("line") or at
                                   # their midpoints x = B/2 ("point", a mesh acting at the pitch-line midpoint)
    basis_tolerance = 0.03         # optional, with a design box: 0 < relative energy-norm residual ≤ 0.5 (default 0.03)
    [ring.design]                  # optional, with cutoff: the box the reduced ring is valid over, role → [lower, upper]
    gamma = [1.06, 1.30]           #   any of gamma, face_width, youngs_modulus, poisson_ratio, density,
    support_transverse = [6e10, 30e10]   # support_transverse, support_axial; lower < upper, within the
    support_axial = [2e10, 10e10]  #   parameter's physical bounds, the nominal value inside ({} : no box)
    [[ring.samples]]               # optional, with cutoff: further parameter points of the basis
    gamma = 1.05                   #   any of gamma, face_width, youngs_modulus, poisson_ratio, density,
    [[ring.samples]]               #   support_transverse, support_axial
    gamma = 1.2

A missing key, a wrong type or sign, an unknown key or a rule broken (γ ≤ 1, a mesh radius outside the ring)
raises :class:`gearsym.ConfigError` naming the full key and the rule, at load; a cutoff below the first mode
when the ring is built. In a planetary stage the mesh keys are left out: the stage gives the contact lines, and
its ``ring_planet.contact`` says whether the meshes act along them or at their midpoints.

Without ``cutoff`` a flexible ring is the full Ritz model (15552 unknowns at the defaults): right for the
ring alone (modes, statics, stresses). Coupled to meshes it is the wrong choice: a mesh deflection through a
port involves every unknown, and its energy ½kδ² a dense Hessian; give a cutoff for the reduced ring.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from components.material import MaterialSpec
from components.ring.base import RingBase
from components.ring.spec import RingSpec, build_ring
from gearsym import ConfigError


def ring_from_config(document: Mapping[str, Any], key: str = "ring", material: Mapping[str, Any] | None = None) -> RingBase:
    """The ring of ``document[key]`` (``key`` may be dotted): FlexibleRing, ReducedRing (``cutoff``) or RigidRing.

    ``material`` is a ``[material]``-like mapping; without it ``document["material"]`` is used if present,
    else steel (components.ring.parameters.STEEL; docs/paper-gaps.md, §3).
    """
    table: Any = document
    for i, part in enumerate(parts := key.split(".")):
        if not isinstance(table, Mapping) or part not in table:
            raise ConfigError(f"{'.'.join(parts[: i + 1])}: required key is missing")
        table = table[part]
    spec = RingSpec.from_mapping(table, key)
    if material is None and "material" in document:
        material = document["material"]
    return build_ring(spec, None if material is None else MaterialSpec.from_mapping(material, "material"))
