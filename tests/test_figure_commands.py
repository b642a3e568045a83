"""The figure options of the CLI, the ``signal`` command and the main job's report, run in-process (gearsym.cli.main).

The sensor spectrum against the published sideband rules, on the 5-MW stage (N = 5 planets, Z_r = 91 ring teeth,
sequentially phased; rigid ring to keep the test cheap). McFadden & Smith (1985), "An explanation for the
asymmetry of the modulation sidebands about the tooth meshing frequency in epicyclic gear vibration", Proc. IMechE
199(C1):65–70: N equally spaced, identical planets let a fixed sensor see only the orders p (frequencies p·f_c)
that N divides, and sequential phasing removes the mesh order Z_r itself. Inalpolat & Kahraman (2010), "A dynamic
model to predict modulation sidebands of a planetary gear set having manufacturing errors", J. Sound Vib.
329:371–393: a planet pin position error makes the planets' loads unequal and adds the other orders.
"""

from __future__ import annotations

import json
import re

import pytest

from gearsym.cli import main

from conftest import CONFIGS

FIVE_MW = str(CONFIGS / "five_mw.toml")
RIGID = "ring.model=rigid"
#: The 5-MW stage with a 10 µm tangential pin position error of planet 1.
PIN_ERROR = "\n[[errors.pin]]\nplanet = 1\ntangential = -1e-5\n"
Z_R, N = 91, 5


def _json(capsys) -> dict:
    return json.loads(capsys.readouterr().out)


def _signal(capsys, *options: str, config: str = FIVE_MW) -> dict:
    assert main(["signal", "--config", config, "--set", RIGID, "--json", *options]) == 0
    return _json(capsys)


def test_modes_plot_writes_the_sheet_and_the_animation(lin_parker_config, tmp_path, capsys):
    """`gearsym modes --plot DIR --animate K --svg`: the sheet of the first 12 modes (PNG and SVG) and mode K's GIF;
    --animate needs --plot and a mode that exists, refused with exit status 2 naming the option."""
    out = tmp_path / "modes"
    assert main(["modes", "--config", str(lin_parker_config), "--plot", str(out), "--animate", "3", "--svg"]) == 0
    assert sorted(p.name for p in out.iterdir()) == ["mode_3.gif", "mode_sheet.png", "mode_sheet.svg"]
    assert (out / "mode_3.gif").read_bytes()[:3] == b"GIF"
    assert f"written: {out / 'mode_sheet.png'}" in capsys.readouterr().out
    assert main(["modes", "--config", str(lin_parker_config), "--animate", "3"]) == 2
    assert "--animate 3: the animation is written with the sheet, give --plot DIR" in capsys.readouterr().err
    assert main(["modes", "--config", str(lin_parker_config), "--plot", str(out), "--animate", "99"]) == 2
    assert "--animate 99: the rule is a mode number 1 … 18" in capsys.readouterr().err


def test_simulate_out_writes_the_spectra_and_the_ring_deformation(tmp_path, capsys):
    """`gearsym simulate --out DIR`: the data, the forces over time, the mesh-force spectra and the polar ring
    deformation (the ring stress spectrum only for the flexible ring)."""
    assert main(["simulate", "--config", FIVE_MW, "--set", RIGID, "--periods", "1", "--out", str(tmp_path)]) == 0
    assert sorted(p.name for p in tmp_path.iterdir()) == ["mesh_force_spectra.png", "mesh_forces.csv", "mesh_forces.png",
                                                          "metrics.json", "ring_deformation.png"]
    assert "ring_deformation.png" in capsys.readouterr().out


def test_signal_lines_follow_the_equal_spacing_rule(capsys, tmp_path):
    """No errors: every line above 1e-8 of the largest is at an order that N = 5 divides; the mesh order 91 is absent
    (sequential phasing), its sidebands 90 and 95 present, 92 absent; each line's frequency is its order × f_c; the
    sensor angle is read in degrees. --out writes the sensor's figures and lines."""
    data = _signal(capsys, "--floor", "1e-8", "--sensor-angle-deg", "30", "--out", str(tmp_path))
    orders = [round(line["order"]) for line in data["lines"]]
    assert orders and all(p % N == 0 for p in orders)
    assert {Z_R - 1, Z_R + 4} <= set(orders) and not {Z_R, Z_R + 1} & set(orders)
    assert data["sideband_pattern"]["off_rule_orders"] == [] and not data["sideband_pattern"]["in_phase"]
    for line in data["lines"]:
        assert line["frequency_hz"] == pytest.approx(line["order"] * data["carrier_frequency_hz"], rel=1e-12)
        assert line["amplitude_N"] > data["floor_N"]
    assert data["sensor_angle_rad"] == pytest.approx(0.5235987755982988) and data["mesh_frequency_hz"] == pytest.approx(
        Z_R * data["carrier_frequency_hz"])
    assert sorted(p.name for p in tmp_path.iterdir()) == ["sensor_signal.png", "sensor_spectrum.json", "sensor_spectrum.png"]


def test_signal_lines_agree_between_the_steady_state_methods(capsys):
    """`--method time` (HHT, the time-domain periodic solve) gives the lines of the default harmonic balance: the same
    orders above 1e-8 of the largest line, all of them multiples of N = 5 (both methods keep the planets' symmetry to
    rounding: measured ≤ 2.3e-12 of the largest line off the rule by harmonic balance); the lines above 1e-3 of the
    largest up to the fifth mesh harmonic agree within 1 % (HHT at its default 1024 steps per mesh period is ≈ 0.8 %
    off in the dynamic part of the force, docs/numerics.md, and its error grows with the line's frequency: 1.3 % at
    the 20th harmonic, 51 steps per cycle)."""
    harmonic = _signal(capsys, "--floor", "1e-8")
    time_domain = _signal(capsys, "--floor", "1e-8", "--method", "time")
    lines = {round(line["order"]): line["amplitude_N"] for line in harmonic["lines"]}
    reference = {round(line["order"]): line["amplitude_N"] for line in time_domain["lines"]}
    assert set(reference) and all(p % N == 0 for p in reference) and time_domain["sideband_pattern"]["off_rule_orders"] == []
    strong = [p for p, a in reference.items() if a > 1e-3 * max(reference.values()) and p <= 5 * Z_R]
    assert len(strong) >= 8  # order 5 and the sidebands k·91 − 1, k·91 + 4 of the mesh harmonics
    for order in strong:
        assert lines[order] == pytest.approx(reference[order], rel=1e-2), order


def test_signal_lines_of_a_pin_error(capsys, tmp_path):
    """A 10 µm tangential pin error on planet 1: the orders 2, 3 (carrier harmonics) and 88, 93 (sidebands of the
    mesh order 91) that 5 does not divide appear above 1e-3 of the largest line — the orders ≡ ±2 (mod 5) that the
    unequal load share adds (tests/test_vibration_signal.py derives them)."""
    config = tmp_path / "pin_error.toml"
    config.write_text((CONFIGS / "five_mw.toml").read_text() + PIN_ERROR)
    data = _signal(capsys, "--floor", "1e-3", config=str(config))
    orders = {round(line["order"]) for line in data["lines"]}
    assert {2, 3, 88, 93} <= orders
    assert {2, 3, 88, 93} <= set(data["sideband_pattern"]["off_rule_orders"])


def test_signal_options_are_checked(capsys):
    """Bad option values exit with status 2 naming the option and the rule, before anything is built."""
    for option, value, rule in (("--floor", "1.5", "0 ≤ floor < 1"), ("--revolutions", "0", "integer ≥ 1"),
                                ("--sensor-angle-deg", "nan", "finite angle")):
        with pytest.raises(SystemExit) as exit_status:
            main(["signal", option, value])
        assert exit_status.value.code == 2
        error = capsys.readouterr().err
        assert option in error and rule in error


def test_main_job_report_links_and_captions_its_figures(tmp_path, capsys):
    """`gearsym run` (5-MW stage, rigid ring): the report links every figure it writes — mode sheet, forces, spectra,
    ring deformation, sensor spectrum and signal — each file exists, and the captions state the numbers: the sensor
    sees only orders 5 divides and not the mesh order 91 (sequential phasing)."""
    assert main(["run", "--config", FIVE_MW, "--set", RIGID, "--out", str(tmp_path)]) == 0
    report = (tmp_path / "report.md").read_text()
    linked = re.findall(r"!\[[^]]*\]\(([^)]+)\)", report)
    assert linked == ["modes.png", "mode_sheet.png", "mesh_forces.png", "mesh_force_spectra.png", "ring_deformation.png",
                      "sensor_spectrum.png", "sensor_signal.png"]
    assert all((tmp_path / name).stat().st_size > 0 for name in linked)
    assert "The sheet draws the first 12 modes" in report
    assert re.search(r"led, the sun–planet force by \d f_m", report)
    assert "only at orders that 5 divides" in report and "The mesh order 91 itself is absent" in report
    assert "sensor_spectrum.json" in report and (tmp_path / "sensor_spectrum.json").exists()
    capsys.readouterr()
