"""Bad input to the shaft component fails at construction, with the argument and the rule named."""

from __future__ import annotations

import pytest

from components.shaft import ShaftMaterial, ShaftSegment, TimoshenkoShaft
from gearsym import ModelError

STEEL = ShaftMaterial(206e9, 0.3, 7850.0)


@pytest.mark.parametrize(
    "segments, message",
    [
        ([], r"segments is empty; a shaft needs at least one element"),
        ([ShaftSegment(0.0, 0.2, 0.1)], r"segments\[1\]\.length = 0 m must be > 0 m"),
        ([ShaftSegment(0.5, 0.2), ShaftSegment(-0.1, 0.2)], r"segments\[2\]\.length = -0\.1 m must be > 0 m"),
        ([ShaftSegment(0.5, 0.0)], r"segments\[1\]\.outer_diameter = 0 m must be > 0 m"),
        ([ShaftSegment(0.5, -0.2)], r"segments\[1\]\.outer_diameter = -0\.2 m must be > 0 m"),
        ([ShaftSegment(0.5, 0.2, -0.01)], r"segments\[1\]\.inner_diameter = -0\.01 m must be ≥ 0 m"),
        ([ShaftSegment(0.5, 0.2, 0.2)], r"segments\[1\]\.inner_diameter = 0\.2 m must be below segments\[1\]\.outer_diameter = 0\.2 m"),
        ([ShaftSegment(0.5, 0.2, 0.3)], r"segments\[1\]\.inner_diameter = 0\.3 m must be below"),
        ([ShaftSegment(0.5, 0.2, 0.1, 0)], r"segments\[1\]\.elements = 0 must be an integer ≥ 1"),
        ([ShaftSegment(0.5, 0.2, 0.1, 2.5)], r"segments\[1\]\.elements = 2\.5 must be an integer ≥ 1"),
        ([ShaftSegment(float("nan"), 0.2)], r"segments\[1\]\.length = nan must be a finite number in m"),
    ],
)
def test_bad_geometry_is_rejected_naming_the_argument(segments, message):
    """Rules: ≥ 1 segment; length, outer diameter > 0; 0 ≤ inner < outer; elements an integer ≥ 1; finite."""
    with pytest.raises(ModelError, match=message):
        TimoshenkoShaft("shaft", segments, STEEL)


def test_unknown_shear_rule_is_rejected_naming_the_allowed_rules():
    """Only the rules of docs/validation.md, §5.2 (Cowper 1966, Hutchinson 2001) or None (rigid in shear) exist."""
    with pytest.raises(ModelError, match=r"shear_coefficient 'timoshenko' is unknown; the allowed rules are \['cowper', 'hutchinson'\]"):
        TimoshenkoShaft("shaft", [ShaftSegment(0.5, 0.2)], STEEL, shear_coefficient="timoshenko")


def test_unknown_mass_rule_is_rejected_naming_the_allowed_rules():
    """Only the kinetic-energy rules of components/shaft/timoshenko.py exist: "blended", "consistent"."""
    with pytest.raises(ModelError, match=r"mass 'lumped' is unknown; the allowed rules are \['blended', 'consistent'\]"):
        TimoshenkoShaft("shaft", [ShaftSegment(0.5, 0.2)], STEEL, mass="lumped")


def test_bad_material_is_rejected_by_the_parameter_bounds():
    """Material values are parameters with bounds (E > 0, −1 < ν ≤ 0.5, ρ > 0)."""
    for material, name in ((ShaftMaterial(-1.0, 0.3, 7850.0), "youngs_modulus"),
                           (ShaftMaterial(206e9, 0.7, 7850.0), "poisson_ratio"),
                           (ShaftMaterial(206e9, 0.3, 0.0), "density")):
        with pytest.raises(ModelError, match=rf"shaft\.{name}"):
            TimoshenkoShaft("shaft", [ShaftSegment(0.5, 0.2)], material)


def test_nodes_are_numbered_from_one_and_out_of_range_nodes_are_rejected():
    """Nodes 1 … n+1 like the seed's Ss1 … Ss6 (seed §3.2); coordinates in RigidBody order."""
    shaft = TimoshenkoShaft("shaft", [ShaftSegment(0.5, 0.2, 0.1, 2)], STEEL, node_labels={"sun": 2})
    assert shaft.node_count == 3 and shaft.labelled_node("sun") == 2
    assert [c.name for c in shaft.node_coordinates(1)] == [
        f"shaft.node1.{c}" for c in ("x", "y", "z", "theta_x", "theta_y", "theta_z")
    ]
    for bad in (0, 4, -1, 1.0):
        with pytest.raises(ModelError, match=r"nodes are numbered 1 … 3"):
            shaft.node_port(bad)
    with pytest.raises(ModelError, match=r"unknown node coordinate 'rx'"):
        shaft.node_coordinate(1, "rx")
    with pytest.raises(ModelError, match=r"no node labelled 'load'; labels are \['sun'\]"):
        shaft.labelled_node("load")
    with pytest.raises(ModelError, match=r"node 7 does not exist"):
        TimoshenkoShaft("s", [ShaftSegment(0.5, 0.2)], STEEL, node_labels={"sun": 7})
