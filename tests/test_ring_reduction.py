"""The reduced ring against the full one: frequencies below the cutoff and the static rim deflection.

Source of the method: modal truncation with static correction ("modal truncation augmentation"),
Craig & Kurdila, *Fundamentals of Structural Dynamics* (2006), §14.6; docs/ring-notes.md, §Reduced ring (fixed numeric
basis, symbolic ΦᵀK(p)Φ); the global-basis parametric
reduction over a design box, Benner, Gugercin & Willcox, SIAM Review 57:483 (2015), §4.1. Facts checked:
at the basis' parameter values the kept frequencies are the full ring's and the static response to the
correction load patterns is exact (the basis spans K⁻¹F); a basis computed at one point is first-order
only (at γ = 1.105 already some frequency > 0.2 % off: the Ritz unknowns are amplitudes of functions of
r̄/h, so a fixed Φ stretches radially with γ), so it refuses other values; a basis over a design box
(γ 1.05–1.20, K_t 6–30·1e10 N/m, seed Table 4 low/high) matches the full ring at test points that are
not its samples — every corner and interior points — to the accuracy its tolerance states; the reduced
ring's ports and stresses are the full ring's of q = Φη.

Ring: the 5-MW ring (R0 = 1027.5 mm, B = 505 mm, γ = 1.1, Table 4 medium supports) at G = Q = 3,
n_max = 10, reduced below 2500 Hz with corrections for five contact lines at the pitch radius 1050.5 mm.
"""

from __future__ import annotations

import numpy as np
import pytest
import scipy.linalg as la

from components.ring import (
    FlexibleRing, ReducedRing, RingRecovery, lowest_frequencies, ring_modes, static_response,
)
from components.ring.design_box import DesignBox
from gearsym import ModelError, Parameter, System, ca, modal_analysis

PITCH, R0, WIDTH = 1.0505, 1.0275, 0.505
ANGLES = 2 * np.pi * np.arange(5) / 5
LOAD = 1e5
CUTOFF = 2500.0
BOX = {"ring.gamma": (1.05, 1.2), "ring.support_transverse": (6e10, 30e10)}
#: The box ring's basis tolerance (relative energy-norm residual of every snapshot) and a coarser one.
TOLERANCE, COARSE = 0.01, 0.05


def _model(component):
    system = System()
    system.add(component)
    return system.assemble()


@pytest.fixture(scope="module")
def rings():
    full = FlexibleRing("ring", inner_radius=R0, face_width=WIDTH, axial_order=3, radial_order=3, max_wave=10)
    lines = [full.contact_line(t, radius=PITCH) for t in ANGLES]
    point = ReducedRing(full, cutoff=CUTOFF, loads=lines)
    box = ReducedRing(full, cutoff=CUTOFF, loads=lines, box=BOX, tolerance=TOLERANCE)
    return full, lines, (point, _model(point)), (box, _model(box))


@pytest.fixture(scope="module")
def coarse(rings):
    full, lines, _, _ = rings
    box = ReducedRing(full, cutoff=CUTOFF, loads=lines, box=BOX, tolerance=COARSE)
    return box, _model(box)


def _rim_deflection(ring, q, values=None):
    """u_r at the outer surface, mid-width, behind planet 1."""
    h = ring.thickness(values)
    return RingRecovery(ring, WIDTH / 2, 0.0, h, values).displacements(q)["u_r"][0]


def _loads(ring, lines, values=None):
    return sum(ring.site_operator(line, "displacement", values).T @ (LOAD * np.array([np.cos(t), np.sin(t), 0.0]))
               for line, t in zip(lines, ANGLES))


def _errors(full, lines, reduced, model, values):
    """(largest relative frequency error below the cutoff, relative rim-deflection error), reduced vs full."""
    modes = ring_modes(full, values)
    full_hz = np.sort(np.concatenate([m.frequencies_hz for m in modes]))
    full_hz = full_hz[full_hz < CUTOFF]
    reduced_hz = modal_analysis(model, values, count=full_hz.size).frequencies_hz
    elastic = full_hz > 0
    frequency = np.max(np.abs(reduced_hz[elastic] / full_hz[elastic] - 1))
    q_full = static_response(modes, _loads(full, lines, values))
    eta = np.linalg.solve(model.static_matrices(values).K.toarray(), reduced.basis.T @ _loads(full, lines, values))
    rim = _rim_deflection(reduced, eta, values) / _rim_deflection(full, q_full, values) - 1
    return frequency, abs(rim)


def test_ring_point_basis_is_exact_at_its_point(rings):
    """At its own point the reduced ring's frequencies below the cutoff and its rim deflection are the full ring's."""
    full, lines, (reduced, model), _ = rings
    frequency, rim = _errors(full, lines, reduced, model, None)
    assert frequency < 1e-9
    assert rim < 1e-8


def test_ring_single_point_basis_is_first_order_only(rings):
    """A basis made at γ = 1.1, used at γ = 1.105 (0.5 % off), puts some kept frequency more than 0.2 % off.

    The Ritz frequencies are those of the full ring's matrices at γ = 1.105 projected on the fixed basis: this is
    why the point ring refuses any other value (next test).
    """
    full, _, (reduced, _), _ = rings
    values = {"ring.gamma": 1.105}
    mass = stiffness = 0.0
    for _, rows, m, k in full.block_matrices(values):
        mass = mass + reduced.basis[rows].T @ m @ reduced.basis[rows]
        stiffness = stiffness + reduced.basis[rows].T @ k @ reduced.basis[rows]
    kept = int(np.sum(~np.array(reduced.structure.corrections)))
    ritz_hz = np.sqrt(la.eigvalsh(stiffness, mass)[:kept]) / (2 * np.pi)
    full_hz = lowest_frequencies(ring_modes(full, values), kept)
    assert np.max(np.abs(ritz_hz / full_hz - 1)) > 2e-3


def test_ring_point_basis_refuses_other_values_of_its_parameters(rings):
    """Every basis parameter of a point-reduced ring is pinned: another value is refused naming it; damping is free."""
    _, _, (reduced, model), _ = rings
    with pytest.raises(ModelError, match=r"ring.gamma = 1.105 is not 1.1: the basis of the reduced ring ring was "
                                         r"computed at ring.gamma = 1.1 only; declare a design box to vary it"):
        model.parameter_values({"ring.gamma": 1.105})
    with pytest.raises(ModelError, match=r"ring.support_transverse = 6e\+10 N/m is not 1.8e\+11 N/m"):
        modal_analysis(model, {"ring.support_transverse": 6e10})
    with pytest.raises(ModelError, match="ring.youngs_modulus"):
        reduced.values({"ring.youngs_modulus": 2.1e11})
    with pytest.raises(ModelError, match="ring.density"):
        reduced.get_parameter("density").value = 7800.0
    assert model.parameter_values({"ring.gamma": 1.1})[[p.name for p in model.parameters].index("ring.gamma")] == 1.1


def test_ring_box_basis_refuses_values_outside_its_box(rings):
    """A box ring accepts its parameters inside the box, refuses them outside naming the box, pins the others."""
    full, _, _, (reduced, model) = rings
    model.parameter_values({"ring.gamma": 1.2, "ring.support_transverse": 6e10})
    with pytest.raises(ModelError, match=r"ring.gamma = 1.35 is outside \[1.05, 1.2\]: the design box the reduced "
                                         r"ring ring's basis was built for"):
        model.parameter_values({"ring.gamma": 1.35})
    with pytest.raises(ModelError, match=r"support_transverse = 5e\+10 N/m is outside \[6e\+10, 3e\+11\] N/m"):
        RingRecovery(reduced, WIDTH / 2, 0.0, 0.01, {"ring.support_transverse": 5e10})
    with pytest.raises(ModelError, match=r"ring.support_axial = 2e\+10 N/m is not 6e\+10 N/m.*declare a design box"):
        model.parameter_values({"ring.support_axial": 2e10})
    full.values({"ring.gamma": 1.35})  # the full ring itself stays valid everywhere


def test_ring_box_is_checked_before_the_basis_is_built(rings):
    """A box over an unknown name, over damping, empty, or not containing the nominal point is refused, naming why."""
    full, lines, _, _ = rings
    with pytest.raises(ModelError, match=r"\['ring.thickness'\] are not parameters that set the basis"):
        ReducedRing(full, cutoff=CUTOFF, loads=lines, box={"ring.thickness": (0.1, 0.2)})
    with pytest.raises(ModelError, match=r"lower < upper"):
        ReducedRing(full, cutoff=CUTOFF, loads=lines, box={"ring.gamma": (1.2, 1.1)})
    with pytest.raises(ModelError, match=r"nominal value ring.gamma = 1.1 lies outside its design box \[1.15, 1.2\]"):
        ReducedRing(full, cutoff=CUTOFF, loads=lines, box={"ring.gamma": (1.15, 1.2)})
    with pytest.raises(ModelError, match=r"ring.support_axial = -1 N/m breaks the rule"):
        ReducedRing(full, cutoff=CUTOFF, loads=lines, box={"ring.support_axial": (-1.0, 1e11)})


@pytest.mark.parametrize("point", DesignBox(BOX).test_points(3), ids=lambda p: f"g{p['ring.gamma']:.3f}-kt{p['ring.support_transverse']:.3g}")
def test_ring_box_basis_matches_the_full_ring_inside_its_box(rings, coarse, point):
    """At every corner of the box and at interior points (none of them a sample), the box ring (tolerance 0.01) has its
    frequencies below the cutoff within 0.05 % of the full ring's and its rim deflection within 0.2 %; with the
    tolerance 0.05 the frequency errors are at least four times larger. A Ritz value's error is quadratic in the
    basis' residual, so it falls like the tolerance squared; a displacement at a point is linear in it."""
    full, lines, _, (reduced, model) = rings
    assert not any(all(np.isclose(s[k], v) for k, v in point.items()) for s in reduced.sample_points)
    frequency, rim = _errors(full, lines, reduced, model, point)
    assert frequency < 5e-4
    assert rim < 2e-3
    coarse_frequency, _ = _errors(full, lines, *coarse, point)
    assert coarse_frequency > 4 * frequency


def test_ring_box_basis_is_block_structured(rings):
    """Mode vectors live in one wave block, corrections in one harmonic class n ≡ ±k (mod 5) of the five loads; the
    reduced mass is the identity at the nominal point, and by wave it adds up to the whole at any point of the box."""
    full, _, _, (reduced, model) = rings
    layout = full.layout
    for j, (wave, correction) in enumerate(zip(reduced.structure.waves, reduced.structure.corrections)):
        blocks = {b.wave for b, rows in zip(layout.blocks, layout.block_slices()) if np.any(reduced.basis[rows, j])}
        if correction:
            assert {min(n % 5, 5 - n % 5) for n in blocks} == {wave}
        else:
            assert blocks == {wave}
    np.testing.assert_allclose(model.static_matrices().M.toarray(), np.eye(model.size), atol=1e-10)
    point = {"ring.gamma": 1.18, "ring.support_transverse": 1e11}
    total, _ = reduced.harmonic_mass_forms(1, point)  # one planet: every wave is in harmonic class 0
    np.testing.assert_allclose(total, model.static_matrices(point).M.toarray(), rtol=1e-10, atol=1e-12)


def test_ring_load_directions_give_one_correction_per_site_and_exact_statics_along_them(rings):
    """With a load direction per site (e.g. a mesh's contact normal) the point basis has one correction per site —
    5 instead of 15 — and the static response to forces along those directions stays exact."""
    full, lines, (point, _), _ = rings
    normals = [np.array([-np.sin(t - 0.4), np.cos(t - 0.4), 0.1]) / np.sqrt(1.01) for t in ANGLES]
    directed = ReducedRing(full, cutoff=CUTOFF, loads=lines, load_directions=normals)
    assert sum(directed.structure.corrections) == 5 and sum(point.structure.corrections) == 15
    model = _model(directed)
    force = sum(full.site_operator(line, "displacement").T @ (LOAD * n) for line, n in zip(lines, normals))
    q_full = static_response(ring_modes(full), force)
    eta = np.linalg.solve(model.static_matrices().K.toarray(), directed.basis.T @ force)
    assert _rim_deflection(directed, eta) == pytest.approx(_rim_deflection(full, q_full), rel=1e-8)
    with pytest.raises(ModelError, match="one unit load direction per load site"):
        ReducedRing(full, cutoff=CUTOFF, loads=lines, load_directions=normals[:4])


def test_ring_reduced_ring_owns_its_parameters_and_pins_shared_ones_in_place():
    """The reduced ring copies the parameters the full ring declared (the full ring stays valid everywhere) and
    restricts a shared one (a material of the stage) in place: every user of it is then held to the basis point."""
    modulus = Parameter("material.youngs_modulus", 206e9, "Pa", "Young's modulus", lower=0.0, lower_inclusive=False)
    full = FlexibleRing("ring", inner_radius=R0, face_width=WIDTH, axial_order=1, radial_order=1, max_wave=3,
                        material={"youngs_modulus": modulus, "poisson_ratio": 0.3, "density": 7850.0})
    with pytest.raises(ModelError, match="shared parameter material.youngs_modulus = 2.06e\\+11 Pa cannot take"):
        ReducedRing(full, cutoff=CUTOFF, overrides={"material.youngs_modulus": 2.1e11})
    reduced = ReducedRing(full, cutoff=CUTOFF)
    assert reduced.get_parameter("gamma") is not full.get_parameter("gamma")
    assert reduced.get_parameter("material.youngs_modulus") is modulus
    full.values({"ring.gamma": 1.2})
    with pytest.raises(ModelError, match="material.youngs_modulus = 2.1e\\+11 Pa is not 2.06e\\+11 Pa"):
        modulus.check(2.1e11)


def test_ring_samples_widen_the_basis_not_the_values_it_accepts(rings):
    """Further sample points join the basis (more vectors), but the parameters stay pinned without a box."""
    full, lines, (point, _), _ = rings
    sampled = ReducedRing(full, cutoff=CUTOFF, loads=lines, samples=[{"ring.gamma": 1.2}])
    assert len(sampled.coordinates) > len(point.coordinates)
    with pytest.raises(ModelError, match="declare a design box"):
        sampled.values({"ring.gamma": 1.2})


def test_ring_reduced_ports_and_stresses_are_those_of_the_expanded_field(rings):
    """Reduced port u(η) and stresses(η) equal the full ring's at q = Φη."""
    full, lines, (reduced, _), _ = rings
    eta = np.random.default_rng(5).standard_normal(len(reduced.coordinates))
    port_r, port_f = reduced.site_port(lines[2]), full.site_port(lines[2])
    p = [full.values()[role] for role in full.symbol]
    f_r = ca.Function("r", [ca.vertcat(*[c.q for c in reduced.coordinates]), ca.vertcat(*reduced.symbol.values())], [port_r.u])
    f_f = ca.Function("f", [ca.vertcat(*[c.q for c in full.coordinates]), ca.vertcat(*full.symbol.values())], [port_f.u])
    np.testing.assert_allclose(np.asarray(f_r(eta, p)), np.asarray(f_f(reduced.expand(eta), p)), rtol=1e-10, atol=1e-16)
    points = (np.array([0.0, 0.2, 0.5]), np.array([0.1, 1.0, 2.0]), np.array([0.023, 0.05, 0.09]))
    np.testing.assert_allclose(RingRecovery(reduced, *points).von_mises(eta),
                               RingRecovery(full, *points).von_mises(reduced.expand(eta)), rtol=1e-10)


def test_ring_cutoff_below_the_first_mode_is_refused(rings):
    """A cutoff at or below the first natural frequency keeps nothing: ModelError stating the rule."""
    full = rings[0]
    first = lowest_frequencies(ring_modes(full), 1)[0]
    with pytest.raises(ModelError, match="below the first mode"):
        ReducedRing(full, cutoff=0.9 * first)
    with pytest.raises(ModelError, match="must be a finite number > 0"):
        ReducedRing(full, cutoff=-1.0)


@pytest.mark.parametrize("point", [{"ring.gamma": 1.18, "ring.support_transverse": 7e10},
                                   {"ring.gamma": 1.06, "ring.support_transverse": 25e10},
                                   {"ring.gamma": 1.2, "ring.support_transverse": 6e10}], ids=("interior", "thin", "corner"))
def test_ring_box_modes_at_values_are_those_of_a_ring_reduced_there(rings, point):
    """The box ring's modes at parameter values (its reduced ΦᵀK(p)Φ, ΦᵀM(p)Φ evaluated there, no new basis): the
    first ten frequencies within 1e-3 of a ring reduced at that very point (whose kept modes are the full ring's),
    with the same circumferential wave each; they equal the box model's modal analysis at the values, move with γ
    and the supports (the coordinates' tags hold the nominal point only), and a value outside the box is refused."""
    full, lines, _, (reduced, model) = rings
    frequencies, waves = reduced.modes_at(point)
    there = ReducedRing(full, cutoff=CUTOFF, loads=lines, overrides=point)
    tags = sorted((c.tags["frequency_hz"], c.tags["wave"]) for c in there.coordinates if not c.tags["correction"])
    np.testing.assert_allclose(frequencies[:10], [f for f, _ in tags[:10]], rtol=1e-3)
    assert list(waves[:10]) == [n for _, n in tags[:10]]
    np.testing.assert_allclose(frequencies[:10], modal_analysis(model, point, count=10).frequencies_hz, rtol=1e-9)
    nominal = min(c.tags["frequency_hz"] for c in reduced.coordinates if not c.tags["correction"])
    assert abs(frequencies[0] / nominal - 1) > 0.02
    with pytest.raises(ModelError, match=r"ring.gamma = 1.35 is outside \[1.05, 1.2\]"):
        reduced.modes_at({**point, "ring.gamma": 1.35})
