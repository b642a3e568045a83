"""Steady-state design metrics (dynamic factor, load sharing) as functions of the design variables with exact Jacobians.

The Jacobian of each metric, from the adjoint and tangent solves of the harmonic balance chained with the tie of the
design variables to their parameters, is checked against 4th-order central differences (Richardson) of the same
metric's values; and the metric's time-domain reference (HHT's periodic steady state) against its harmonic-balance
value within the reference's stated accuracy.
"""

from __future__ import annotations

import numpy as np
import pytest

from components.planetary import build, configuration_path
from components.planetary.config import load_stage
from components.planetary.design_metrics import DESIGN_METRICS, DesignContext
from gearsym import ConfigError, ModelError, ca
from gearsym.design_space import DesignVariable, design_space

PIN_ERROR = {"planet1_bearing.e_y": 5e-5}


@pytest.fixture(scope="module")
def rigid() -> DesignContext:
    return DesignContext(*build(load_stage(configuration_path("five_mw"), {"ring.model": "rigid"})))


def _space(context: DesignContext):
    """Ring support (log), every planet bearing's radial and tangential stiffness tied (log), the ring–planet
    transmission-error amplitude of every mesh tied (linear), planet 1's pin 50 µm off."""
    return design_space(context.model, [DesignVariable("ring.support_transverse", 1e10, 4e11, scaling="log"),
                                        DesignVariable("planet*_bearing.k_[xy]", 5e9, 3e10, scaling="log"),
                                        DesignVariable("ring_planet*.te_amplitude", 0.0, 5e-5, start=2.2e-5)], PIN_ERROR)


@pytest.mark.parametrize("name, options", [("load_sharing.ring_planet", {}), ("dynamic_factor.sun_planet", {}),
                                           ("dynamic_factor.ring_planet", {"aggregate": "ks", "harmonics": 64})])
def test_jacobian_matches_central_differences(rigid, name, options):
    """Every entry of the exact Jacobian within 1e-5 relative of Richardson central differences (steps 1e-4 |v_i|:
    small, because a sample maximum changes its maximiser within a larger step)."""
    space = _space(rigid)
    metric = DESIGN_METRICS.build(rigid, name, space, options)
    v = ca.MX.sym("v", space.size)
    jacobian = np.array(ca.Function("jacobian", [v], [ca.jacobian(metric.function(v), v)])(space.start)).ravel()
    value = metric(space.start)[0]
    for i in range(space.size):
        h = 1e-4 * abs(space.start[i])

        def central(step):
            e = np.zeros(space.size)
            e[i] = step
            return (metric(space.start + e)[0] - metric(space.start - e)[0]) / (2 * step)

        richardson = (4 * central(h / 2) - central(h)) / 3
        assert abs(jacobian[i] * space.start[i] / value) > 1e-5, "a parameter the metric does not feel checks nothing"
        assert jacobian[i] == pytest.approx(richardson, rel=1e-5), (name, space.names[i])
    assert not metric.errors


@pytest.mark.slow
def test_time_domain_reference_agrees(rigid):
    """The load-sharing coefficient and the dynamic factor at the start by HHT's periodic steady state (4096 steps per
    period) within the stated reference tolerance of the harmonic-balance values."""
    space = _space(rigid)
    point = {**{p.name: float(space.base[i]) for i, p in enumerate(space.parameters)},
             **space.parameter_values(space.start)}
    for name in ("load_sharing.ring_planet", "dynamic_factor.sun_planet"):
        metric = DESIGN_METRICS.build(rigid, name, space)
        assert metric.reference(point)[0] == pytest.approx(metric(space.start)[0], abs=metric.reference_tolerance)


@pytest.mark.parametrize("name, options, match", [
    ("load_sharing.planet_planet", {}, "must be one of \\['sun_planet', 'ring_planet'\\]"),
    ("dynamic_factor.sun_planet", {"aggregate": "mean"}, "breaks the rule aggregate ∈"),
    ("ring_von_mises", {}, "the stage's ring is rigid"),
    ("load_sharing", {}, "name it as load_sharing.<mesh type>"),
])
def test_bad_requests_are_named(rigid, name, options, match):
    with pytest.raises((ModelError, ConfigError), match=match):
        DESIGN_METRICS.build(rigid, name, _space(rigid), options)


@pytest.fixture(scope="module")
def flexible() -> DesignContext:
    return DesignContext(*build(load_stage(configuration_path("five_mw"), {})))


@pytest.mark.slow
@pytest.mark.parametrize("name", ["ring_von_mises", "ring_deformation"])
def test_ring_field_jacobian_matches_central_differences(flexible, name):
    """The flexible ring's largest von Mises stress and deformation (H = 64) with respect to the transverse support
    stiffness and every planet bearing's stiffness (tied): the exact Jacobian within 1e-5 relative of Richardson
    central differences. The reduced ring's basis is that of the nominal point (derivatives of the reduced model)."""
    context = flexible
    space = design_space(context.model, [DesignVariable("ring.support_transverse", 9e10, 3e11, scaling="log"),
                                         DesignVariable("planet*_bearing.k_[xy]", 5e9, 3e10, scaling="log")], PIN_ERROR)
    metric = DESIGN_METRICS.build(context, name, space, {"harmonics": 64})
    v = ca.MX.sym("v", space.size)
    jacobian = np.array(ca.Function("jacobian", [v], [ca.jacobian(metric.function(v), v)])(space.start)).ravel()
    for i in range(space.size):
        h = 1e-4 * abs(space.start[i])

        def central(step):
            e = np.zeros(space.size)
            e[i] = step
            return (metric(space.start + e)[0] - metric(space.start - e)[0]) / (2 * step)

        assert jacobian[i] == pytest.approx((4 * central(h / 2) - central(h)) / 3, rel=1e-5), space.names[i]
