"""The 5-MW stage of the seed paper assembled from its configuration: geometry, phasing, statics, modes, errors.

Sources: contact ratios and phases per docs/validation.md, §6 and §7 (ISO 21771; Parker & Lin 2004);
the mode-excitation rules of equally spaced planets (Parker 2000, J. Sound Vib. 236:561; Ambarisha &
Parker 2006): harmonic l excites only rotational modes if l·Z_s/N is an integer, only translational
modes if (l·Z_s ± 1)/N is; torque balance of a planetary stage (a statics identity); mode types of
equally spaced planetary systems (Lin & Parker 1999; Eritenel & Parker 2009 for the 3-D names).
"""

from __future__ import annotations

import numpy as np
import pytest

from components.planetary.config import load_stage
from components.planetary.mode_types import classify_modes
from components.planetary.response import error_free_static_forces, stage_response
from components.planetary.stage import build_stage
from gearsym import ConfigError, modal_analysis
from gearsym.simulation import Simulator
from gearsym.static import static_equilibrium

from conftest import CONFIGS

FIVE_MW = CONFIGS / "five_mw.toml"


@pytest.fixture(scope="module")
def stage_and_model():
    stage = build_stage(load_stage(FIVE_MW, {"ring.model": "rigid"}))  # the rigid ring: symmetric, exact mode types
    return stage, stage.system.assemble()


def test_contact_ratios_and_phases(stage_and_model):
    """ε_α 1.466 (sun–planet), 1.608 (ring–planet), ε_β 0.609 within 0.005; phases 0, 0.8, 0.6, 0.4, 0.2."""
    stage, _ = stage_and_model
    gears = stage.spec.gears
    assert gears.sun_planet.transverse_contact_ratio == pytest.approx(1.466, abs=0.005)
    assert gears.ring_planet.transverse_contact_ratio == pytest.approx(1.608, abs=0.005)
    assert gears.sun_planet.overlap_ratio == pytest.approx(0.609, abs=0.005)
    np.testing.assert_allclose(stage.phases.sun, [0, 0.8, 0.6, 0.4, 0.2], atol=1e-12)
    np.testing.assert_allclose(stage.phases.ring_relative, [0, 0.8, 0.6, 0.4, 0.2], atol=1e-12)
    assert stage.mesh_frequency() == pytest.approx(17.199, abs=1e-3)


def test_static_equal_loads_and_torque_balance(stage_and_model):
    """No errors: every planet carries the same load to 1e-9; the mesh moments balance the torques to 1e-9."""
    stage, model = stage_and_model
    static = static_equilibrium(model)
    sun = np.array([static.force(m.name) for m in stage.sun_meshes])
    ring = np.array([static.force(m.name) for m in stage.ring_meshes])
    np.testing.assert_allclose(sun, sun.mean(), rtol=1e-9)
    np.testing.assert_allclose(ring, ring.mean(), rtol=1e-9)
    assert sun.min() > 0 and ring.min() > 0  # the loaded flanks are in compression
    gears = stage.spec.gears
    torque = abs(stage.spec.operating.carrier_torque)
    cos_bb = np.cos(gears.sun_planet.base_helix_angle)
    sun_moment = sun.sum() * gears.sun.base_radius * cos_bb
    ring_moment = ring.sum() * gears.ring.base_radius * cos_bb
    z_s, z_r = gears.sun.teeth, gears.ring.teeth
    assert sun_moment == pytest.approx(torque * z_s / (z_s + z_r), rel=1e-9)
    assert ring_moment == pytest.approx(torque * z_r / (z_s + z_r), rel=1e-9)
    assert sun_moment + ring_moment == pytest.approx(torque, rel=1e-9)


def test_tangential_pin_error_raises_the_share_linearly(stage_and_model):
    """A tangential pin error on planet 1: its static share changes linearly with the error and rises for an
    error in the direction of its mesh forces on the carrier (−tangential here, the drive side s = +1)."""
    stage, model = stage_and_model
    def share(error):
        static = static_equilibrium(model, {"planet1_bearing.e_y": error})
        forces = np.array([static.force(m.name) for m in stage.sun_meshes])
        return stage.spec.planets * forces[0] / forces.sum()
    base = share(0.0)
    assert base == pytest.approx(1.0, abs=1e-12)
    small, double = share(-1e-5), share(-2e-5)
    assert small > 1.0
    assert (double - 1.0) / (small - 1.0) == pytest.approx(2.0, rel=1e-9)
    assert (share(1e-5) - 1.0) == pytest.approx(-(small - 1.0), rel=1e-9)


def test_three_dimensional_mode_types(stage_and_model):
    """Rigid ring, identical planets: every mode is rotational-axial (×1), translational-tilting (×2) or planet (×N−3)."""
    stage, model = stage_and_model
    modes = modal_analysis(model)
    types = classify_modes(model, modes, stage.central_members, stage.planet_members, spatial=True)
    kinds = [t.type for t in types]
    assert "mixed" not in kinds and "rigid-body" not in kinds
    expected = {"rotational-axial": 1, "translational-tilting": 2, "planet": stage.spec.planets - 3}
    assert set(kinds) == set(expected)
    for t in types:
        assert t.multiplicity == expected[t.type], t
    # each body has 6 coordinates: the planets' 6N split 6 / 12 / 6(N − 3) over the three harmonic classes
    planets = stage.spec.planets
    rotational, translational = kinds.count("rotational-axial"), kinds.count("translational-tilting")
    assert kinds.count("planet") == 6 * (planets - 3)
    assert rotational + translational == model.size - 6 * (planets - 3)


def _amplitudes(signal: np.ndarray, samples_per_period: int, periods: int) -> np.ndarray:
    """Harmonic amplitudes of a periodic signal sampled at whole periods (index = harmonic of f_m)."""
    spectrum = np.abs(np.fft.rfft(signal - signal.mean())) * 2 / len(signal)
    return spectrum[::periods][: samples_per_period // 2]


def test_phasing_rules_in_the_dynamics(stage_and_model, tmp_path):
    """Stiffness variation the only excitation (no transmission error), rigid ring: at the first mesh harmonic the
    sun's rotation (r_bs θ_z) is below 1 % of its lateral motion; at the fifth it is the rotation that responds."""
    stage, model = stage_and_model
    values = {name: 0.0 for name in stage.error_parameters}
    simulator = Simulator(model, "hht", cache=tmp_path)
    result = stage_response(stage, model, simulator, values=values, periods=4, steps_per_period=512, outputs_per_period=64)
    response = result.response
    node = stage.shaft.labelled_node("sun")
    names = {a: f"{stage.shaft.name}.node{node}.{a}" for a in ("x", "y", "theta_z")}
    r_bs = stage.spec.gears.sun.base_radius
    rotation = _amplitudes(r_bs * response.coordinate(names["theta_z"]), 64, 4)
    lateral = np.hypot(_amplitudes(response.coordinate(names["x"]), 64, 4), _amplitudes(response.coordinate(names["y"]), 64, 4))
    assert rotation[1] < 0.01 * lateral[1]
    assert lateral[1] > 0
    # harmonic 5 (l·Z_s/N = 29, an integer) forces only rotational modes; the lateral response there is of second
    # order (products of the stiffness variation and the first-order response), as is the rotation at harmonic 1
    assert rotation[5] > 20 * lateral[5]
    assert result.dynamic_factor["sun_planet"] > 1.0


def test_dynamic_metrics_use_the_error_free_static_force(stage_and_model):
    """F_static is the error-free static mesh force: the same whatever pin or transmission errors are set."""
    stage, model = stage_and_model
    clean = error_free_static_forces(stage, model)
    with_error = error_free_static_forces(stage, model, {"planet2_bearing.e_y": 5e-5, "ring_planet3.te_mean": 1e-5})
    assert with_error == pytest.approx(clean, rel=1e-12)
    assert clean["sun_planet"] == pytest.approx(clean["ring_planet"], rel=1e-9)  # F_sp = F_rp by planet moment balance


@pytest.mark.parametrize(
    "edit, message",
    [
        (lambda t: t.replace("ring_teeth = 91", "ring_teeth = 92"), r"gears\.sun_teeth: .*"),
        (lambda t: t.replace("planets = 5 ", "planets = 7 "), r"gears\.sun_teeth: .*"),
        (lambda t: t.replace("normal_module = 0.023 ", "normal_module = -0.023 "), r"gears\.normal_module: must be > 0 m"),
        (lambda t: t.replace("carrier_torque = -4.2105e6", "carrier_torque = 4.2105e6"), r"operating\.carrier_torque: must have the sign"),
        (lambda t: t.replace("radial = 1.26e10 ", "radial = -1.26e10 "), r"planet\.bearing\.radial: must be ≥ 0"),
        (lambda t: t.replace("stiffness = 8.65e9 ", 'stiffness = "stiff" '), r"sun_planet\.stiffness: must be a number"),
        (lambda t: t.replace('stiffness_model = "contact_line"\n', 'stiffness_model = "sawtooth"\n'), r"sun_planet\.stiffness_model: must be one of"),
        (lambda t: t.replace("[carrier.support]", "[carrier.suport]"), r"carrier\.suport: unknown key|carrier\.support: required"),
        (lambda t: t.replace("helix_angle_deg = 5.0", "helix_angle = 5.0"), r"gears\.helix_angle: unknown key; .*'helix_angle_deg'"),
    ],
)
def test_bad_five_mw_configuration(tmp_path, edit, message):
    """Tooth counts that do not assemble, missing keys, wrong types or signs: refused at load time with the key."""
    path = tmp_path / "bad.toml"
    text = FIVE_MW.read_text()
    edited = edit(text)
    assert edited != text
    path.write_text(edited)
    with pytest.raises(ConfigError, match=message):
        load_stage(path)


def test_flexible_ring_modes_keep_the_three_types():
    """Elastic ring (the default reduced ring): the modes of the equally spaced stage still fall into rotational-axial
    (×1), translational-tilting (×2) and planet (×N−3) modes (Wu & Parker 2008, J. Appl. Mech. 75:031014;
    docs/validation.md, §2), the ring's waves n counting by n mod N."""
    from components.planetary import load

    model = load(FIVE_MW)
    result = model.modes()
    assert model.stage.flexible_ring
    expected = {"rotational-axial": 1, "translational-tilting": 2, "planet": model.spec.planets - 3}
    kinds = [t.type for t in result.types]
    assert "mixed" not in kinds, [(t.frequency_hz, t.harmonic0_share, t.harmonic1_share) for t in result.types if t.type == "mixed"][:5]
    for t in result.types:
        assert t.multiplicity == expected[t.type], t
