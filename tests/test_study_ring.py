"""The seed paper's ring stress and deformation claims (§4, Figs. 6–9) on the quick studies' data.

One flexible-ring periodic steady state of the default 5-MW stage (rated torque, two mesh periods) is built
once for the module and fed to both studies (:mod:`studies.ring_stress`, :mod:`studies.ring_distribution`) at
their quick resolution. Where our model reproduces a claim the test asserts the claim; where it does not, the
test asserts what our model does and its docstring says why (the studies' summaries say the same); nothing is
tuned to the paper.
"""

from __future__ import annotations

import csv

import numpy as np
import pytest

from studies import ring_distribution, ring_stress
from studies.registry import STUDIES, study_runner


@pytest.fixture(scope="module")
def simulation():
    return ring_stress.stage_simulation(quick=True)  # (the flexible-ring model, its steady state)


@pytest.fixture(scope="module")
def stress(simulation, tmp_path_factory):
    return ring_stress.report(*simulation, tmp_path_factory.mktemp("ring_stress"), quick=True)


@pytest.fixture(scope="module")
def distribution(simulation, tmp_path_factory):
    return ring_distribution.report(simulation[1], tmp_path_factory.mktemp("ring_distribution"), quick=True)


def test_ring_studies_are_registered():
    """``gearsym study ring_stress`` / ``ring_distribution`` / ``printed_torque`` resolve to their runners."""
    for name in ("ring_stress", "ring_distribution", "printed_torque"):
        assert name in STUDIES
        assert callable(study_runner(name))


def test_fig6_mesh_frequency_17_2_hz(stress):
    """Seed §4: f_m = 17.2 Hz (91 teeth × 11.34 rpm / 60 = 17.199 Hz, docs/paper-gaps.md, §2)."""
    assert stress.numbers["mesh_frequency_hz"] == pytest.approx(17.199, abs=1e-3)


def test_fig6_root_stress_exceeds_pitch_stress(stress):
    """Seed §4, Fig. 6: "Like a beam, the stress of the tooth root is larger than the stress of the pitch line"
    (485 vs 366 MPa). Reproduced at the midpoints x = B/2, at every instant, not only at the maxima."""
    n = stress.numbers
    assert n["root_exceeds_pitch"]
    assert n["root"]["min_von_mises_Pa"] > n["pitch"]["max_von_mises_Pa"]


def test_fig6_spectral_lines_are_mesh_harmonics_led_by_2fm_and_3fm(stress):
    """Seed §4, Fig. 6: the spectra's main components are f_m and 2 f_m. Not reproduced: ours are led by 2 f_m,
    then 3 f_m, with f_m third, at both midpoints, and planet 1's ring–planet force ranks its lines alike. The
    excitation is dominated by f_m, but the five meshes' f_m harmonics form the translational pattern (l = 1,
    docs/validation.md, §7) that the floating sun's whirl and the planets' free spin take up with little mesh
    force, while the 2 f_m and 3 f_m patterns (planet modes) load the meshes. Every line is a multiple of f_m.
    """
    n = stress.numbers
    for line in ("pitch", "root"):
        harmonics = [l["harmonic"] for l in n[line]["lines"]]
        assert np.allclose(harmonics, np.round(harmonics), atol=1e-9)
        assert [round(h) for h in harmonics[:3]] == [2, 3, 1]
    assert [round(l["harmonic"]) for l in n["ring_planet1_force"]["lines"][:3]] == [2, 3, 1]
    assert not n["spectra_dominated_by_fm_and_2fm"]
    stiffness = n["ring_planet1_excitation"]["stiffness_over_mean"]
    assert stiffness[0] > 5 * max(stiffness[1:])  # the excitation itself is led by f_m


def test_fig6_stress_magnitude_is_the_rims_not_the_papers(stress):
    """Seed §4: 366 MPa (pitch) and 485 MPa (root). Ours stay under 5 % of that: the teeth are not modelled, and
    the annulus R0…R1 under the mesh load averaged along the contact line carries stresses of the order of the mesh
    force over the rim's section, F/(B·(R1 − R0)) ≈ 13 MPa (components/ring/recovery.py)."""
    n = stress.numbers
    nominal = n["rim_section_stress_Pa"]
    assert nominal == pytest.approx(12.97e6, rel=0.01)
    for line, paper in ring_stress.PAPER_MAX_STRESS_MPA.items():
        peak = n[line]["max_von_mises_Pa"]
        assert peak < 0.05 * paper * 1e6
        assert 0.1 * nominal < peak < 2 * nominal


def test_fig6_outputs_have_named_columns_with_units(stress):
    """The study writes its time histories and spectra with named, unit-bearing columns, figures and a summary."""
    names = {p.name: p for p in stress.files}
    for name in ("ring_stress_history.csv", "ring_stress_spectrum.csv", "fig6_stress_history.png",
                 "fig6_stress_spectrum.png", "ring_stress.md", "ring_stress.json"):
        assert names[name].stat().st_size > 0
    with names["ring_stress_spectrum.csv"].open() as stream:
        header = next(csv.reader(stream))
    assert header[:3] == ["frequency_hz", "harmonic_f_over_fm", "amplitude_pitch_Pa"]
    assert "Wall time" in stress.summary and stress.seconds > 0


def test_fig7_pitch_and_root_stress_lowest_near_mid_width(distribution):
    """Seed §4, Fig. 7: the stress of the pitch line and the root "is symmetric about the midpoint and gradually
    declines to both ends". Not reproduced: ours is lowest near mid-width and rises toward the end faces. The mesh
    load is spread along the contact line over the whole width, the ring is held only by the boundary springs on its
    end faces, and under the load the pitch line is in nearly hydrostatic compression (small von Mises stress) while
    toward the end faces the shear of the load's path into the supports grows."""
    sw = distribution.numbers["stress_along_width"]
    for line in ("pitch", "root"):
        p = sw[line]
        assert not p["peaks_mid_symmetric"]
        assert 0.3 <= p["x_of_min_over_B"] <= 0.7
        assert p["ends_over_max"] > p["mid_over_max"]
    comp = distribution.numbers["pitch_line_components_T2_Pa"]["x=B/2"]
    assert comp["mean_stress"] < 0 and abs(comp["mean_stress"]) > comp["von_mises"]  # nearly hydrostatic compression


def test_fig7_tip_stress_peaks_inside_the_face_off_centre(distribution):
    """Seed §4: "the stress mainly appears in the middle of the tooth width". Only our tip circle (the bore) peaks
    inside the face, off-centre and not symmetric: the mesh is helical (diagonal contact line, axial force)."""
    p = distribution.numbers["stress_along_width"]["tip"]
    assert 0.55 <= p["x_of_max_over_B"] <= 0.9
    assert p["asymmetry"] > ring_distribution.SYMMETRY_TOLERANCE


def test_fig7_fig8_periodic_with_the_mesh_period(distribution):
    """Seed §4: "The dynamic stress [deformation] varies periodically" with the mesh period T. Reproduced to round-off.
    The paper's extremes at 0, T (min) and T/2, 3T/2 (max) depend on its unstated time origin; ours (t = 0: planet 1's
    mesh phase zero) are recorded, and the fluctuation is a few per cent of the static stress (K_v ≈ 1.01)."""
    for key, entry in distribution.numbers["time"].items():
        assert entry["periodicity_error"] < 1e-8, key
        assert entry["relative_fluctuation"] < 0.05, key


def test_fig8_deformation_grows_from_root_to_tip(distribution):
    """Seed §4, Figs. 8–9: "The deformation of the tooth top is larger than the deformation of the pitch line" and
    "gradually increases from tooth root edge to tooth top edge". Reproduced at x = B/2 and, on the T/2 surface, the
    tip exceeds the root in every column x (strictly monotone in most; elsewhere a shallow maximum < 1 µm lies just
    inside the bore)."""
    n = distribution.numbers
    assert n["deformation_grows_root_to_tip"]
    assert n["surface"]["deformation_tip_above_root_share"] == 1.0
    assert n["surface"]["deformation_max_inside_bore_excess_m"] < 1e-6


def test_fig8_deformation_largest_at_mid_width_not_at_the_ends(distribution):
    """Seed §4, Fig. 8: "The maximum deformation for both the pitch line and the tooth top appear at the ends" (316 µm).
    Not reproduced: ours is largest at mid-width and smallest at the ends, symmetric about B/2, and about 59 µm. The end
    faces are where the ring is held (boundary springs, seed eq. (4)); between them the rim bulges outward under the
    planet's push like a beam between two supports."""
    dw = distribution.numbers["deformation_along_width"]
    for line in ("pitch", "tip", "root"):
        p = dw[line]
        assert abs(p["x_of_max_over_B"] - 0.5) <= ring_distribution.MID_BAND
        assert p["peaks_mid_symmetric"]
        assert p["ends_over_max"] < 0.8
    disp = distribution.numbers["tip_displacement_components_T2_m"]
    assert disp["x=B/2"]["u_r"] > 1.5 * max(disp["x=0"]["u_r"], disp["x=B"]["u_r"])
    assert distribution.numbers["surface"]["max_deformation_m"] < 0.25 * ring_distribution.PAPER_MAX_DEFORMATION_UM * 1e-6


def test_fig9_surface_stress_largest_at_the_tip_circle(distribution):
    """Seed §4, Fig. 9: "the stress gradually increases from tooth top edge to tooth root edge". Not reproduced: our
    stress is largest on the tip circle, the bore of the annulus, where the rim's hoop bending stress is greatest; the
    root circle lies at the rim's mid-thickness (its neutral surface). The root stress still exceeds the pitch stress
    at mid-width (Fig. 6's claim)."""
    n = distribution.numbers
    surface = n["surface"]
    assert surface["max_von_mises_at"]["radius_m"] == pytest.approx(n["radii_m"]["tip"])
    assert surface["stress_grows_tip_to_root_share"] < 0.1
    assert n["radii_m"]["root"] == pytest.approx(n["rim_mid_radius_m"], abs=1e-3)
    assert n["root_stress_exceeds_pitch"]


def test_fig7_to_9_outputs(distribution):
    """The study writes the width–time data in long form with units, the T/2 surface, three figures and a summary."""
    names = {p.name: p for p in distribution.files}
    for name in ("ring_width_time.csv", "tooth_surface_T2.csv", "fig7_stress_width_time.png",
                 "fig8_deformation_width_time.png", "fig9_tooth_surface.png", "ring_distribution.md"):
        assert names[name].stat().st_size > 0
    with names["ring_width_time.csv"].open() as stream:
        assert next(csv.reader(stream)) == ["time_s", "t_over_T", "line", "x_m", "von_mises_Pa", "deformation_m"]
    assert distribution.numbers["t_half_over_T"] == pytest.approx(0.5, abs=1e-9)


@pytest.mark.slow
def test_fig7_point_contact_keeps_the_distribution():
    """The paper's own contact assumption (mesh at the pitch-line midpoint, seed eq. (9)) does not make our pitch and
    root stresses peak at mid-width either: the smooth Ritz field of the rim, not the contact model, sets the shape."""
    point = ring_distribution.stage_simulation("point")
    _, _, numbers = ring_distribution.distribution(point, quick=True)
    for line in ("pitch", "root"):
        assert not numbers["stress_along_width"][line]["peaks_mid_symmetric"]
        assert 0.3 <= numbers["stress_along_width"][line]["x_of_min_over_B"] <= 0.7
