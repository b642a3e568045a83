"""Model updating (gearsym.calibration): recovery of a known truth, identifiability, weights, pairing, bad input.

Sources: the recovery tests perturb parameters of the Lin & Parker (1999) planar example (J. Vib. Acoust.
121:316–321) and of the 5-MW stage, compute the perturbed model's frequencies and fit them from the unperturbed
values (a known-truth check, as in model-updating practice: Friswell & Mottershead, *Finite Element Model Updating
in Structural Dynamics*, Kluwer 1995, ch. 1). The analytical checks use two oscillators on one spring stiffness:
f_i = √(k/m_i)/2π, so ln f_i = ½(ln k − ln m_i) + const — the singular values of the scaled sensitivity matrix and
its null direction are known in closed form. The MAC is Allemang & Brown's (Proc. 1st IMAC, 1982).
"""

from __future__ import annotations

import fnmatch
import math

import numpy as np
import pytest

from gearsym import AnalysisError, Component, ModelError, System, modal_analysis
from gearsym.calibration import FreeParameter, calibrate
from gearsym.mode_pairing import FrequencyTarget, mode_clusters, modal_assurance
from gearsym.sensitivity import cluster_frequency_sensitivities
from studies.calibration import build_stage_model, stage_labeller

#: Tied parameter groups of the Lin & Parker stage and their perturbation factors (±30 % at most).
LP_TRUTH = {"sun.mass": 1.3, "carrier.mass": 0.75, "planet*.mass": 1.2, "sun_planet*.stiffness": 0.8,
            "ring_planet*.stiffness": 1.25, "planet*_bearing.k_?": 0.7, "sun_support.k_?": 1.15,
            "carrier_support.k_?": 0.85, "planet*.inertia_zz": 1.1, "carrier.inertia_zz": 0.9}
#: The same for the 5-MW stage (rigid ring).
FIVE_MW_TRUTH = {"planet*.mass": 1.3, "planet*_bearing.k_[xy]": 0.75, "planet*_bearing.k_z": 1.2,
                 "planet*_bearing.kappa_?": 0.8, "carrier.mass": 1.25, "carrier_support.k_[xy]": 0.7,
                 "carrier_support.k_z": 1.15, "carrier_support.kappa_?": 0.85, "sun.mass": 1.1,
                 "planet*.inertia_zz": 0.9, "carrier.inertia_zz": 1.2, "shaft_support6.k_[xy]": 0.8}


class TwoOscillators(Component):
    """Two masses m1, m2 on springs of one stiffness k to ground: f_i = √(k/m_i)/2π."""

    def __init__(self) -> None:
        super().__init__("pair")
        self.x = [self.coordinate(f"x{i}", "m", f"displacement of mass {i}", kind="translation", axis="x") for i in (1, 2)]
        self.k = self.parameter("k", 1.0e6, "N/m", "stiffness of both springs", lower=0.0, lower_inclusive=False)
        self.m = [self.parameter(f"m{i}", value, "kg", f"mass {i}", lower=0.0, lower_inclusive=False)
                  for i, value in ((1, 1.0), (2, 4.0))]

    def kinetic_energy(self):
        return 0.5 * sum(m * x.v**2 for m, x in zip(self.m, self.x))

    def potential_energy(self):
        return 0.5 * self.k * sum(x.q**2 for x in self.x)


@pytest.fixture(scope="module")
def oscillators():
    system = System()
    system.add(TwoOscillators())
    return system.assemble()


def _stage(config, **options):
    stage, model = build_stage_model(config, **options)
    return stage, model, stage_labeller(stage, model)


def _expand(model, groups):
    """Model parameter values of tied groups scaled by their factors."""
    values = {}
    for pattern, factor in groups.items():
        for p in model.parameters:
            if fnmatch.fnmatchcase(p.name, pattern):
                values[p.name] = p.value * factor
    return values


def _default(model, pattern):
    return next(p.value for p in model.parameters if fnmatch.fnmatchcase(p.name, pattern))


def _truth_targets(model, labels, truth, count=None):
    modes = modal_analysis(model, _expand(model, truth))
    clusters = mode_clusters(modes, labels(modes))[:count]
    return [FrequencyTarget(c.frequency_hz, c.label, name=f"target[{i + 1}]") for i, c in enumerate(clusters)], modes


def _assert_recovered(report, model, truth, tolerance=1e-4):
    assert report.converged, report.message
    assert report.unidentifiable == []
    for parameter in report.parameters:
        assert parameter.value == pytest.approx(_default(model, parameter.name) * truth[parameter.name], rel=tolerance), parameter


@pytest.fixture(scope="module")
def lin_parker():
    return _stage("lin_parker_1999", overrides={"stage.planets": 4})


def test_recovers_a_perturbed_lin_parker_stage_through_mode_crossings(lin_parker):
    """Ten tied parameter groups perturbed by up to ±30 %, fitted from the unperturbed values to the 14 distinct
    frequencies of the perturbed stage (pairing by type and order): the truth is recovered within 1e-4, although
    the modes cross on the way (the order of the types along the frequency axis differs at start and truth)."""
    _, model, labels = lin_parker
    targets, _ = _truth_targets(model, labels, LP_TRUTH)
    start = mode_clusters(modal_analysis(model), labels(modal_analysis(model)))
    assert [c.label for c in start] != [t.label for t in targets]  # crossings between start and truth
    free = [FreeParameter(name, 0.5 * _default(model, name), 2.0 * _default(model, name)) for name in LP_TRUTH]
    report = calibrate(model, targets, free, labeller=labels)
    _assert_recovered(report, model, LP_TRUTH)
    assert report.max_residual < 1e-9
    assert all(t.label == t.model_label for t in report.targets)


def test_recovers_a_perturbed_five_mw_stage():
    """Twelve tied groups of the 5-MW stage (rigid ring; bearings, masses, inertias) perturbed by up to ±30 %,
    recovered within 1e-4 from its 20 lowest distinct frequencies with their types (3-D: rotational-axial,
    translational-tilting, planet; a decoupled cluster holds modes of two types)."""
    _, model, labels = _stage("five_mw", ring="rigid")
    targets, _ = _truth_targets(model, labels, FIVE_MW_TRUTH, count=20)
    free = [FreeParameter(name, 0.5 * _default(model, name), 2.0 * _default(model, name)) for name in FIVE_MW_TRUTH]
    report = calibrate(model, targets, free, labeller=labels)
    _assert_recovered(report, model, FIVE_MW_TRUTH)


def _shaped_targets(model, modes, labels, components):
    """One target per cluster with its first mode's shape on the coordinates of ``components`` (types if labels)."""
    names = [n for n in model.coordinate_names if n.split(".")[0] in components]
    rows = [model.coordinate_index(n) for n in names]
    clusters = mode_clusters(modes, labels)
    return [FrequencyTarget(c.frequency_hz, c.label, shape=dict(zip(names, modes.shapes[rows, c.modes[0]])),
                            name=f"target[{i + 1}]") for i, c in enumerate(clusters)]


def test_recovers_the_truth_by_mac(lin_parker):
    """Targets with mode shapes, paired by MAC: on every coordinate without types, and on a sensor set (the central
    members and planet 1) with types, the truth is recovered and every pair ends with MAC = 1."""
    stage, model, labels = lin_parker
    _, modes = _truth_targets(model, labels, LP_TRUTH)
    free = [FreeParameter(name, 0.5 * _default(model, name), 2.0 * _default(model, name)) for name in LP_TRUTH]
    everywhere = _shaped_targets(model, modes, None, set(stage.central_members + stage.planet_members))
    sensors = _shaped_targets(model, modes, labels(modes), {"sun", "carrier", "ring", "planet1"})
    for targets, labeller in ((everywhere, None), (sensors, labels)):
        report = calibrate(model, targets, free, labeller=labeller)
        _assert_recovered(report, model, LP_TRUTH)
        assert min(t.mac for t in report.targets) > 1 - 1e-8


def test_a_wrong_mac_assignment_is_not_reported_as_converged(lin_parker):
    """Shapes on the sensor set alone, without types, from the ±30 % start: the fit settles on an assignment with a
    pair below MAC 0.9 — reported as not converged, naming the target, instead of as an optimum."""
    _, model, labels = lin_parker
    _, modes = _truth_targets(model, labels, LP_TRUTH)
    free = [FreeParameter(name, 0.5 * _default(model, name), 2.0 * _default(model, name)) for name in LP_TRUTH]
    report = calibrate(model, _shaped_targets(model, modes, None, {"sun", "carrier", "ring", "planet1"}), free)
    poor = [t.name for t in report.targets if t.mac < 0.9]
    assert poor and not report.converged
    assert f"poorly correlated pairs (MAC < 0.9) at the solution: {', '.join(poor)}" in report.message


def test_too_few_targets_name_the_unidentifiable_parameters(lin_parker):
    """Three targets cannot determine six parameters: three are reported not identifiable and held exactly at
    their start; the three fitted reproduce the targets."""
    _, model, labels = lin_parker
    targets, _ = _truth_targets(model, labels, LP_TRUTH, count=3)
    names = list(LP_TRUTH)[:6]
    free = [FreeParameter(name, 0.5 * _default(model, name), 2.0 * _default(model, name)) for name in names]
    report = calibrate(model, targets, free, labeller=labels)
    assert len(report.unidentifiable) == 3
    for parameter in report.parameters:
        if not parameter.identifiable:
            assert parameter.value == parameter.start
    assert report.max_residual < 1e-9
    assert len(report.weak_directions) == 3
    assert "Not identifiable (held at their start)" in report.to_text()


def test_singular_values_and_null_direction_in_closed_form(oscillators):
    """Free k, m1, m2, targets f1, f2: ∂(ln f)/∂(ln k, ln m1, ln m2) = ½[[1, −1, 0], [1, 0, −1]] at the solution,
    singular values √3/2 and 1/2, and the scaling (1, 1, 1)/√3 of stiffness and masses is not determined: one
    parameter is held at its start, the other two fit both targets exactly."""
    targets = [FrequencyTarget(f, name=f"f{i}") for i, f in enumerate((math.sqrt(1.3e6 / 0.9) / (2 * math.pi),
                                                                        math.sqrt(1.3e6 / 4.5) / (2 * math.pi)))]
    free = [FreeParameter(name, 1e-3 * v, 1e3 * v) for name, v in (("pair.k", 1e6), ("pair.m1", 1.0), ("pair.m2", 4.0))]
    report = calibrate(oscillators, targets, free)
    np.testing.assert_allclose(report.singular_values[:2], [math.sqrt(3) / 2, 0.5], rtol=1e-9)
    assert len(report.unidentifiable) == 1 and report.max_residual < 1e-10
    (direction,) = report.weak_directions
    np.testing.assert_allclose(sorted(abs(c) for c in direction.values()), [1 / math.sqrt(3)] * 3, rtol=1e-9)
    fitted = {p.name: p.value for p in report.parameters}
    assert fitted["pair.k"] / fitted["pair.m1"] == pytest.approx(1.3e6 / 0.9, rel=1e-9)


@pytest.mark.parametrize("scaling", ["log", "linear"])
def test_weights_give_the_weighted_least_squares_optimum(oscillators, scaling):
    """Only k free, two inconsistent targets: f_i = √(k/k₀) f_i⁰, so with b_i = f_i⁰/f_i* the weighted optimum of
    Σ w_i (√(k/k₀) b_i − 1)² is √(k/k₀) = Σ w_i b_i / Σ w_i b_i², whatever the scaling."""
    start = [math.sqrt(1e6 / m) / (2 * math.pi) for m in (1.0, 4.0)]
    reference, weights = (start[0] * 1.2, start[1] * 0.9), (4.0, 1.0)
    targets = [FrequencyTarget(f, weight=w, name=f"f{i}") for i, (f, w) in enumerate(zip(reference, weights))]
    report = calibrate(oscillators, targets, [FreeParameter("pair.k", 1e5, 1e7, scaling=scaling)])
    b = np.array(start) / np.array(reference)
    w = np.array(weights)
    root = float(w @ b / (w @ b**2))
    assert report.parameters[0].value == pytest.approx(1e6 * root**2, rel=1e-8)
    np.testing.assert_allclose([t.residual for t in report.targets], root * b - 1, rtol=1e-7)


def test_cluster_sensitivity_of_a_split_double_mode(lin_parker):
    """The mean eigenvalue of a translational pair stays differentiable when planet 1's mass breaks the symmetry
    and splits it: ∂f̄/∂p by the trace formula against a central difference of √(mean λ)/2π (Seyranian et al. 1994)."""
    _, model, _ = lin_parker
    modes = modal_analysis(model)
    pair = next(c for c in mode_clusters(modes) if c.multiplicity == 2)
    names = ["planet1.mass", "planet2_bearing.k_x", "sun_planet3.stiffness"]
    derivative = cluster_frequency_sensitivities(model, modes, [pair.modes], names)[0]
    for j, name in enumerate(names):
        h = 1e-5 * model.parameter(name).value

        def mean_frequency(value):
            lam = modal_analysis(model, {name: value}).eigenvalues[list(pair.modes)]
            return math.sqrt(lam.mean()) / (2 * math.pi)

        value = model.parameter(name).value
        difference = (mean_frequency(value + h) - mean_frequency(value - h)) / (2 * h)
        assert derivative[j] == pytest.approx(difference, rel=1e-5, abs=1e-9 * pair.frequency_hz / value)
    with pytest.raises(AnalysisError, match="incomplete"):
        cluster_frequency_sensitivities(model, modes, [pair.modes[:1]], names)


def test_modal_assurance_criterion():
    """MAC 1 for parallel vectors, 0 for orthogonal ones, (cos θ)² in between; with a span, the projection's share."""
    a = np.array([1.0, 2.0, 0.0])
    assert modal_assurance(a, -3 * a) == pytest.approx(1.0)
    assert modal_assurance(a, np.array([2.0, -1.0, 5.0])) == pytest.approx(0.0, abs=1e-15)
    assert modal_assurance(np.array([1.0, 0.0]), np.array([1.0, 1.0])) == pytest.approx(0.5)
    span = np.array([[1.0, 0.0], [0.0, 1.0], [0.0, 0.0]])
    assert modal_assurance(np.array([3.0, -4.0, 0.0]), span) == pytest.approx(1.0)
    assert modal_assurance(np.array([3.0, 0.0, 4.0]), span) == pytest.approx(9 / 25)


@pytest.mark.parametrize("free, message", [
    ([FreeParameter("pair.q", 1.0, 2.0)], "model .* has no parameter 'pair.q'"),
    ([FreeParameter("pear*.k", 1.0, 2.0)], "matches no parameter"),
    ([FreeParameter("pair.m1", 0.1, 0.5)], r"its start \(the model's value 1\) lies outside its bounds"),
    ([FreeParameter("pair.m?", 0.1, 5.0)], "ties parameters of different values"),
    ([FreeParameter("pair.m*", 0.1, 5.0, start=1.0), FreeParameter("pair.m2", 1.0, 5.0)], "both set pair.m2"),
    ([FreeParameter("pair.k", -1.0, 1e7, scaling="linear")], "bound -1 is outside the valid range of pair.k"),
])
def test_bad_free_parameters_are_named(oscillators, free, message):
    target = [FrequencyTarget(100.0)]
    with pytest.raises(ModelError, match=message):
        calibrate(oscillators, target, free)


@pytest.mark.parametrize("build, message", [
    (lambda: FreeParameter("pair.k", 2.0, 1.0), "break the rule lower < upper"),
    (lambda: FreeParameter("pair.k", 1.0, 2.0, start=3.0), "start 3 lies outside its bounds"),
    (lambda: FreeParameter("pair.k", 0.0, 2.0, scaling="log"), "log scaling needs lower > 0"),
    (lambda: FrequencyTarget(0.0, name="target[2]"), r"target\[2\].frequency_hz = 0.0: .* > 0 Hz"),
    (lambda: FrequencyTarget(-5.0), "must be a finite number > 0 Hz"),
    (lambda: FrequencyTarget(10.0, weight=0.0), "weight .* > 0"),
    (lambda: FrequencyTarget(10.0, order=0), "order is an integer ≥ 1"),
])
def test_bad_targets_and_bounds_are_named(build, message):
    with pytest.raises(ModelError, match=message):
        build()


def test_pairing_errors_name_the_target(lin_parker):
    """A type no mode has, an order beyond the modes of a type, and a type without a classifier are refused."""
    _, model, labels = lin_parker
    free = [FreeParameter("sun.mass", 0.2, 0.8)]
    with pytest.raises(AnalysisError, match=r"target\[1\]: no mode has type 'rotatonal'"):
        calibrate(model, [FrequencyTarget(1500.0, "rotatonal", name="target[1]")], free, labeller=labels)
    with pytest.raises(AnalysisError, match=r"target\[1\]: order 9 but the model has only 3 clusters of type 'planet'"):
        calibrate(model, [FrequencyTarget(1500.0, "planet", order=9, name="target[1]")], free, labeller=labels)
    with pytest.raises(AnalysisError, match="no mode classifier"):
        calibrate(model, [FrequencyTarget(1500.0, "planet", name="target[1]")], free)
