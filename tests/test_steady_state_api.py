"""The harmonic-balance steady state on the planetary API and CLI: the default method, sensitivities and their check.

The physics is validated in test_steady_state_stage (against HHT at 4096 steps per period, gradients against central
differences); here the API gives the same numbers as the stage's steady state it wraps, its record is the truncated
harmonic series, the exact derivatives agree with Richardson central differences of the same method, and bad names
are refused naming them.
"""

from __future__ import annotations

import json

import numpy as np
import pytest

import components.planetary as planetary
from components.planetary.response import MESH_TYPES
from gearsym import AnalysisError, ModelError
from gearsym.cli import main

PIN_ERROR = {"planet1_bearing.e_y": 5e-5}
HARMONICS = 64  # cheap; the derivatives are exact for any H


@pytest.fixture(scope="module")
def rigid():
    return planetary.load("five_mw", ring="rigid")


def test_harmonic_balance_is_the_default_method_and_records_its_series(rigid):
    """simulate() uses "harmonic": the metrics of the stage's steady state on its N instants, and a record of
    ``periods`` periods at ``outputs_per_period`` instants that repeats with the period and meets the N samples."""
    state = rigid.simulate(PIN_ERROR, periods=2, outputs_per_period=64)
    assert state.method == "harmonic" and isinstance(state, planetary.SteadyState)
    response, steady = rigid.harmonic_steady_state().solve(PIN_ERROR)
    assert state.dynamic_factor == response.dynamic_factor and state.load_sharing == response.load_sharing
    record = state.response
    assert record.times.shape == (128,) and record.times[1] == pytest.approx(steady.period / 64, rel=1e-12)
    stride = steady.grid.samples // 64
    for kind in MESH_TYPES:
        np.testing.assert_allclose(record.forces[kind][:64], response.forces[kind][::stride], rtol=1e-9)
        np.testing.assert_allclose(record.forces[kind][64:], record.forces[kind][:64], rtol=1e-9)
    assert state.metrics()["floquet_multiplier_max"] == pytest.approx(steady.floquet.largest)


def test_options_choose_and_are_checked_against_the_method(rigid):
    with pytest.raises(AnalysisError, match=r"options \['scheme'\] are not options of the steady-state method "
                                            r"'harmonic'; its options: \['check_stability', 'harmonics', 'tolerance'\]"):
        rigid.simulate(method="harmonic", scheme="hht")
    with pytest.raises(AnalysisError, match=r"method 'fourier': unknown steady-state method; use one of \['harmonic', 'time'\]"):
        rigid.simulate(method="fourier")
    assert rigid.simulate(periods=1, steps_per_period=64).method == "time"  # a time-domain option chooses "time"


def test_sensitivities_are_exact_and_their_check_agrees(rigid):
    """With a pin error every maximum has one maximiser: AD through the harmonic balance and Richardson central
    differences of the same method (step 1e-4·|z|) agree within 1e-5 relative for the strong sensitivities."""
    of = ["dynamic_factor.sun_planet", "load_sharing.ring_planet", "load_sharing.sun_planet:ks",
          "mesh_force_amplitude.ring_planet2.1"]
    wrt = ["planet1_bearing.e_y", "sun_planet1.stiffness", "operating.carrier_speed"]
    result = rigid.sensitivity(of, wrt, PIN_ERROR, check=True, harmonics=HARMONICS)
    assert result.harmonics == HARMONICS and list(result.metrics) == of
    assert result.derivative_units["dynamic_factor.sun_planet"]["planet1_bearing.e_y"] == "1/m"
    assert result.derivative_units["mesh_force_amplitude.ring_planet2.1"]["sun_planet1.stiffness"] == "N/(N/m)"
    for m in of:
        for z in wrt:
            normalised = abs(result.derivatives[m][z]) * abs(result.parameters[z]) / abs(result.metrics[m])
            if normalised >= 1e-3:
                assert result.check[m][z]["relative_error"] <= 1e-5, (m, z, result.check[m][z])
    static = rigid.simulate(PIN_ERROR, harmonics=HARMONICS)
    assert result.metrics["dynamic_factor.sun_planet"] == pytest.approx(static.dynamic_factor["sun_planet"], rel=1e-12)
    data = result.to_dict()
    assert data["check"]["dynamic_factor.sun_planet"]["planet1_bearing.e_y"]["step"] == pytest.approx(5e-9)


def test_bad_metric_and_parameter_names_are_refused_listing_the_valid_ones(rigid):
    with pytest.raises(AnalysisError, match=r"unknown steady-state metric 'dynamic_factor.ring_plnet'; use one of "
                                            r"\['dynamic_factor.sun_planet', "):
        rigid.sensitivity(["dynamic_factor.ring_plnet"], ["ring.gamma"], harmonics=HARMONICS)
    with pytest.raises(ModelError, match=r"unknown parameters \['ring.gama'\] of model .*; valid: \['sun.mass', "):
        rigid.sensitivity(["dynamic_factor.ring_planet"], ["ring.gama"])
    with pytest.raises(ModelError, match=r"no parameter given"):
        rigid.sensitivity(["dynamic_factor.ring_planet"], [])


def test_cli_sensitivity_and_simulate_method(capsys):
    """`gearsym sensitivity --json` prints the derivatives with their units; `simulate --method` chooses the method."""
    assert main(["sensitivity", "--ring", "rigid", "--of", "dynamic_factor.ring_planet", "--wrt",
                 "ring.gamma,planet1_bearing.k_x", "--harmonics", str(HARMONICS), "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert set(data["derivatives"]["dynamic_factor.ring_planet"]) == {"ring.gamma", "planet1_bearing.k_x"}
    assert data["derivative_units"]["dynamic_factor.ring_planet"] == {"ring.gamma": "1", "planet1_bearing.k_x": "1/(N/m)"}
    assert data["check"] is None
    assert main(["simulate", "--ring", "rigid", "--method", "harmonic", "--scheme", "rk4"]) == 2
    assert "--scheme chooses the time integrator: it needs --method time" in capsys.readouterr().err


def test_the_planets_share_alike_to_round_off_without_errors(rigid):
    """Equally spaced planets without errors: each mesh force is planet 1's shifted by a multiple of T_m/5 (the
    meshes' phasing), to round-off, because the default samples N are a multiple of the planet count (with N = 2048
    the sampled kinked stiffness broke this at 5e-6 of the force)."""
    steady = rigid.harmonic_steady_state(HARMONICS)
    assert steady.steady.grid.samples % rigid.spec.planets == 0
    response, state = steady.solve()
    forces = response.forces["sun_planet"]
    step = state.grid.samples // rigid.spec.planets
    for i in range(1, rigid.spec.planets):
        error = min(np.abs(np.roll(forces[:, 0], -k * step) - forces[:, i]).max() for k in range(rigid.spec.planets))
        assert error <= 1e-10 * np.abs(forces).max(), (i, error)
