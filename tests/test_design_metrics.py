"""Design metrics of a planetary stage and optimisation problems on them with answers known independently.

Sources: Lin & Parker, "Analytical characterization of the unique properties of planetary gear free vibration",
J. Vib. Acoust. 121:316–321, 1999 — Table 1 (the example's parameters), Table 2 (its planet-mode frequencies
1808.2, 5963.8, 6981.7 Hz) and the planet-mode theorem (central members at rest, every planet on its own bearing and
meshes: a 3 × 3 eigenproblem in the planet's radial, tangential and rotational motion, their eqs. with K_p1, K_p2,
K_p3); the ring's annulus mass ρπR0²(γ² − 1)B; Fox & Kapoor (AIAA J. 6:2426–2429, 1968) for the frequency
derivatives, checked here against central differences.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
import scipy.linalg as la
from scipy.optimize import brentq

from components.planetary import build, configuration_path
from components.planetary.config import load_stage
from components.planetary.design_metrics import DESIGN_METRICS, DesignContext
from gearsym import ModelError, modal_analysis
from gearsym.design_space import DesignVariable, design_space
from gearsym.mode_pairing import mode_clusters
from gearsym.problem_file import read_problem
from studies.optimize import run_problem

#: Lin & Parker's planet: mass [kg], I/r² [kg], mesh stiffnesses [N/m], pressure angle.
LP_PLANET = {"mass": 0.66, "inertia_over_r2": 0.61, "k_sp": 5e8, "k_rp": 5e8, "alpha": math.radians(24.6)}


def _context(config: str, overrides: dict) -> DesignContext:
    return DesignContext(*build(load_stage(configuration_path(config), overrides)))


@pytest.fixture(scope="module")
def lin_parker() -> DesignContext:
    """Lin & Parker's example with five planets (planet modes of multiplicity 2)."""
    return _context("lin_parker_1999", {"stage.planets": 5})


@pytest.fixture(scope="module")
def rigid_five_mw() -> DesignContext:
    """The 5-MW stage with the rigid ring (symbolic in γ, B, ρ and the supports)."""
    return _context("five_mw", {"ring.model": "rigid"})


def planet_mode_frequencies(bearing: float) -> np.ndarray:
    """The planet-mode frequencies [Hz] of Lin & Parker's example from their 3 × 3 planet eigenproblem."""
    s, c = math.sin(LP_PLANET["alpha"]), math.cos(LP_PLANET["alpha"])
    sun = LP_PLANET["k_sp"] * np.array([[s * s, -s * c, -s], [-s * c, c * c, c], [-s, c, 1.0]])
    ring = LP_PLANET["k_rp"] * np.array([[s * s, s * c, -s], [s * c, c * c, -c], [-s, -c, 1.0]])
    stiffness = sun + ring + bearing * np.diag([1.0, 1.0, 0.0])
    mass = np.diag([LP_PLANET["mass"], LP_PLANET["mass"], LP_PLANET["inertia_over_r2"]])
    return np.sqrt(la.eigh(stiffness, mass, eigvals_only=True)) / (2 * math.pi)


def test_planet_eigenproblem_reproduces_lin_parker_table_2():
    """The independent 3 × 3 planet problem gives LP99's planet-mode frequencies (so it can check the optimum)."""
    assert planet_mode_frequencies(1e8) == pytest.approx([1808.2, 5963.8, 6981.7], abs=0.06)


@pytest.mark.parametrize("metric", ["natural_frequency.translational.1", "natural_frequency.planet.1",
                                    "natural_frequency.rotational.2", "natural_frequency.4"])
def test_frequency_jacobian_matches_central_differences(lin_parker, metric):
    """∂f/∂v of simple and double clusters (translational and planet modes of LP99 with N = 5), over tied
    parameters, against central differences (relative step 1e-5) within 1e-6 relative."""
    space = design_space(lin_parker.model, [DesignVariable("planet*.mass", 0.3, 1.2),
                                            DesignVariable("sun_planet*.stiffness", 1e8, 2e9),
                                            DesignVariable("planet*_bearing.k_[xy]", 2e7, 1e9)])
    frequency = DESIGN_METRICS.build(lin_parker, metric, space)
    v = space.start
    jacobian = np.array(frequency.function.jacobian()(v, frequency(v))).ravel()
    for j in range(space.size):
        step = 1e-5 * v[j]
        plus, minus = v.copy(), v.copy()
        plus[j] += step
        minus[j] -= step
        difference = (frequency(plus)[0] - frequency(minus)[0]) / (2 * step)
        assert jacobian[j] == pytest.approx(difference, rel=1e-6, abs=1e-12 * frequency(v)[0] / v[j])


def test_lin_parker_frequency_placement_optimum(lin_parker):
    """The built-in problem: the softest planet bearings keeping the lowest planet mode ≥ 2000 Hz. The optimum is the
    stiffness at which the 3 × 3 planet problem gives 2000 Hz (found by a root-finder), from every one of 5 starts,
    with the grid and the fresh modal analysis agreeing."""
    expected = brentq(lambda k: planet_mode_frequencies(k)[0] - 2000.0, 1e7, 1e9, xtol=1e-3, rtol=1e-14)
    run = run_problem("lin_parker_planet_bearing", context=lin_parker)
    result = run.result
    assert run.passed and result.agreement.same_optimum and len(result.runs) == 5
    assert result.optimum.values["planet*_bearing.k_[xy]"] == pytest.approx(expected, rel=1e-8)
    assert result.optimum.constraints["lowest planet mode"][0] == pytest.approx(2000.0, rel=1e-9)
    assert result.checks["grid"].passed and result.checks["reference"].passed


def test_ring_mass_and_support_cost(rigid_five_mw):
    """ring_mass is ρπR0²(γ² − 1)B at any (γ, B); the support cost is 1 as built and ½(2 + 1) with K_t doubled."""
    model = rigid_five_mw.model
    space = design_space(model, [DesignVariable("ring.gamma", 1.06, 1.3), DesignVariable("ring.face_width", 0.4, 0.8),
                                 DesignVariable("ring.support_transverse", 6e10, 4e11)])
    mass = DESIGN_METRICS.build(rigid_five_mw, "ring_mass", space)
    r0 = rigid_five_mw.stage.ring.inner_radius
    for gamma, width in ((1.1, 0.505), (1.25, 0.7)):
        v = np.array([gamma, width, 18e10])
        assert mass(v)[0] == pytest.approx(7850.0 * math.pi * r0**2 * (gamma**2 - 1) * width, rel=1e-12)
    cost = DESIGN_METRICS.build(rigid_five_mw, "support_stiffness_cost", space)
    assert cost(np.array([1.1, 0.505, 18e10]))[0] == pytest.approx(1.0)
    assert cost(np.array([1.1, 0.505, 36e10]))[0] == pytest.approx(1.5)
    speed = model.parameter("operating.carrier_speed").value
    frequency = DESIGN_METRICS.build(rigid_five_mw, "mesh_frequency", space)
    assert frequency(space.start)[0] == pytest.approx(91 * abs(speed) / (2 * math.pi), rel=1e-12)


LIGHTEST_RIGID_RING = """
name = "lightest_rigid_ring"
description = "test problem: the lightest rigid ring whose stage keeps 5 % from the first two mesh harmonics"
[model]
config = "five_mw"
ring = "rigid"
values = { "operating.carrier_speed" = -75.95052 }   # rad/s: f_m = 1100 Hz (a fast stage), near the ring modes
[[variable]]
name = "ring.gamma"
bounds = [1.06, 1.10]
scaling = "linear"
[[variable]]
name = "ring.face_width"
bounds = [0.505, 0.75]
start = 0.6
scaling = "linear"
[objective]
metric = "ring_mass"
[[constraint]]
metric = "frequency_separation"
separation = 0.05
harmonics = 2
[solver]
starts = 5
[verify]
grid = 9
"""


def _separation_margin(context: DesignContext, values: dict[str, float], separation: float, harmonics: int) -> float:
    """min over every distinct frequency and k = 1…K of |f/(k f_m) − 1| − x, by a plain modal analysis."""
    modes = modal_analysis(context.model, values)
    frequencies = np.array([c.frequency_hz for c in mode_clusters(modes)])
    mesh = 91 * abs(values["operating.carrier_speed"]) / (2 * math.pi)
    ratio = frequencies[None, :] / (np.arange(1, harmonics + 1)[:, None] * mesh)
    return float(np.min(np.abs(ratio - 1)) - separation)


def test_lightest_rigid_ring_subject_to_frequency_separation(rigid_five_mw, tmp_path):
    """Minimum ring mass over (γ, B) with every natural frequency 5 % from f_m and 2 f_m (f_m = 1100 Hz).

    From 5 starts IPOPT reaches one optimum; the 9 × 9 grid confirms it and the separation holds over every mode by a
    fresh modal analysis. Independent check: the optimum lies on the face-width bound B = 0.505 m with γ the smallest
    value at which a plain modal analysis gives every mode the 5 % separation — found here by a root-finder on the
    separation margin along that bound (the mass grows with γ, so no lighter feasible point exists on it).
    """
    path = tmp_path / "lightest_rigid_ring.toml"
    path.write_text(LIGHTEST_RIGID_RING)
    run = run_problem(read_problem(path, DESIGN_METRICS), context=rigid_five_mw)
    result = run.result
    assert run.passed, result.status
    assert result.agreement.same_optimum and len(result.runs) == 5
    best = result.optimum
    assert best.values["ring.face_width"] == pytest.approx(0.505, abs=1e-7)
    values = {"operating.carrier_speed": -75.95052, "ring.face_width": 0.505}

    def margin(gamma: float) -> float:
        return _separation_margin(rigid_five_mw, {**values, "ring.gamma": gamma}, 0.05, 2)

    assert margin(1.06) < 0 < margin(best.values["ring.gamma"] + 1e-6)
    gamma = brentq(margin, 1.06, best.values["ring.gamma"] + 1e-3, xtol=1e-10)
    assert best.values["ring.gamma"] == pytest.approx(gamma, abs=1e-6)
    assert result.checks["grid"].passed and result.checks["reference"].passed


@pytest.mark.parametrize("metric, options, match", [
    ("ring_mas", {}, "did you mean \\['ring_mass'"),
    ("natural_frequency.bogus.1", {}, "with a type of"),
    ("natural_frequency.0", {}, "must be an integer ≥ 1"),
    ("ring_mass.total", {}, "takes no suffix"),
    ("frequency_separation", {"separation": 0.05}, "harmonics: required option"),
    ("frequency_separation", {"separation": 1.5, "harmonics": 2}, "breaks the rule 0 < separation < 1"),
    ("frequency_separation", {"separation": 0.05, "harmonics": 2, "margin": 1}, "unknown option"),
    ("parameter.ring.gama", {}, "did you mean \\['ring.gamma'\\]"),
])
def test_bad_metric_requests_are_named(rigid_five_mw, metric, options, match):
    """Unknown metrics (with the close names), bad suffixes and bad options are refused with the rule."""
    space = design_space(rigid_five_mw.model, [DesignVariable("ring.gamma", 1.06, 1.3)])
    with pytest.raises(ModelError, match=match):
        DESIGN_METRICS.build(rigid_five_mw, metric, space, options)


def test_metrics_that_do_not_apply_to_a_lumped_stage(lin_parker):
    """Lin & Parker's stage has no ring component and no gears: ring_mass and the mesh frequency are refused."""
    space = design_space(lin_parker.model, [DesignVariable("planet*.mass", 0.3, 1.2)])
    with pytest.raises(ModelError, match="lumped rigid body"):
        DESIGN_METRICS.build(lin_parker, "ring_mass", space)
    with pytest.raises(ModelError, match="no mesh frequency"):
        DESIGN_METRICS.build(lin_parker, "frequency_separation", space, {"separation": 0.05, "harmonics": 2})
