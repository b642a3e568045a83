"""Mode-shape drawings: the drawn geometry puts the displacements where the mode's type says, and is the mode.

Sources: Lin & Parker (1999), "Analytical characterization of the unique properties of planetary gear free
vibration", J. Vib. Acoust. 121:316–321 — in a rotational mode the central members only rotate and every planet
moves alike in its own frame; in a translational mode the central members only translate; in a planet mode the
central members do not move. Eritenel & Parker (2009), J. Sound Vib. 325:397–420, for the 3-D types
(rotational-axial: central members rotate and move axially, no tilt; translational-tilting: they translate and
tilt, no axial motion). Geometry: a line of action is tangent to both base circles (involute gearing). The
elastic ring's drawn rim is its Ritz field: the reduced ring's coordinates expanded through the basis, q = Φη,
in the full ring's field (the recovery of components/ring/recovery.py).
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from threadpoolctl import threadpool_limits

from components.planetary.drawing import StageKinematics, elastic_rim_map
from components.planetary.mode_shapes import mode_shapes, modal_values
from components.planetary.mode_types import classified_stage_modes
from components.ring import FlexibleRing, ReducedRing, RingRecovery
from components.rigid_body import rotation_about_z
from gearsym import ca, modal_analysis
import components.planetary as planetary

from conftest import CONFIGS

TINY = 1e-9  # of the largest displacement (1 after normalisation)
CENTRAL = ("sun", "ring", "carrier")


def _stage_modes(config, overrides):
    loaded = planetary.load(CONFIGS / config, overrides)
    stage, model = loaded.stage, loaded.model
    modes, types = classified_stage_modes(stage, model, modal_analysis(model))
    return stage, model, modes, types


@pytest.fixture(scope="module", params=[4, 5])
def lin_parker(request):
    """Lin & Parker's example with N = 4 and 5 planets; every mode drawn."""
    stage, model, modes, types = _stage_modes("lin_parker_1999.toml", {"stage.planets": request.param})
    return stage, model, modes, types, mode_shapes(stage, model, modes, range(len(modes)), types=types)


@pytest.fixture(scope="module")
def five_mw_rigid():
    """The 5-MW stage with the rigid ring (3-D, exact mode types), its first 40 modes drawn."""
    stage, model, modes, types = _stage_modes("five_mw.toml", {"ring.model": "rigid"})
    return stage, model, modes, types, mode_shapes(stage, model, modes, range(40), types=types)


def _central(shape):
    return [m for m in shape.drawing.members if m.kind in CENTRAL]


def _planets(shape):
    return [m for m in shape.drawing.members if m.kind == "planet"]


def _of_type(shapes, kind):
    found = [s for s in shapes if s.type == kind]
    assert found, kind
    return found


def test_rotational_modes_turn_the_central_members_and_move_the_planets_alike(lin_parker):
    """Rotational modes: no central member's centre moves (1e-9); central members turn; every planet's translation
    and rotation in its own frame is the same (1e-9)."""
    *_, shapes = lin_parker
    for shape in _of_type(shapes, "rotational"):
        assert all(np.linalg.norm(m.translation) < TINY for m in _central(shape))
        assert max(m.radius * abs(m.rotation[2]) for m in _central(shape)) > 1e-3
        planets = _planets(shape)
        local = [rotation_about_z(-m.marker_angle) @ m.translation for m in planets]
        for m, u in zip(planets, local):
            np.testing.assert_allclose(u, local[0], atol=TINY)
            assert m.rotation[2] == pytest.approx(planets[0].rotation[2], abs=TINY)


def test_translational_modes_move_the_central_members_without_turning_them(lin_parker):
    """Translational modes: no central member turns (r|θ_z| below 1e-9); the central members translate."""
    *_, shapes = lin_parker
    for shape in _of_type(shapes, "translational"):
        assert all(m.radius * abs(m.rotation[2]) < TINY for m in _central(shape))
        assert max(np.linalg.norm(m.translation) for m in _central(shape)) > 1e-3


def test_planet_modes_leave_the_central_members_at_rest(lin_parker):
    """Planet modes (N ≥ 4): the sun, ring and carrier neither translate nor turn (1e-9), drawn circles and markers
    on their reference; the planets carry the whole motion (their largest displacement is the mode's, 1)."""
    *_, shapes = lin_parker
    for shape in _of_type(shapes, "planet"):
        for m in _central(shape):
            assert np.linalg.norm(m.translation) < TINY and m.radius * abs(m.rotation[2]) < TINY
            np.testing.assert_allclose(m.drawn_centre(0.01), m.centre, atol=TINY * 0.01)
            np.testing.assert_allclose(m.marker(0.01), m.marker(0.0), atol=TINY * 0.01)
        assert max(m.largest_displacement for m in _planets(shape)) == pytest.approx(1.0, rel=1e-12)


def test_the_drawing_is_the_mode_vector(lin_parker):
    """Drawn centres and markers are the mode's coordinates, normalised and magnified: a planet's (x, y) turned by
    ψ_n into the global frame, its marker turned by s θ_z; the largest displacement is 1 (1e-12)."""
    stage, model, modes, _, shapes = lin_parker
    scale = 0.01
    for shape in shapes:
        phi = modes.shapes[:, shape.index] / shape.normalisation
        for m in shape.drawing.members:
            x, y, theta = (phi[model.coordinate_index(f"{m.name}.{c}")] for c in ("x", "y", "theta_z"))
            expected = (rotation_about_z(m.marker_angle) @ np.array([x, y, 0.0]))[:2]
            np.testing.assert_allclose((m.drawn_centre(scale) - m.centre) / scale, expected, atol=1e-12)
            start, end = m.marker(scale)
            turned = np.arctan2(end[1] - start[1], end[0] - start[0]) - m.marker_angle
            assert np.angle(np.exp(1j * (turned - scale * theta))) == pytest.approx(0.0, abs=1e-9)
        assert shape.drawing.largest_displacement == pytest.approx(1.0, rel=1e-12)


def test_lines_of_action_touch_the_base_circles(lin_parker, five_mw_rigid):
    """Each mesh line runs from the central member's base circle to the planet's (1e-12 m): Lin & Parker's lumped
    base radii; for the 5-MW involute pairs the segment also lies along the transverse line of action (1e-9)."""
    for stage, model, *_ in (lin_parker, five_mw_rigid):
        kinematics = StageKinematics(stage, model)
        spec = stage.spec
        if spec.gears is None:
            bases = {"sun_planet": spec.sun.base_radius, "ring_planet": spec.ring.base_radius}
            planet_base = spec.planet.base_radius
        else:
            bases = {"sun_planet": spec.gears.sun.base_radius, "ring_planet": spec.gears.ring.base_radius}
            planet_base = spec.gears.planet.base_radius
        for mesh, drawn in zip(stage.sun_meshes + stage.ring_meshes, kinematics.drawing(np.zeros(model.size)).meshes):
            centre = stage.planets[drawn.planet].centre[:2]
            assert np.linalg.norm(drawn.ends[0]) == pytest.approx(bases[drawn.kind], abs=1e-12)
            assert np.linalg.norm(drawn.ends[1] - centre) == pytest.approx(planet_base, abs=1e-12)
            if spec.gears is not None:
                along = (drawn.ends[1] - drawn.ends[0]) / np.linalg.norm(drawn.ends[1] - drawn.ends[0])
                direction = mesh.normal[:2] / np.linalg.norm(mesh.normal[:2])
                assert abs(along[0] * direction[1] - along[1] * direction[0]) < 1e-9


def test_mesh_deflections_are_the_model_springs(five_mw_rigid):
    """The drawn mesh deflection n·(u_a − u_b) of a mode equals the model's spring deflection a(p)·φ (1e-9 of the
    largest): the ports, the sun joined to its shaft node, and the planets' frames are read right."""
    stage, model, modes, _, shapes = five_mw_rigid
    p = model.parameter_values(modal_values(model, modes))
    springs = {s.name: ca.Function("a", [model.p], [s.direction])(p).full().ravel() for s in model.springs}
    for shape in shapes[:12]:
        phi = modes.shapes[:, shape.index]
        drawn = np.array([m.deflection * shape.normalisation for m in shape.drawing.meshes])
        expected = np.array([springs[m.name] @ phi for m in shape.drawing.meshes])
        np.testing.assert_allclose(drawn, expected, atol=1e-9 * np.abs(expected).max())


def test_spatial_mode_types_in_the_axial_view(five_mw_rigid):
    """5-MW stage, rigid ring (Eritenel & Parker 2009): rotational-axial modes tilt no central member,
    translational-tilting modes move none axially, planet modes move none at all (1e-9)."""
    *_, shapes = five_mw_rigid
    for shape in _of_type(shapes, "rotational-axial"):
        assert all(abs(m.tilt) < TINY and np.linalg.norm(m.translation[:2]) < TINY for m in _central(shape))
    for shape in _of_type(shapes, "translational-tilting"):
        assert all(abs(m.axial) < TINY and abs(m.rotation[2]) * m.radius < TINY for m in _central(shape))
    for shape in _of_type(shapes, "planet"):
        assert all(m.largest_displacement < TINY for m in _central(shape))


def test_labels_carry_frequency_type_and_strain_energy_shares(lin_parker):
    """The rigid-body mode has no shares (also when the modal analysis reports NaN for it); the others list at most
    three groups, largest first, equal to the modal analysis' group shares."""
    stage, model, modes, types, shapes = lin_parker
    rigid = shapes[0]
    assert rigid.rigid and rigid.strain_energy_shares == [] and "no strain energy" in rigid.shares_text
    groups, shares = modes.group_share("strain")
    for shape in shapes[1:]:
        listed = shape.strain_energy_shares
        assert 1 <= len(listed) <= 3 and [s for _, s in listed] == sorted((s for _, s in listed), reverse=True)
        for group, share in listed:
            assert share == pytest.approx(shares[shape.index, groups.index(group)], rel=1e-12)
        assert f"{shape.frequency_hz:.1f} Hz" in shape.title and shape.type in shape.title
    nan_rows = modes.strain_energy_share.copy()
    nan_rows[modes.rigid] = np.nan
    flagged = dataclasses.replace(modes, strain_energy_share=nan_rows)
    flagged_shape = mode_shapes(stage, model, flagged, [0], types=types)[0]
    assert flagged_shape.strain_energy_shares == [] and all(v is None for v in flagged_shape.record()["mesh_shares"].values())


def test_elastic_rim_is_the_expanded_ritz_field():
    """A reduced ring's rim map applied to η equals the full ring's field of q = Φη, both through the rim map and
    through the stress recovery's displacements (1e-12 of the largest), at 72 points of the pitch circle."""
    full = FlexibleRing("ring", inner_radius=1.0275, face_width=0.505, axial_order=2, radial_order=2, max_wave=8)
    angles = 2 * np.pi * np.arange(5) / 5
    lines = [full.contact_line(a, radius=1.0505) for a in angles]
    with threadpool_limits(1):  # many small eigenproblems: one BLAS thread is several times faster on a shared machine
        reduced = ReducedRing(full, cutoff=2500.0, loads=lines)
    eta = np.random.default_rng(7).standard_normal(len(reduced.coordinates))
    theta = 2 * np.pi * np.arange(72) / 72
    drawn = (elastic_rim_map(reduced, 1.0505, theta) @ eta).reshape(-1, 3)
    q = reduced.expand(eta)
    expanded = (elastic_rim_map(full, 1.0505, theta) @ q).reshape(-1, 3)
    largest = np.abs(expanded).max()
    np.testing.assert_allclose(drawn, expanded, atol=1e-12 * largest)
    recovered = RingRecovery(full, np.full(72, 0.2525), theta, np.full(72, 1.0505 - 1.0275)).displacements(q)
    np.testing.assert_allclose(drawn[:, 0] * np.cos(theta) + drawn[:, 1] * np.sin(theta), recovered["u_r"],
                               atol=1e-12 * largest)
    np.testing.assert_allclose(-drawn[:, 0] * np.sin(theta) + drawn[:, 1] * np.cos(theta), recovered["u_theta"],
                               atol=1e-12 * largest)
    np.testing.assert_allclose(drawn[:, 2], recovered["u_x"], atol=1e-12 * largest)


@pytest.mark.slow
def test_five_mw_flexible_ring_drawing_matches_the_recovered_field():
    """The 5-MW stage with its reduced flexible ring: in the drawing of a planet mode and a rotational-axial mode
    the ring's rim is the recovered Ritz field of the mode's ring coordinates (1e-12), and the central rigid
    members of the planet mode do not move (1e-9)."""
    stage, model, modes, types = _stage_modes("five_mw.toml", None)
    ring = stage.ring
    indices = [next(t.index for t in types if t.type == kind) for kind in ("planet", "rotational-axial")]
    shapes = mode_shapes(stage, model, modes, indices, types=types)
    columns = [model.coordinate_index(c.name) for c in ring.coordinates]
    pitch = stage.spec.gears.ring_planet.operating_pitch_radius(stage.spec.gears.ring)
    for shape in shapes:
        rim = shape.drawing.member(ring.name)
        assert rim.elastic and rim.radius == pytest.approx(pitch)
        eta = modes.shapes[columns, shape.index] / shape.normalisation
        points = rim.rim_angles.size
        recovered = RingRecovery(ring, np.full(points, 0.5 * ring.face_width()), rim.rim_angles,
                                 np.full(points, pitch - ring.inner_radius)).displacements(eta)
        np.testing.assert_allclose(rim.radial_displacement, recovered["u_r"], atol=1e-12)
        np.testing.assert_allclose(rim.tangential_displacement, recovered["u_theta"], atol=1e-12)
        np.testing.assert_allclose(rim.rim_displacement[:, 2], recovered["u_x"], atol=1e-12)
    planet_mode = shapes[0]
    assert all(m.largest_displacement < TINY for m in planet_mode.drawing.members if m.kind in ("sun", "carrier"))
