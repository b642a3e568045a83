"""The seed paper's sweep studies (§4, Figs. 10–12; Conclusions 3), checked on the quick studies' data files.

Each quick study runs once per module (module-scoped fixtures, a process pool over the machine's CPUs) and
writes its CSV files; every test states one of the paper's claims and asserts it on those files — or, where
our model does not reproduce the claim, asserts what our model does and says why (the studies' summaries
say the same). Runtime: about 90 s (Fig. 10: 2 models) + 15 s (Fig. 11) + 16 s (Fig. 12) on 2 cores.
"""

from __future__ import annotations

import csv
import json
from collections import defaultdict
from pathlib import Path

import numpy as np
import pytest

from components.planetary.api import configuration_path
from components.planetary.config import load_stage
from components.ring.spec import build_ring
from studies.box_accuracy import POINT_RING, ring_overrides
from studies.registry import STUDIES, study_runner
from studies.sweep import SerialExecutor, StageCase
from studies.thickness import CONFIG, FLAT_SPREAD, PAPER_SUPPORTS, LoadSharingTask, evaluate_tasks, thickness_values

#: The radial and axial pin offsets "leave the coefficient unchanged" in our model: below this change [-].
UNCHANGED = 1e-9


def read_csv(path: Path) -> list[dict[str, str]]:
    with open(path, newline="") as stream:
        return list(csv.DictReader(stream))


def curves(rows: list[dict[str, str]], group: tuple[str, ...], x: str, y: str = "load_sharing_coefficient") -> dict:
    """group values → (x, y) arrays sorted by x."""
    out: dict = defaultdict(list)
    for r in rows:
        out[tuple(r[g] for g in group)].append((float(r[x]), float(r[y])))
    return {k: tuple(np.array(v) for v in zip(*sorted(pts))) for k, pts in out.items()}


@pytest.fixture(scope="module")
def thickness(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("thickness")
    report = study_runner("thickness")(out, True)
    assert report.seconds > 0 and all(p.exists() for p in report.files)
    return out


@pytest.fixture(scope="module")
def pin_error(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("pin_error")
    report = study_runner("pin_error")(out, True)
    assert report.seconds > 0 and all(p.exists() for p in report.files)
    return out


@pytest.fixture(scope="module")
def transmission_error(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("transmission_error")
    report = study_runner("transmission_error")(out, True)
    assert report.seconds > 0 and all(p.exists() for p in report.files)
    return out


def test_sweep_studies_are_registered() -> None:
    assert {"thickness", "pin_error", "transmission_error"} <= set(STUDIES)


# ------------------------------------------------------------------------------------------ Fig. 10
def test_fig10_points_are_values_of_one_model_per_ring_type(thickness: Path) -> None:
    """The JSON summary's ``models_built``: one model per ring type (2) for all (γ, support) points, the flexible ring's
    reduced over the configured design box. Its lowest frequency at each point is that of a ring reduced at that very
    point (checked, with its lowest n ≥ 2 bending mode, at the two extreme points of the study within 1e-3 — the box
    basis' frequency error, study box_accuracy — and at the thin ring on high supports within 2e-3: its lowest mode,
    825 Hz, lies above the ring's 800 Hz cutoff, where the basis is coarser (measured 1.5e-3; the point ring is
    reduced at 1000 Hz there)), all nine differ, and on the same springs a thicker (heavier) ring's support mode falls."""
    data = json.loads((thickness / "thickness.json").read_text())
    assert data["models_built"] == 2
    assert data["model_instances"]["built"] <= data["models_built"]
    rows = {(r["support"], float(r["gamma_R1_over_R0"])): r for r in read_csv(thickness / "thickness.csv")
            if r["ring"] == "flexible"}
    for support, gamma, cutoff, rel in (("low", 1.06, {}, 1e-3), ("high", 1.30, {}, 1e-3),
                                        ("high", 1.06, {"ring.cutoff": 1000.0}, 2e-3)):
        point = {**POINT_RING, **cutoff, **ring_overrides(thickness_values(gamma, support))}
        spec = load_stage(configuration_path(CONFIG), point)
        reduced_there = build_ring(spec.ring, spec.material)
        modes = sorted((c.tags["frequency_hz"], c.tags["wave"]) for c in reduced_there.coordinates
                       if not c.tags["correction"])
        row = rows[(support, gamma)]
        assert float(row["ring_first_mode_Hz"]) == pytest.approx(modes[0][0], rel=rel)
        assert float(row["ring_first_bending_mode_Hz"]) == pytest.approx(min(f for f, n in modes if n >= 2), rel=rel)
    frequencies = {key: float(r["ring_first_mode_Hz"]) for key, r in rows.items()}
    assert len(set(np.round(list(frequencies.values()), 3))) == len(frequencies) == 3 * 3
    for support in PAPER_SUPPORTS:
        by_gamma = sorted((g, f) for (s, g), f in frequencies.items() if s == support)
        assert by_gamma[0][1] > by_gamma[-1][1]


def test_fig10_medium_and_high_support_load_sharing_hardly_changes_with_thickness(thickness: Path) -> None:
    """Seed §4, Fig. 10: with medium and high support stiffness the load-sharing coefficient hardly changes with γ.

    Reproduced: over γ = 1.06…1.30 the flexible ring's coefficient varies by less than 0.005 (ours: < 0.001).
    """
    data = curves(read_csv(thickness / "thickness.csv"), ("support", "ring"), "gamma_R1_over_R0")
    for support in ("medium", "high"):
        gamma, coefficient = data[(support, "flexible")]
        assert gamma[0] == pytest.approx(1.06) and gamma[-1] == pytest.approx(1.30)
        assert coefficient.max() - coefficient.min() < FLAT_SPREAD
        assert np.all(coefficient > 1.0)


def test_fig10_low_support_load_sharing_does_not_fall_with_thickness_in_our_model(thickness: Path) -> None:
    """Seed §4, Fig. 10: with low support stiffness the load-sharing coefficient falls rapidly as γ grows.

    Not reproduced. Ours stays as flat on the low supports as on the stiffer ones (varies by < 0.005 over
    γ = 1.06…1.30, and does not fall from the thinnest to the thickest ring by more than 0.001; quick and full
    resolution both show a slight rise, +0.0006 to +0.0009), because our ring responds
    quasi-statically: its lowest mode (on its support springs) stays above 10 f_m for every thickness and support,
    far above the f_m harmonics that excite the stage, and even the low support is 5.5 times stiffer than a
    ring–planet mesh. The paper's ring model (mass, supports, damping) is not published; nothing is tuned.
    """
    rows = read_csv(thickness / "thickness.csv")
    data = curves(rows, ("support", "ring"), "gamma_R1_over_R0")
    gamma, coefficient = data[("low", "flexible")]
    assert coefficient.max() - coefficient.min() < FLAT_SPREAD
    assert coefficient[0] - coefficient[-1] < 0.001
    mesh_frequency = 91 * 11.34 / 60
    assert min(float(r["ring_first_mode_Hz"]) for r in rows if r["ring"] == "flexible") > 10 * mesh_frequency


# ------------------------------------------------------------------------------------------ Fig. 11
def test_fig11_tangential_pin_misalignment_raises_load_sharing(pin_error: Path) -> None:
    """Seed §4, Fig. 11a: pin misalignment of one planet (0 → 0.05 mm) raises the load-sharing coefficient.

    Reproduced for the tangential direction (paper: rigid ring 1.03 → 1.12, flexible 1.015 → 1.065; ours rigid
    1.013 → 1.10, flexible 1.012 → 1.09): the coefficient rises monotonically by more than 0.05 with both rings.
    """
    data = curves(read_csv(pin_error / "pin_error.csv"), ("ring", "label"), "misalignment_mm")
    for ring in ("rigid", "flexible"):
        e, c = data[(ring, "tangential")]
        assert e[0] == 0.0 and e[-1] == pytest.approx(0.05)
        assert np.all(np.diff(c) > 0)
        assert c[-1] - c[0] > 0.05


def test_fig11_radial_and_axial_pin_misalignment_leave_load_sharing_unchanged_in_our_model(pin_error: Path) -> None:
    """Seed §4, Fig. 11a: radial and axial misalignment raise the coefficient too (rigid 1.03 → 1.10 and → 1.046).

    Not reproduced: in our model they leave it unchanged (to 1e-9). The planet turns freely on its pin; a radial
    offset e projects onto the sun–planet and ring–planet lines of action as −e sin α_t and +e sin α_t (equal
    transverse pressure angles, unshifted gears), an axial one as ∓e sin β_b (the two meshes see the planet's helix
    from opposite sides), and a planet rotation r_b φ adds +r_b φ to one mesh and −r_b φ to the other, so a rotation
    absorbs either offset without any mesh force. A tangential offset (−e cos α_t on both meshes) cannot be absorbed.
    """
    data = curves(read_csv(pin_error / "pin_error.csv"), ("ring", "label"), "misalignment_mm")
    for ring in ("rigid", "flexible"):
        for direction in ("radial", "axial"):
            _, c = data[(ring, direction)]
            assert np.ptp(c) < UNCHANGED


def test_fig11_tangential_pin_misalignment_has_the_largest_effect(pin_error: Path) -> None:
    """Seed §4, Fig. 11a; Conclusions 3: the tangential misalignment has the greatest influence. Reproduced."""
    data = curves(read_csv(pin_error / "pin_error.csv"), ("ring", "label"), "misalignment_mm")
    for ring in ("rigid", "flexible"):
        rise = {d: data[(ring, d)][1][-1] - data[(ring, d)][1][0] for d in ("radial", "tangential", "axial")}
        assert rise["tangential"] > max(rise["radial"], rise["axial"]) + 0.05


def test_fig11_flexible_ring_shares_the_load_better_under_pin_misalignment(pin_error: Path) -> None:
    """Seed §4, Fig. 11: with the flexible ring the load-sharing performance is better (1.015 → 1.065 against
    1.03 → 1.12 for the tangential misalignment). Reproduced: the flexible ring's coefficient is the lower at every
    direction and misalignment, and its tangential rise is the smaller (ours 0.080 against 0.091).
    """
    data = curves(read_csv(pin_error / "pin_error.csv"), ("ring", "label"), "misalignment_mm")
    for direction in ("radial", "tangential", "axial"):
        assert np.all(data[("flexible", direction)][1] < data[("rigid", direction)][1])
    rise = {ring: np.ptp(data[(ring, "tangential")][1]) for ring in ("rigid", "flexible")}
    assert rise["flexible"] < rise["rigid"]


def test_fig11_dynamic_load_sharing_grows_and_fluctuates_more_with_tangential_misalignment(pin_error: Path) -> None:
    """Seed §4, Figs. 11b, c: with the tangential misalignment growing from 0 to 0.05 mm the dynamic load-sharing
    coefficient becomes larger and its amplitude increases. Reproduced with both rings: the mean and the
    peak-to-peak of max_i L_i(t) over the record both grow.
    """
    rows = read_csv(pin_error / "pin_error_histories.csv")
    for ring in ("rigid", "flexible"):
        columns = [c for c in rows[0] if c.startswith(f"{ring}_tangential") and c.endswith("_max_over_planets")]
        assert len(columns) == 3
        series = [np.array([float(r[c]) for r in rows]) for c in columns]  # in increasing misalignment
        means, spans = [s.mean() for s in series], [np.ptp(s) for s in series]
        assert np.all(np.diff(means) > 0)
        assert spans[-1] > spans[0]


# ------------------------------------------------------------------------------------------ Fig. 12
def test_fig12_load_sharing_is_lowest_when_the_transmission_errors_are_equal(transmission_error: Path) -> None:
    """Seed §4, Fig. 12a: with the others at 0.022 mm, one planet's static transmission error from 0 to 0.05 mm gives
    the lowest load-sharing coefficient at 0.022 mm, rising on both sides (rigid ring 1.20 → 1.03 → 1.27).

    Reproduced with both rings (ours rigid 1.031 → 1.013 → 1.038): the minimum is at 0.022 mm and the coefficient
    falls towards it and rises after it. Ours is about 9 times shallower (see the study's summary).
    """
    data = curves(read_csv(transmission_error / "transmission_error.csv"), ("ring",), "te_amplitude_mm")
    for ring in ("rigid", "flexible"):
        e, c = data[(ring,)]
        k = int(np.argmin(c))
        assert e[k] == pytest.approx(0.022)
        assert 0 < k < len(c) - 1
        assert np.all(np.diff(c[:k + 1]) < 0) and np.all(np.diff(c[k:]) > 0)


def test_fig12_flexible_ring_is_less_sensitive_to_the_transmission_error(transmission_error: Path) -> None:
    """Seed §4, Fig. 12: after considering the flexibility of the ring, the static transmission error has less effect
    on the load-sharing coefficient. Reproduced: the flexible ring's coefficient varies less over 0…0.05 mm (ours 0.023
    against 0.026) and is the lower at every amplitude.
    """
    data = curves(read_csv(transmission_error / "transmission_error.csv"), ("ring",), "te_amplitude_mm")
    rigid, flexible = data[("rigid",)][1], data[("flexible",)][1]
    assert np.ptp(flexible) < np.ptp(rigid)
    assert np.all(flexible < rigid)


# ------------------------------------------------------------------------------------------ the task runner
@pytest.mark.parametrize("study", ["pin_error", "transmission_error"])
def test_error_sweeps_build_one_model_per_ring_type(study: str, request: pytest.FixtureRequest) -> None:
    """Figs. 11 and 12 sweep the errors as parameter values: the JSON summary reports ``models_built`` = 2 (one model
    per ring type, rigid and flexible), and no process built a model another had put in the model cache (at most
    one build per model; a warm cache builds none)."""
    out = request.getfixturevalue(study)
    data = json.loads((out / f"{study}.json").read_text())
    assert data["models_built"] == 2
    instances = data["model_instances"]
    assert instances["built"] <= 2 and instances["built"] + instances["loaded_from_cache"] >= 2


def test_sweep_tasks_give_identical_results_serially_and_over_processes() -> None:
    """The studies' task runner gives the same bits in the calling process and in worker processes (BLAS on one thread)."""
    case = StageCase("five_mw", ring="rigid", periods=1, steps_per_period=128)
    tasks = [LoadSharingTask(case, {}), LoadSharingTask(case, {"planet1_bearing.e_y": 3e-5})]
    serial = evaluate_tasks(tasks, SerialExecutor(), progress=False)
    parallel = evaluate_tasks(tasks, progress=False)
    for a, b in zip(serial, parallel):
        assert a["load_sharing"] == b["load_sharing"] and a["dynamic_factor"] == b["dynamic_factor"]
        for kind in a["load_sharing_history"]:
            assert np.array_equal(a["load_sharing_history"][kind], b["load_sharing_history"][kind])
