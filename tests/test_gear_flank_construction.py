"""Tooth-by-tooth construction of the meshes: an independent check of contact ratio and mesh phases.

Here no closed-form mesh formula is used. Each gear's flanks are drawn as explicit involute curves in
polar form, θ(r) = c ± (s_b/(2 r_b) − inv α(r)), α(r) = acos(r_b/r), for every tooth (for the ring,
every space, which is shaped like an external tooth); each flank is intersected with the transverse
line of action (direction d of Lin & Parker 1999, components.gears.line_of_action) by root finding;
a crossing is a contact candidate where the flank's tangent is perpendicular to d and it lies on the
pitch-point side of the gear's base tangent point; the active path is where the line lies inside
both tip circles (outside the ring's tip circle). Turning a gear a little tells which way contacts
run, hence where pairs enter. The cycle position of a mesh is the distance run since the last entry
over the base pitch.

Checks: (1) the mean number of pairs in contact over a mesh cycle is ε_α (its definition); (2) the
ring-to-sun phase γ_rs of components.gears.phasing for both drive sides and senses of rotation,
unshifted and with profile shifts; (3) the planet-to-planet phases γ_sn, γ_rn (Parker & Lin 2004,
docs/validation.md, §7) from the sun's and ring's own teeth.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.optimize import brentq

from components.gears import (
    Gear,
    GearPair,
    involute,
    planet_angles,
    ring_planet_phases,
    ring_to_sun_phase,
    sun_planet_phases,
    transverse_direction,
)

MM = 1e-3
DEG = math.pi / 180


def stage(shifts=(0.0, 0.0, 0.0)):
    common = dict(normal_module=23 * MM, normal_pressure_angle=25 * DEG, helix_angle=5 * DEG)
    sun = Gear(29, face_width=505 * MM, hand=-1, profile_shift=shifts[0], name="sun", **common)
    planet = Gear(31, face_width=515 * MM, hand=1, profile_shift=shifts[1], name="planet", **common)
    ring = Gear(91, face_width=505 * MM, hand=1, internal=True, profile_shift=shifts[2], name="ring", **common)
    return sun, planet, ring, GearPair(sun, planet), GearPair(ring, planet)


# ------------------------------------------------------------------------------------ flank machinery
def _flanks(gear: Gear, rotation: float, near: float):
    """Polar flank curves θ(r) of the teeth (external) or spaces (internal) centred within 0.8 rad of
    the direction ``near``; the tooth/space half-width on the base circle from the gear's own data."""
    rb = gear.base_radius
    half = (gear.base_space_width if gear.internal else gear.base_tooth_thickness) / (2 * rb)
    curves = []
    for k in range(gear.teeth):
        c = rotation + 2 * math.pi * k / gear.teeth
        if abs((c - near + math.pi) % (2 * math.pi) - math.pi) > 0.8:
            continue
        curves.append(lambda r, c=c: c + half - involute(math.acos(min(1.0, rb / r))))
        curves.append(lambda r, c=c: c - half + involute(math.acos(min(1.0, rb / r))))
    return curves


def _crossings(gear, centre, rotation, point, d, r_max):
    """Positions λ (along d from ``point``) of conjugate flank crossings on the pitch side of the gear's
    base tangent point."""
    rb = gear.base_radius
    near = math.atan2(point[1] - centre[1], point[0] - centre[0])
    lam_tangent = float(d @ (centre - point))
    found = []
    for theta in _flanks(gear, rotation, near):
        def at(r):
            return centre + r * np.array([math.cos(theta(r)), math.sin(theta(r))])

        def side(r):
            p = at(r) - point
            return d[0] * p[1] - d[1] * p[0]

        radii = np.linspace(rb * (1 + 1e-12), r_max, 40)
        values = [side(r) for r in radii]
        for r0, r1, v0, v1 in zip(radii[:-1], radii[1:], values[:-1], values[1:]):
            if v0 * v1 < 0:
                r = brentq(side, r0, r1, xtol=1e-15)
                tangent = at(r * (1 + 1e-7)) - at(r * (1 - 1e-7))
                lam = float(d @ (at(r) - point))
                perpendicular = abs(tangent @ d) < 1e-5 * np.linalg.norm(tangent)
                if perpendicular and (lam - lam_tangent) * (0.0 - lam_tangent) > 0:
                    found.append(lam)
    return found


def _chord(point, d, centre, radius):
    p = point - centre
    b, q = p @ d, p @ p - radius**2
    root = math.sqrt(b * b - q)
    return -b - root, -b + root


def _mesh_line(pair: GearPair, psi: float, drive_side: int):
    """(d, pitch point, planet centre, path interval) of the mesh at planet angle ψ, central gear at 0."""
    central = pair.internal_gear if pair.internal else pair.first
    planet = pair.external_gear if pair.internal else pair.second
    e = np.array([math.cos(psi), math.sin(psi)])
    d = transverse_direction(pair.kind, psi, pair.operating_pressure_angle, drive_side)[:2]
    pitch = pair.operating_pitch_radius(central) * e
    planet_centre = pair.operating_centre_distance * e
    p_lo, p_hi = _chord(pitch, d, planet_centre, planet.tip_radius)
    c_lo, c_hi = _chord(pitch, d, np.zeros(2), central.tip_radius)
    if pair.internal:  # outside the ring's tip circle, on the pitch point's side
        c_lo, c_hi = (c_hi, math.inf) if c_hi < 0 else (-math.inf, c_lo)
    return d, pitch, planet_centre, (max(p_lo, c_lo), min(p_hi, c_hi))


def _cycle_position(gear, centre, rotation, sense, d, pitch, path, r_max):
    """Cycle position of the mesh from ``gear``'s flanks turning with ``sense`` (±1 about +z)."""
    now = _crossings(gear, centre, rotation, pitch, d, r_max)
    later = _crossings(gear, centre, rotation + 1e-6 * sense, pitch, d, r_max)
    lam = now[0]
    moved = min(later, key=lambda x: abs(x - lam)) - lam
    direction = 1 if moved > 0 else -1
    entry = path[0] if direction > 0 else path[1]
    return ((lam - entry) * direction / gear.base_pitch) % 1.0, now


def _planet_side_position(pair, s, sigma_p, rotation):
    planet = pair.external_gear if pair.internal else pair.second
    d, pitch, centre, path = _mesh_line(pair, 0.0, s)
    return _cycle_position(planet, centre, rotation, sigma_p, d, pitch, path, 1.3 * planet.tip_radius)


# ------------------------------------------------------------------------------------------ tests
@pytest.mark.parametrize("which", ["sun_planet", "ring_planet"])
def test_mean_number_of_pairs_in_contact_is_contact_ratio(which):
    """Averaged over one angular pitch of the planet, the number of flank contacts inside the active
    path equals ε_α (1.466 / 1.608 for the stage) — the definition of the transverse contact ratio."""
    *_, sp, rp = stage()
    pair = sp if which == "sun_planet" else rp
    planet = pair.external_gear if pair.internal else pair.second
    d, pitch, centre, (lo, hi) = _mesh_line(pair, 0.0, 1)
    counts = []
    for rotation in (np.arange(100) + 0.5) / 100 * 2 * math.pi / planet.teeth:
        lams = _crossings(planet, centre, rotation, pitch, d, 1.3 * planet.tip_radius)
        counts.append(sum(lo <= lam <= hi for lam in lams))
    assert set(counts) == {1, 2}
    assert np.mean(counts) == pytest.approx(pair.transverse_contact_ratio, abs=1.0 / 100)


@pytest.mark.parametrize("shifts", [(0.0, 0.0, 0.0), (0.3, -0.1, 0.2)])
@pytest.mark.parametrize("drive_side", [1, -1])
@pytest.mark.parametrize("sun_rotation", [1, -1])
def test_ring_to_sun_phase_by_flank_construction(shifts, drive_side, sun_rotation):
    """γ_rs from the planet's own flanks at its two meshes equals ring_to_sun_phase, for both drive
    sides and senses, also with profile shifts (per mesh: the two meshes need not be coaxial here).
    The planet turns against the sun relative to the carrier: σ_p = −σ."""
    *_, sp, rp = stage(shifts)
    for rotation in (0.0, 0.037):
        phi_s, _ = _planet_side_position(sp, drive_side, -sun_rotation, rotation)
        phi_r, _ = _planet_side_position(rp, drive_side, -sun_rotation, rotation)
        expected = ring_to_sun_phase(sp, rp, drive_side=drive_side, sun_rotation=sun_rotation)
        difference = (phi_r - phi_s - expected + 0.5) % 1.0 - 0.5
        assert abs(difference) < 1e-9


def test_ring_to_sun_phase_values_of_the_stage():
    """The stage's γ_rs (this project's derivation, docs/derivations.md, §Mesh phases): 0.0047 for s σ_p = +1
    (e.g. s = +1 with the carrier turning clockwise), 0.1377 for s σ_p = −1."""
    *_, sp, rp = stage()
    assert ring_to_sun_phase(sp, rp, drive_side=1, sun_rotation=-1) == pytest.approx(0.004662, abs=1e-6)
    assert ring_to_sun_phase(sp, rp, drive_side=1, sun_rotation=1) == pytest.approx(0.137700, abs=1e-6)
    assert ring_to_sun_phase(sp, rp, drive_side=-1, sun_rotation=1) == pytest.approx(0.004662, abs=1e-6)


@pytest.mark.parametrize("sun_rotation", [1, -1])
def test_planet_to_planet_phases_from_central_teeth(sun_rotation):
    """Sun–planet and ring–planet phases of the five planets, from the sun's teeth and the ring's
    spaces crossing each planet's line of action: they equal γ_sn = frac(−σ z_s ψ_n/2π) and
    γ_rn − γ_r1 = frac(σ z_r ψ_n/2π) — 0, 0.8, 0.6, 0.4, 0.2 for σ = −1 (Parker & Lin 2004's formulas)."""
    sun, _, ring, sp, rp = stage()
    psi = planet_angles(5)
    drive_side = 1
    measured = {}
    for name, pair, gear, sense in (("sun", sp, sun, sun_rotation), ("ring", rp, ring, -sun_rotation)):
        positions = []
        for angle in psi:
            d, pitch, _, path = _mesh_line(pair, angle, drive_side)
            r_max = 1.2 * gear.root_radius if gear.internal else 1.3 * gear.tip_radius
            positions.append(_cycle_position(gear, np.zeros(2), 0.01, sense, d, pitch, path, r_max)[0])
        measured[name] = (np.array(positions) - positions[0]) % 1.0
    expected_sun = sun_planet_phases(29, psi, sun_rotation)
    expected_ring = ring_planet_phases(91, psi, sun_rotation)
    assert np.allclose(((measured["sun"] - expected_sun) + 0.5) % 1.0 - 0.5, 0.0, atol=1e-9)
    assert np.allclose(((measured["ring"] - expected_ring) + 0.5) % 1.0 - 0.5, 0.0, atol=1e-9)
    if sun_rotation == -1:
        assert np.allclose(expected_sun, [0.0, 0.8, 0.6, 0.4, 0.2], atol=1e-12)
