"""The shaft's TOML configuration: the 5-MW sun shaft loads, and every bad key fails naming itself.

Also shows the intended use in a gearbox: a rigid sun gear joined to the shaft's sun node, the load
torque at the load node, the output end held.
"""

from __future__ import annotations

import copy
import inspect
import math
import tomllib
from pathlib import Path

import numpy as np
import pytest
import scipy.sparse.linalg as spla

from components.rigid_body import RigidBody
from components.shaft import TimoshenkoShaft, shaft_from_config
from components.shaft import section
from gearsym import ConfigError, PortLoad, System

FIVE_MW = Path(__file__).resolve().parents[1] / "components" / "planetary" / "configs" / "five_mw.toml"


@pytest.fixture(scope="module")
def five_mw() -> dict:
    with FIVE_MW.open("rb") as handle:
        return tomllib.load(handle)


def test_five_mw_sun_shaft_matches_the_seed_layout(five_mw):
    """Seed §3.2, Fig. 4a: 5 elements, 6 nodes, the sun on node 2, the load torque at node 5."""
    assert {"material", "shaft"} <= set(five_mw)
    shaft = shaft_from_config(five_mw)
    assert isinstance(shaft, TimoshenkoShaft)
    assert (shaft.element_count, shaft.node_count) == (5, 6)
    assert shaft.node_labels == {"sun": 2, "load": 5}
    assert shaft.shear_rule == "hutchinson" and shaft.rotary_inertia and shaft.mass == "consistent"
    assert shaft.get_parameter("youngs_modulus").value == 206e9
    # node 2 lies at mid-face of the sun (face width 505 mm, seed Table 1)
    assert shaft.node_position(2)[2] == pytest.approx(0.505 / 2)


def test_five_mw_shaft_respects_its_stated_shear_allowance(five_mw):
    """The comment's sizing rule: τ = 16 T_s D/(π(D⁴ − d⁴)) ≤ 60 MPa at T_s = 4.21 MN·m · 29/120."""
    torque = 5e6 / (11.34 * 2 * math.pi / 60) * 29 / 120
    for segment in five_mw["shaft"]["segments"]:
        D, d = segment["outer_diameter"], segment["inner_diameter"]
        tau = torque * (D / 2) / section.polar_moment_of_area(D, d)
        assert 50e6 < tau <= 60e6


def test_sun_gear_joined_at_the_sun_node_and_torque_at_the_load_node(five_mw):
    """A RigidBody sun joined to node 2 moves with it; a torque T at node 2 reacted at node 6 (held) twists
    node 2 by T (z₆ − z₂)/(GJ) and node 5 by T (z₆ − z₅)/(GJ) (uniform torsion, exact for the bar element)."""
    shaft = shaft_from_config(five_mw)
    sun_node, load_node = shaft.labelled_node("sun"), shaft.labelled_node("load")
    sun = RigidBody("sun", 900.0, (60.0, 60.0, 100.0), position=shaft.node_position(sun_node))
    torque = 1.0e6
    system = System()
    system.add(shaft, sun, PortLoad("drive", sun.port(), moment=(0.0, 0.0, torque)))
    system.join(sun.coordinates, shaft.node_coordinates(sun_node))
    system.ground(*shaft.node_coordinates(6))
    model = system.assemble([])
    assert model.size == 30 and not any(name.startswith("sun.") for name in model.coordinate_names)
    mats = model.static_matrices()
    q = spla.spsolve(mats.K.tocsc(), mats.F)
    segment = five_mw["shaft"]["segments"][0]
    G = 206e9 / (2 * 1.3)
    GJ = G * section.polar_moment_of_area(segment["outer_diameter"], segment["inner_diameter"])
    z = shaft.stations
    twist = {n: q[model.coordinate_index(shaft.node_coordinate(n, "theta_z").name)] for n in (sun_node, load_node)}
    assert twist[sun_node] == pytest.approx(torque * (z[5] - z[1]) / GJ, rel=1e-10)
    assert twist[load_node] == pytest.approx(torque * (z[5] - z[4]) / GJ, rel=1e-10)
    # the sun's mass and inertia sit on node 2's coordinates, on top of the shaft's own
    alone = System()
    alone.add(shaft)
    alone.ground(*shaft.node_coordinates(6))
    shaft_mass = alone.assemble([]).static_matrices().M
    for local, added in (("x", 900.0), ("z", 900.0), ("theta_x", 60.0), ("theta_z", 100.0)):
        i = model.coordinate_index(shaft.node_coordinate(sun_node, local).name)
        assert mats.M[i, i] - shaft_mass[i, i] == pytest.approx(added, rel=1e-9)


def _broken(five_mw, edit):
    table = copy.deepcopy(five_mw)
    edit(table)
    return table


@pytest.mark.parametrize(
    "edit, message",
    [
        (lambda t: t["shaft"]["segments"][1].update(inner_diameter=0.5),
         r"^shaft\.segments\[2\]\.inner_diameter: must be < outer_diameter = 0\.45 m, got 0\.5 m$"),
        (lambda t: t["shaft"]["segments"][1].update(inner_diameter=-0.1),
         r"^shaft\.segments\[2\]\.inner_diameter: must be ≥ 0 m"),
        (lambda t: t["shaft"]["segments"][0].update(length=0.0), r"^shaft\.segments\[1\]\.length: must be > 0 m"),
        (lambda t: t["shaft"]["segments"][4].update(outer_diameter=-0.45),
         r"^shaft\.segments\[5\]\.outer_diameter: must be > 0 m"),
        (lambda t: t["shaft"]["segments"][2].update(length="0.4"),
         r"^shaft\.segments\[3\]\.length: must be a number in m, got '0\.4'"),
        (lambda t: t["shaft"]["segments"][2].pop("outer_diameter"), r"^shaft\.segments\[3\]\.outer_diameter: required key is missing"),
        (lambda t: t["shaft"]["segments"][2].update(diameter=0.4), r"^shaft\.segments\[3\]\.diameter: unknown key"),
        (lambda t: t["shaft"]["segments"][0].update(elements=0), r"^shaft\.segments\[1\]\.elements: must be ≥ 1, got 0"),
        (lambda t: t["shaft"].update(segments=[]), r"^shaft\.segments: needs at least one"),
        (lambda t: t["shaft"].pop("segments"), r"^shaft\.segments: needs at least one"),
        (lambda t: t["shaft"].update(shear_coefficient="timoshenko"),
         r"^shaft\.shear_coefficient: must be one of \['cowper', 'hutchinson', 'rigid'\], got 'timoshenko'"),
        (lambda t: t["shaft"].update(sun_node=7), r"^shaft\.sun_node: must be a node number 1 … 6"),
        (lambda t: t["shaft"].update(load_node=0), r"^shaft\.load_node: must be a node number 1 … 6"),
        (lambda t: t["shaft"].update(stiffness_damping=-1e-5), r"^shaft\.stiffness_damping: must be ≥ 0 s"),
        (lambda t: t["shaft"].update(rotary_inertia="yes"), r"^shaft\.rotary_inertia: must be true or false"),
        (lambda t: t["shaft"].update(mass="lumped"),
         r"^shaft\.mass: must be one of \['blended', 'consistent'\], got 'lumped'"),
        (lambda t: t["shaft"].update(axis_position=[0.0]), r"^shaft\.axis_position: must have 2 entries, got 1"),
        (lambda t: t["shaft"].update(lenght=1.0), r"^shaft\.lenght: unknown key"),
        (lambda t: t["material"].update(poisson_ratio=0.6), r"^material\.poisson_ratio: must be in \(−1, 0\.499\] .*, got 0\.6"),
        (lambda t: t["material"].update(youngs_modulus=0), r"^material\.youngs_modulus: must be > 0 Pa"),
        (lambda t: t["material"].pop("density"), r"^material\.density: required key is missing"),
        (lambda t: t.pop("material"), r"^material: missing table"),
        (lambda t: t.pop("shaft"), r"^shaft: missing table"),
    ],
)
def test_bad_configuration_names_the_full_key_and_the_rule(five_mw, edit, message):
    """The input rule (gearsym/config.py): bad input fails at load time naming the key (segments from 1) and the rule."""
    with pytest.raises(ConfigError, match=message):
        shaft_from_config(_broken(five_mw, edit))


def test_material_argument_and_dotted_key():
    """``material=`` overrides the document's [material]; ``key`` may point into a nested table."""
    document = {"stage": {"sun_shaft": {"shear_coefficient": "rigid",
                                        "segments": [{"length": 1.0, "outer_diameter": 0.2, "inner_diameter": 0.0}]}}}
    material = {"youngs_modulus": 70e9, "poisson_ratio": 0.33, "density": 2700.0}
    shaft = shaft_from_config(document, "stage.sun_shaft", material=material)
    assert shaft.name == "sun_shaft" and shaft.shear_rule is None
    assert shaft.get_parameter("density").value == 2700.0
    assert np.allclose(shaft.node_position(2), [0.0, 0.0, 1.0])


@pytest.mark.parametrize("mass", ["consistent", "blended"])
def test_mass_rule_key(five_mw, mass):
    """[shaft] mass = "blended" | "consistent" selects the kinetic-energy rule; absent, the component's default."""
    table = _broken(five_mw, lambda t: t["shaft"].update(mass=mass))
    assert shaft_from_config(table).mass == mass
    default = inspect.signature(TimoshenkoShaft).parameters["mass"].default
    assert shaft_from_config(_broken(five_mw, lambda t: t["shaft"].pop("mass", None))).mass == default
