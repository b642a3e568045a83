"""The ring options that follow the seed paper's print: a subset of waves and families, eq. (4)'s printed measure.

Sources: seed paper eq. (6) (u = U cos θ, v = V sin θ, w = W cos θ: one wave, one family) and eq. (4) (the end
springs integrated over "dθ dx" for x ∈ [0, h], read as dθ dr̄ with r̄ ∈ [0, h] and no Jacobian r; its
densities k then in N/m²). Analytical values (components/ring/end_springs.py): a rigid translation δ stores
½δ²K with K = 2kM₀ per direction, a rigid rotation about the axis ½θ²·2k_t M₂, about a diameter
½θ²(k_x M₂ + k_t M₀ B²/2), with the face moments M₀ = ∬dμ, M₂ = ∬r²dμ: for the area element r dr̄ dθ
M₀ = π(R1² − R0²), M₂ = π(R1⁴ − R0⁴)/2 and the support parameters are the totals K = 2kM₀; for the printed
measure M₀ = 2πh, M₂ = 2π(R1³ − R0³)/3 and the parameters are the densities k.
The energies decouple in (n, family) (docs/derivations.md, §Circumferential waves), so a ring that keeps a subset
of the blocks has exactly the matrices of those blocks in the full ring.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from components.ring import FlexibleRing, RigidRing, lowest_frequencies, ring_from_config, ring_modes
from components.ring.basis import gauss_legendre
from gearsym import ConfigError, ModelError, System, modal_analysis

R0, WIDTH, RHO = 1.0275, 0.505, 7850.0
#: Table 4's medium supports, as totals [N/m] (area) or as densities [N/m²] (printed).
KT, KA = 18e10, 6e10


def _ring(**options) -> FlexibleRing:
    return FlexibleRing("ring", inner_radius=R0, face_width=WIDTH, axial_order=1, radial_order=1,
                        support_transverse=KT, support_axial=KA, **options)


def _expected_support(measure: str, gamma: float) -> dict[str, float]:
    """Closed-form stiffnesses of the six rigid motions about the centre (module docstring)."""
    r1, h = R0 * gamma, R0 * (gamma - 1)
    if measure == "area":
        m0, m2 = math.pi * (r1**2 - R0**2), math.pi * (r1**4 - R0**4) / 2
        kt, ka = KT / (2 * m0), KA / (2 * m0)
    else:
        m0, m2 = 2 * math.pi * h, 2 * math.pi * (r1**3 - R0**3) / 3
        kt, ka = KT, KA
    return {"x": 2 * kt * m0, "y": 2 * kt * m0, "z": 2 * ka * m0, "rx": ka * m2 + kt * m0 * WIDTH**2 / 2,
            "ry": ka * m2 + kt * m0 * WIDTH**2 / 2, "rz": 2 * kt * m2}


def _coefficients(basis, function) -> np.ndarray:
    """The coefficients of ``function`` (of s ∈ [0, 1]) on an orthonormal set: ∫ φ_a f ds by an exact rule."""
    s, w = gauss_legendre(2 * basis.size + 4)
    return basis.values(s) @ (w * function(s))


def _rigid_motion(ring: FlexibleRing, motion: str, gamma: float) -> np.ndarray:
    """Ritz coordinates of a unit rigid motion about the ring's centre (0, 0, B/2), built from the field forms.

    Translation x: w = cos θ, v = −sin θ (n = 1, cos); y: w = sin θ, v = cos θ (n = 1, sin); z: u = 1 (n = 0, cos).
    Rotation about z: v = r (n = 0, sin); about y: w = (x − B/2) cos θ, v = −(x − B/2) sin θ, u = −r cos θ (n = 1,
    cos); about x: w = −(x − B/2) sin θ, v = −(x − B/2) cos θ, u = r sin θ (n = 1, sin).
    """
    h = R0 * (gamma - 1)
    one = lambda s: np.ones_like(s)  # noqa: E731
    radius = lambda t: R0 + h * t  # noqa: E731
    lever = lambda s: WIDTH * (s - 0.5)  # noqa: E731
    # (wave, family) → field → (axial function, radial function, sign); the sin family's u, w carry −sin nθ
    forms = {
        "x": ((1, "cos"), {"w": (one, one, 1.0), "v": (one, one, -1.0)}),
        "y": ((1, "sin"), {"w": (one, one, -1.0), "v": (one, one, 1.0)}),
        "z": ((0, "cos"), {"u": (one, one, 1.0)}),
        "rz": ((0, "sin"), {"v": (one, radius, 1.0)}),
        "ry": ((1, "cos"), {"w": (lever, one, 1.0), "v": (lever, one, -1.0), "u": (one, radius, -1.0)}),
        "rx": ((1, "sin"), {"w": (lever, one, 1.0), "v": (lever, one, -1.0), "u": (one, radius, -1.0)}),
    }
    (wave, family), fields = forms[motion]
    q = np.zeros(ring.layout.size)
    block = next(b for b in ring.layout.blocks if (b.wave, b.family) == (wave, family))
    k = ring.layout.radial_size
    for field, (axial, radial, sign) in fields.items():
        amplitudes = sign * np.outer(_coefficients(ring.axial_set, axial), _coefficients(ring.radial_set, radial))
        for a, o in enumerate(ring.layout.outer_indices(block, field)):
            q[o * k : (o + 1) * k] = amplitudes[a]
    return q


@pytest.mark.parametrize("measure", ["area", "printed"])
@pytest.mark.parametrize("gamma", [1.1, 1.3])
def test_rigid_motions_store_the_closed_form_spring_energy_under_both_measures(measure, gamma):
    """q_rigidᵀ K q_rigid of the six rigid motions = the closed forms of the module docstring (to 1e-10).

    Under the printed measure the translational stiffness is 4πh k: 1.29 k at γ = 1.1, 3.87 k at γ = 1.3.
    """
    ring = _ring(max_wave=1, support_measure=measure)
    values = {"ring.gamma": gamma}
    expected = _expected_support(measure, gamma)
    stiffness = np.zeros((ring.layout.size,) * 2)
    for _, rows, _, k_block in ring.block_matrices(values):
        stiffness[rows, rows] = k_block
    measured = {}
    for motion in expected:
        q = _rigid_motion(ring, motion, gamma)
        measured[motion] = q @ stiffness @ q
    for motion, value in expected.items():
        assert measured[motion] == pytest.approx(value, rel=1e-10), motion
    h = R0 * (gamma - 1)
    if measure == "printed":
        assert measured["x"] == pytest.approx(4 * math.pi * h * KT, rel=1e-10)
    else:
        assert measured["x"] == pytest.approx(KT, rel=1e-10)


@pytest.mark.parametrize("measure", ["area", "printed"])
def test_rigid_ring_supports_follow_the_measure(measure):
    """RigidRing's six support stiffnesses (through the kernel) = the closed forms, at γ = 1.1 and 1.3 (to 1e-12)."""
    rigid = RigidRing("ring", inner_radius=R0, face_width=WIDTH, support_transverse=KT, support_axial=KA,
                      support_measure=measure)
    system = System()
    system.add(rigid)
    model = system.assemble()
    order = {"x": "x", "y": "y", "z": "z", "theta_x": "rx", "theta_y": "ry", "theta_z": "rz"}
    for gamma in (1.1, 1.3):
        stiffness = model.static_matrices({"ring.gamma": gamma}).K.toarray()
        expected = _expected_support(measure, gamma)
        for i, name in enumerate(model.coordinate_names):
            assert stiffness[i, i] == pytest.approx(expected[order[name.split(".")[-1]]], rel=1e-12), name


def test_printed_measure_rigid_ring_is_the_flexible_ring_with_infinite_modulus():
    """Printed measure: RigidRing's six frequencies = the six lowest of a flexible ring with E = 2.06e17 Pa (1e-6)."""
    rigid = RigidRing("ring", inner_radius=R0, face_width=WIDTH, support_transverse=KT, support_axial=KA,
                      support_measure="printed")
    system = System()
    system.add(rigid)
    rigid_hz = modal_analysis(system.assemble()).frequencies_hz
    stiff = _ring(max_wave=1, support_measure="printed",
                  material={"youngs_modulus": 206e15, "poisson_ratio": 0.3, "density": RHO})
    np.testing.assert_allclose(lowest_frequencies(ring_modes(stiff), 6), np.sort(rigid_hz), rtol=1e-6)


def test_support_parameters_carry_the_unit_of_their_measure():
    """Totals in N/m under the area measure, eq. (4)'s densities in N/m² under the printed one."""
    for measure, unit in (("area", "N/m"), ("printed", "N/m^2")):
        ring = _ring(max_wave=0, support_measure=measure)
        units = {p.name: p.unit for p in ring.parameters}
        assert units["ring.support_transverse"] == units["ring.support_axial"] == unit


def test_printed_measure_assembles_to_the_block_matrices():
    """The kernel's quadratic-form path gives the same K as the ring's numeric blocks under the printed measure."""
    ring = _ring(max_wave=2, support_measure="printed")
    system = System()
    system.add(ring)
    values = {"ring.gamma": 1.2, "ring.support_transverse": 6e10}
    stiffness = system.assemble().static_matrices(values).K.tocsr()
    for _, rows, _, k_block in ring.block_matrices(values):
        np.testing.assert_allclose(stiffness[rows, rows].toarray(), k_block, rtol=0, atol=1e-12 * np.abs(k_block).max())


@pytest.mark.parametrize("waves, families", [((1,), ("cos",)), ((0, 2), ("cos", "sin")), ((1, 3), ("sin",))])
def test_a_subset_of_waves_has_the_modes_of_those_blocks_of_the_full_ring(waves, families):
    """Each kept block's frequencies, through the kernel, equal the full ring's block (n ≤ 3) to 1e-9."""
    full = {(m.block.wave, m.block.family): m.frequencies_hz for m in ring_modes(_ring(max_wave=3))}
    subset = _ring(waves=waves, families=families)
    assert [(b.wave, b.family) for b in subset.layout.blocks] == [(n, f) for n in waves for f in families]
    expected = np.sort(np.concatenate([full[(n, f)] for n in waves for f in families]))
    system = System()
    system.add(subset)
    measured = np.sort(modal_analysis(system.assemble()).frequencies_hz)
    elastic = expected > 1.0
    np.testing.assert_allclose(measured[elastic], expected[elastic], rtol=1e-9)
    assert subset.resolution == (1, max(waves))


def test_the_single_wave_ring_has_the_printed_number_of_unknowns_per_field_layout():
    """n = 1, cos family: three fields on (G + 4)(Q + 4) functions each, no more."""
    ring = _ring(waves=(1,), families=("cos",))
    assert len(ring.coordinates) == 3 * 5 * 5
    assert {c.tags["wave"] for c in ring.coordinates} == {1}
    assert {c.tags["family"] for c in ring.coordinates} == {"cos"}


@pytest.mark.parametrize("options, message", [
    ({"max_wave": 3, "waves": (1,)}, "not both"),
    ({"waves": ()}, "non-empty"),
    ({"waves": (2, 1)}, "ascending"),
    ({"waves": (1, 1)}, "distinct"),
    ({"waves": (-1,)}, "≥ 0"),
    ({"waves": (1.5,)}, "integers"),
    ({"families": ("cos", "tan")}, "families"),
    ({"families": ()}, "families"),
    ({"support_measure": "volume"}, "support_measure"),
])
def test_bad_ring_options_are_refused_with_the_rule(options, message):
    with pytest.raises(ModelError, match=message):
        _ring(**options)


def _table(**changes) -> dict:
    """A [ring] document of the small flexible ring (G = Q = 1) with ``changes``."""
    ring = {"model": "flexible", "inner_radius": R0, "face_width": WIDTH, "gamma": 1.1, "support_transverse": KT,
            "support_axial": KA, "axial_order": 1, "radial_order": 1}
    return {"ring": {**ring, **changes}}


def test_config_reads_waves_families_and_the_measure():
    """The [ring] keys waves, families and support_measure reach the flexible and the rigid ring."""
    ring = ring_from_config(_table(waves=[1], families=["cos"], support_measure="printed"))
    assert [(b.wave, b.family) for b in ring.layout.blocks] == [(1, "cos")]
    assert ring.energy.support_measure.name == "printed"
    rigid = ring_from_config(_table(model="rigid", support_measure="printed"))  # the flexible keys are ignored
    assert rigid.support_measure.name == "printed"
    assert ring_from_config(_table(max_wave=2)).layout.waves == (0, 1, 2)


def test_config_reduced_ring_corrects_at_the_contact_points():
    """mesh_contact = "point": the static corrections are the responses to unit loads at x = B/2 (exact there)."""
    full = ring_from_config(_table(waves=[0, 1, 2, 3, 4, 5]))
    site = full.point(0.5 * WIDTH, math.radians(72), radius=1.0505)
    operator = full.site_operator(site)
    force = operator.T @ np.array([1.0, 0.0, 0.0])
    stiffness = np.zeros((full.layout.size,) * 2)
    for _, rows, _, k_block in full.block_matrices():
        stiffness[rows, rows] = k_block
    exact = operator @ np.linalg.solve(stiffness, force)
    errors = {}
    for contact in ("point", "line"):
        table = _table(waves=[0, 1, 2, 3, 4, 5], cutoff=3000.0, mesh_radius=1.0505,
                       mesh_angles_deg=[0, 72, 144, 216, 288], helix_angle_deg=5.0, mesh_contact=contact)
        modal = ring_from_config(table).basis
        approximate = operator @ modal @ np.linalg.solve(modal.T @ stiffness @ modal, modal.T @ force)
        errors[contact] = np.abs(approximate - exact).max() / np.abs(exact).max()
    assert errors["point"] < 1e-8
    assert errors["line"] > 1e-4  # the contact lines' corrections miss the point's own static response


@pytest.mark.parametrize("changes, key", [
    ({"waves": [1], "max_wave": 3}, "ring.waves"),
    ({"waves": [2, 1]}, "ring.waves"),
    ({"waves": [0.5]}, "ring.waves"),
    ({"families": ["tan"]}, "ring.families"),
    ({"families": ["cos", "cos"]}, "ring.families"),
    ({"support_measure": "volume"}, "ring.support_measure"),
    ({"cutoff": 3000.0, "mesh_radius": 1.0505, "mesh_angles_deg": [0.0], "mesh_contact": "patch"}, "ring.mesh_contact"),
])
def test_config_refuses_bad_paper_reading_keys_naming_them(changes, key):
    with pytest.raises(ConfigError, match=key.replace(".", r"\.")):
        ring_from_config(_table(**changes))
