"""The 5-MW stage's periodic steady state by harmonic balance, against the landed time-domain steady state.

Reference: :meth:`gearsym.simulation.Simulator.periodic` with HHT (Newmark, α = 0) at 4096 steps per mesh period —
the one-period map of the discrete scheme solved for its fixed point; at 4096 steps its own mesh-force error is
about 0.1 % of the dynamic part max|F − F_static| (a sixteenth of the 1024-step error, second order). The
gradients are checked against 4th-order central differences (Richardson) of the same harmonic-balance solve and,
in a slow test, against central differences of the time-domain steady state within its accuracy.
"""

from __future__ import annotations

import numpy as np
import pytest

from components.planetary.metrics import dynamic_factor, load_sharing_coefficient
from components.planetary.response import MESH_TYPES, stage_response
from components.planetary.steady_metrics import SteadyMetrics
from components.planetary.steady_state import StageSteadyState
from gearsym.simulation import Simulator
import components.planetary as planetary

PIN_ERROR = {"planet1_bearing.e_y": 5e-5}


@pytest.fixture(scope="module")
def rigid():
    loaded = planetary.load("five_mw", ring="rigid")
    return loaded.stage, loaded.model


@pytest.fixture(scope="module")
def flexible():
    loaded = planetary.load("five_mw", ring="flexible")
    return loaded.stage, loaded.model


def _compare(stage, model, values, cache):
    """Harmonic balance (default H) against HHT at 4096 steps per period, on the reference's 256 instants."""
    reference = stage_response(stage, model, Simulator(model, "hht", cache=cache), values=values, periods=1,
                               steps_per_period=4096, outputs_per_period=256)
    response, steady = StageSteadyState(stage, model).solve(values)
    stride = steady.grid.samples // 256
    out = {"floquet": steady.floquet.largest, "reference_floquet": reference.response.info["floquet_multiplier_max"]}
    for kind in MESH_TYPES:
        forces, expected = response.forces[kind][::stride], reference.forces[kind]
        static = np.array([reference.response.static_spring_forces[n] for n in
                           (m.name for m in (stage.sun_meshes if kind == "sun_planet" else stage.ring_meshes))])
        out[f"force_{kind}"] = float(np.abs(forces - expected).max() / np.abs(expected - static).max())
        out[f"kv_{kind}"] = abs(dynamic_factor(forces, response.static_force[kind]) - reference.dynamic_factor[kind])
        out[f"ls_{kind}"] = abs(load_sharing_coefficient(forces) - reference.load_sharing[kind])
    return out


def _assert_agreement(out):
    for kind in MESH_TYPES:
        assert out[f"force_{kind}"] < 0.01, out
        assert out[f"kv_{kind}"] < 1e-4 and out[f"ls_{kind}"] < 1e-4, out
    assert out["floquet"] == pytest.approx(out["reference_floquet"], rel=1e-4)


def test_rigid_stage_matches_the_time_domain_steady_state(rigid, tmp_path):
    """Rigid ring, no errors: mesh forces within 1 % of their dynamic part of HHT's periodic steady state, dynamic
    factor and load-sharing coefficient within 1e-4, the largest Floquet multiplier within 1e-4."""
    _assert_agreement(_compare(*rigid, None, tmp_path))


@pytest.mark.slow
def test_rigid_stage_with_a_pin_error_matches_the_time_domain_steady_state(rigid, tmp_path):
    """Rigid ring, planet 1's pin 50 µm off tangentially: the same bounds."""
    _assert_agreement(_compare(*rigid, PIN_ERROR, tmp_path))


@pytest.mark.slow
@pytest.mark.parametrize("values", [None, PIN_ERROR], ids=["no_error", "pin_error"])
def test_flexible_stage_matches_the_time_domain_steady_state(flexible, tmp_path, values):
    """Reduced flexible ring (119 coordinates), with and without the pin error: the same bounds."""
    _assert_agreement(_compare(*flexible, values, tmp_path))


def _check_gradients(stage, model, names, wrt, harmonics=64):
    """Jacobian by AD through the harmonic balance against Richardson central differences of the same solve.

    Entries with a normalised sensitivity |∂m/∂z|·|z|/|m| ≥ 1e-3 agree within 1e-5 relative; the others (too
    small for differences to resolve) within 1e-8 in normalised terms.
    """
    metrics = SteadyMetrics(StageSteadyState(stage, model, harmonics, check_stability=False, tolerance=1e-13))
    value = metrics.function(names, wrt, PIN_ERROR)
    with_jacobian = metrics.function(names, wrt, PIN_ERROR, jacobian=True)
    base = model.parameter_values(PIN_ERROR)
    z0 = np.array([base[model.parameters.index(model.parameter(n))] for n in wrt])
    m0, jacobian = (np.array(a) for a in with_jacobian(z0))
    m0 = m0.ravel()
    for i, name in enumerate(wrt):
        h = 1e-4 * abs(z0[i])  # small: a maximum's sample may change within a larger step (a kink)

        def central(step):
            e = np.zeros(len(wrt))
            e[i] = step
            return (np.array(value(z0 + e)).ravel() - np.array(value(z0 - e)).ravel()) / (2 * step)

        richardson = (4 * central(h / 2) - central(h)) / 3
        normalised = np.abs(jacobian[:, i]) * abs(z0[i]) / np.abs(m0)
        error = np.abs(jacobian[:, i] - richardson)
        big = normalised >= 1e-3
        assert np.all(error[big] <= 1e-5 * np.abs(jacobian[big, i])), (name, np.array(names)[big], error[big])
        assert np.all(error[~big] * abs(z0[i]) / np.abs(m0[~big]) <= 1e-8), (name, np.array(names)[~big])


def test_stage_metric_gradients_match_central_differences(rigid):
    """Dynamic factors, load sharing (exact and KS) and a mesh-force amplitude of the rigid stage with a pin error,
    with respect to a pin error, a mesh stiffness, the carrier speed, a bearing stiffness, a transmission error and
    the torque: AD through the harmonic balance agrees with central differences of the same solve."""
    stage, model = rigid
    names = [f"{m}.{kind}" for m in ("dynamic_factor", "load_sharing") for kind in MESH_TYPES]
    names += ["dynamic_factor.sun_planet:ks", "load_sharing.ring_planet:ks", "mesh_force_amplitude.sun_planet1.1"]
    wrt = ["planet1_bearing.e_y", "sun_planet1.stiffness", "operating.carrier_speed", "planet2_bearing.k_y",
           "ring_planet1.te_amplitude", "operating.carrier_torque"]
    _check_gradients(stage, model, names, wrt)


@pytest.mark.slow
def test_flexible_ring_field_gradients_match_central_differences(flexible):
    """Maximum ring von Mises stress and deformation (exact and KS) and the dynamic factors of the flexible stage
    with respect to the parameters of the ring's design box (γ, the ring supports) and a pin error. The reduced ring's
    basis is fixed over the box, so these are exact derivatives of the reduced model
    (module components.planetary.steady_ring_fields); the face width and E are pinned at the basis point."""
    stage, model = flexible
    names = ["ring_von_mises", "ring_deformation", "ring_von_mises:ks", "ring_deformation:ks",
             "dynamic_factor.ring_planet", "load_sharing.sun_planet"]
    wrt = ["ring.gamma", "ring.support_transverse", "ring.support_axial", "planet1_bearing.e_y"]
    _check_gradients(stage, model, names, wrt)


def test_smooth_maximum_is_a_close_lower_bound(rigid):
    """The KS aggregate of the mesh forces lies below the exact maximum and within 0.5 % of F_static of it."""
    stage, model = rigid
    metrics = SteadyMetrics(StageSteadyState(stage, model, 64, check_stability=False))
    names = ["dynamic_factor.sun_planet", "dynamic_factor.sun_planet:ks"]
    values, _ = metrics.evaluate(names, values=PIN_ERROR)
    exact, smooth = values[names[0]], values[names[1]]
    assert exact - 5e-3 < smooth <= exact


@pytest.mark.slow
def test_gradients_match_differences_of_the_time_domain_steady_state(rigid, tmp_path):
    """d K_v / d(pin error, torque) by harmonic balance against central differences (±1 %) of HHT's periodic steady
    state at 2048 steps: within 2 % — the accuracy of those differences (HHT's error, 0.2 % of the dynamic part,
    changes little over the step; a weak parameter would drown in it, so two strong ones are used)."""
    stage, model = rigid
    metrics = SteadyMetrics(StageSteadyState(stage, model))
    names = ["dynamic_factor.sun_planet", "dynamic_factor.ring_planet"]
    wrt = ["planet1_bearing.e_y", "operating.carrier_torque"]
    _, gradients = metrics.evaluate(names, wrt, PIN_ERROR)
    simulator = Simulator(model, "hht", cache=tmp_path)
    for name in wrt:
        z = model.parameter_values(PIN_ERROR)[model.parameters.index(model.parameter(name))]
        step = 0.01 * abs(z)
        ends = []
        for sign in (1, -1):
            values = {**PIN_ERROR, name: z + sign * step}
            response = stage_response(stage, model, simulator, values=values, periods=1, steps_per_period=2048,
                                      outputs_per_period=1024)
            ends.append(np.array([response.dynamic_factor[k] for k in MESH_TYPES]))
        difference = (ends[0] - ends[1]) / (2 * step)
        exact = np.array([gradients[m][name] for m in names])
        np.testing.assert_allclose(exact, difference, rtol=0.02, err_msg=name)


@pytest.mark.slow
def test_symbolic_ring_fields_match_the_numeric_recovery(flexible):
    """The ring's maximum von Mises stress and deformation from the symbolic line operators equal those of
    components.planetary.ring_fields (numeric recovery, components.ring.recovery) on the same steady state."""
    from components.planetary.ring_fields import ring_fields

    stage, model = flexible
    steady = StageSteadyState(stage, model, 64, check_stability=False)
    _, state = steady.solve(PIN_ERROR)
    maxima = ring_fields(stage, state.response, values=PIN_ERROR).maxima()
    values, _ = SteadyMetrics(steady).evaluate(["ring_von_mises", "ring_deformation"], values=PIN_ERROR)
    assert values["ring_von_mises"] == pytest.approx(max(v["max_von_mises_Pa"] for v in maxima.values()), rel=1e-12)
    assert values["ring_deformation"] == pytest.approx(max(v["max_deformation_m"] for v in maxima.values()), rel=1e-12)
