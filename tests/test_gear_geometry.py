"""Gear and gear-pair geometry (components.gears.geometry).

Sources: docs/validation.md, §6 (the project's stage, seed Table 1: z_r 91, z_s 29, z_p 31,
m_n 23 mm, β 5°, α_n 25°, b 505 mm; ISO 21771 contact ratios); the worked example "Profile Shifted
External Spur Gears" of bolsover.com (module 3, 20°, z 12/24, x 0.6/0.36, a_w 56.5 mm, contact ratio
1.202); an ISO 21771:2007 worked example ("Gear Generating Profile Shift Calculations", scribd
document 376176518: z 31/30, m_n 3.5 mm, α_n 20°, a_w 116.5 mm, Σx 0.651877131252, α_wt 23.8707609654°).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from components.gears import Gear, GearPair, inverse_involute, involute
from gearsym import ModelError

MM = 1e-3
DEG = math.pi / 180


def stage() -> tuple[Gear, Gear, Gear, GearPair, GearPair]:
    """The seed paper's stage (Table 1), unshifted, h_a = 1, internal tip d − 2 m_n."""
    common = dict(normal_module=23 * MM, normal_pressure_angle=25 * DEG, helix_angle=5 * DEG)
    sun = Gear(29, face_width=505 * MM, hand=-1, name="sun", **common)
    planet = Gear(31, face_width=515 * MM, hand=1, name="planet", **common)
    ring = Gear(91, face_width=505 * MM, hand=1, internal=True, name="ring", **common)
    return sun, planet, ring, GearPair(sun, planet), GearPair(ring, planet)


def test_validation_6_2_intermediate_values():
    """docs/validation.md, §6: α_t 25.084°, m_t 23.088 mm, β_b 4.53°, d 669.55/715.72/2101.0 mm,
    base radii 303.20/324.11/951.42 mm, a = 692.64 mm (to the printed digits)."""
    sun, planet, ring, sp, rp = stage()
    assert math.degrees(sp.transverse_pressure_angle) == pytest.approx(25.084, abs=5e-4)
    assert sp.transverse_module / MM == pytest.approx(23.088, abs=5e-4)
    assert math.degrees(sp.base_helix_angle) == pytest.approx(4.53, abs=5e-3)
    for gear, d, half_digit in ((sun, 669.55, 5e-3), (planet, 715.72, 5e-3), (ring, 2101.0, 5e-2)):
        assert 2 * gear.pitch_radius / MM == pytest.approx(d, abs=half_digit)
    for gear, rb in ((sun, 303.20), (planet, 324.11), (ring, 951.42)):
        assert gear.base_radius / MM == pytest.approx(rb, abs=5e-3)
    for pair in (sp, rp):
        assert pair.operating_centre_distance / MM == pytest.approx(692.64, abs=5e-3)
        assert pair.operating_pressure_angle == pytest.approx(pair.transverse_pressure_angle, abs=1e-15)
    # the ring's tip rule d_a = d − 2 m_n and root d + 2·1.25 m_n
    assert 2 * (ring.pitch_radius - ring.tip_radius) / MM == pytest.approx(46.0, abs=1e-9)
    assert 2 * (ring.root_radius - ring.pitch_radius) / MM == pytest.approx(57.5, abs=1e-9)


def test_validation_6_2_contact_ratios():
    """docs/validation.md, §6: ε_α 1.466 (sun–planet), 1.608 (ring–planet), ε_β 0.609 (b 505 mm),
    ε_γ 2.08 / 2.22 — all within 0.005, and the printed roundings reproduced."""
    _, _, _, sp, rp = stage()
    assert sp.transverse_contact_ratio == pytest.approx(1.466, abs=5e-4)
    assert rp.transverse_contact_ratio == pytest.approx(1.608, abs=5e-4)
    assert sp.overlap_ratio == pytest.approx(0.609, abs=5e-4) and rp.overlap_ratio == sp.overlap_ratio
    assert sp.contact_face_width == pytest.approx(505 * MM)  # the planet's 515 mm overhang does not mesh
    assert round(sp.total_contact_ratio, 2) == 2.08 and round(rp.total_contact_ratio, 2) == 2.22
    assert sp.total_contact_ratio == pytest.approx(sp.transverse_contact_ratio + sp.overlap_ratio, rel=1e-15)


def _explicit_path_length(pair: GearPair) -> float:
    """Path of contact by explicit geometry: gear centres in the plane, the line through the pitch
    point tangent to the first gear's base circle, intersected with both tip circles (quadratics).

    Independent of the closed forms ρ_a = √(r_a² − r_b²): this is the definition of the path of
    contact (ISO 21771 §5; e.g. Shigley's Mechanical Engineering Design, §13-5) drawn out."""
    a = pair.operating_centre_distance
    first, second = pair.first, pair.second
    o1, o2 = np.zeros(2), np.array([a, 0.0])
    # the pitch point divides the centre line in the ratio of the base radii (outside it, internal)
    r_w1 = a * first.base_radius / abs(first.base_radius + (-1 if pair.internal else 1) * second.base_radius)
    c = np.array([r_w1, 0.0])
    # tangent from C to the first base circle: the tangent point T at angle φ with (C−T)·T = 0
    dist = np.linalg.norm(c - o1)
    phi = math.atan2(c[1], c[0]) + math.acos(first.base_radius / dist)
    t = first.base_radius * np.array([math.cos(phi), math.sin(phi)])
    d = (c - t) / np.linalg.norm(c - t)
    # the line must be tangent to the second base circle too
    n = np.array([-d[1], d[0]])
    assert abs(abs((o2 - t) @ n) - second.base_radius) < 1e-12 * a

    def chord(centre, radius):
        p = c - centre
        b, q = p @ d, p @ p - radius**2
        root = math.sqrt(b * b - q)
        return -b - root, -b + root

    lo1, hi1 = chord(o1, first.tip_radius)
    lo2, hi2 = chord(o2, second.tip_radius)
    if not pair.internal:
        return min(hi1, hi2) - max(lo1, lo2)
    # internal: inside the external gear's tip circle, outside the ring's tip circle, on the pitch side
    ring_lo, ring_hi = (lo1, hi1)
    ext_lo, ext_hi = (lo2, hi2)
    outside = (ring_hi, math.inf) if ring_hi < 0 else (-math.inf, ring_lo)
    return min(ext_hi, outside[1]) - max(ext_lo, outside[0])


@pytest.mark.parametrize("which", ["sun_planet", "ring_planet"])
def test_contact_ratio_by_explicit_tip_circle_geometry(which):
    """ε_α of the stage's pairs drawn out (tip circles ∩ line of action) equals the ISO 21771 form."""
    _, _, _, sp, rp = stage()
    pair = sp if which == "sun_planet" else rp
    assert _explicit_path_length(pair) / pair.base_pitch == pytest.approx(pair.transverse_contact_ratio, rel=1e-12)


def test_textbook_spur_pair_explicit_geometry():
    """A textbook spur pair (Shigley's Example 13-1 data: 16 and 40 teeth, P = 2 teeth/in, i.e.
    m = 12.7 mm, 20°, full-depth addendum 1/P) by both constructions; ε_α ≈ 1.61 by hand:
    (√(4.5² − 3.7588²) + √(10.5² − 9.3969²) − 14 sin 20°)/(π/2 · cos 20°) in inches."""
    m = 25.4 * MM / 2
    pair = GearPair(Gear(16, m, 20 * DEG, name="pinion"), Gear(40, m, 20 * DEG, name="gear"))
    assert pair.operating_centre_distance == pytest.approx(14 * 25.4 * MM, rel=1e-14)
    assert pair.transverse_contact_ratio == pytest.approx(1.606, abs=1e-3)
    assert _explicit_path_length(pair) / pair.base_pitch == pytest.approx(pair.transverse_contact_ratio, rel=1e-12)


def test_bolsover_profile_shifted_spur_example():
    """bolsover.com, "Profile Shifted External Spur Gears": m 3, α 20°, z 12/24, x 0.6/0.36, a_w 56.5 mm:
    working pressure angle 26.0888°, base diameters 33.8289/67.6579 mm, working pitch diameters
    37.667/75.333 mm, outside diameters 44.840/79.400 mm (tip-shortened) and contact ratio 1.202.
    Zero backlash with Σx = 0.960 gives a_w = 56.500 mm (to the table's rounding of Σx)."""
    m, alpha = 3 * MM, 20 * DEG
    pinion = Gear(12, m, alpha, profile_shift=0.6, tip_diameter=44.840 * MM, name="pinion")
    gear = Gear(24, m, alpha, profile_shift=0.36, tip_diameter=79.400 * MM, name="gear")
    pair = GearPair(pinion, gear, centre_distance=56.5 * MM)
    assert math.degrees(pair.operating_pressure_angle) == pytest.approx(26.0888, abs=5e-5)
    assert 2 * pinion.base_radius / MM == pytest.approx(33.8289, abs=5e-5)
    assert 2 * gear.base_radius / MM == pytest.approx(67.6579, abs=5e-5)
    assert 2 * pair.operating_pitch_radius(pinion) / MM == pytest.approx(37.667, abs=5e-4)
    assert 2 * pair.operating_pitch_radius(gear) / MM == pytest.approx(75.333, abs=5e-4)
    assert pair.transverse_contact_ratio == pytest.approx(1.202, abs=5e-4)
    assert _explicit_path_length(pair) / pair.base_pitch == pytest.approx(pair.transverse_contact_ratio, rel=1e-12)
    zero_backlash = GearPair(Gear(12, m, alpha, profile_shift=0.6), Gear(24, m, alpha, profile_shift=0.36))
    assert zero_backlash.operating_centre_distance / MM == pytest.approx(56.5, abs=5e-4)


def test_iso_21771_helical_profile_shift_example():
    """ISO 21771:2007 worked example (scribd 376176518): z 31/30, m_n 3.5 mm, α_n 20°, β 21° (which
    reproduces its α_t = 21.2990642859° and a = 114.3447280708 mm), Σx = 0.651877131252 for zero
    backlash at a_w = 116.5 mm, α_wt = 23.8707609654°, inv α_wt = 0.0259052382."""
    common = dict(normal_module=3.5 * MM, normal_pressure_angle=20 * DEG, helix_angle=21 * DEG)
    g1 = Gear(31, profile_shift=0.291, hand=1, name="pinion", **common)
    g2 = Gear(30, profile_shift=0.651877131252 - 0.291, hand=-1, name="wheel", **common)
    pair = GearPair(g1, g2)
    assert math.degrees(pair.transverse_pressure_angle) == pytest.approx(21.2990642859, abs=1e-9)
    assert pair.reference_centre_distance / MM == pytest.approx(114.3447280708, abs=1e-9)
    assert pair.operating_centre_distance / MM == pytest.approx(116.5, abs=1e-8)
    assert math.degrees(pair.operating_pressure_angle) == pytest.approx(23.8707609654, abs=1e-9)
    assert involute(pair.operating_pressure_angle) == pytest.approx(0.0259052382, abs=1e-10)
    # the same pair at its given centre distance: the same operating pressure angle
    fixed = GearPair(g1, g2, centre_distance=116.5 * MM)
    assert fixed.operating_pressure_angle == pytest.approx(pair.operating_pressure_angle, abs=1e-11)


@pytest.mark.parametrize("internal", [False, True])
def test_zero_backlash_operating_pitch_circle(internal):
    """Zero backlash, checked from tooth thicknesses: at the operating pitch circles the tooth of one
    gear fills the space of the other, s_w1/r_w1 + s_w2/r_w2 = 2π/z … written as arcs:
    external s_w1 + s_w2 = p_w; internal s_w(pinion) = e_w(ring). Tooth thickness at radius r_y:
    s_y = r_y (s/r + 2 inv α_t − 2 inv α_y) (external), e_y likewise for the ring's space."""
    common = dict(normal_module=4 * MM, normal_pressure_angle=20 * DEG, helix_angle=12 * DEG)
    pinion = Gear(23, profile_shift=0.35, hand=1, name="pinion", **common)
    mate = Gear(71, profile_shift=0.2, hand=1 if internal else -1, internal=internal, name="mate", **common)
    pair = GearPair(mate, pinion)
    alpha_w, alpha_t = pair.operating_pressure_angle, pair.transverse_pressure_angle

    def at_pitch(gear, arc_at_reference):
        r_w = pair.operating_pitch_radius(gear)
        return r_w * (arc_at_reference / gear.pitch_radius + 2 * involute(alpha_t) - 2 * involute(alpha_w))

    s_pinion = at_pitch(pinion, pinion.tooth_thickness)
    pitch_w = 2 * math.pi * pair.operating_pitch_radius(pinion) / pinion.teeth
    if internal:
        space = math.pi * mate.transverse_module - mate.tooth_thickness
        assert s_pinion == pytest.approx(at_pitch(mate, space), rel=1e-12)
    else:
        assert s_pinion + at_pitch(mate, mate.tooth_thickness) == pytest.approx(pitch_w, rel=1e-12)


def test_inverse_involute_round_trip():
    """inv⁻¹(inv α) = α to 1e-14 over 1°…60°."""
    for degrees in (1, 14.5, 20, 25, 40, 60):
        assert inverse_involute(involute(degrees * DEG)) == pytest.approx(degrees * DEG, abs=1e-14)


@pytest.mark.parametrize(
    "kwargs, words",
    [
        (dict(teeth=0), "teeth ≥ 1"),
        (dict(teeth=12.5), "integer"),
        (dict(normal_module=-0.002), "normal_module > 0"),
        (dict(normal_module=0.0), "normal_module > 0"),
        (dict(normal_pressure_angle=20.0), "radians"),
        (dict(helix_angle=-0.1), "helix_angle"),
        (dict(face_width=0.0), "face_width > 0"),
        (dict(hand=0), "hand"),
    ],
)
def test_bad_gear_input_names_argument_and_rule(kwargs, words):
    """Bad input raises ModelError naming the argument and the rule."""
    base = dict(teeth=20, normal_module=2 * MM, normal_pressure_angle=20 * DEG, name="g")
    base.update(kwargs)
    with pytest.raises(ModelError, match=words):
        Gear(**base)


def test_bad_pairs_name_the_rule():
    """Mismatched modules, helix hands, two internal gears, interference: ModelError naming the rule."""
    a = Gear(20, 2 * MM, 20 * DEG, name="a")
    with pytest.raises(ModelError, match="normal_module differs"):
        GearPair(a, Gear(30, 3 * MM, 20 * DEG, name="b"))
    h = dict(normal_module=2 * MM, normal_pressure_angle=20 * DEG, helix_angle=10 * DEG)
    with pytest.raises(ModelError, match="opposite hands"):
        GearPair(Gear(20, hand=1, name="a", **h), Gear(30, hand=1, name="b", **h))
    with pytest.raises(ModelError, match="equal hands"):
        GearPair(Gear(80, hand=1, internal=True, name="r", **h), Gear(30, hand=-1, name="p", **h))
    with pytest.raises(ModelError, match="two internal gears"):
        GearPair(Gear(80, 2 * MM, 20 * DEG, internal=True), Gear(90, 2 * MM, 20 * DEG, internal=True))
    with pytest.raises(ModelError, match="z_internal > z_external"):
        GearPair(Gear(30, 2 * MM, 20 * DEG, internal=True, addendum_coefficient=0.5), Gear(30, 2 * MM, 20 * DEG))
    with pytest.raises(ModelError, match="interference"):  # a 6-tooth pinion with a rack-like mate, 14.5°
        GearPair(Gear(6, 2 * MM, 14.5 * DEG, name="tiny"), Gear(100, 2 * MM, 14.5 * DEG, name="big"))
    with pytest.raises(ModelError, match="r_a > r_b"):  # an internal gear whose tip lies inside its base circle
        Gear(20, 2 * MM, 20 * DEG, internal=True, addendum_coefficient=1.2, name="ring")


def test_face_width_rules():
    """The contact face width is the smaller one (or the pair's); a helical pair without face widths
    cannot give ε_β (ModelError), a spur pair gives ε_β = 0 regardless."""
    h = dict(normal_module=2 * MM, normal_pressure_angle=20 * DEG, helix_angle=10 * DEG)
    pair = GearPair(Gear(20, hand=1, face_width=0.03, **h), Gear(30, hand=-1, face_width=0.04, **h))
    assert pair.contact_face_width == 0.03
    assert GearPair(pair.first, pair.second, face_width=0.02).overlap_ratio == pytest.approx(
        0.02 * math.sin(10 * DEG) / (math.pi * 2 * MM), rel=1e-15)
    bare = GearPair(Gear(20, hand=1, **h), Gear(30, hand=-1, **h))
    with pytest.raises(ModelError, match="no face width"):
        bare.overlap_ratio
    assert GearPair(Gear(20, 2 * MM, 20 * DEG), Gear(30, 2 * MM, 20 * DEG)).overlap_ratio == 0.0
