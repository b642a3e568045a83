"""Typed specifications: every bad input the TOML loader rejects, Python construction rejects the same way.

Each case edits a valid configuration table (Lin & Parker 1999, the 5-MW stage, a ring or a shaft on its own)
and reads it both ways:

* the loader — :meth:`gearsym.spec.Spec.from_mapping`, what ``load_stage`` / ``ring_from_config`` /
  ``shaft_from_config`` run on a parsed file;
* Python — the specification classes' keyword constructors called bottom-up with SI names and values, each
  part given its ``path`` by its parent, as a user writing a gearbox in Python does (:func:`python_build`).

Both must raise the same exception type, naming the same key (modulo the ``_deg``/``_rpm`` suffix of a
converted key) with the same rule text. An unknown key is "unknown key" on both edges (each then lists the
names it takes: with suffixes in a file, without in Python). The cases are those of tests/test_errors.py,
test_ring_config.py, test_shaft_config.py and test_five_mw_stage.py, and every rule between tables of the
readers (:mod:`components.planetary.spec`). Rules that need the built ring (a cutoff below its first mode,
a basis point out of bounds) are checked after building both specs. Not swept: what only a file can get
wrong (malformed TOML, a table that is not a table), and an SI name written in a file for a converted key
(``helix_angle = 5.0`` is an unknown key there; in Python ``helix_angle`` is the field, in radians).
"""

from __future__ import annotations

import copy
import re
import tomllib
from typing import Any

import pytest

from components.material import MaterialSpec
from components.planetary.spec import StageSpec
from components.ring.spec import RingSpec, build_ring
from components.shaft.spec import ShaftSpec
from gearsym import ConfigError
from gearsym.spec import Labels, Spec, SpecError, Sub, SubList

from conftest import CONFIGS

DELETE = object()

RING_TABLE = {"model": "flexible", "inner_radius": 1.0275, "face_width": 0.505, "gamma": 1.1,
              "support_transverse": 18e10, "support_axial": 6e10, "axial_order": 1, "radial_order": 1, "max_wave": 5}


def _toml(name: str) -> dict:
    with (CONFIGS / f"{name}.toml").open("rb") as handle:
        return tomllib.load(handle)


ROOTS = {
    "lin_parker": (StageSpec, lambda: _toml("lin_parker_1999")),
    "five_mw": (StageSpec, lambda: _toml("five_mw")),
    "ring": (RingSpec, lambda: copy.deepcopy(RING_TABLE)),
    "shaft": (ShaftSpec, lambda: copy.deepcopy(_toml("five_mw")["shaft"])),
    "material": (MaterialSpec, lambda: copy.deepcopy(_toml("five_mw")["material"])),
}


def python_build(kind: type[Spec], table: dict[str, Any], path: str) -> Spec:
    """The spec of ``table`` made by the keyword constructors, children first, with SI names and values."""
    keys = kind.edge_keys()
    labels = {rule.suffix: name for name, rule in kind.RULES.items() if isinstance(rule, Labels)}
    values: dict[str, Any] = {}
    for key, value in table.items():
        label = next((s for s in labels if key.endswith(s) and key not in keys), None)
        if label is not None:
            values.setdefault(labels[label], {})[key.removesuffix(label)] = value
            continue
        name = keys.get(key, key)  # an unknown key goes to the constructor as it is
        rule = kind.RULES.get(name)
        child = f"{path}.{key}" if path else key
        if isinstance(rule, Sub) and isinstance(value, dict):
            values[name] = python_build(rule.pick(table) if rule.pick else rule.kinds[0], value, child)
        elif isinstance(rule, SubList) and isinstance(value, list):
            values[name] = tuple(python_build(rule.kind, v, f"{child}[{i + 1}]") for i, v in enumerate(value))
        else:
            values[name] = value if rule is None else rule.read(value, child, "")
    return kind(path=path, **values)


def _edit(table: dict, key: str, value: Any) -> None:
    *parents, last = re.findall(r"[^.\[\]]+|\[\d+\]", key)
    for part in parents:
        table = table[int(part[1:-1]) - 1] if part.startswith("[") else table[part]
    if value is DELETE:
        del table[last]
    else:
        table[last] = value


def _caught(read) -> SpecError:  # noqa: ANN001
    with pytest.raises(ConfigError) as error:
        read()
    assert isinstance(error.value, SpecError), error.value
    return error.value


def _normalised(error: SpecError) -> tuple[str, str]:
    key = re.sub(r"_(deg|rpm)$", "", error.key)
    text = error.text.split(";")[0] if error.text.startswith("unknown key") else error.text
    return key, text


CASES = [
    # tests/test_errors.py (Lin & Parker 1999)
    ("lin_parker", {"sun.mass": -0.4}, "sun.mass", "must be > 0 kg"),
    ("lin_parker", {"sun_planet.stiffness": DELETE}, "sun_planet.stiffness", "required key is missing"),
    ("lin_parker", {"stage.planets": "three"}, "stage.planets", "must be an integer"),
    ("lin_parker", {"stage.planets": 0}, "stage.planets", "must be ≥ 1"),
    ("lin_parker", {"stage.model": "flat"}, "stage.model", "must be one of"),
    ("lin_parker", {"sun.support.laterl": 3.0}, "sun.support.laterl", "unknown key"),
    ("lin_parker", {"carrier": DELETE}, "carrier", "required key is missing"),
    ("lin_parker", {"sun_planet.pressure_angle_deg": 95}, "sun_planet.pressure_angle", "must be ≤ 45 deg"),
    # the lumped geometry's rules between tables
    ("lin_parker", {"sun_planet.pressure_angle_deg": DELETE}, "sun_planet.pressure_angle", "required key is missing"),
    ("lin_parker", {"stage.model": "spatial"}, "sun.transverse_inertia", "required for a spatial model"),
    ("lin_parker", {"sun_planet.stiffness_model": "rectangular"}, "sun_planet.stiffness_model", "a time-varying mesh needs"),
    ("lin_parker", {"carrier.mass": DELETE}, "carrier.mass", "required key is missing"),
    ("lin_parker", {"planet.base_radius": DELETE}, "planet.base_radius", "required key is missing"),
    ("lin_parker", {"operating": {"carrier_speed_rpm": 10.0, "carrier_torque": 100.0}}, "operating", "needs [gears]"),
    ("lin_parker", {"sun.polar_inertia": DELETE}, "sun.polar_inertia", "required with mass"),
    ("lin_parker", {"sun.support": DELETE}, "sun.support", "required key is missing"),
    # tests/test_five_mw_stage.py
    ("five_mw", {"gears.ring_teeth": 92}, "gears.sun_teeth", "tooth counts do not assemble"),
    ("five_mw", {"stage.planets": 7}, "gears.sun_teeth", "tooth counts do not assemble"),
    ("five_mw", {"gears.normal_module": -0.023}, "gears.normal_module", "must be > 0 m"),
    ("five_mw", {"operating.carrier_torque": 4.2105e6}, "operating.carrier_torque", "must have the sign"),
    ("five_mw", {"planet.bearing.radial": -1.26e10}, "planet.bearing.radial", "must be ≥ 0"),
    ("five_mw", {"sun_planet.stiffness": "stiff"}, "sun_planet.stiffness", "must be a number"),
    ("five_mw", {"sun_planet.stiffness_model": "sawtooth"}, "sun_planet.stiffness_model", "must be one of"),
    ("five_mw", {"carrier.suport": {}}, "carrier.suport", "unknown key"),
    # the 5-MW stage's other rules (readers and rules between tables)
    ("five_mw", {"gears.normal_pressure_angle_deg": 50.0}, "gears.normal_pressure_angle", "must be ≤ 40 deg"),
    ("five_mw", {"gears.planet_hand": "up"}, "gears.planet_hand", "must be one of"),
    ("five_mw", {"gears.sun_teeth": 2}, "gears.sun_teeth", "must be ≥ 3"),
    ("five_mw", {"operating.carrier_speed_rpm": 0.0}, "operating.carrier_speed", "must be non-zero"),
    ("five_mw", {"operating.carrier_speed_rpm": "slow"}, "operating.carrier_speed", "must be a number (a speed)"),
    ("five_mw", {"sun_planet.damping": 1e4}, "sun_planet.damping_ratio", "give damping or damping_ratio, not both"),
    ("five_mw", {"sun_planet.contact": "area"}, "sun_planet.contact", "must be one of"),
    ("five_mw", {"sun_planet.loss_of_contact": "no"}, "sun_planet.loss_of_contact", "must be true or false"),
    ("five_mw", {"sun_planet.fourier_harmonics": -1}, "sun_planet.fourier_harmonics", "must be ≥ 0"),
    ("five_mw", {"sun_planet.pressure_angle_deg": 20.0}, "sun_planet.pressure_angle", "not used with [gears]"),
    ("five_mw", {"carrier.inner_diameter": 2.0}, "carrier.inner_diameter", "must be < outer_diameter"),
    ("five_mw", {"carrier.width": DELETE}, "carrier.width", "required key is missing"),
    ("five_mw", {"carrier.mass": 4000.0, "carrier.polar_inertia": 2e3}, "carrier.outer_diameter", "not used"),
    ("five_mw", {"carrier.support": DELETE}, "carrier.support", "required key is missing"),
    ("five_mw", {"sun.mass": 700.0}, "sun.polar_inertia", "required with mass"),
    ("five_mw", {"sun.base_radius": 0.3}, "sun.base_radius", "not used with [gears]"),
    ("five_mw", {"sun.support": {"lateral": 1e9}}, "sun.support", "not used: this member is carried by the sun shaft"),
    ("five_mw", {"planet.bore_diameter": -0.1}, "planet.bore_diameter", "must be ≥ 0 m"),
    ("five_mw", {"planet.bearing": DELETE}, "planet.bearing", "required key is missing"),
    ("five_mw", {"damping.structural": -1.0}, "damping.structural", "must be ≥ 0 s"),
    ("five_mw", {"ring.inner_radius": 1.03}, "ring.inner_radius", "but the gear geometry gives"),
    ("five_mw", {"ring.face_width": 0.5}, "ring.face_width", "but the gear geometry gives"),
    ("five_mw", {"ring.mesh_radius": 1.05}, "ring.mesh_radius", "not used in a stage"),
    ("five_mw", {"ring.gamma": 1.01, "ring.design": {}}, "ring.gamma", "must exceed the pitch circle"),
    ("five_mw", {"ring.gamma": 1.35}, "ring.design.gamma", "lower ≤ nominal ≤ upper"),
    ("five_mw", {"ring.design.gamma": [1.3, 1.06]}, "ring.design.gamma", "lower < upper"),
    ("five_mw", {"ring.gamm": 1.2}, "ring.gamm", "unknown key"),
    ("five_mw", {"errors": {"pin": [{"planet": 6, "tangential": 1e-5}]}}, "errors.pin[1].planet", "must be ≤ the number of planets 5"),
    ("five_mw", {"errors": {"transmission": [{"mesh": "ring_planet", "planet": 2, "amplitude": 1e-5},
                                             {"mesh": "ring_planet", "planet": 2, "amplitude": 2e-5}]}},
     "errors.transmission[2].planet", "already has this error"),
    ("five_mw", {"errors": {"transmission": [{"mesh": "sun_gear", "planet": 1, "amplitude": 1e-5}]}},
     "errors.transmission[1].mesh", "must be one of"),
    ("five_mw", {"errors": {"pin": [{"planet": 1, "radial": "far"}]}}, "errors.pin[1].radial", "must be a number in m"),
    ("five_mw", {"shaft_supports[1].node": 7}, "shaft_supports[1].node", "must be ≤ the shaft's 6 nodes"),
    ("five_mw", {"shaft_supports[1].node": 0}, "shaft_supports[1].node", "must be ≥ 1"),
    ("five_mw", {"shaft_supports[1].lateral": DELETE}, "shaft_supports[1].lateral", "required key is missing"),
    ("five_mw", {"shaft.sun_node": DELETE}, "shaft.sun_node", "required key is missing"),
    ("five_mw", {"shaft.sun_node": 3}, "shaft.sun_node", "but the sun's mid-face is at"),
    ("five_mw", {"shaft": DELETE}, "sun.support", "required key is missing"),
    ("five_mw", {"material": DELETE}, "material", "required key is missing"),
    # tests/test_shaft_config.py (in the 5-MW stage)
    ("five_mw", {"shaft.segments[2].inner_diameter": 0.5}, "shaft.segments[2].inner_diameter",
     "must be < outer_diameter = 0.45 m, got 0.5 m"),
    ("five_mw", {"shaft.segments[2].inner_diameter": -0.1}, "shaft.segments[2].inner_diameter", "must be ≥ 0 m"),
    ("five_mw", {"shaft.segments[1].length": 0.0}, "shaft.segments[1].length", "must be > 0 m"),
    ("five_mw", {"shaft.segments[5].outer_diameter": -0.45}, "shaft.segments[5].outer_diameter", "must be > 0 m"),
    ("five_mw", {"shaft.segments[3].length": "0.4"}, "shaft.segments[3].length", "must be a number in m, got '0.4'"),
    ("five_mw", {"shaft.segments[3].outer_diameter": DELETE}, "shaft.segments[3].outer_diameter", "required key is missing"),
    ("five_mw", {"shaft.segments[3].diameter": 0.4}, "shaft.segments[3].diameter", "unknown key"),
    ("five_mw", {"shaft.segments[1].elements": 0}, "shaft.segments[1].elements", "must be ≥ 1, got 0"),
    ("five_mw", {"shaft.segments": []}, "shaft.segments", "needs at least one"),
    ("five_mw", {"shaft.segments": DELETE}, "shaft.segments", "needs at least one"),
    ("five_mw", {"shaft.shear_coefficient": "timoshenko"}, "shaft.shear_coefficient", "must be one of"),
    ("five_mw", {"shaft.sun_node": 7}, "shaft.sun_node", "must be a node number 1 … 6"),
    ("five_mw", {"shaft.load_node": 0}, "shaft.load_node", "must be a node number 1 … 6"),
    ("five_mw", {"shaft.load_node": "last"}, "shaft.load_node", "must be an integer"),
    ("five_mw", {"shaft.stiffness_damping": -1e-5}, "shaft.stiffness_damping", "must be ≥ 0 s"),
    ("five_mw", {"shaft.rotary_inertia": "yes"}, "shaft.rotary_inertia", "must be true or false"),
    ("five_mw", {"shaft.mass": "lumped"}, "shaft.mass", "must be one of"),
    ("five_mw", {"shaft.axis_position": [0.0]}, "shaft.axis_position", "must have 2 entries, got 1"),
    ("five_mw", {"shaft.lenght": 1.0}, "shaft.lenght", "unknown key"),
    ("five_mw", {"material.poisson_ratio": 0.6}, "material.poisson_ratio", "must be in (−1, 0.499]"),
    ("five_mw", {"material.youngs_modulus": 0}, "material.youngs_modulus", "must be > 0 Pa"),
    ("five_mw", {"material.density": DELETE}, "material.density", "required key is missing"),
    ("shaft", {"segments[1].length": -1.0}, "shaft.segments[1].length", "must be > 0 m"),
    ("material", {"poisson_ratio": -1.0}, "material.poisson_ratio", "must be in (−1, 0.499]"),
    # tests/test_ring_config.py (a ring on its own)
    ("ring", {"gamma": 1.0}, "ring.gamma", "must be > 1 (the outer radius R1 = γR0 exceeds the bore R0), got 1"),
    ("ring", {"gamma": 0.9}, "ring.gamma", "must be > 1"),
    ("ring", {"face_width": 0.0}, "ring.face_width", "must be > 0 m"),
    ("ring", {"face_width": -0.5}, "ring.face_width", "must be > 0 m"),
    ("ring", {"axial_order": -1}, "ring.axial_order", "must be ≥ 0"),
    ("ring", {"radial_order": -2}, "ring.radial_order", "must be ≥ 0"),
    ("ring", {"max_wave": -1}, "ring.max_wave", "must be ≥ 0"),
    ("ring", {"axial_order": 2.5}, "ring.axial_order", "must be an integer"),
    ("ring", {"support_transverse": -1.0}, "ring.support_transverse", "must be ≥ 0"),
    ("ring", {"support_axial": -6e10}, "ring.support_axial", "must be ≥ 0"),
    ("ring", {"inner_radius": DELETE}, "ring.inner_radius", "required key is missing"),
    ("ring", {"model": "elastic"}, "ring.model", "must be one of"),
    ("ring", {"gamma_ratio": 1.1}, "ring.gamma_ratio", "unknown key"),
    ("ring", {"radial_points": 3}, "ring.radial_points", "must be ≥ 5"),
    ("ring", {"cutoff": -5.0}, "ring.cutoff", "must be > 0"),
    ("ring", {"cutoff": 3000.0, "mesh_angles_deg": [0.0]}, "ring.mesh_radius", "required key is missing"),
    ("ring", {"cutoff": 3000.0, "mesh_radius": 0.9, "mesh_angles_deg": [0.0]}, "ring.mesh_radius", "outside the ring"),
    ("ring", {"mesh_radius": 1.05}, "ring.mesh_radius", "only with a cutoff"),
    ("ring", {"cutoff": 3000.0, "mesh_radius": 1.05, "mesh_angles_deg": "north"}, "ring.mesh_angles", "must be an array"),
    ("ring", {"cutoff": 3000.0, "helix_angle_deg": 60.0}, "ring.helix_angle", "must be ≤ 45 deg"),
    ("ring", {"cutoff": 3000.0, "samples": [{"gamma": 1.05, "gama": 1.2}]}, "ring.samples[1].gama", "unknown key"),
    # the options that follow the seed paper's print (components/ring/end_springs.py, layout.py)
    ("ring", {"waves": [1]}, "ring.waves", "give max_wave (the waves 0 … n_max) or waves (the list), not both"),
    ("ring", {"max_wave": DELETE, "waves": []}, "ring.waves", "must be a non-empty array of integers"),
    ("ring", {"max_wave": DELETE, "waves": [1.5]}, "ring.waves", "must be a non-empty array of integers"),
    ("ring", {"max_wave": DELETE, "waves": [-1, 1]}, "ring.waves", "every entry must be ≥ 0"),
    ("ring", {"max_wave": DELETE, "waves": [2, 1]}, "ring.waves", "must be distinct and in ascending order"),
    ("ring", {"max_wave": DELETE, "waves": [1, 1]}, "ring.waves", "must be distinct and in ascending order"),
    ("ring", {"families": ["tan"]}, "ring.families", "must hold each of ['cos', 'sin'] at most once"),
    ("ring", {"families": ["cos", "cos"]}, "ring.families", "at most once"),
    ("ring", {"families": []}, "ring.families", "must be a non-empty array of strings"),
    ("ring", {"families": "cos"}, "ring.families", "must be a non-empty array of strings"),
    ("ring", {"support_measure": "volume"}, "ring.support_measure", "must be one of ['area', 'printed']"),
    ("ring", {"mesh_contact": "point"}, "ring.mesh_contact", "only with a cutoff"),
    ("ring", {"cutoff": 3000.0, "mesh_contact": "patch"}, "ring.mesh_contact", "must be one of ['line', 'point']"),
    ("five_mw", {"ring.mesh_contact": "point"}, "ring.mesh_contact", "not used in a stage: ring_planet.contact"),
    ("five_mw", {"ring.support_measure": 1}, "ring.support_measure", "must be a string"),
]


@pytest.mark.parametrize("root, edits, key, rule", CASES, ids=[f"{c[0]}:{c[2]}" for c in CASES])
def test_python_specs_reject_what_the_loader_rejects(root, edits, key, rule):
    kind, read = ROOTS[root]
    table = read()
    for dotted, value in edits.items():
        _edit(table, dotted, value if value is DELETE else copy.deepcopy(value))
    path = kind.DEFAULT_PATH or ""
    loaded = _caught(lambda: kind.from_mapping(copy.deepcopy(table), path))
    built = _caught(lambda: python_build(kind, copy.deepcopy(table), path))
    assert type(loaded) is type(built)
    assert _normalised(loaded) == _normalised(built), (str(loaded), str(built))
    assert _normalised(built)[0] == key and rule in built.text, str(built)


@pytest.mark.parametrize("edits, key, rule", [
    ({"cutoff": 10.0}, "ring.cutoff", "below the first mode"),
    ({"cutoff": 3000.0, "samples": [{"gamma": 0.8}]}, "ring.samples[1]", "parameter ring.gamma = 0.8"),
])
def test_rules_of_the_built_ring_are_the_same_both_ways(edits, key, rule):
    """A cutoff below the ring's first mode, a basis point out of a parameter's bounds: found when the ring is
    built (they need its modes and parameters), from either spec, with the same message."""
    table = {**copy.deepcopy(RING_TABLE), **edits}
    messages = []
    for spec in (RingSpec.from_mapping(copy.deepcopy(table)), python_build(RingSpec, copy.deepcopy(table), "ring")):
        with pytest.raises(ConfigError, match=re.escape(f"{key}: ") + ".*" + re.escape(rule)) as error:
            build_ring(spec)
        messages.append(str(error.value))
    assert messages[0] == messages[1]


def test_the_loader_names_the_file_and_the_configuration_key():
    """Through the loader a converted key carries its suffix and the message its file; in Python neither."""
    table = _toml("lin_parker_1999")
    table["sun_planet"]["pressure_angle_deg"] = 95
    with pytest.raises(ConfigError, match=r"^lp\.toml: sun_planet\.pressure_angle_deg: must be ≤ 45 deg \(0\.785398 rad\)"):
        StageSpec.from_mapping(table, source="lp.toml")
    with pytest.raises(ConfigError, match=r"^sun_planet\.pressure_angle: must be ≤ 45 deg"):
        python_build(StageSpec, table, "")


def test_a_spec_on_its_own_is_named_by_its_class_and_adopted_under_its_parent_key():
    """A part made alone names itself by its class (or its table where that is unique); a stage re-paths it."""
    from components.planetary.spec import MeshSpec

    with pytest.raises(ConfigError, match=r"^MeshSpec\.stiffness: must be > 0 N/m, got -1"):
        MeshSpec(stiffness=-1.0)
    with pytest.raises(ConfigError, match=r"^ring\.gamma: must be > 1"):
        RingSpec(inner_radius=1.0, face_width=0.5, gamma=1.0, support_transverse=1e10, support_axial=1e10)
    with pytest.raises(ConfigError, match=r"^MeshSpec\.stifness: unknown key; this table takes \["):
        MeshSpec(stifness=1e9)
    stage = StageSpec.from_mapping(_toml("lin_parker_1999"))
    assert (stage.sun_planet.path, stage.planet.bearing.path, stage.ring.support.path) == \
           ("sun_planet", "planet.bearing", "ring.support")


def test_specs_read_back_their_own_tables_and_take_overrides_by_configuration_key():
    """to_mapping gives the configuration table back (degrees, rpm); overrides use the configuration's keys."""
    for name in ("lin_parker_1999", "five_mw", "five_mw_paper_reading"):
        stage = StageSpec.from_mapping(_toml(name))
        again = StageSpec.from_mapping(stage.to_mapping())
        assert again == stage and hash(again) == hash(stage)
    stage = StageSpec.from_mapping(_toml("five_mw"))
    changed = stage.with_overrides({"gears.normal_pressure_angle_deg": 22.0, "operating.carrier_speed_rpm": -12.0,
                                    "shaft.load_node": 4, "stage.planets": 5})
    assert changed.gears.normal_pressure_angle == pytest.approx(0.3839724354387525, rel=1e-15)
    assert changed.operating.carrier_speed == pytest.approx(-12.0 * 2 * 3.141592653589793 / 60, rel=1e-15)
    assert dict(changed.shaft.node_labels)["load"] == 4 and changed.shaft.path == "shaft"
    with pytest.raises(ConfigError, match=r"^ring\.gamm: unknown key"):
        stage.with_overrides({"ring.gamm": 1.2})
    with pytest.raises(ConfigError, match=r"^gears\.helix_angle_deg: must be ≤ 45 deg"):
        stage.with_overrides({"gears.helix_angle_deg": 50.0})
    with pytest.raises(ConfigError, match=r"override errors\.pin: errors is not a table"):
        stage.with_overrides({"errors.pin": []})
