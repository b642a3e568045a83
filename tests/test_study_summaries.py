"""The studies' summaries say only what their numbers show: each claim's verdict flips when the data flip it.

Every summary function is fed synthetic study data (built through the studies' own number functions where they
have them: thickness_numbers, pin_numbers, te_numbers, RingStress.numbers) in which one of the seed paper's claims
holds, then the same data changed so that it fails; the verdict of that claim, and the sentences that explain a
difference, follow. No model is built or run: these are tests of the report text, cheap by design.
"""

from __future__ import annotations

import re

import numpy as np
import pytest

from studies import fig5, pin_error, ring_stress, thickness, transmission_error_study
from studies.report_text import direction, partial_verdict, percent_change, relation, times, verdict


def claim_verdict(summary: str, title: str) -> str:
    """The verdict written after the claim whose bold title starts with ``title``."""
    match = re.search(r"^\* \*\*" + re.escape(title) + r"[^\n]*?\*\*[^\n]*? — (reproduced|partly reproduced|not reproduced)",
                      summary, re.MULTILINE)
    assert match, f"no verdict for the claim {title!r} in:\n{summary}"
    return match.group(1)


# ---------------------------------------------------------------------------------------- the words themselves
def test_report_words_follow_the_numbers():
    """Verdicts, directions, relations, ratios and percentages from the numbers, and bad arguments refused."""
    assert verdict(True) == "reproduced" and verdict(False) == "not reproduced"
    assert [partial_verdict(k, 3) for k in (0, 1, 3)] == ["not reproduced", "partly reproduced", "reproduced"]
    assert [direction(d, 0.01) for d in (0.02, -0.02, 0.005)] == ["rises", "falls", "does not change"]
    assert [relation(v, 1.0) for v in (1.1, 0.9, 1.0)] == ["above", "below", "equal to"]
    assert times(1.0, 4.0) == "4.0× lower" and times(3.0, 1.0) == "3.0× higher"
    assert percent_change(0.05, 0.09) == "44 % less" and percent_change(0.12, 0.1) == "20 % more"
    with pytest.raises(ValueError, match="holding"):
        partial_verdict(4, 3)
    with pytest.raises(ValueError, match="must both be > 0"):
        times(0.0, 1.0)


# ---------------------------------------------------------------------------------------- Fig. 10: thickness
def thickness_rows(curves: dict[str, tuple[float, ...]], rigid_offset: float = 0.001, ring_mode_hz: float = 400.0) -> list[dict]:
    """Rows of the thickness study: flexible curves per support over γ = 1.06, 1.18, 1.30; the rigid ring offset."""
    rows = []
    for ring in ("flexible", "rigid"):
        for support, curve in curves.items():
            for gamma, value in zip(thickness.GAMMA_QUICK, curve):
                flexible = ring == "flexible"
                rows.append({"support": support, "gamma": gamma, "ring": ring,
                             "load_sharing_coefficient": value + (0.0 if flexible else rigid_offset),
                             "ring_first_mode_hz": ring_mode_hz * gamma if flexible else None,
                             "ring_first_bending_mode_hz": 2 * ring_mode_hz * gamma if flexible else None,
                             "mesh_frequency_hz": 17.2, "periods": 1, "steps_per_period": 256,
                             "floquet_multiplier_max": 0.9})
    return rows


def thickness_summary(curves, **options) -> str:
    rows = thickness_rows(curves, **options)
    return thickness._summary(rows, thickness.thickness_numbers(rows), True, 1.0)


FLAT = (1.010, 1.011, 1.012)


def test_thickness_low_support_claim_follows_the_data():
    """Seed Fig. 10: "with low support stiffness the coefficient falls rapidly as γ grows". Flat data (our model's):
    not reproduced, with the explanation; a falling curve (−0.04 over γ): reproduced, without it."""
    flat = thickness_summary({"low": FLAT, "medium": FLAT, "high": FLAT})
    assert claim_verdict(flat, "Low support stiffness") == "not reproduced"
    assert "Why ours differs" in flat and "quasi-statically" in flat
    falling = thickness_summary({"low": (1.05, 1.03, 1.01), "medium": FLAT, "high": FLAT})
    assert claim_verdict(falling, "Low support stiffness") == "reproduced"
    assert "Why ours differs" not in falling and "ours falls, from 1.05000 to 1.01000" in falling


def test_thickness_stiff_supports_claim_follows_the_data():
    """Seed Fig. 10: "with medium and high support stiffness the coefficient hardly changes with γ": flat medium
    and high curves reproduce it; a medium curve rising by 0.02 does not. A ring whose lowest mode is near the
    mesh frequency is not called quasi-static."""
    assert claim_verdict(thickness_summary({"low": FLAT, "medium": FLAT, "high": FLAT}),
                         "Medium and high support stiffness") == "reproduced"
    steep = thickness_summary({"low": FLAT, "medium": (1.00, 1.01, 1.02), "high": FLAT})
    assert claim_verdict(steep, "Medium and high support stiffness") == "not reproduced"
    slow_ring = thickness_summary({"low": FLAT, "medium": FLAT, "high": FLAT}, ring_mode_hz=50.0)
    assert "Why ours differs" in slow_ring and "quasi-statically" not in slow_ring


# ---------------------------------------------------------------------------------------- Fig. 11: pin error
def pin_rows(rises: dict[tuple[str, str], float], base: dict[str, float] | None = None,
             peak_to_peak: tuple[float, float, float] = (0.01, 0.03, 0.035)) -> list[dict]:
    """Rows of the pin-error study at 0, 0.025 and 0.05 mm: each (ring, direction) rises linearly by its value."""
    base = base or {"rigid": 1.010, "flexible": 1.008}
    rows = []
    for (ring, label), rise in rises.items():
        for k, error in enumerate(pin_error.MISALIGNMENTS_QUICK):
            value = base[ring] + rise * k / 2
            rows.append({"ring": ring, "label": label, "error_m": error, "load_sharing_coefficient": value,
                         "dynamic_peak_to_peak": peak_to_peak[k], "dynamic_mean": value - 0.002})
    return rows


def pin_summary(rises, **options) -> str:
    return pin_error._summary(pin_error.pin_numbers(pin_rows(rises, **options)), True, (1, 256), 1.0)


OURS_PIN = {("rigid", "radial"): 1e-10, ("rigid", "tangential"): 0.09, ("rigid", "axial"): -1e-10,
            ("flexible", "radial"): 1e-10, ("flexible", "tangential"): 0.07, ("flexible", "axial"): 1e-10}


def test_pin_error_claims_follow_the_data():
    """Seed Fig. 11: misalignment raises the coefficient in all three directions, the tangential most, and the
    flexible ring shares the load better. Our model's pattern (only the tangential offset acts): partly reproduced,
    with the free-planet explanation; all three rising: reproduced, without it. Raising the flexible ring's
    coefficient above the rigid one flips "shares the load better"; a radial rise above the tangential one flips
    "the tangential has the largest effect"."""
    ours = pin_summary(OURS_PIN)
    assert claim_verdict(ours, "Misalignment raises") == "partly reproduced"
    assert "the planet turns freely on its pin" in ours and "radial and axial leave our coefficient unchanged" in ours
    assert claim_verdict(ours, "The tangential misalignment has the largest effect") == "reproduced"
    assert claim_verdict(ours, "The flexible ring shares the load better") == "reproduced"
    everywhere = pin_summary({**OURS_PIN, ("rigid", "radial"): 0.07, ("flexible", "radial"): 0.03,
                              ("rigid", "axial"): 0.016, ("flexible", "axial"): 0.005})
    assert claim_verdict(everywhere, "Misalignment raises") == "reproduced"
    assert "turns freely" not in everywhere
    radial_first = pin_summary({**OURS_PIN, ("rigid", "radial"): 0.12, ("flexible", "radial"): 0.1})
    assert claim_verdict(radial_first, "The tangential misalignment has the largest effect") == "not reproduced"
    worse = pin_summary(OURS_PIN, base={"rigid": 1.010, "flexible": 1.03})
    assert claim_verdict(worse, "The flexible ring shares the load better") == "not reproduced"


def test_pin_error_dynamic_claim_follows_the_histories():
    """"The dynamic coefficient grows and its amplitude increases": a peak-to-peak that grows mostly at the first
    step gets that explanation; one that shrinks gives "partly reproduced" and the static-shift explanation."""
    growing = pin_summary(OURS_PIN)
    assert claim_verdict(growing, "With growing tangential misalignment") == "reproduced"
    assert "mostly at the first step" in growing
    shrinking = pin_summary(OURS_PIN, peak_to_peak=(0.03, 0.02, 0.01))
    assert claim_verdict(shrinking, "With growing tangential misalignment") == "partly reproduced"
    assert "it does not increase" in shrinking and "mostly at the first step" not in shrinking


# ---------------------------------------------------------------------------------------- Fig. 12: transmission error
def te_numbers(curves: dict[str, tuple[float, ...]], tangential_pin: float = 0.02) -> dict:
    """te_numbers of curves over the quick amplitudes 0, 0.011, 0.022, 0.033, 0.05 mm, with the references."""
    rows = [{"ring": ring, "label": transmission_error_study.LABEL, "error_m": a, "load_sharing_coefficient": c,
             "dynamic_peak_to_peak": 0.01}
            for ring, curve in curves.items() for a, c in zip(transmission_error_study.AMPLITUDES_QUICK, curve)]
    numbers = transmission_error_study.te_numbers(rows)
    numbers["references"] = {"mismatch_m": 2.8e-5, "configured": 1.01, "static_offset": 1.015,
                             "tangential_pin": 1.01 + tangential_pin}
    for ring in transmission_error_study.RINGS:
        numbers[ring]["static_force_kN"] = 673.0
    return numbers


def te_summary(curves, **options) -> str:
    return transmission_error_study._summary(te_numbers(curves, **options), True, (1, 256), 1.0)


V_RIGID, V_FLEXIBLE = (1.030, 1.020, 1.010, 1.020, 1.037), (1.020, 1.015, 1.008, 1.013, 1.025)


def test_transmission_error_v_claim_follows_the_data():
    """Seed Fig. 12: the coefficient is lowest at 0.022 mm and rises on both sides. A V on both rings: reproduced,
    with the explanation of the V; on one ring: partly; a coefficient that only rises with the amplitude: not
    reproduced, without the V's explanation."""
    both = te_summary({"rigid": V_RIGID, "flexible": V_FLEXIBLE})
    assert claim_verdict(both, "The coefficient is lowest at 0.022 mm") == "reproduced"
    assert "(a V, since the coefficient is a maximum)" in both
    monotone = (1.01, 1.02, 1.03, 1.04, 1.05)
    one = te_summary({"rigid": V_RIGID, "flexible": monotone})
    assert claim_verdict(one, "The coefficient is lowest at 0.022 mm") == "partly reproduced"
    none = te_summary({"rigid": monotone, "flexible": tuple(c - 0.005 for c in monotone)})
    assert claim_verdict(none, "The coefficient is lowest at 0.022 mm") == "not reproduced"
    assert "a V, since" not in none


def test_transmission_error_sensitivity_and_depth_follow_the_data():
    """"The flexible ring is less sensitive": a smaller range on the flexible ring reproduces it (with the
    series-compliance explanation), a larger one does not. Our shallow V is called shallower than the paper's and
    explained; a V deeper than the paper's (0.24) is called deeper, without that explanation."""
    ours = te_summary({"rigid": V_RIGID, "flexible": V_FLEXIBLE})
    assert claim_verdict(ours, "The flexible ring is less sensitive") == "reproduced"
    assert "compliance adds to the meshes' in series" in ours
    assert "× shallower than the paper's" in ours and "only a small part of the mismatch" in ours
    wide = tuple(1.0 + 3 * (c - 1.0) for c in V_RIGID)
    flipped = te_summary({"rigid": V_FLEXIBLE, "flexible": wide})
    assert claim_verdict(flipped, "The flexible ring is less sensitive") == "not reproduced"
    assert "in series" not in flipped
    deep = te_summary({"rigid": (1.3, 1.2, 1.01, 1.2, 1.4), "flexible": V_FLEXIBLE})
    assert "× deeper than the paper's" in deep and "only a small part of the mismatch" not in deep


# ---------------------------------------------------------------------------------------- Fig. 6: ring stress
def ring_stress_summary(means_mpa: dict[str, float], harmonics: dict[int, float], nominal_pa: float = 3e6) -> str:
    """ring_stress._summary of synthetic midpoint stresses: mean per line plus the given harmonics [Pa] of f_m."""
    fm, periods, per_period = 17.2, 2, 64
    times_s = np.arange(periods * per_period) / (per_period * fm)
    stress = {line: means_mpa[line] * 1e6 + sum(a * np.cos(2 * np.pi * h * fm * times_s) for h, a in harmonics.items())
              for line in ring_stress.LINES}
    spectra = {line: ring_stress.amplitude_spectrum(stress[line], times_s[1], per_period) for line in ring_stress.LINES}
    force = 673e3 + 10 * sum(a * np.cos(2 * np.pi * h * fm * times_s) for h, a in harmonics.items())
    frequencies, force_amplitude, _ = ring_stress.amplitude_spectrum(force, times_s[1], per_period)
    data = ring_stress.RingStress(times_s, 1 / fm, periods, fm, stress, frequencies,
                                  {line: spectra[line][1] for line in ring_stress.LINES},
                                  {line: spectra[line][2] for line in ring_stress.LINES}, force, force_amplitude, 673e3)
    numbers = data.numbers()
    numbers.update(rim_section_stress_Pa=nominal_pa, ring_model="waves n ≤ 20",
                   ring_planet1_excitation={"stiffness_over_mean": [0.05, 0.01, 0.002], "transmission_error_m": [2.2e-5, 0, 0]},
                   stage={"planets": 5, "sun_teeth": 29, "ring_teeth": 91})
    return ring_stress._summary(data, numbers, nominal_pa, True)


def test_ring_stress_root_claim_follows_the_data():
    """Seed Fig. 6: root stress above pitch stress. Root above pitch: reproduced; below: not reproduced. The
    tip-circle sentence appears only when the tip carries the most."""
    root_high = ring_stress_summary({"pitch": 3.0, "root": 3.5, "tip": 4.0}, {1: 2e3, 2: 1e3})
    assert claim_verdict(root_high, "Root stress exceeds pitch stress") == "reproduced"
    assert "The tip circle (the ring's bore) carries more" in root_high
    root_low = ring_stress_summary({"pitch": 3.5, "root": 3.0, "tip": 2.0}, {1: 2e3, 2: 1e3})
    assert claim_verdict(root_low, "Root stress exceeds pitch stress") == "not reproduced"
    assert "carries more" not in root_low


def test_ring_stress_spectrum_and_magnitude_claims_follow_the_data():
    """Spectra dominated by f_m and 2 f_m: reproduced when those are the two largest lines; with 2 f_m and 3 f_m
    ahead, not reproduced, f_m called weaker and the phasing explanation given. Stresses of a few MPa are called
    lower than the paper's hundreds and of the order of the rim-section stress; stresses above the paper's are
    called higher, without the tooth-bending explanation."""
    led_by_fm = ring_stress_summary({"pitch": 3.0, "root": 3.5, "tip": 4.0}, {1: 2e3, 2: 1e3, 3: 1e2})
    assert claim_verdict(led_by_fm, "Spectra dominated by f_m and 2 f_m") == "reproduced"
    led_by_2fm = ring_stress_summary({"pitch": 3.0, "root": 3.5, "tip": 4.0}, {1: 1e2, 2: 2e3, 3: 1e3})
    assert claim_verdict(led_by_2fm, "Spectra dominated by f_m and 2 f_m") == "not reproduced"
    assert "f_m is weaker" in led_by_2fm and "phased as a translational pattern" in led_by_2fm
    assert "× lower than the paper's" in led_by_2fm and "of that order" in led_by_2fm
    assert "tooth's root bending stress" in led_by_2fm
    huge = ring_stress_summary({"pitch": 400.0, "root": 500.0, "tip": 600.0}, {1: 2e3, 2: 1e3})
    assert "× higher than the paper's" in huge and "tooth's root bending stress" not in huge


# ---------------------------------------------------------------------------------------- Fig. 5: rigid vs flexible ring
def fig5_metrics(rigid: tuple[float, float, float], flexible: tuple[float, float, float]) -> dict:
    """(ring–planet K_v, sun–planet K_v, load sharing) per ring."""
    return {ring: {"dynamic_factor": {"ring_planet": v[0], "sun_planet": v[1]},
                   "load_sharing": {"ring_planet": v[2], "sun_planet": v[2] - 0.001},
                   "static_mesh_force_N": {"ring_planet": 673e3, "sun_planet": 673e3}}
            for ring, v in (("rigid", rigid), ("flexible", flexible))}


def test_fig5_claims_follow_the_data():
    """Seed Fig. 5: the flexible ring lowers the ring–planet dynamic factor and the load-sharing coefficient, and
    the sun–planet dynamic factor rises slightly. The paper's pattern reproduces all three; the reverse pattern
    none. Dynamic factors closer to 1 than the paper's get the explanation; larger ones do not."""
    paper_like = fig5._summary(fig5_metrics((1.045, 1.010, 1.029), (1.020, 1.012, 1.013)))
    for title in ("The flexible ring lowers the ring–planet dynamic factor", "The flexible ring lowers the load-sharing",
                  "The sun–planet dynamic factor rises slightly"):
        assert claim_verdict(paper_like, title) == "reproduced", title
    assert "closer to 1 than the paper's" not in paper_like
    reverse = fig5._summary(fig5_metrics((1.010, 1.012, 1.013), (1.012, 1.010, 1.015)))
    for title in ("The flexible ring lowers the ring–planet dynamic factor", "The flexible ring lowers the load-sharing",
                  "The sun–planet dynamic factor rises slightly"):
        assert claim_verdict(reverse, title) == "not reproduced", title
    assert "closer to 1 than the paper's" in reverse and "it falls slightly" in reverse
    assert "The effect of the flexible ring is small here" in reverse


# ---------------------------------------------------------------------------------------- the printed torque
def printed_runs(steady_out_of_contact: float, deflection_over_error: float) -> tuple[dict, dict]:
    """(runs, linear) of the printed-torque study: both torques, both mesh types, five planets."""
    def mesh(ratio: float, dynamic_factor: float, steady: float) -> dict:
        return {"static_force_N": 7.8e3 * ratio * 28, "static_deflection_m": ratio * 22e-6, "transmission_error_m": 22e-6,
                "deflection_over_error": ratio, "out_of_contact_first_period": [0.3] * 5,
                "out_of_contact_transient": [0.01] * 5, "out_of_contact_steady": [steady] * 5,
                "dynamic_factor": dynamic_factor, "load_sharing": 1.01, "max_force_transient_over_static": 3.0,
                "min_deflection_steady_m": 1e-7 if steady == 0 else -1e-7, "deflection_fm_amplitude_m": 2e-7,
                "dynamic_force_N": 300.0 / ratio ** 0.5}

    def run(torque: float, ratio: float, dynamic_factor: float, steady: float) -> dict:
        return {"torque_Nm": torque, "period_s": 1 / 17.2, "steady_periods": 2, "settled_periods": 20, "settled_s": 1.2,
                "decay_ratio_per_period": 0.6, "decay_time_constant_s": 0.11, "last_loss_of_contact_s": 0.4,
                "whirl_at_fm_m": {"sun_lateral_m": 2e-5, "planet1_spin_times_base_radius_m": 1.5e-5,
                                  "sun_planet_phases": [0.0, 0.8, 0.6, 0.4, 0.2]},
                **{kind: mesh(ratio, dynamic_factor, steady) for kind in ("sun_planet", "ring_planet")}}

    runs = {"printed": run(-48_800.0, deflection_over_error, 1.04, steady_out_of_contact),
            "rated": run(-4.2105e6, 3.5, 1.01, 0.0)}
    linear = {label: {"dynamic_factor": {k: r[k]["dynamic_factor"] for k in ("sun_planet", "ring_planet")}}
              for label, r in runs.items()}
    return runs, linear


def test_printed_torque_implications_follow_the_data():
    """At the printed torque the static deflection lies below the error and contact is lost only in the start-up
    transient, which the "why the steady state keeps contact" bullet then explains. A run that also loses contact
    in the steady state says so and drops that bullet; a deflection above the error is "not confirmed"."""
    from studies import printed_torque

    kept = printed_torque._summary(*printed_runs(0.0, 0.04), True)
    assert "Static mesh deflection below the transmission error** — confirmed" in kept
    assert "**Loss of contact** — only in the start-up transient" in kept and "Why the steady state keeps contact" in kept
    assert "the error is 25× the static deflection" in kept
    lost = printed_torque._summary(*printed_runs(0.2, 0.04), True)
    assert "**Loss of contact** — in the start-up transient and in the steady state" in lost
    assert "Why the steady state keeps contact" not in lost
    stiff = printed_torque._summary(*printed_runs(0.0, 1.5), True)
    assert "Static mesh deflection below the transmission error** — not confirmed" in stiff


# ---------------------------------------------------------------------------------------- Figs. 7–9: ring distribution
def distribution_numbers(hump: bool, ends_high: bool) -> dict:
    """Numbers of the ring-distribution study: stress profiles along the width that peak at B/2 (``hump``) or dip
    there (ours); deformation profiles largest at the ends (``ends_high``, the paper's) or at B/2 (ours)."""
    from studies.ring_distribution import width_profile

    x = np.linspace(0.0, 0.505, 21)
    shape = np.sin(np.pi * x / x[-1])
    stress = (3e6 * (1 + 0.2 * shape)) if hump else (3e6 * (1.2 - 0.2 * shape))
    deformation = (60e-6 * (1.2 - 0.2 * shape)) if ends_high else (60e-6 * (1 + 0.2 * shape))
    components = {"s_r": -3e6, "s_theta": -2.5e6, "s_x": -2.8e6, "t_rx": 0.4e6, "t_thetax": 0.3e6, "von_mises": 0.5e6}
    displacements = {"u_r": 50e-6, "u_theta": 20e-6}
    history = {"max_at_t_over_T": 0.31, "min_at_t_over_T": 0.8, "relative_fluctuation": 0.01, "periodicity_error": 1e-6}
    return {
        "width_points": 21, "radius_points": 9, "radii_m": {"tip": 1.0275, "pitch": 1.0505, "root": 1.0792},
        "rim_mid_radius_m": 1.079,
        "stress_along_width": {line: width_profile(x, stress * k) for line, k in (("pitch", 1.0), ("root", 1.1), ("tip", 1.3))},
        "deformation_along_width": {line: width_profile(x, deformation * k) for line, k in (("pitch", 1.0), ("root", 0.9), ("tip", 1.1))},
        "surface": {"max_von_mises_Pa": 4e6, "max_von_mises_at": {"x_over_B": 0.5, "radius_m": 1.0275},
                    "max_deformation_m": 70e-6, "max_deformation_at": {"x_over_B": 0.5, "radius_m": 1.0275},
                    "share_above_250um": 0.0, "stress_grows_tip_to_root_share": 0.0,
                    "deformation_grows_root_to_tip_share": 0.8, "deformation_tip_above_root_share": 1.0,
                    "deformation_max_inside_bore_excess_m": 0.5e-6},
        "midpoint_max_von_mises_Pa": {"pitch": 3e6, "root": 3.3e6, "tip": 3.9e6},
        "midpoint_max_deformation_m": {"pitch": 60e-6, "root": 54e-6, "tip": 66e-6},
        "root_stress_exceeds_pitch": True, "deformation_grows_root_to_tip": True,
        "pitch_line_components_T2_Pa": {w: components for w in ("x=0", "x=B/2", "x=B")},
        "tip_displacement_components_T2_m": {w: displacements for w in ("x=0", "x=B/2", "x=B")},
        "time": {f"{name}_{line}": history for name in ("von_mises", "deformation") for line in ("pitch", "root", "tip")},
    }


def test_ring_distribution_claims_follow_the_data():
    """Seed Figs. 7–9: stress peaks at mid-width and falls symmetrically to both ends; deformation is largest at both
    ends. Our shapes (a dip at B/2 in stress, a bulge in deformation): not reproduced, with both explanations; the
    paper's shapes: reproduced, without them. The stress maximum at the tip circle (our annulus' bore) is explained
    only while the surface stress does not grow toward the root."""
    from studies import ring_distribution

    ours = ring_distribution._summary(distribution_numbers(hump=False, ends_high=False), True, None)
    assert claim_verdict(ours, "Stress peaks at mid-width") == "not reproduced"
    assert "Why: the mesh load is spread along the contact line" in ours
    assert claim_verdict(ours, "Maximum deformation at both ends") == "not reproduced"
    assert "the rim bulges outward" in ours
    assert "54.0 (root) < 60.0 (pitch) < 66.0 (tip) µm" in ours
    papers = ring_distribution._summary(distribution_numbers(hump=True, ends_high=True), True, None)
    assert claim_verdict(papers, "Stress peaks at mid-width") == "reproduced"
    assert claim_verdict(papers, "Maximum deformation at both ends") == "reproduced"
    assert "Why: the mesh load" not in papers and "bulges" not in papers
    assert claim_verdict(ours, "Periodic with the mesh period") == "partly reproduced"


# ---------------------------------------------------------------------------------------- Table 3
def test_table3_describes_the_lowest_modes_from_their_shares():
    """The summary names our lowest modes by type and the group that holds their strain energy, and says whether
    the sun shaft governs a mode (> 50 % of its strain energy) only as the shares show."""
    from studies import table3

    def rows(shaft_share: float) -> dict:
        modes = [{"frequency_hz": 32.8, "type": "rotational-axial", "multiplicity": 1, "strain_energy": {"supports": 0.97}},
                 {"frequency_hz": 60.9, "type": "translational-tilting", "multiplicity": 2, "strain_energy": {"supports": 0.95}},
                 {"frequency_hz": 60.9, "type": "translational-tilting", "multiplicity": 2, "strain_energy": {"supports": 0.95}},
                 {"frequency_hz": 115.5, "type": "rotational-axial", "multiplicity": 1,
                  "strain_energy": {"TimoshenkoShaft": shaft_share, "supports": 1 - shaft_share}}]
        return {"rigid": modes, "flexible": modes}

    lines = [[k + 1, 27, 31, 27, "32.8", "rotational-axial", "", "32.8", "rotational-axial", ""] for k in range(4)]
    governed = table3._summary(rows(0.93), lines)
    assert "Our lowest modes (rigid ring): 32.8 Hz rotational-axial, 97 % of its strain energy in the supports; " \
           "60.9 Hz translational-tilting (×2)" in governed
    assert "115.5 Hz rotational-axial mode (93 %), which it governs" in governed
    assert "governs none of them" in table3._summary(rows(0.2), lines)
    assert "not published" in governed
