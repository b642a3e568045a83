"""The dynamics of the 5-MW stage: schemes agree, energy is conserved, the seed paper's Fig. 5 trend, bad input.

Sources: HHT-α/Newmark and RK4 converge to the solution of the same ODE, CVODES (SUNDIALS, BDF at tight
tolerance) being the adaptive reference; Newmark's average acceleration conserves the energy of an undamped
linear system; the seed paper's §4/Fig. 5: the flexible ring lowers the ring–planet dynamic factor and the
load-sharing coefficient (1.045 → 1.020 and 1.029 → 1.0129 there).
"""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest
import scipy.linalg as la

from components.planetary import load
from components.planetary.response import stage_response
from gearsym.cvodes import cvodes_response
from gearsym.simulation import Simulator

TOLERANCE = 0.005  # of the peak mesh force (docs/numerics.md, §The adaptive reference)


@pytest.fixture(scope="module")
def rigid(tmp_path_factory):
    planetary = load("five_mw", ring="rigid")
    return planetary.stage, planetary.model, tmp_path_factory.mktemp("cache")


def _agreement(stage, model, cache):
    """Periodic mesh forces by HHT (512 steps a period) and RK4 (its stability limit), and CVODES from that state."""
    period = 1 / stage.mesh_frequency()
    hht = Simulator(model, "hht", cache=cache).periodic(period, steps_per_period=512, periods=1, outputs_per_period=64)
    rk4 = Simulator(model, "rk4", cache=cache).periodic(period, periods=1, outputs_per_period=64)
    peak = np.abs(hht.spring_forces).max()
    start = hht.times[0]
    times = start + period * np.arange(1, 65) / 64
    reference = cvodes_response(Simulator(model, "hht", cache=cache).dynamics(), times, rtol=1e-9, atol=1e-14,
                                t0=start, initial_displacement=hht.displacement[0], initial_velocity=hht.velocity[0])
    rolled = np.vstack([hht.spring_forces[1:], hht.spring_forces[:1]])  # periodic: F(t0 + T) = F(t0)
    return {
        "rk4_vs_hht": np.abs(rk4.spring_forces - hht.spring_forces).max() / peak,
        "cvodes_vs_hht": np.abs(reference.spring_forces - rolled).max() / peak,
        "hht_periodicity": hht.info["periodicity_error"],
    }


def test_schemes_agree_on_the_steady_state_rigid_ring(rigid):
    """RK4, HHT (Newmark) and CVODES agree on the periodic mesh forces of the rigid-ring 5-MW model within 0.5 %."""
    stage, model, cache = rigid
    errors = _agreement(stage, model, cache)
    assert errors["rk4_vs_hht"] < TOLERANCE and errors["cvodes_vs_hht"] < TOLERANCE, errors
    assert errors["hht_periodicity"] < 1e-9


@pytest.mark.slow
def test_schemes_agree_on_the_steady_state_flexible_ring(tmp_path):
    """The same for the full flexible model (reduced ring)."""
    planetary = load("five_mw", ring="flexible")
    errors = _agreement(planetary.stage, planetary.model, tmp_path)
    assert errors["rk4_vs_hht"] < TOLERANCE and errors["cvodes_vs_hht"] < TOLERANCE, errors


def test_energy_is_conserved_without_damping_and_excitation(tmp_path):
    """Undamped, constant stiffness, unforced 5-MW model: Newmark keeps the energy to 1e-8 over 1000 steps; RK4 loses
    it at its known rate, at most 1000·(ω_max h)⁶/72 of it."""
    overrides = {"sun_planet.stiffness_model": "constant", "ring_planet.stiffness_model": "constant",
                 "damping.structural": 0.0, "ring.model": "rigid"}
    model = load("five_mw", overrides).model
    undamped = {p.name: 0.0 for p in model.parameters if p.name.split(".")[-1].startswith(("c_", "damping_ratio", "te_"))
                or p.name.endswith(("stiffness_damping", "mass_damping"))}
    simulator = Simulator(model, "hht", cache=tmp_path, values=undamped)
    d = simulator.dynamics(undamped)
    assert not d.C.count_nonzero()
    for t in np.linspace(0, 0.1, 7):  # no excitation left: constant stiffness, no transmission error, no load change
        k, _ = d.excitation(t)
        assert np.array_equal(k, d.mean_stiffness) and not np.abs(d.forcing(t)).any()
    x0 = la.solve(d.K.toarray(), d.M @ np.ones(model.size)) * 1e-2  # a smooth initial deflection
    energy = lambda x, v: 0.5 * v @ (d.M @ v) + 0.5 * x @ (d.K @ x)  # noqa: E731
    e0 = energy(x0, np.zeros(model.size))
    omega_max = np.sqrt(la.eigvalsh(d.K.toarray(), d.M.toarray()).max())
    h = 0.5 / omega_max
    newmark = simulator.run(1000 * h, values=undamped, step=h, initial_displacement=x0)
    drift = max(abs(energy(x, v) - e0) / e0 for x, v in zip(newmark.displacement, newmark.velocity))
    assert drift < 1e-8
    rk4 = Simulator(model, "rk4", cache=tmp_path, values=undamped).run(1000 * h, values=undamped, step=h, initial_displacement=x0)
    loss = (e0 - energy(rk4.displacement[-1], rk4.velocity[-1])) / e0
    assert 0 <= loss < 1000 * (omega_max * h) ** 6 / 72


@pytest.mark.slow
def test_flexible_ring_lowers_the_ring_planet_dynamic_factor_and_load_sharing(tmp_path):
    """Seed Fig. 5 trend: against the rigid ring, the flexible ring lowers K_v(ring–planet) and the load-sharing
    coefficient; the sun–planet dynamic factor changes little (within 1 %)."""
    results = {}
    for ring in ("rigid", "flexible"):
        planetary = load("five_mw", ring=ring)
        results[ring] = stage_response(planetary.stage, planetary.model, Simulator(planetary.model, "hht", cache=tmp_path),
                                       periods=1)
    rigid, flexible = results["rigid"], results["flexible"]
    assert flexible.dynamic_factor["ring_planet"] < rigid.dynamic_factor["ring_planet"]
    assert flexible.load_sharing["ring_planet"] < rigid.load_sharing["ring_planet"]
    assert abs(flexible.dynamic_factor["sun_planet"] / rigid.dynamic_factor["sun_planet"] - 1) < 0.01


def _cli(*args):
    return subprocess.run([sys.executable, "-m", "gearsym.cli", *args], capture_output=True, text=True, timeout=600)


def test_simulate_json_and_bad_input(tmp_path):
    """`gearsym simulate --json` prints the metrics; a bad ring option or duration is refused with the rule."""
    done = _cli("simulate", "--periods", "1", "--json", "--out", str(tmp_path))
    assert done.returncode == 0, done.stderr
    data = json.loads(done.stdout)
    for key in ("sun_planet", "ring_planet"):
        assert data["dynamic_factor"][key] > 1.0 and data["load_sharing"][key] >= 1.0
    assert {p.name for p in tmp_path.iterdir()} >= {"mesh_forces.csv", "metrics.json", "mesh_forces.png"}
    bad = _cli("simulate", "--ring", "elastic")
    assert bad.returncode == 2 and "unknown ring option" in bad.stderr
    bad = _cli("simulate", "--duration", "0")
    assert bad.returncode == 2 and "duration must be > 0 s" in bad.stderr


def test_flexible_ring_with_non_ring_parameter_values():
    """A flexible-ring simulation at changed non-ring values (a pin error) recovers the ring fields: the ring takes
    only its own parameters; the pin error raises the ring–planet load sharing above the error-free value."""
    model = load("five_mw", ring="flexible")
    clean = model.simulate(periods=1)
    skewed = model.simulate(periods=1, values={"planet1_bearing.e_y": -2e-5})
    assert skewed.fields is not None
    assert skewed.response.load_sharing["ring_planet"] > clean.response.load_sharing["ring_planet"] + 0.01


def test_study_sweep_options_only_for_sweeping_studies():
    bad = _cli("study", "table3", "--workers", "2")
    assert bad.returncode == 2 and "runs no sweep" in bad.stderr
