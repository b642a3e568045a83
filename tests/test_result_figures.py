"""The results of the planetary API draw themselves: every plot method returns its figure, draws into the axes it is
given, and the figure writers put whole PNG/SVG/GIF/JSON files into a folder.

What is drawn is checked on the drawing data (tests/test_mode_shapes.py) and the sensor spectrum against the
published sideband rules (tests/test_vibration_signal.py); here the contracts of the result objects. Cheap models
only: Lin & Parker's example (N = 4) and the 5-MW stage with the rigid ring, one steady state each.
"""

from __future__ import annotations

import dataclasses
import json
import math
import re

import numpy as np
import pytest
from matplotlib.figure import Figure

import components.planetary as planetary
from components.planetary.commands import print_sensor_lines
from components.planetary.plots import new_figure
from components.planetary.results import ModesResult
from components.planetary.stage_figures import write_mode_figures, write_sensor_figures, write_steady_state_figures
from components.planetary.vibration_signal import sensor_sampling
from gearsym import AnalysisError
from gearsym.modal import with_shapes
from studies.main_job_captions import sensor_caption

from conftest import CONFIGS

#: Integration steps and outputs per mesh period of the 5-MW steady state: multiples of N = 5 (the sampling rule of
#: components/planetary/vibration_signal.py), small enough for a fast test.
STEPS, OUTPUTS = 320, 160


@pytest.fixture(scope="module")
def lin_parker_modes() -> ModesResult:
    return planetary.load(CONFIGS / "lin_parker_1999.toml", {"stage.planets": 4}).modes()


@pytest.fixture(scope="module")
def five_mw():
    """The 5-MW stage (rigid ring) and its steady state over one mesh period."""
    model = planetary.load(CONFIGS / "five_mw.toml", {"ring.model": "rigid"})
    return model, model.simulate(periods=1, steps_per_period=STEPS, outputs_per_period=OUTPUTS)


def test_modes_plot_themselves(lin_parker_modes, tmp_path):
    """plot(), plot_mode(k) and plot_sheet(count) return their figure; given axes are drawn into; a GIF animates mode k."""
    modes = lin_parker_modes
    assert isinstance(modes.plot(), Figure)
    own = new_figure((4, 4))
    ax = own.add_subplot()
    assert modes.plot(ax) is own and ax.collections
    figure = modes.plot_mode(5)
    assert isinstance(figure, Figure) and figure.axes[0].get_xlabel() == "x [m]"
    own = new_figure((4, 4))
    ax = own.add_subplot()
    assert modes.plot_mode(5, ax) is own and ax.lines and "mode 6:" in ax.get_title()
    sheet = modes.plot_sheet(3)
    assert len(sheet.axes) == 3 and sheet.axes[2].get_title().startswith("mode 3:")
    assert len(modes.plot_sheet().axes) == 12
    gif = modes.animate(5, tmp_path / "mode_6.gif", frames=2)
    assert gif.read_bytes()[:6] in (b"GIF89a", b"GIF87a")
    with pytest.raises(AnalysisError, match="count = 0"):
        modes.plot_sheet(0)
    with pytest.raises(AnalysisError, match=f"outside the {len(modes.modes)} modes"):
        modes.plot_mode(len(modes.modes))


def test_modes_without_their_stage_cannot_be_drawn(lin_parker_modes):
    """A ModesResult made without its stage and model (e.g. by hand) refuses to draw, saying where to get one."""
    bare = dataclasses.replace(lin_parker_modes, stage=None, model=None)
    with pytest.raises(AnalysisError, match="PlanetaryModel.modes"):
        bare.plot_mode(0)


def test_repeated_modes_are_given_in_the_basis_of_their_type(five_mw):
    """The API's modes are in the symmetry-adapted basis their types are decided on (Lin & Parker 1999;
    components/planetary/mode_types.py): still mass-orthonormal, φᵀMφ = I to 1e-9, and the strain-energy shares recomputed for those shapes (they sum to 1);
    shapes that are not mass-normalised are refused (gearsym.modal.with_shapes)."""
    model, _ = five_mw
    result = model.modes(count=20)
    modes = result.modes
    phi, M = modes.shapes, modes.mass_matrix
    assert any(r["multiplicity"] > 1 for r in result.table())
    assert np.allclose(phi.T @ (M @ phi), np.eye(phi.shape[1]), atol=1e-9)
    elastic = ~modes.rigid
    assert np.allclose(modes.strain_energy_share[elastic].sum(axis=1), 1.0, atol=1e-9)
    with pytest.raises(AnalysisError, match="mass-normalised"):
        with_shapes(model.model, modes, 2 * phi)


def test_steady_state_plots_itself(five_mw):
    """plot_spectra on two given axes, the polar ring deformation on given polar axes, both on new figures; the ring
    stress spectrum is refused for the rigid ring, naming the key to set."""
    _, state = five_mw
    own = new_figure((6, 6))
    axes = own.subplots(2, 1)
    assert state.plot_spectra(axes) is own
    assert all(a.get_xlabel() == "frequency [Hz]" and a.containers for a in axes)
    assert len(state.plot_spectra().axes) >= 2
    own = new_figure((4, 4))
    polar = own.add_subplot(projection="polar")
    assert state.plot_ring_deformation(ax=polar) is own and polar.lines
    assert isinstance(state.plot_ring_deformation(instant=0), Figure)
    with pytest.raises(AnalysisError, match="ring.model"):
        state.plot_ring_stress_spectrum()


def test_sensor_signal_result(five_mw, tmp_path, capsys):
    """sensor_signal(θ_s, R): the spectrum's lines in Hz and in carrier orders (frequency = order × f_c), at whole
    orders also over R = 2 revolutions (the signal is periodic in the carrier period), a figure, and JSON with the
    same lines above the floor and the sensor angle converted to degrees."""
    _, state = five_mw
    result = state.sensor_signal(math.radians(30.0), 2)
    spectrum = result.spectrum()
    lines = result.lines(1e-4)
    assert lines and all(line.amplitude > 1e-4 * spectrum.amplitudes[1:].max() for line in lines)
    for line in lines:
        assert line.frequency_hz == pytest.approx(line.order * spectrum.carrier_frequency)
        assert line.order == pytest.approx(round(line.order), abs=1e-9)
    assert result.sensor_angle == pytest.approx(math.radians(30.0))
    own = new_figure((6, 3))
    ax = own.add_subplot()
    assert result.plot(ax) is own and ax.lines
    assert isinstance(result.plot_spectrum(), Figure)
    data = json.loads(result.to_json(tmp_path / "lines.json", 1e-4).read_text())
    assert data["sensor_angle_deg"] == pytest.approx(30.0) and data["revolutions"] == 2
    assert [line["order"] for line in data["lines"]] == [line.order for line in lines]
    print_sensor_lines(result, 1e-4, as_json=False)  # the table of `gearsym signal`
    table = capsys.readouterr().out
    assert "sensor at 30.0°, 2 carrier revolution(s)" in table and "lines above 0.0001 × the largest" in table
    assert len(table.splitlines()) == 3 + len(lines)


def test_sensor_signal_refuses_a_sampling_that_breaks_the_sideband_rules(five_mw):
    """Outputs per mesh period that N = 5 does not divide put the planets' mesh phases between samples; the sensor
    signal is refused, naming the argument and a valid value (components/planetary/vibration_signal.py, Sampling)."""
    model, _ = five_mw
    state = model.simulate(periods=1, steps_per_period=STEPS, outputs_per_period=64)
    with pytest.raises(AnalysisError, match=r"outputs_per_period = 64.*multiple of 5.*outputs_per_period = 65"):
        state.sensor_signal()
    assert sensor_sampling(model.stage, 128) == 130


def test_figure_writers(lin_parker_modes, five_mw, tmp_path):
    """The writers of the CLI and the main job: the files named by the module docstring, PNG and SVG on request,
    nothing else left in the folder; an unknown format is refused by name."""
    _, state = five_mw
    files = write_mode_figures(lin_parker_modes, tmp_path, count=2, formats=("png", "svg"))
    files += write_steady_state_figures(state, tmp_path, formats=("svg",))
    files += write_sensor_figures(state.sensor_signal(), tmp_path)
    names = ["mode_sheet.png", "mode_sheet.svg", "mesh_force_spectra.svg", "ring_deformation.svg",
             "sensor_signal.png", "sensor_spectrum.png", "sensor_spectrum.json"]
    assert [f.name for f in files] == names
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted(names)
    assert all(f.stat().st_size > 0 for f in files)
    assert b"<svg" in (tmp_path / "ring_deformation.svg").read_bytes()[:2000]
    with pytest.raises(AnalysisError, match="formats"):
        write_mode_figures(lin_parker_modes, tmp_path, count=1, formats=("pdf",))


def test_sensor_caption_names_the_rule_that_applies(five_mw):
    """The main job's sentence under the sensor spectrum follows the numbers: error-free, only orders 5 divides and
    the mesh order 91 cancelled (McFadden & Smith 1985); with a 10 µm tangential pin error on planet 1 the orders 5
    does not divide are named as present, the unequal load share (Inalpolat & Kahraman 2010)."""
    model, state = five_mw
    clean = sensor_caption(state.sensor_signal(), 1e-4)
    assert "only at orders that 5 divides" in clean and "The mesh order 91 itself is absent" in clean
    erred = model.simulate({"planet1_bearing.e_y": -1e-5}, periods=1, steps_per_period=STEPS, outputs_per_period=OUTPUTS)
    caption = sensor_caption(erred.sensor_signal(), 1e-3)
    assert re.search(r"Lines at orders 5 does not divide are present \(2, 3, ", caption)
    assert "the planets' forces differ" in caption
