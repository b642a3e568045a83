"""The targets file of a calibration and the ``gearsym calibrate`` command: every bad file names the key and the rule;
a valid file round-trips; the command fits the Lin & Parker (1999) stage to the frequencies of a perturbed copy.

Source of the model: Lin & Parker, J. Vib. Acoust. 121:316–321 (1999), Table 1 (components/planetary/configs/lin_parker_1999.toml).
"""

from __future__ import annotations

import argparse
import json

import pytest

from gearsym import ConfigError, modal_analysis
from gearsym.calibration_targets import format_targets, read_targets
from gearsym.mode_pairing import mode_clusters
from studies.calibration import build_stage_model, register, run_calibration, stage_labeller

VALID = """
[calibration]
identifiability_tolerance = 1e-4

[[target]]
frequency_hz = 1500.0
type = "rotational"
weight = 2.0

[[target]]
frequency_hz = 700.0
type = "translational"
order = 1

[free]
"sun.mass" = [0.2, 0.8]
"planet*_bearing.k_?" = { bounds = [5e7, 2e8], start = 1.1e8, scaling = "linear" }
"""


def _write(tmp_path, text):
    path = tmp_path / "targets.toml"
    path.write_text(text)
    return path


def test_a_valid_file_is_read_and_round_trips(tmp_path):
    contents = read_targets(_write(tmp_path, VALID))
    assert contents.identifiability_tolerance == 1e-4
    assert [(t.frequency_hz, t.label, t.order, t.weight) for t in contents.targets] == [
        (1500.0, "rotational", None, 2.0), (700.0, "translational", 1, 1.0)]
    assert [(p.name, p.lower, p.upper, p.start, p.scaling) for p in contents.free] == [
        ("sun.mass", 0.2, 0.8, None, None), ("planet*_bearing.k_?", 5e7, 2e8, 1.1e8, "linear")]
    again = read_targets(_write(tmp_path, format_targets(contents)))
    assert again.targets == contents.targets and again.free == contents.free
    assert again.identifiability_tolerance == contents.identifiability_tolerance


SHAPE = '[[target]]\nfrequency_hz = 10.0\nshape = { "sun.x" = 1.0 }\n'
FREE = '[free]\n"sun.mass" = [0.2, 0.8]\n'


@pytest.mark.parametrize("text, message", [
    (FREE, "target: required key is missing"),
    ("target = []\n" + FREE, "target: give at least one"),
    ("[[target]]\nfrequency_hz = 0.0\n" + FREE, r"target\[1\].frequency_hz = 0.0: a target frequency must be a finite number > 0 Hz"),
    ("[[target]]\nfrequency_hz = -27.0\n" + FREE, r"target\[1\].frequency_hz = -27.0"),
    ('[[target]]\nfrequency_hz = "27"\n' + FREE, r"target\[1\].frequency_hz: must be a number in Hz"),
    ("[[target]]\n" + FREE, r"target\[1\].frequency_hz: required key is missing"),
    ("[[target]]\nfrequency_hz = 27.0\nweight = 0.0\n" + FREE, r"target\[1\].weight = 0.0: a weight must be a finite number > 0"),
    ("[[target]]\nfrequency_hz = 27.0\norder = 0\n" + FREE, r"target\[1\].order: must be ≥ 1, got 0"),
    ("[[target]]\nfrequency_hz = 27.0\ntipe = 'planet'\n" + FREE, r"target\[1\].tipe: unknown key"),
    ('[[target]]\nfrequency_hz = 27.0\norder = 2\nshape = { "sun.x" = 1.0 }\n' + FREE, "give an order or a shape, not both"),
    ('[[target]]\nfrequency_hz = 27.0\nshape = { "sun.x" = 0.0 }\n' + FREE, r"target\[1\].shape: the shape vector is zero"),
    (SHAPE + "[[target]]\nfrequency_hz = 27.0\n" + FREE, r"target\[2\]: give a shape to every target"),
    ("[[target]]\nfrequency_hz = 27.0\norder = 1\n[[target]]\nfrequency_hz = 30.0\n" + FREE,
     r"target\[2\]: give an order to every target without a type or to none"),
    ("[[target]]\nfrequency_hz = 27.0\norder = 1\n[[target]]\nfrequency_hz = 30.0\norder = 1\n" + FREE,
     r"target\[2\]: order 1 is already target\[1\]'s"),
    ("[[target]]\nfrequency_hz = 27.0\n", "free: required key is missing"),
    ("[[target]]\nfrequency_hz = 27.0\n[free]\n", "free: give at least one free parameter"),
    ('[[target]]\nfrequency_hz = 27.0\n[free]\n"sun.mass" = [0.8, 0.2]\n', r'free.sun.mass: .*bounds \[0.8, 0.2\] break the rule lower < upper'),
    ('[[target]]\nfrequency_hz = 27.0\n[free]\n"sun.mass" = [0.2, 0.5, 0.8]\n', r"free.sun.mass: must have 2 entries, got 3"),
    ('[[target]]\nfrequency_hz = 27.0\n[free]\n"sun.mass" = { bounds = [0.2, 0.8], start = 1.0 }\n',
     r'free.sun.mass: .*start 1 lies outside its bounds \[0.2, 0.8\]'),
    ('[[target]]\nfrequency_hz = 27.0\n[free]\n"sun.mass" = { bounds = [0.2, 0.8], scaling = "cubic" }\n',
     r"free.sun.mass.scaling: must be one of \['log', 'linear'\]"),
    ('[[target]]\nfrequency_hz = 27.0\n[free]\n"ring.e_x" = { bounds = [-1e-4, 1e-4], scaling = "log" }\n',
     "log scaling needs lower > 0"),
    ('[[target]]\nfrequency_hz = 27.0\n[free]\n"sun.mass" = { bound = [0.2, 0.8] }\n', r"free.sun.mass.bounds: required key is missing"),
    ("[calibration]\nidentifiability_tolerance = 2.0\n[[target]]\nfrequency_hz = 27.0\n" + FREE,
     r"calibration.identifiability_tolerance: must lie in \(0, 1\)"),
    ("[targets]\nx = 1\n[[target]]\nfrequency_hz = 27.0\n" + FREE, "targets: unknown key"),
])
def test_bad_targets_files_name_the_key_and_the_rule(tmp_path, text, message):
    with pytest.raises(ConfigError, match=message):
        read_targets(_write(tmp_path, text))


def test_model_rules_are_checked_when_the_calibration_starts(tmp_path, lin_parker_config):
    """A type the stage's classifier never gives, an unknown parameter and a --free key without bounds are named."""
    bad_type = "[[target]]\nfrequency_hz = 1500.0\ntype = 'rotational-axial'\n" + FREE
    with pytest.raises(ConfigError, match=r"target\[1\].type = 'rotational-axial': must be one of \['rotational', 'translational', 'planet'\]"):
        run_calibration(lin_parker_config, _write(tmp_path, bad_type))
    unknown = "[[target]]\nfrequency_hz = 1500.0\n[free]\n\"sun.masss\" = [0.2, 0.8]\n"
    with pytest.raises(Exception, match="free parameter sun.masss: model .* has no parameter 'sun.masss'"):
        run_calibration(lin_parker_config, _write(tmp_path, unknown))
    with pytest.raises(ConfigError, match=r"--free carrier.mass: not in the targets file's \[free\] table"):
        run_calibration(lin_parker_config, _write(tmp_path, VALID), ["carrier.mass"])


def test_calibrate_command_fits_a_perturbed_stage(tmp_path, lin_parker_config, capsys):
    """`gearsym calibrate --config --targets --free --json --out`: the targets are the typed frequencies of the
    stage with 20 % heavier planets and 15 % softer planet bearings; with those two free the command recovers them
    (within 1e-6), prints JSON, writes calibration.json and calibration.md; a third key of [free] left out by --free
    stays at its value."""
    stage, model = build_stage_model(lin_parker_config)
    truth = {**{f"planet{i}.mass": 0.66 * 1.2 for i in (1, 2, 3)},
             **{f"planet{i}_bearing.k_{a}": 1e8 * 0.85 for i in (1, 2, 3) for a in "xy"}}
    modes = modal_analysis(model, truth)
    clusters = mode_clusters(modes, stage_labeller(stage, model)(modes))
    lines = [f"[[target]]\nfrequency_hz = {c.frequency_hz!r}\ntype = '{c.label}'\n" for c in clusters]
    lines.append('[free]\n"planet*.mass" = [0.4, 1.0]\n"planet*_bearing.k_?" = [5e7, 2e8]\n"sun.mass" = [0.2, 0.8]\n')
    targets = _write(tmp_path, "\n".join(lines))
    parser = argparse.ArgumentParser()
    register(parser.add_subparsers())
    args = parser.parse_args(["calibrate", "--config", str(lin_parker_config), "--targets", str(targets),
                              "--free", "planet*.mass,planet*_bearing.k_?", "--json", "--out", str(tmp_path / "out")])
    assert args.handler(args) == 0
    data = json.loads(capsys.readouterr().out)
    fitted = {p["name"]: p["value"] for p in data["parameters"]}
    assert fitted["planet*.mass"] == pytest.approx(0.66 * 1.2, rel=1e-6)
    assert fitted["planet*_bearing.k_?"] == pytest.approx(0.85e8, rel=1e-6)
    assert "sun.mass" not in fitted and data["values"]["planet2_bearing.k_y"] == pytest.approx(0.85e8, rel=1e-6)
    assert json.loads((tmp_path / "out" / "calibration.json").read_text())["converged"] is True
    assert "| parameter |" in (tmp_path / "out" / "calibration.md").read_text()
