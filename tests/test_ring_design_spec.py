"""The ring's design box in the configuration: [ring.design] and basis_tolerance, their rules, and the ring they build.

Rules (each error names the full key and the rule): only known role names; each entry a range [lower, upper] with
lower < upper, both inside the parameter's physical bounds (γ > 1, K_t, K_a ≥ 0, −1 < ν ≤ 0.499, …); the nominal
value inside the range; a design box and a basis tolerance only for a reduced ring (with a cutoff). A ring built
with a design box accepts parameter values inside it and refuses others, naming the parameter, the value and
the range; a configuration override (a rebuild) may move the nominal point anywhere inside the box.
"""

from __future__ import annotations

import argparse
import json

import pytest

import components.planetary as planetary
from components.planetary import commands
from components.ring.reduction import DEFAULT_BOX_TOLERANCE, ReducedRing
from components.ring.spec import RingSpec, build_ring
from gearsym import ConfigError, ModelError

#: A coarse 5-MW-like ring reduced below 2500 Hz with five contact lines (cheap: G = Q = 2, n_max = 6).
TABLE = {"inner_radius": 1.0275, "face_width": 0.505, "gamma": 1.1, "support_transverse": 18e10, "support_axial": 6e10,
         "axial_order": 2, "radial_order": 2, "max_wave": 6, "cutoff": 2500.0, "mesh_radius": 1.0505,
         "mesh_angles_deg": [0.0, 72.0, 144.0, 216.0, 288.0]}


def _spec(**entries) -> RingSpec:
    return RingSpec.from_mapping({**TABLE, **entries}, "ring")


@pytest.mark.parametrize("design, key, rule", [
    ({"gama": [1.06, 1.3]}, "ring.design.gama", "unknown key"),
    ({"gamma": [1.2, 1.06]}, "ring.design.gamma", "lower < upper"),
    ({"gamma": [1.06]}, "ring.design.gamma", "range [lower, upper]"),
    ({"gamma": [0.9, 1.3]}, "ring.design.gamma", "must be > 1"),
    ({"support_axial": [-1e10, 1e10]}, "ring.design.support_axial", "must be ≥ 0"),
    ({"poisson_ratio": [0.2, 0.6]}, "ring.design.poisson_ratio", "must be ≤ 0.499"),
    ({"gamma": [1.15, 1.3]}, "ring.design.gamma", "lower ≤ nominal ≤ upper"),
    ({"support_transverse": [6e10, 9e10]}, "ring.design.support_transverse", "the nominal value 1.8e+11"),
])
def test_design_box_rules_name_the_key_and_the_rule(design, key, rule):
    with pytest.raises(ConfigError) as caught:
        _spec(design=design)
    assert f"{key}:" in str(caught.value) and rule in str(caught.value)


def test_design_box_and_tolerance_need_a_cutoff_and_a_positive_tolerance():
    table = {k: v for k, v in TABLE.items() if k not in ("cutoff", "mesh_radius", "mesh_angles_deg")}
    with pytest.raises(ConfigError, match=r"ring.design: only with a cutoff"):
        RingSpec.from_mapping({**table, "design": {"gamma": [1.06, 1.3]}}, "ring")
    with pytest.raises(ConfigError, match=r"ring.basis_tolerance: must be > 0"):
        _spec(basis_tolerance=0.0)
    with pytest.raises(ConfigError, match=r"ring.basis_tolerance: must be ≤ 0.5"):
        _spec(basis_tolerance=1.0)


def test_nominal_material_outside_its_box_is_refused_at_build():
    with pytest.raises(ConfigError, match=r"ring.design.youngs_modulus: the nominal value 2.06e\+11"):
        build_ring(_spec(design={"youngs_modulus": [1.0e11, 2.0e11]}))


def test_design_box_reads_back_and_takes_overrides_by_key():
    spec = _spec(design={"gamma": [1.06, 1.3]}, basis_tolerance=0.05)
    assert spec.design.ranges == {"gamma": (1.06, 1.3)}
    assert RingSpec.from_mapping(spec.to_mapping(), "ring") == spec
    wider = spec.with_overrides({"design": {"gamma": [1.05, 1.3], "support_axial": [2e10, 10e10]}})
    assert wider.design.ranges == {"gamma": (1.05, 1.3), "support_axial": (2e10, 10e10)}
    assert spec.with_overrides({"design": {}}).design.ranges == {}


@pytest.fixture(scope="module")
def boxed():
    return build_ring(_spec(design={"gamma": [1.08, 1.14]}))


def test_design_box_builds_a_box_ring_that_refuses_values_outside_it(boxed):
    """Inside the box a value is a parameter value (no rebuild); outside it is refused by name, value and range;
    the parameters not boxed stay pinned to the nominal point."""
    assert isinstance(boxed, ReducedRing) and boxed.tolerance == DEFAULT_BOX_TOLERANCE
    assert boxed.box.ranges == {"ring.gamma": (1.08, 1.14)}
    assert boxed.values({"ring.gamma": 1.14})["gamma"] == 1.14
    with pytest.raises(ModelError, match=r"ring.gamma = 1.2 is outside \[1.08, 1.14\]: the design box"):
        boxed.values({"ring.gamma": 1.2})
    with pytest.raises(ModelError, match=r"ring.support_axial = 7e\+10 N/m is not 6e\+10 N/m: the basis of the "
                                         r"reduced ring ring was computed at ring.support_axial = 6e\+10 N/m only"):
        boxed.values({"ring.support_axial": 7e10})


def test_without_a_design_box_the_ring_is_reduced_at_its_point():
    ring = build_ring(_spec(design={}))
    assert ring.box is None and ring.tolerance == 0.0
    with pytest.raises(ModelError, match=r"ring.gamma = 1.12 is not 1.1: the basis .* declare a design box to vary it"):
        ring.values({"ring.gamma": 1.12})


#: The 5-MW stage with a coarse ring boxed over γ 1.08–1.14 (configuration overrides).
SMALL_STAGE = {"ring.axial_order": 2, "ring.radial_order": 2, "ring.max_wave": 6, "ring.design": {"gamma": [1.08, 1.14]}}


def test_stage_values_inside_the_box_need_no_rebuild_and_outside_are_refused_and_inspect_reports_the_box(capsys):
    """Parameter values (``values=``, ``--value``: no rebuild) inside the configuration's design box are accepted,
    outside it refused naming the parameter, the value and the box; a configuration override (a rebuild) moves the
    nominal point and must stay inside the box; ``gearsym inspect --json`` reports the box, the basis size and the
    coordinate count."""
    model = planetary.load("five_mw", SMALL_STAGE)
    assert model.checked_values({"ring.gamma": 1.135}) == {"ring.gamma": 1.135}
    with pytest.raises(ModelError, match=r"ring.gamma = 1.2 is outside \[1.08, 1.14\]: the design box"):
        model.simulate(values={"ring.gamma": 1.2})
    with pytest.raises(ConfigError, match=r"ring.design.gamma: the nominal value 1.2 must lie inside the range"):
        planetary.load("five_mw", {**SMALL_STAGE, "ring.gamma": 1.2})
    parser = argparse.ArgumentParser()
    commands.register(parser.add_subparsers())
    small = ["--set=ring.axial_order=2", "--set=ring.radial_order=2", "--set=ring.max_wave=6",
             "--set=ring.design={gamma = [1.08, 1.14]}"]
    args = parser.parse_args(["modes", *small, "--value=ring.gamma=1.2"])  # --value: a parameter value
    with pytest.raises(ModelError, match=r"ring.gamma = 1.2 is outside \[1.08, 1.14\]"):
        args.handler(args)
    args = parser.parse_args(["inspect", "--json", *small])
    assert args.handler(args) == 0
    report = json.loads(capsys.readouterr().out)
    basis = report["ring_basis"]
    assert basis["box"] == {"ring.gamma": [1.08, 1.14]} and basis["sample_points"] == 1 + 4
    assert basis["basis_size"] == len(model.stage.ring.coordinates) and basis["corrections"] > 0
    assert basis["valid_ranges"]["ring.support_axial"] == [6e10, 6e10]
    assert len(report["coordinates"]) == model.model.size
