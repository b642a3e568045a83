"""Masses and inertias of gear blanks (components.gears.blanks).

Sources: the moments of inertia of a homogeneous hollow cylinder (e.g. Gere & Goodno, *Mechanics of
Materials*, App. E), checked against hand-computed values and against direct quadrature of
∫ρ r² dV and ∫ρ (y² + z²) dV; steel ρ = 7850 kg/m³ (docs/paper-gaps.md, §3); the stage's gears (seed Table 1).
"""

from __future__ import annotations

import math

import pytest
from scipy import integrate

from components.gears import STEEL_DENSITY, Gear, annular_cylinder, external_gear_blank, ring_gear_blank
from gearsym import ModelError

MM = 1e-3
DEG = math.pi / 180


def test_solid_disc_by_hand():
    """Steel disc R = 100 mm, b = 20 mm: m = 7850·π·0.1²·0.02 = 4.932300 kg, J = m R²/2 = 0.02466150 kg·m²,
    I_d = m (3R² + b²)/12 = 0.01249516 kg·m² (hand computation)."""
    disc = annular_cylinder(0.1, 0.0, 0.02)
    assert disc.mass == pytest.approx(4.932300, rel=1e-6)
    assert disc.polar_inertia == pytest.approx(0.02466150, rel=1e-6)
    assert disc.transverse_inertia == pytest.approx(0.01249516, rel=1e-6)
    assert disc.principal_inertias == (disc.transverse_inertia, disc.transverse_inertia, disc.polar_inertia)


def test_annulus_against_quadrature():
    """m, J, I_d of an annulus (R_o 0.4 m, R_i 0.15 m, b 0.5 m) equal triple integrals over the volume."""
    r_o, r_i, b, rho = 0.4, 0.15, 0.5, STEEL_DENSITY
    blank = annular_cylinder(r_o, r_i, b, rho)
    opts = dict(epsabs=0.0, epsrel=1e-12)
    limits = [(r_i, r_o), (0.0, 2 * math.pi), (-b / 2, b / 2)]
    mass = integrate.nquad(lambda r, t, z: rho * r, limits, opts=opts)[0]
    polar = integrate.nquad(lambda r, t, z: rho * r**3, limits, opts=opts)[0]
    diametral = integrate.nquad(lambda r, t, z: rho * ((r * math.sin(t)) ** 2 + z**2) * r, limits, opts=opts)[0]
    assert blank.mass == pytest.approx(mass, rel=1e-10)
    assert blank.polar_inertia == pytest.approx(polar, rel=1e-10)
    assert blank.transverse_inertia == pytest.approx(diametral, rel=1e-10)


def test_thin_ring_limit():
    """R_i → R_o: J → m R², I_d → m (R²/2 + b²/12)."""
    blank = annular_cylinder(1.0, 1.0 - 1e-7, 0.3)
    assert blank.polar_inertia == pytest.approx(blank.mass * 1.0, rel=1e-6)
    assert blank.transverse_inertia == pytest.approx(blank.mass * (0.5 + 0.09 / 12), rel=1e-6)


def test_stage_blanks():
    """The stage's sun (solid to the pitch circle, r = 334.774 mm, b 505 mm): m = 7850·π·0.334774²·0.505
    = 1395.8 kg; a 200-mm bore removes 7850·π·0.1²·0.505 = 124.5 kg. Ring from its tip circle
    (1027.5 mm) to an outer diameter of 2.3 m by default; the choice of radii is explicit."""
    common = dict(normal_module=23 * MM, normal_pressure_angle=25 * DEG, helix_angle=5 * DEG)
    sun = Gear(29, face_width=505 * MM, hand=-1, name="sun", **common)
    ring = Gear(91, face_width=505 * MM, hand=1, internal=True, name="ring", **common)
    solid = external_gear_blank(sun)
    assert solid.outer_radius == pytest.approx(334.774 * MM, abs=1e-6)
    assert solid.mass == pytest.approx(1395.8, abs=0.1)
    bored = external_gear_blank(sun, bore_diameter=0.2)
    assert solid.mass - bored.mass == pytest.approx(124.5, abs=0.1)
    assert external_gear_blank(sun, outer="root").outer_radius == pytest.approx(sun.root_radius)
    assert external_gear_blank(sun, outer=0.3).mass < solid.mass
    blank = ring_gear_blank(ring, outer_diameter=2.3)
    assert blank.inner_radius == pytest.approx(ring.tip_radius) and blank.outer_radius == pytest.approx(1.15)
    expected = STEEL_DENSITY * math.pi * (1.15**2 - ring.tip_radius**2) * 0.505
    assert blank.mass == pytest.approx(expected, rel=1e-14)
    assert ring_gear_blank(ring, outer_diameter=2.3, inner="root").mass < blank.mass


@pytest.mark.parametrize(
    "call, words",
    [
        (lambda: annular_cylinder(0.1, 0.2, 0.1), "outer_radius > inner_radius"),
        (lambda: annular_cylinder(0.1, -0.01, 0.1), "inner_radius = -0.01 m breaks the rule inner_radius ≥ 0"),
        (lambda: annular_cylinder(0.1, 0.0, 0.0), "length = 0.0 m breaks the rule length > 0"),
        (lambda: annular_cylinder(0.1, 0.0, 0.1, density=-1.0), "density"),
        (lambda: external_gear_blank(Gear(20, 0.002, 0.35, name="g"), outer="outside"), "outer"),
        (lambda: external_gear_blank(Gear(90, 0.002, 0.35, internal=True, name="r")), "ring_gear_blank"),
        (lambda: ring_gear_blank(Gear(20, 0.002, 0.35, name="g"), outer_diameter=0.1), "external_gear_blank"),
        (lambda: ring_gear_blank(Gear(90, 0.002, 0.35, internal=True, face_width=0.02, name="r"), outer_diameter=0.1),
         "outer_radius > inner_radius"),
        (lambda: external_gear_blank(Gear(20, 0.002, 0.35, name="g")), "no face width"),
    ],
)
def test_bad_blank_input(call, words):
    """Bad input raises ModelError naming the argument and the rule."""
    with pytest.raises(ModelError, match=words):
        call()
