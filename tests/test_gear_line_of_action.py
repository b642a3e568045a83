"""Lines of action, contact normals and contact points (components.gears.line_of_action).

Sources: Lin & Parker (1999), appendix — the directions d_sp = (−sin(ψ−α), cos(ψ−α)),
d_rp = (−sin(ψ+α), cos(ψ+α)) and the deflections δ_sn, δ_rn (docs/validation.md, §1, the form
that reproduces LP99's Table); seed paper eq. (8) (helical normal with components sin α_n,
cos α_n cos β, cos α_n sin β); the involute helicoid (ISO 21771: base helix angle β_b) for the
helical tilt, checked against an explicitly built tooth surface.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from components.gears import (
    Gear,
    GearPair,
    drive_side_for_carrier_torque,
    involute,
    mesh_geometry,
    mesh_normal,
    path_offsets,
    planet_angles,
    transverse_direction,
)
from gearsym import ModelError

MM = 1e-3
DEG = math.pi / 180
Z = np.array([0.0, 0.0, 1.0])


def stage(helix=5 * DEG, planet_hand=1):
    common = dict(normal_module=23 * MM, normal_pressure_angle=25 * DEG, helix_angle=helix)
    sun = Gear(29, face_width=505 * MM, hand=-planet_hand, name="sun", **common)
    planet = Gear(31, face_width=515 * MM, hand=planet_hand, name="planet", **common)
    ring = Gear(91, face_width=505 * MM, hand=planet_hand, internal=True, name="ring", **common)
    return sun, planet, ring, GearPair(sun, planet), GearPair(ring, planet)


@pytest.mark.parametrize("psi", [0.0, 0.7, 2 * math.pi / 5, 3.0, 5.1])
def test_lin_parker_1999_directions_spur(psi):
    """For spur gears and s = +1: d_sp = (−sin(ψ−α), cos(ψ−α), 0), d_rp = (−sin(ψ+α), cos(ψ+α), 0)."""
    *_, sp, rp = stage(helix=0.0)
    alpha = sp.operating_pressure_angle
    lp_sp = np.array([-math.sin(psi - alpha), math.cos(psi - alpha), 0.0])
    lp_rp = np.array([-math.sin(psi + alpha), math.cos(psi + alpha), 0.0])
    assert np.allclose(transverse_direction("external", psi, alpha, 1), lp_sp, atol=1e-15)
    assert np.allclose(transverse_direction("internal", psi, alpha, 1), lp_rp, atol=1e-15)
    assert np.allclose(mesh_geometry(sp, psi).normal, lp_sp, atol=1e-15)
    assert np.allclose(mesh_geometry(rp, psi).normal, lp_rp, atol=1e-15)


def _rigid_displacement(u, theta, arm):
    return u + theta * np.cross(Z, arm)


@pytest.mark.parametrize("psi", [0.0, 1.3, 4.0])
def test_deflection_reproduces_lin_parker_1999(psi):
    """δ = n·(u_central(P) − u_planet(P)) with the contact points of mesh_geometry gives LP99's
    δ_sn = −x_s sinψ_sn + y_s cosψ_sn + u_s − ζ sinα − η cosα + u_n and
    δ_rn = −x_r sinψ_rn + y_r cosψ_rn + u_r + ζ sinα − η cosα − u_n (u_j = r_bj θ_j, ζ, η radial and
    tangential planet displacements), for random small motions."""
    sun, planet, ring, sp, rp = stage(helix=0.0)
    rng = np.random.default_rng(7)
    alpha = sp.operating_pressure_angle
    e_r = np.array([math.cos(psi), math.sin(psi), 0.0])
    e_t = np.array([-math.sin(psi), math.cos(psi), 0.0])
    for _ in range(5):
        xs, ys, ts, xr, yr, tr, zeta, eta, tp = rng.normal(size=9) * 1e-4
        u_planet = zeta * e_r + eta * e_t
        g = mesh_geometry(sp, psi)
        delta = g.normal @ (_rigid_displacement(np.array([xs, ys, 0]), ts, g.central_arm)
                            - _rigid_displacement(u_planet, tp, g.planet_arm))
        psi_s = psi - alpha
        lp = (-xs * math.sin(psi_s) + ys * math.cos(psi_s) + sun.base_radius * ts - zeta * math.sin(alpha)
              - eta * math.cos(alpha) + planet.base_radius * tp)
        assert delta == pytest.approx(lp, abs=1e-15)
        g = mesh_geometry(rp, psi)
        delta = g.normal @ (_rigid_displacement(np.array([xr, yr, 0]), tr, g.central_arm)
                            - _rigid_displacement(u_planet, tp, g.planet_arm))
        psi_r = psi + alpha
        lp = (-xr * math.sin(psi_r) + yr * math.cos(psi_r) + ring.base_radius * tr + zeta * math.sin(alpha)
              - eta * math.cos(alpha) - planet.base_radius * tp)
        assert delta == pytest.approx(lp, abs=1e-15)


@pytest.mark.parametrize("side", [1, -1])
def test_moment_arms_are_base_radii(side):
    """ẑ·(P × d) = s r_b,central for both meshes; about the planet −s r_bp (sun mesh), +s r_bp (ring mesh)."""
    sun, planet, ring, sp, rp = stage(helix=0.0)
    for psi in planet_angles(5):
        for pair, central, planet_sign in ((sp, sun, -1), (rp, ring, 1)):
            g = mesh_geometry(pair, psi, drive_side=side)
            assert Z @ np.cross(g.central_arm, g.transverse_direction) == pytest.approx(side * central.base_radius, rel=1e-13)
            assert Z @ np.cross(g.planet_arm, g.transverse_direction) == pytest.approx(
                planet_sign * side * planet.base_radius, rel=1e-13)


def _helicoid_normal(pair: GearPair, geometry, hand: int) -> np.ndarray:
    """Unit normal of the planet's involute helicoid flank through the pitch point, built explicitly:
    the transverse flank θ(r) = c ± (s_b/2r_b − inv α(r)) twisted by h z tan β / r with the axial
    position z; of the two flanks through the pitch point, the one whose transverse normal is ∥ d."""
    planet = pair.external_gear if pair.internal else pair.second
    rb, r_ref, beta = planet.base_radius, planet.pitch_radius, planet.helix_angle
    centre = geometry.planet_centre
    arm = geometry.contact_point - centre
    r0 = float(np.hypot(arm[0], arm[1]))
    polar0 = math.atan2(arm[1], arm[0])
    d = geometry.transverse_direction
    for sign in (1, -1):
        def surface(r, z, sign=sign):
            theta = polar0 + sign * (involute(math.acos(rb / r0)) - involute(math.acos(rb / r))) + hand * z * math.tan(beta) / r_ref
            return centre + np.array([r * math.cos(theta), r * math.sin(theta), z])

        h = 1e-6
        d_r = (surface(r0 + h, 0.0) - surface(r0 - h, 0.0)) / (2 * h)
        d_z = (surface(r0, h) - surface(r0, -h)) / (2 * h)
        if abs(d_r @ d) < 1e-6 * np.linalg.norm(d_r):  # the conjugate flank: its profile is ⟂ d
            normal = np.cross(d_r, d_z)
            normal /= np.linalg.norm(normal)
            return normal if normal @ d > 0 else -normal
    raise AssertionError("no flank through the pitch point is conjugate to d")


@pytest.mark.parametrize("side", [1, -1])
@pytest.mark.parametrize("hand", [1, -1])
@pytest.mark.parametrize("which", ["sun_planet", "ring_planet"])
def test_helical_normal_is_the_helicoid_normal(side, hand, which):
    """n = cos β_b d + χ sin β_b ẑ equals the normal of the explicitly built involute helicoid of the
    planet's loaded flank at the pitch point (both drive sides, both hands, both meshes, β = 5°, 20°)."""
    for helix in (5 * DEG, 20 * DEG):
        *_, sp, rp = stage(helix=helix, planet_hand=hand)
        pair = sp if which == "sun_planet" else rp
        for psi in (0.0, 2.0):
            g = mesh_geometry(pair, psi, drive_side=side, axial_position=0.0)
            assert np.allclose(g.normal, _helicoid_normal(pair, g, hand), atol=1e-8)
            assert np.linalg.norm(g.normal) == pytest.approx(1.0, abs=1e-15)


def test_seed_eq8_components_and_planet_thrust():
    """Unshifted stage: in the planet's radial/tangential/axial frame the normal's components have the
    magnitudes of seed eq. (8): sin α_n, cos α_n cos β, cos α_n sin β; and the sun and ring meshes push
    the planet axially in opposite senses (no net mesh thrust on a single-helical planet)."""
    *_, sp, rp = stage()
    alpha_n, beta = 25 * DEG, 5 * DEG
    for psi in planet_angles(5):
        frame = np.array([[math.cos(psi), math.sin(psi), 0.0], [-math.sin(psi), math.cos(psi), 0.0], Z])
        for side in (1, -1):
            n_sp = mesh_geometry(sp, psi, drive_side=side).normal
            n_rp = mesh_geometry(rp, psi, drive_side=side).normal
            for n in (n_sp, n_rp):
                local = np.abs(frame @ n)
                assert np.allclose(local, [math.sin(alpha_n), math.cos(alpha_n) * math.cos(beta),
                                           math.cos(alpha_n) * math.sin(beta)], atol=1e-14)
            assert n_sp[2] == pytest.approx(-n_rp[2], abs=1e-15)


@pytest.mark.parametrize("side", [1, -1])
def test_path_offsets_end_on_the_tip_circles(side):
    """The ends of the active path, pitch point + offset·d, lie on the two tip circles; high − low = g_α."""
    sun, planet, ring, sp, rp = stage()
    psi = 0.9
    for pair, central in ((sp, sun), (rp, ring)):
        g = mesh_geometry(pair, psi, drive_side=side)
        low, high = path_offsets(pair)
        assert low < 0 < high
        assert high - low == pytest.approx(pair.path_of_contact_length, rel=1e-14)
        radii = []
        for offset in (low, high):
            p = g.contact_point + offset * g.transverse_direction
            radii.append((np.linalg.norm(p[:2]) / central.tip_radius, np.linalg.norm((p - g.planet_centre)[:2]) / planet.tip_radius))
        on_tip = sorted(min(range(2), key=lambda k: abs(r[k] - 1)) for r in radii)
        assert on_tip == [0, 1]  # one end on each gear's tip circle
        assert all(min(abs(r[0] - 1), abs(r[1] - 1)) < 1e-12 for r in radii)


def test_drive_side_for_carrier_torque_loads_the_meshes_in_compression():
    """Ring fixed, carrier driven by T_c: with s = drive_side_for_carrier_torque(T_c) and compressive mesh
    forces F n on each planet (−F n on sun and ring), the planets' reaction on the carrier turns
    against T_c and the sun's load is reacted — torque balance signs: sgn(T_c,ext) = −s, sun and ring
    external torques have the sign s."""
    *_, sp, rp = stage()
    for torque in (4.21e6, -4.21e6):
        s = drive_side_for_carrier_torque(torque)
        sun_torque = ring_torque = carrier_torque = 0.0
        for psi in planet_angles(5):
            g_s, g_r = mesh_geometry(sp, psi, drive_side=s), mesh_geometry(rp, psi, drive_side=s)
            sun_torque += Z @ np.cross(g_s.central_arm, -g_s.normal)   # mesh torque on the sun
            ring_torque += Z @ np.cross(g_r.central_arm, -g_r.normal)
            carrier_torque += Z @ np.cross(g_s.planet_centre, g_s.normal + g_r.normal)  # via the planet bearing
        # external torques balance the mesh torques
        assert np.sign(-carrier_torque) == np.sign(torque)
        assert np.sign(-sun_torque) == s and np.sign(-ring_torque) == s
        assert -sun_torque - ring_torque - carrier_torque == pytest.approx(0.0, abs=1e-9)


def test_mesh_geometry_points():
    """Pitch points: r_ws e_r from the sun, −r_wp e_r from the planet; r_wr e_r from the ring, +r_wp e_r
    from the planet; the axial position is carried; the offset moves the point along d."""
    sun, planet, ring, sp, rp = stage()
    psi = 1.1
    e_r = np.array([math.cos(psi), math.sin(psi), 0.0])
    g = mesh_geometry(sp, psi, axial_position=0.1)
    assert np.allclose(g.central_arm, sp.operating_pitch_radius(sun) * e_r + 0.1 * Z, atol=1e-15)
    assert np.allclose(g.planet_arm, -sp.operating_pitch_radius(planet) * e_r + 0.1 * Z, atol=1e-14)
    g = mesh_geometry(rp, psi, offset=0.01)
    assert np.allclose(g.planet_arm, rp.operating_pitch_radius(planet) * e_r + 0.01 * g.transverse_direction, atol=1e-14)
    assert g.central_base_radius == ring.base_radius and g.planet_base_radius == planet.base_radius


def test_bad_line_of_action_input():
    """ModelError naming the argument and the rule."""
    with pytest.raises(ModelError, match="kind"):
        transverse_direction("spur", 0.0, 0.4, 1)
    with pytest.raises(ModelError, match="drive_side = 0"):
        transverse_direction("external", 0.0, 0.4, 0)
    with pytest.raises(ModelError, match="radians"):
        transverse_direction("external", 0.0, 25.0, 1)
    with pytest.raises(ModelError, match="planet_hand"):
        mesh_normal("internal", 0.0, 0.4, 0.1, planet_hand=2)
    *_, sp, rp = stage()
    with pytest.raises(ModelError, match="ring first"):
        mesh_geometry(GearPair(rp.second, rp.first), 0.0)
