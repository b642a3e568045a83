"""Study ``calibration``: the 5-MW stage fitted to the MASTA column of seed Table 3 (27 … 231 Hz), rigid ring.

Claims checked on the quick run: the bounds contain the configuration's values (the uncalibrated start); the fit
lowers the residual against MASTA and stays within the bounds; parameters the ten frequencies cannot determine are
held at the configuration's values; the summary says it is a calibration, not a validation, and quotes the numbers
of the report; the targets file it writes reproduces the fit through ``run_calibration``.
"""

from __future__ import annotations

import fnmatch

import pytest

from studies.calibration import build_stage_model, run_calibration
from studies.masta_calibration import FREE, MASTA_HZ, run


@pytest.fixture(scope="module")
def rigid():
    return build_stage_model("five_mw", ring="rigid")


@pytest.fixture(scope="module")
def quick(tmp_path_factory):
    out = tmp_path_factory.mktemp("calibration")
    return out, run(out, quick=True)


def test_bounds_contain_the_configuration(rigid):
    """Every study bound contains the value the configuration gives (so the uncalibrated stage is the start)."""
    _, model = rigid
    for bound in FREE:
        values = {p.value for p in model.parameters if fnmatch.fnmatchcase(p.name, bound.name)}
        assert len(values) == 1, bound.name
        assert bound.lower < values.pop() < bound.upper, bound


def test_calibration_to_masta(quick):
    out, report = quick
    numbers = report.numbers
    rms, before = numbers["rms_residual"]["rigid"], numbers["uncalibrated_rms_residual"]
    assert rms < 0.5 * before
    assert MASTA_HZ == [27, 61, 69, 85, 101, 123, 173, 201, 226, 231]
    data = numbers["values"]["rigid"]
    for bound in FREE:
        members = [v for name, v in data.items() if fnmatch.fnmatchcase(name, bound.name)]
        assert members and all(bound.lower <= v <= bound.upper for v in members)
    assert "**A calibration, not a validation**" in report.summary
    assert f"{100 * before:.2f} % before, {100 * rms:.2f} % after" in report.summary
    for name in ("calibration.csv", "calibration.json", "calibration.md", "targets.toml"):
        assert (out / name).stat().st_size > 0


def test_unidentifiable_parameters_stay_at_the_configuration(quick, rigid):
    _, report = quick
    held = report.numbers["unidentifiable"]["rigid"]
    assert held and "not identifiable" in report.summary
    _, model = rigid
    for name, value in report.numbers["values"]["rigid"].items():
        if any(fnmatch.fnmatchcase(name, pattern) for pattern in held):
            assert value == model.parameter(name).value


def test_the_written_targets_file_reproduces_the_fit(quick, rigid):
    """`gearsym calibrate --config five_mw --ring rigid --targets targets.toml` gives the study's values."""
    out, report = quick
    again = run_calibration("five_mw", out / "targets.toml", built=rigid)
    for name, value in report.numbers["values"]["rigid"].items():
        assert again.values[name] == pytest.approx(value, rel=1e-9)
