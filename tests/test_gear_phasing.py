"""Planet spacing, assembly condition, mesh phases and mode-excitation rules (components.gears.phasing).

Sources: docs/validation.md, §7 (Parker & Lin 2004 phasing formulas; the stage's phases
0, 0.8, 0.6, 0.4, 0.2; mode-excitation rules after Parker 2000 and Ambarisha & Parker 2006: for
z_s 29, N 5, l = 1, 4 translational, 2, 3 planet, 5 rotational). The
flank-level check of the same phases is in test_gear_flank_construction.py.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from components.gears import (
    Gear,
    GearPair,
    check_assembly,
    drive_side_for_carrier_torque,
    excited_mode_type,
    excited_mode_types_from_phases,
    mesh_phases,
    planet_angles,
    ring_planet_phases,
    sun_planet_phases,
    sun_rotation_sense,
)
from gearsym import ConfigError, ModelError

MM = 1e-3
DEG = math.pi / 180


def stage(z=(29, 31, 91), shifts=(0.0, 0.0, 0.0)):
    common = dict(normal_module=23 * MM, normal_pressure_angle=25 * DEG, helix_angle=5 * DEG)
    sun = Gear(z[0], face_width=505 * MM, hand=-1, profile_shift=shifts[0], name="sun", **common)
    planet = Gear(z[1], face_width=515 * MM, hand=1, profile_shift=shifts[1], name="planet", **common)
    ring = Gear(z[2], face_width=505 * MM, hand=1, internal=True, profile_shift=shifts[2], name="ring", **common)
    return GearPair(sun, planet), GearPair(ring, planet)


def test_planet_angles():
    """ψ_n = 2π(n−1)/N."""
    assert np.allclose(planet_angles(5), np.radians([0, 72, 144, 216, 288]), atol=1e-15)
    assert planet_angles(1).tolist() == [0.0]


def test_stage_phases_parker_lin():
    """docs/validation.md, §7: the stage's sun–planet and ring–planet phases are 0, 0.8, 0.6, 0.4, 0.2
    for σ = −1 (Parker & Lin's formulas; the sense the LP99 drive side s = +1 implies for a carrier-driven
    stage), relative to each mesh type's planet 1; the mirror sense gives 0.2, 0.4, 0.6, 0.8."""
    sp, rp = stage()
    phases = mesh_phases(sp, rp, 5, drive_side=1, sun_rotation=-1)
    expected = [0.0, 0.8, 0.6, 0.4, 0.2]
    assert np.allclose(phases.sun, expected, atol=1e-12)
    assert np.allclose(phases.ring_relative, expected, atol=1e-12)
    assert np.allclose(phases.ring, (np.array(expected) + phases.ring_to_sun) % 1.0, atol=1e-12)
    assert phases.ring_to_sun == pytest.approx(0.004662, abs=1e-6)
    mirror = mesh_phases(sp, rp, 5, drive_side=-1, sun_rotation=1)
    assert np.allclose(mirror.sun, [0.0, 0.2, 0.4, 0.6, 0.8], atol=1e-12)
    assert np.allclose(mirror.ring_relative, [0.0, 0.2, 0.4, 0.6, 0.8], atol=1e-12)
    assert mirror.ring_to_sun == pytest.approx(phases.ring_to_sun, abs=1e-12)  # the mirror image


def test_phases_are_the_literal_parker_lin_formulas():
    """γ_sn = frac(z_s ψ_n/2π), γ_rn = −frac(z_r ψ_n/2π) (mod 1) for σ = −1, for other tooth counts and
    unequal spacing too, and the ring phases equal the sun phases whenever (z_s + z_r)/N is integer."""
    psi = np.array([0.0, 1.1, 2.9, 4.4])
    for z_s, z_r in ((29, 91), (17, 61), (40, 101)):
        gs = sun_planet_phases(z_s, psi, -1)
        gr = ring_planet_phases(z_r, psi, -1)
        assert np.allclose(gs, np.mod(z_s * psi / (2 * np.pi), 1.0), atol=1e-12)
        assert np.allclose(gr, np.mod(-np.mod(z_r * psi / (2 * np.pi), 1.0), 1.0), atol=1e-12)
    for n, (z_s, z_r) in ((3, (19, 71)), (4, (20, 80)), (5, (29, 91))):
        psi = planet_angles(n)
        assert np.allclose(sun_planet_phases(z_s, psi, 1), ring_planet_phases(z_r, psi, 1), atol=1e-12)


def test_phases_in_unit_interval_and_exact_zero():
    """Phases lie in [0, 1); integer multiples give exactly 0 (no 0.9999999…)."""
    psi = planet_angles(6)
    gamma = sun_planet_phases(24, psi, 1)  # 24·(n−1)/6 integer
    assert gamma.tolist() == [0.0] * 6
    gamma = sun_planet_phases(29, planet_angles(7), -1)
    assert np.all((gamma >= 0) & (gamma < 1))


@pytest.mark.parametrize("harmonic, kind", [(1, "translational"), (2, "planet"), (3, "planet"), (4, "translational"),
                                            (5, "rotational"), (6, "translational"), (10, "rotational")])
def test_excited_mode_type_stage(harmonic, kind):
    """docs/validation.md, §7: z_s 29, N 5: l = 1, 4 translational; 2, 3 planet; 5 rotational (period 5 in l)."""
    assert excited_mode_type(harmonic, 29, 5) == kind


@pytest.mark.parametrize("z_sun, n_planets", [(29, 5), (31, 4), (20, 4), (17, 3), (23, 6), (40, 5), (21, 7)])
def test_excitation_rule_agrees_with_phase_sums(z_sun, n_planets):
    """The rule of Parker (2000) follows from the phases: the l-th mesh harmonics add up to a net torque
    (rotational), a net force (translational) or cancel on the central members (planet modes)."""
    psi = planet_angles(n_planets)
    for sigma in (1, -1):
        gamma = sun_planet_phases(z_sun, psi, sigma)
        for harmonic in range(1, 2 * n_planets + 1):
            assert excited_mode_types_from_phases(harmonic, gamma, psi) == {excited_mode_type(harmonic, z_sun, n_planets)}


def test_assembly_condition_passes_for_the_stage():
    """(29 + 91)/5 = 24, 91 − 29 = 2·31, planets clear each other (2 a sin 36° = 814 mm > 761.7 mm)."""
    sp, rp = stage()
    check_assembly(29, 91, 5, 31)
    check_assembly(29, 91, 5, sun_planet=sp, ring_planet=rp)


def test_assembly_condition_violations_name_rule_and_values():
    """Tooth counts that do not assemble raise ConfigError naming the rule and the numbers."""
    with pytest.raises(ConfigError, match=r"\(z_sun \+ z_ring\)/n_planets.*\(29 \+ 91\)/7"):
        check_assembly(29, 91, 7, 31)
    with pytest.raises(ConfigError, match=r"z_ring − z_sun = 2 z_planet.*91 − 29 = 62 ≠ 2·30"):
        check_assembly(29, 91, 5, 30)
    with pytest.raises(ConfigError, match="n_planets = 0 breaks the rule n_planets ≥ 1"):
        check_assembly(29, 91, 0)
    sp, rp = stage(shifts=(0.3, 0.0, 0.0))  # the sun–planet pair stretched, the ring pair not
    with pytest.raises(ConfigError, match=r"a_w\(sun–planet\) = a_w\(ring–planet\)"):
        check_assembly(29, 91, 5, sun_planet=sp, ring_planet=rp)
    sp, rp = stage()
    with pytest.raises(ConfigError, match=r"2 a_w sin\(π/N\) > d_a\(planet\)"):
        check_assembly(29, 91, 6, sun_planet=sp, ring_planet=rp)  # 120/6 = 20, but six 762-mm planets do not fit
    with pytest.raises(ConfigError):
        mesh_phases(sp, rp, 7, drive_side=1, sun_rotation=1)


def test_shifted_coaxial_stage_assembles():
    """Profile shifts x_s + x_p = 0 and x_p + x_r = 0 keep both centre distances at 692.64 mm."""
    sp, rp = stage(shifts=(0.25, -0.25, 0.25))
    check_assembly(29, 91, 5, sun_planet=sp, ring_planet=rp)
    assert sp.operating_centre_distance == pytest.approx(rp.operating_centre_distance, rel=1e-14)


def test_senses_and_sides():
    """σ = sgn(ω_s − ω_c) by Willis (ring fixed: σ = sgn ω_c); s = −sgn(T_c)."""
    assert sun_rotation_sense(29, 91, carrier_speed=1.19) == 1
    assert sun_rotation_sense(29, 91, carrier_speed=-1.19) == -1
    assert sun_rotation_sense(29, 91, carrier_speed=0.0, ring_speed=2.0) == -1  # ring driven, carrier held
    assert drive_side_for_carrier_torque(-4.21e6) == 1
    assert drive_side_for_carrier_torque(4.88e4) == -1
    with pytest.raises(ModelError, match="non-zero torque"):
        drive_side_for_carrier_torque(0.0)
    with pytest.raises(ModelError, match="do not turn"):
        sun_rotation_sense(29, 91, carrier_speed=1.0, ring_speed=1.0)


@pytest.mark.parametrize(
    "call, words",
    [
        (lambda: excited_mode_type(0, 29, 5), "harmonic = 0 breaks the rule harmonic ≥ 1"),
        (lambda: excited_mode_type(1.5, 29, 5), "harmonic = 1.5 breaks the rule"),
        (lambda: excited_mode_type(1, 0, 5), "z_sun = 0 breaks the rule z_sun ≥ 1"),
        (lambda: sun_planet_phases(29, planet_angles(5), 0), "sun_rotation"),
        (lambda: planet_angles(0), "n_planets = 0"),
    ],
)
def test_bad_phasing_input(call, words):
    """Bad input raises ModelError naming the argument and the rule."""
    with pytest.raises(ModelError, match=words):
        call()
