"""The command line: each command prints what the Python API returns (run through the installed entry point)."""

from __future__ import annotations

import json
import subprocess
import sys

import pytest

from gearsym.cli import main


def _gearsym(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "gearsym.cli", *args], capture_output=True, text=True, timeout=300)


def test_modes_json(lin_parker_config):
    """`gearsym modes --config PATH --json` prints one JSON object with a list of modes (frequency_hz, type)."""
    done = _gearsym("modes", "--config", str(lin_parker_config), "--set", "stage.planets=5", "--json")
    assert done.returncode == 0, done.stderr
    data = json.loads(done.stdout)
    modes = data["modes"]
    assert len(modes) == 24
    assert {"frequency_hz", "type", "multiplicity"} <= set(modes[0])
    planet = [m for m in modes if m["type"] == "planet"]
    assert len(planet) == 6 and abs(planet[0]["frequency_hz"] - 1808.2) < 1.0


def test_inspect_prints_the_summary(lin_parker_config, capsys):
    assert main(["inspect", "--config", str(lin_parker_config)]) == 0
    text = capsys.readouterr().out
    for expected in ("Coordinates", "planet3.theta_z", "Parameters", "sun_planet1.stiffness", "kinetic energy T",
                     "Equations", "Sparsity", "M: 18×18"):
        assert expected in text


def test_run_writes_the_report(tmp_path, capsys):
    """`gearsym run` on the built-in default configuration (flexible ring) writes its data, figures and report."""
    assert main(["run", "--out", str(tmp_path)]) == 0
    for name in ("modes.csv", "modes.json", "modes.png", "mode_sheet.png", "mesh_force_spectra.png",
                 "ring_stress_spectrum.png", "ring_deformation.png", "sensor_spectrum.png", "report.md"):
        assert (tmp_path / name).stat().st_size > 0
    assert "frequency [Hz]" in capsys.readouterr().out


def test_errors_exit_2_with_the_culprit(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text("[stage]\nname = 'x'\n")
    done = _gearsym("modes", "--config", str(bad))
    assert done.returncode == 2
    assert "stage.model: required key is missing" in done.stderr
    assert "Traceback" not in done.stderr
    with pytest.raises(SystemExit):
        main(["modes", "--no-such-flag"])
