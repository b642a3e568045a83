"""The planetary API a gear engineer uses: load, modes, steady state, sweeps, results that remember their values.

Sources: the mesh frequency f_m = Z_r |n_c| / 60 of a stage with the ring fixed (seed paper §4: 91 teeth at
11.34 rpm, 17.2 Hz); Lin & Parker (1999, J. Vib. Acoust. 121:316-321) for the free rotation of their example's
sun and carrier (a rigid-body mode, which stores no strain energy).
"""

from __future__ import annotations

import csv
import json
import math
import subprocess
import sys
import textwrap

import pytest

import components.planetary as planetary
from gearsym import AnalysisError, ConfigError, ModelError
from studies.sweep import SerialExecutor

NEWCOMER = """\
import components.planetary as planetary

model = planetary.load("five_mw")
modes = model.modes(count=12)
for row in modes.table()[:10]:
    print(f"{row['frequency_hz']:8.2f} Hz  {row['type']}")
state = model.simulate()
metrics = state.metrics()
print("dynamic factor", metrics["dynamic_factor"])
print("load sharing", metrics["load_sharing"])
state.plot().savefig("mesh_forces.png")
"""


def _run(code: str, cwd, timeout: float = 900) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-c", code], cwd=cwd, capture_output=True, text=True, timeout=timeout)


@pytest.fixture(scope="module")
def rigid():
    """The 5-MW stage with the rigid ring (cheap to build), shared by the module."""
    return planetary.load("five_mw", ring="rigid")


@pytest.fixture(scope="module")
def lin_parker():
    return planetary.load("lin_parker_1999")


def test_newcomers_script_from_any_directory(tmp_path):
    """At most 15 lines, run from outside the repository with the installed package: the built-in 5-MW stage's
    first ten frequencies with their types, its steady state's dynamic factor and load sharing, a figure."""
    assert len(NEWCOMER.strip().splitlines()) <= 15
    done = _run(NEWCOMER, tmp_path)
    assert done.returncode == 0, done.stderr
    lines = done.stdout.splitlines()
    assert len(lines) == 12
    for line in lines[:10]:
        frequency, kind = line.split(" Hz  ")
        assert float(frequency) > 0 and kind in {"rotational-axial", "translational-tilting", "planet"}
    assert lines[10].startswith("dynamic factor {'sun_planet': 1.0") and lines[11].startswith("load sharing {")
    assert (tmp_path / "mesh_forces.png").stat().st_size > 10_000


def test_results_remember_the_values_they_were_computed_at(rigid):
    """simulate(values=…) at another carrier speed: metrics() reports f_m at that speed, values not passed again."""
    speed = -20.0 * 2 * math.pi / 60  # 20 rpm
    state = rigid.simulate(values={"operating.carrier_speed": speed}, periods=1, steps_per_period=128)
    metrics = state.metrics()
    assert metrics["values"] == {"operating.carrier_speed": speed}
    assert metrics["mesh_frequency_hz"] == pytest.approx(91 * 20.0 / 60, rel=1e-12)
    assert rigid.mesh_frequency() == pytest.approx(91 * 11.34 / 60, rel=1e-12)  # the model's own default
    assert rigid.mesh_frequency({"operating.carrier_speed": speed}) == metrics["mesh_frequency_hz"]
    assert len(state.response.times) == 128  # one period at 128 outputs
    with pytest.raises(ModelError, match=r"no parameter 'operating\.carrier_sped'"):
        rigid.simulate(values={"operating.carrier_sped": speed})


def test_parameters_name_their_unit_and_bounds(rigid):
    names = {p.name: p for p in rigid.parameters}
    assert len(names) == len(rigid.model.parameters)
    gamma = names["ring.gamma"]
    assert (gamma.value, gamma.unit, gamma.lower, gamma.lower_inclusive) == (1.1, "1", 1.0, False)
    assert names["operating.carrier_torque"].unit == "N*m"


def test_modes_write_null_shares_for_rigid_body_modes(lin_parker, tmp_path):
    """LP99's sun and carrier rotate freely: that rigid-body mode has no strain-energy shares (JSON null, CSV empty)."""
    modes = lin_parker.modes()
    table = modes.table()
    assert table[0]["rigid"] and table[0]["type"] == "rigid-body"
    assert set(table[0]["strain_energy_share"].values()) == {None}
    assert sum(table[1]["strain_energy_share"].values()) == pytest.approx(1.0, abs=1e-10)
    data = json.loads(modes.to_json(tmp_path / "modes.json").read_text())
    assert data["modes"][0]["strain_energy_share"]["supports"] is None
    assert data["source"].endswith("lin_parker_1999.toml") and data["configuration"]["stage"]["planets"] == 3
    with modes.to_csv(tmp_path).open() as handle:
        rows = list(csv.DictReader(handle))
    assert len(rows) == 18 and rows[0]["strain_share_supports"] == "" and float(rows[1]["frequency_hz"]) > 700
    figure = modes.plot()
    assert figure.axes[0].get_ylabel() == "natural frequency [Hz]"


def test_steady_state_writes_and_plots_itself(rigid, tmp_path):
    state = rigid.simulate(periods=1, steps_per_period=128)
    assert state.fields is None and state.ring == "rigid"
    forces, = state.to_csv(tmp_path)
    with forces.open() as handle:
        header = next(csv.reader(handle))
    assert header[0] == "time_s" and len(header) == 1 + 10
    data = json.loads(state.to_json(tmp_path / "metrics.json").read_text())
    assert data["configuration"]["ring"]["model"] == "rigid" and data["method"] == "time" and data["scheme"] == "hht"
    assert data["dynamic_factor"] == state.dynamic_factor
    import matplotlib.pyplot as plt

    figure, axes = plt.subplots(3, 1)
    assert state.plot(axes, label="first") is figure
    state.plot(axes, label="second")
    assert [line.get_label() for line in axes[0].get_lines()] == ["first", "second"]
    with pytest.raises(ValueError, match="sequence of 3 axes"):
        state.plot(axes[0])


def test_sweep_runs_here_or_on_an_executor_and_checks_points_first(rigid):
    points = [{"planet1_bearing.e_y": 0.0}, {"planet1_bearing.e_y": 2e-5}]
    here = rigid.sweep(points, periods=1, steps_per_period=128)
    elsewhere = rigid.sweep(points, SerialExecutor(), progress=False, periods=1, steps_per_period=128)
    assert here == elsewhere
    assert here[1]["load_sharing"]["ring_planet"] > here[0]["load_sharing"]["ring_planet"]
    with pytest.raises(ModelError, match=r"sweep point 1 .*planet1_bearing\.e_w"):
        rigid.sweep([{"planet1_bearing.e_y": 0.0}, {"planet1_bearing.e_w": 1.0}])


def test_overrides_rebuild_and_apply_to_a_spec_as_to_a_file(lin_parker):
    """Configuration overrides by dotted key: the same spec from a file or from a spec in Python."""
    from_file = planetary.load("lin_parker_1999", {"stage.planets": 4, "sun_planet.pressure_angle_deg": 20.0})
    from_spec = planetary.load(lin_parker.spec, {"stage.planets": 4, "sun_planet.pressure_angle_deg": 20.0})
    assert from_spec.spec == from_file.spec and from_spec.model.size == 21
    assert from_spec.source == lin_parker.source  # a spec read from a file keeps its source
    assert planetary.load(planetary.StageSpec.from_mapping(lin_parker.spec.to_mapping())).source == "python"


def test_bad_sources_options_and_methods_are_named(lin_parker, tmp_path):
    with pytest.raises(ConfigError, match=r"configuration 'five_mv': no such file and no built-in configuration; "
                                          r"built-in: \['five_mw', 'five_mw_paper_reading', 'lin_parker_1999'\]"):
        planetary.load("five_mv")
    with pytest.raises(ConfigError, match="configuration file not found"):
        planetary.load(tmp_path / "missing.toml")
    with pytest.raises(ConfigError, match=r"ring 'elastic': unknown ring option"):
        planetary.load("five_mw", ring="elastic")
    with pytest.raises(ConfigError, match=r"ring: this stage's ring is a lumped rigid body"):
        planetary.load("lin_parker_1999", ring="rigid")
    with pytest.raises(ConfigError, match=r"ring\.gamm: unknown key"):
        planetary.load("five_mw", {"ring.gamm": 1.2})
    with pytest.raises(AnalysisError, match=r"method 'fourier': unknown steady-state method; use one of \['harmonic', 'time'\]"):
        lin_parker.simulate(method="fourier")
    with pytest.raises(ModelError, match="the mesh frequency needs"):
        lin_parker.mesh_frequency()


@pytest.mark.parametrize("key", ["ring.gamm", "shaft.lenght"])
def test_cli_fails_at_load_naming_a_misspelt_key(key, tmp_path):
    """`gearsym modes --set ring.gamm=1.2` exits 2 naming ring.gamm, before anything is built."""
    done = subprocess.run([sys.executable, "-m", "gearsym.cli", "modes", "--set", f"{key}=1.2"], cwd=tmp_path,
                          capture_output=True, text=True, timeout=120)
    assert done.returncode == 2
    assert f"{key}: unknown key" in done.stderr and "Traceback" not in done.stderr


def test_builtin_configurations_ship_with_the_package():
    assert planetary.builtin_configurations() == ["five_mw", "five_mw_paper_reading", "lin_parker_1999"]
    code = textwrap.dedent("""
        import components.planetary as planetary
        print(planetary.configuration_path("five_mw").is_file())
    """)
    done = _run(code, "/")
    assert done.returncode == 0 and done.stdout.strip() == "True", done.stderr
