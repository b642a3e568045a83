"""The error sweeps of Figs. 11 and 12 run as parameter values of one model: the value path gives a rebuild's numbers.

A pin offset (``planet1_bearing.e_y``) and a mesh's transmission-error amplitude (``ring_planet1.te_amplitude``) are
parameters of the 5-MW model, so the studies build one model per ring type and pass the errors as values
(:func:`studies.thickness.evaluate_task`). What is proved: at two points — a tangential pin offset of planet 1 and
the amplitude of planet 1's ring–planet transmission error — the steady-state gear metrics of the value path equal
those of a model rebuilt with the error written into its configuration (``[[errors.pin]]``,
``[[errors.transmission]]``), to 1e-10 relative. The fast test uses the rigid ring; a slow one the flexible ring.
Likewise Fig. 10 with the rigid ring: its thickness ratio γ and support stiffnesses are parameter values of one
model, equal to the configuration overrides that rebuild it at two (γ, support) points.
"""

from __future__ import annotations

from dataclasses import replace

import pytest

import components.planetary as planetary
from components.planetary import ErrorsSpec, PinErrorSpec, ToothErrorSpec
from components.planetary.api import read_spec
from gearsym.parallel import single_threaded_blas
from studies.sweep import StageCase
from studies.thickness import CONFIG, LoadSharingTask, evaluate_task, thickness_task

#: (mesh periods, HHT steps per period): coarse, the comparison is between two paths at one resolution.
RUN = (1, 256)
#: The two points: a parameter value of the study's model and the configuration entry that builds it in.
POINTS = {
    "tangential pin offset": ("planet1_bearing.e_y", 3e-5, lambda e: ErrorsSpec(pin=(PinErrorSpec(planet=1, tangential=e),))),
    "ring-planet TE amplitude": ("ring_planet1.te_amplitude", 5e-5, lambda a: ErrorsSpec(
        transmission=(ToothErrorSpec(mesh="ring_planet", planet=1, amplitude=a),))),
}


METRICS = ("load_sharing", "dynamic_factor", "static_mesh_force_N", "max_mesh_force_N")


def _assert_same_metrics(swept, reference) -> None:
    """The gear metrics of two runs agree to 1e-10 relative (per mesh type)."""
    for key in METRICS:
        for mesh, number in reference[key].items():
            assert swept[key][mesh] == pytest.approx(number, rel=1e-10, abs=0), (key, mesh)
    assert swept["floquet_multiplier_max"] == pytest.approx(reference["floquet_multiplier_max"], rel=1e-10)


def _compare(ring: str, point: str) -> None:
    parameter, value, errors = POINTS[point]
    swept = evaluate_task(LoadSharingTask(StageCase(CONFIG, ring=ring, periods=RUN[0], steps_per_period=RUN[1]),
                                          {parameter: value}))
    spec, source = read_spec(CONFIG, ring=ring)
    rebuilt = planetary.load(replace(spec, errors=errors(value)), cache=False)
    assert rebuilt.model.parameter(parameter).value == value  # the error is built in, not passed
    with single_threaded_blas():
        reference = rebuilt.simulate(periods=RUN[0], steps_per_period=RUN[1]).metrics()
    assert reference["values"] == {}
    _assert_same_metrics(swept, reference)
    assert swept["load_sharing_coefficient"] > 1.01  # the error unbalances the planets: the comparison is not trivial


@pytest.mark.parametrize("point", list(POINTS))
def test_rigid_ring_error_as_a_value_equals_a_rebuild(point):
    """Rigid ring: the swept value and the rebuilt configuration give the same metrics (1e-10 relative)."""
    _compare("rigid", point)


@pytest.mark.slow
@pytest.mark.parametrize("point", list(POINTS))
def test_flexible_ring_error_as_a_value_equals_a_rebuild(point):
    """Flexible ring: the errors leave the ring's reduced basis unchanged, so the value path equals a rebuild too."""
    _compare("flexible", point)


@pytest.mark.parametrize(("gamma", "support"), [(1.30, "low"), (1.12, "high")])
def test_rigid_ring_thickness_and_support_as_values_equal_a_rebuild(gamma, support):
    """Fig. 10, rigid ring: the study's task (γ and the Table 4 supports as values of the one rigid-ring model) gives
    the metrics of the same stage rebuilt with them as configuration overrides, and differs from the configured
    stage's (γ = 1.1, medium supports), so the values reach the model."""
    task = thickness_task(gamma, support, "rigid", RUN)
    assert task.values and not task.case.overrides
    rebuilt = LoadSharingTask(replace(task.case, overrides=dict(task.values)))
    swept, reference = evaluate_task(task), evaluate_task(rebuilt)
    assert swept["model"]["key"] != reference["model"]["key"]
    _assert_same_metrics(swept, reference)
    configured = evaluate_task(LoadSharingTask(task.case))
    assert swept["dynamic_factor"] != configured["dynamic_factor"]
