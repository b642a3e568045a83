"""Study ``paper_reading``: every claim of the seed paper on its own reading of the model, on ours, and on the steps between.

The models are :func:`studies.paper_variants.variants`: our default 5-MW stage, the paper reading
(``five_mw_paper_reading``: the default with the four departures waves, measure, contact, torque), each departure
alone on the default ("default + d") and the paper reading with each one undone ("paper − d"). On each the study
measures the claims of seed §4 by the claim functions of the studies that own them:

* Table 3 (:func:`studies.table3.mode_rows`): the first ten non-zero frequencies, each within
  :data:`TABLE3_TOLERANCE` of the paper's "Present" column;
* Fig. 5 (:func:`studies.fig5.fig5_claims`): the flexible ring against the rigid ring on the same supports and torque;
  a change counts when it exceeds the harmonic-balance truncation error, measured as the difference of the numbers
  at H and H/2 harmonics;
* Fig. 6 (:class:`studies.ring_stress.RingStress`): the midpoint stress level (within a factor :data:`LEVEL_FACTOR`
  of 366 / 485 MPa), root above pitch, spectra led by f_m and 2 f_m;
* Figs. 7–9 (:func:`studies.ring_distribution.distribution_claims`) and the 316 µm maximum deformation;
* Fig. 10 (:func:`studies.thickness.thickness_claims`): γ sweeps per Table 4 support class, a rebuild per γ and
  support as the thickness study does;
* Fig. 11 (:func:`studies.pin_error.pin_error_claims`) and Fig. 12
  (:func:`studies.transmission_error_study.transmission_error_claims`): parameter sweeps of the built models.

Every steady state is the harmonic-balance periodic solution (:class:`components.planetary.steady_state.StageSteadyState`;
docs/numerics.md, §Frequency-domain steady state): the Fig. 5 differences of the paper reading are of order 1e-3, below
what the time-domain integration resolves at affordable steps. The model is linear in its mesh forces, which holds
only while every mesh stays in contact: each run's minimum mesh force over the period is recorded, and a claim whose
runs lose contact anywhere is reported as not decidable on that model (None), never as reproduced or not.

For each claim the departures that decide it: those that, alone on the default, give the paper reading's verdict
("sufficient"), and those that, undone on the paper reading, give the default's ("necessary"). The paper reading's
numbers are followed over G = Q within n = 1, and against the full (unreduced) n = 1 ring, to show what the
truncation itself does.
"""

from __future__ import annotations

import platform
import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

import numpy as np

from components.planetary import PlanetaryModel, SteadyState, load
from components.planetary.api import read_spec
from components.planetary.response import MESH_TYPES
from components.planetary.steady_state import StageSteadyState
from components.ring.recovery import RingRecovery, across_face_width
from gearsym.results import write_json_atomic, write_text_atomic
from studies.fig5 import fig5_claims
from studies.paper_variants import DEFAULT_CONFIG, DEPARTURE_TEXT, DEPARTURES, PAPER_CONFIG, Variant, variants
from studies.pin_error import DIRECTIONS, add_history_numbers, pin_error_claims, pin_numbers
from studies.printed_torque import PRINTED_TORQUE
from studies.registry import StudyReport
from studies.report_text import direction, percent_change
from studies.ring_distribution import distribution, distribution_claims
from studies.ring_stress import ring_stress
from studies.table3 import PAPER_TABLE3, mode_rows
from studies.thickness import PAPER_SUPPORTS, thickness_claims, thickness_numbers
from studies.transmission_error_study import LABEL as TE_LABEL
from studies.transmission_error_study import PARAMETER as TE_PARAMETER
from studies.transmission_error_study import transmission_error_claims, te_numbers

RINGS = ("rigid", "flexible")
#: The rated input torque of the default configuration [N·m] (components/planetary/configs/five_mw.toml).
RATED_TORQUE = -4.2105e6
#: Seed §4: Fig. 6 maxima [MPa], Fig. 9 maximum deformation [µm].
PAPER_STRESS_MPA = {"pitch": 366.0, "root": 485.0}
PAPER_DEFORMATION_UM = 316.0
#: Table 3 counts as reproduced when every one of the ten frequencies lies within this fraction of the paper's.
TABLE3_TOLERANCE = 0.10
#: A stress or deformation level counts as the paper's when within this factor of it (either way).
LEVEL_FACTOR = 2.0
#: The stated effect of the contact departure on the midpoint stress (pitch, root), measured in the time domain and
#: written in components/planetary/configs/five_mw_paper_reading.toml: on the paper reading, and on the default ring.
STATED_CONTACT_RATIO = {"paper": {"pitch": 1.8, "root": 1.6}, "default": {"pitch": 2.6, "root": 4.6}}
#: A departure's measured effect "exceeds its stated one" when the ratios differ by more than this fraction.
STATED_EFFECT_TOLERANCE = 0.10


@dataclass(frozen=True)
class Resolution:
    """What a run resolves: harmonics of the steady state, the sweeps' points, the G = Q orders within n = 1.

    ``fig10_full_ring``: whether Fig. 10 is swept on the variants with the default (n ≤ 40) ring too (a rebuild of
    ≈ 12 s per γ and support) or only on the single-wave ones (≈ 2 s); no ``gammas``: Fig. 10 on none.
    """

    quick: bool
    harmonics: int
    gammas: tuple[float, ...]
    misalignments: tuple[float, ...]
    amplitudes: tuple[float, ...]
    orders: tuple[int, ...]
    fig10_full_ring: bool


FULL = Resolution(False, 256, (1.06, 1.18, 1.30), (0.0, 1e-5, 2e-5, 3e-5, 4e-5, 5e-5),
                  (0.0, 1.1e-5, 2.2e-5, 3.3e-5, 5e-5), (3, 4, 5, 6, 8), True)
QUICK = Resolution(True, 128, (1.06, 1.30), (0.0, 5e-5), (0.0, 2.2e-5, 5e-5), (3, 4, 5), False)


# ------------------------------------------------------------------------------ steady states
class HarmonicRunner:
    """Harmonic-balance steady states of one built model (the balance set up once, solved per parameter set).

    Returned as the API's :class:`SteadyState`, so that the ring studies' post-processing applies unchanged; it stands
    for ``model.simulate(method="harmonic")`` until that method is registered in the API.
    """

    def __init__(self, model: PlanetaryModel, harmonics: int) -> None:
        self.model = model
        self.harmonics = harmonics
        self.balance = StageSteadyState(model.stage, model.model, harmonics)

    def state(self, values: Mapping[str, float]) -> SteadyState:
        """The steady state at ``values`` as the API's :class:`SteadyState` (one mesh period, method "harmonic")."""
        values = self.model.checked_values(values)
        start = time.perf_counter()
        response, steady = self.balance.solve(values)
        settings = {"harmonics": self.harmonics, "samples": steady.grid.samples}
        return SteadyState(self.model.spec, self.model.source, values, self.model.model.name, self.model.model.size,
                           "harmonic", settings, self.model.mesh_frequency(values), 1, response, self.model.stage,
                           {"total": time.perf_counter() - start})


def contact_margin(state: SteadyState) -> float:
    """min over the period, the planets and both mesh types of F / F̄: > 0 while every mesh stays in contact."""
    response = state.response
    return float(min(response.forces[kind].min() / response.static_force[kind] for kind in MESH_TYPES))


def gear_metrics(state: SteadyState) -> dict[str, Any]:
    """Dynamic factors and load sharing per mesh type, their larger load sharing, the contact margin."""
    response = state.response
    return {"dynamic_factor": dict(response.dynamic_factor), "load_sharing": dict(response.load_sharing),
            "load_sharing_coefficient": max(response.load_sharing.values()), "contact_margin": contact_margin(state)}


def fig5_numbers(runners: Mapping[str, HarmonicRunner], coarse: Mapping[str, HarmonicRunner],
                 values: Mapping[str, float]) -> dict[str, Any]:
    """Both rings' gear metrics at ``values`` and the truncation error: the largest change of K_v or the
    load-sharing coefficient from H/2 to H harmonics (an upper estimate of the error at H)."""
    metrics = {ring: gear_metrics(runners[ring].state(values)) for ring in RINGS}
    error = 0.0
    for ring in RINGS:
        half = gear_metrics(coarse[ring].state(values))
        for key in ("dynamic_factor", "load_sharing"):
            error = max(error, *(abs(half[key][k] - metrics[ring][key][k]) for k in MESH_TYPES))
    return {"metrics": metrics, "truncation_error": error,
            "contact_margin": min(m["contact_margin"] for m in metrics.values())}


def static_midpoint_stress(state: SteadyState) -> dict[str, float]:
    """The von Mises stress [Pa] of the static displacement q̄ alone at x = B/2 on the pitch line and the tooth root of
    planet 1's mesh: the part of the ring's load that the torque sets (the static mesh forces are linear in it)."""
    stage, record = state.stage, state.response.response
    ring = stage.ring
    columns = [record.coordinate_names.index(c.name) for c in ring.coordinates]
    q = record.static_displacement[columns][:, None]
    ring_values = {k: v for k, v in state.values.items() if k in {p.name for p in ring.parameters}}
    out = {}
    for line in ("pitch", "root"):
        x, theta, rbar = across_face_width(ring, state.fields.radii[line], stage.planet_angles[0], 3)
        out[line] = float(RingRecovery(ring, x, theta, rbar, ring_values).von_mises(q)[1, 0])
    return out


def ring_numbers(state: SteadyState, quick: bool) -> dict[str, Any]:
    """Figs. 6–9 on a flexible-ring steady state: the midpoint stress and its spectrum, the width and surface numbers,
    the static part of the midpoint stress."""
    _, _, numbers = distribution(state, quick)
    return {"stress": ring_stress(state).numbers(), "distribution": numbers, "static_stress_Pa": static_midpoint_stress(state),
            "contact_margin": contact_margin(state)}


# ------------------------------------------------------------------------------ sweeps (Figs. 10–12)
def parameter_sweep(runners: Mapping[str, HarmonicRunner], values: Mapping[str, float], parameters: Mapping[str, str],
                    errors: Sequence[float]) -> list[dict[str, Any]]:
    """Rows (ring, label, error, load-sharing coefficient, history) with ``parameters[label]`` = error, as
    :func:`studies.pin_error.pin_numbers` reads them; each row's contact margin beside."""
    rows = []
    for ring in RINGS:
        for label, parameter in parameters.items():
            for error in errors:
                state = runners[ring].state({**values, parameter: float(error)})
                rows.append({"ring": ring, "label": label, "error_m": float(error),
                             "load_sharing_coefficient": max(state.response.load_sharing.values()),
                             "load_sharing_history": {"ring_planet": state.response.load_sharing_history("ring_planet")},
                             "contact_margin": contact_margin(state)})
    add_history_numbers(rows)
    for r in rows:
        del r["load_sharing_history"]
    return rows


def thickness_rows(variant: Variant, values: Mapping[str, float], gammas: Sequence[float], harmonics: int,
                   built: dict[tuple, HarmonicRunner]) -> list[dict[str, Any]]:
    """Rows (support, γ, ring, coefficient, contact margin) of Fig. 10 on ``variant``: a build per (γ, support, ring),
    kept in ``built`` for the variants that differ from this one only in parameter values (the torque)."""
    rows = []
    for ring in RINGS:
        for support, (transverse, axial) in PAPER_SUPPORTS.items():
            for gamma in gammas:
                extra = {"ring.gamma": float(gamma), "ring.support_transverse": transverse, "ring.support_axial": axial}
                key = (variant.build, ring, support, float(gamma))
                if key not in built:
                    built[key] = HarmonicRunner(load(DEFAULT_CONFIG, variant.overrides(extra), ring=ring), harmonics)
                state = built[key].state(values)
                rows.append({"support": support, "gamma": float(gamma), "ring": ring,
                             "load_sharing_coefficient": max(state.response.load_sharing.values()),
                             "contact_margin": contact_margin(state)})
    return rows


def sweep_numbers(variant: Variant, runners: Mapping[str, HarmonicRunner], resolution: Resolution,
                  built: dict[tuple, HarmonicRunner]) -> dict[str, Any]:
    """Figs. 10–12 on one variant: the rows and each study's numbers (Fig. 10 None where the resolution skips it;
    ``built``: the Fig. 10 models already built, :func:`thickness_rows`)."""
    values = variant.values
    pin = parameter_sweep(runners, values, DIRECTIONS, resolution.misalignments)
    te = parameter_sweep(runners, values, {TE_LABEL: TE_PARAMETER}, resolution.amplitudes)
    out: dict[str, Any] = {"pin_error": {"rows": pin, "numbers": pin_numbers(pin)},
                           "transmission_error": {"rows": te, "numbers": te_numbers(te)}}
    if resolution.gammas and (variant.single_wave or resolution.fig10_full_ring):
        rows = thickness_rows(variant, values, resolution.gammas, resolution.harmonics, built)
        out["thickness"] = {"rows": rows, "numbers": thickness_numbers(rows)}
    else:
        out["thickness"] = None
    return out


# ------------------------------------------------------------------------------ one model
def measure_variant(variant: Variant, runners: Mapping[str, HarmonicRunner], coarse: Mapping[str, HarmonicRunner],
                    resolution: Resolution, built: dict[tuple, HarmonicRunner] | None = None) -> dict[str, Any]:
    """Every number of one variant on its built models (``runners``: per ring, at H; ``coarse``: at H/2; ``built``:
    the Fig. 10 models shared with the variants of the same build)."""
    start = time.perf_counter()
    values = variant.values
    flexible = runners["flexible"]
    modes = flexible.model.modes(values)
    groups, shares = modes.modes.group_share("strain")
    elastic = ~modes.modes.rigid
    ring_share = shares[elastic][:10, groups.index("ring")] if "ring" in groups else np.zeros(10)
    data = {"departures": list(variant.departures), "overrides": variant.overrides(), "values": values,
            "coordinates": flexible.model.model.size,
            "table3": mode_rows(modes, 10), "ring_strain_share_max": float(np.nanmax(ring_share)),
            "fig5": fig5_numbers(runners, coarse, values),
            "ring": ring_numbers(flexible.state(values), resolution.quick),
            **sweep_numbers(variant, runners, resolution, {} if built is None else built)}
    data["seconds"] = time.perf_counter() - start
    return data


def build_runners(build: tuple[str, ...], harmonics: int) -> tuple[dict[str, HarmonicRunner], dict[str, HarmonicRunner]]:
    """The rigid and flexible models of the build departures ``build``, with runners at H and H/2 harmonics."""
    overrides = Variant("build", build).overrides()
    models = {ring: load(DEFAULT_CONFIG, overrides, ring=ring) for ring in RINGS}
    return ({ring: HarmonicRunner(m, harmonics) for ring, m in models.items()},
            {ring: HarmonicRunner(m, harmonics // 2) for ring, m in models.items()})


def measure_all(resolution: Resolution, progress: bool = True) -> dict[str, dict[str, Any]]:
    """Every variant's numbers, the models built once per set of build departures (the torque is a value)."""
    groups: dict[tuple[str, ...], list[Variant]] = {}
    for v in variants():
        groups.setdefault(v.build, []).append(v)
    results = {}
    for build, members in groups.items():
        runners, coarse = build_runners(build, resolution.harmonics)
        built: dict[tuple, HarmonicRunner] = {}
        for v in members:
            results[v.name] = measure_variant(v, runners, coarse, resolution, built)
            if progress:
                print(f"{v.name}: {results[v.name]['seconds']:.0f} s", flush=True)
    return {v.name: results[v.name] for v in variants()}


# ------------------------------------------------------------------------------ the claims
def _table3_hits(data: Mapping[str, Any]) -> int:
    return sum(abs(r["frequency_hz"] / p[0] - 1) <= TABLE3_TOLERANCE for r, p in zip(data["table3"], PAPER_TABLE3))


def _within(value: float, reference: float) -> bool:
    return 1 / LEVEL_FACTOR <= value / reference <= LEVEL_FACTOR


def _in_contact(*margins: float) -> bool:
    return min(margins) > 0


def claim_verdicts(data: Mapping[str, Any]) -> dict[str, bool | None]:
    """Every claim's verdict on one variant's numbers: True, False, or None where its runs lose contact (or Fig. 10
    was not run at this resolution)."""
    fig5, ring = data["fig5"], data["ring"]
    stress, dist = ring["stress"], ring["distribution"]
    f5 = fig5_claims(fig5["metrics"], fig5["truncation_error"]) if _in_contact(fig5["contact_margin"]) else None
    ok_ring = _in_contact(ring["contact_margin"])
    d = distribution_claims(dist) if ok_ring else None
    out: dict[str, bool | None] = {"table3": _table3_hits(data) == len(PAPER_TABLE3)}
    for claim in ("ring_planet_lowered", "sun_planet_rises_slightly", "load_sharing_lowered"):
        out[f"fig5_{claim}"] = None if f5 is None else f5[claim]
    out["fig6_stress_level"] = (all(_within(stress[k]["max_von_mises_Pa"] / 1e6, v) for k, v in PAPER_STRESS_MPA.items())
                                if ok_ring else None)
    out["fig6_root_above_pitch"] = stress["root_exceeds_pitch"] if ok_ring else None
    out["fig6_spectra_fm_2fm"] = stress["spectra_dominated_by_fm_and_2fm"] if ok_ring else None
    for claim in ("stress_peaks_mid_width", "deformation_largest_at_ends", "stress_grows_tip_to_root",
                  "deformation_grows_root_to_tip"):
        out[f"fig7_9_{claim}"] = None if d is None else d[claim]
    out["fig9_deformation_level"] = (_within(dist["surface"]["max_deformation_m"] * 1e6, PAPER_DEFORMATION_UM)
                                     if ok_ring else None)
    sweeps = {"fig10": ("thickness", thickness_claims), "fig11": ("pin_error", pin_error_claims),
              "fig12": ("transmission_error", transmission_error_claims)}
    for figure, (key, claims) in sweeps.items():
        entry = data[key]
        verdicts = claims(entry["numbers"]) if entry is not None else None
        valid = entry is not None and _in_contact(*(r["contact_margin"] for r in entry["rows"]))
        for claim, holds in (verdicts or {}).items():
            out[f"{figure}_{claim}"] = bool(holds) if valid else None
        if verdicts is None:
            out.update({k: None for k in CLAIMS if k.startswith(figure)})
    return out


#: claim → the paper's statement (seed §4 and its conclusions).
CLAIMS: dict[str, str] = {
    "table3": "Table 3: first ten frequencies 27 … 237 Hz (present)",
    "fig5_ring_planet_lowered": "Fig. 5: the flexible ring lowers K_v ring–planet (1.045 → 1.020)",
    "fig5_sun_planet_rises_slightly": "Fig. 5: K_v sun–planet rises slightly",
    "fig5_load_sharing_lowered": "Fig. 5: the flexible ring lowers the load-sharing coefficient (1.029 → 1.0129)",
    "fig6_stress_level": "Fig. 6: 366 MPa (pitch) and 485 MPa (root) at the midpoints",
    "fig6_root_above_pitch": "Fig. 6: root stress above pitch stress",
    "fig6_spectra_fm_2fm": "Fig. 6: spectra led by f_m and 2 f_m",
    "fig7_9_stress_peaks_mid_width": "Fig. 7: stress peaks at mid-width, falling symmetrically to the ends",
    "fig7_9_deformation_largest_at_ends": "Fig. 8: deformation largest at both ends of the face",
    "fig7_9_stress_grows_tip_to_root": "Fig. 9: stress grows from the tooth tip to the root",
    "fig7_9_deformation_grows_root_to_tip": "Fig. 9: deformation grows from the root to the tip",
    "fig9_deformation_level": "Fig. 9: maximum deformation 316 µm",
    "fig10_stiff_supports_flat": "Fig. 10: on medium and high supports the coefficient hardly changes with γ",
    "fig10_low_support_falls_rapidly": "Fig. 10: on low supports the coefficient falls rapidly with γ",
    "fig11_raises_radial": "Fig. 11: radial pin misalignment raises the coefficient",
    "fig11_raises_tangential": "Fig. 11: tangential pin misalignment raises the coefficient",
    "fig11_raises_axial": "Fig. 11: axial pin misalignment raises the coefficient",
    "fig11_tangential_largest": "Fig. 11: the tangential misalignment matters most",
    "fig11_flexible_lower_everywhere": "Fig. 11: the flexible ring's coefficient is the lower everywhere",
    "fig11_dynamic_grows": "Fig. 11: the dynamic coefficient grows with tangential misalignment",
    "fig11_dynamic_amplitude_increases": "Fig. 11: its amplitude increases",
    "fig12_v_shaped_rigid": "Fig. 12: lowest at 0.022 mm, rising on both sides (rigid ring)",
    "fig12_v_shaped_flexible": "Fig. 12: lowest at 0.022 mm, rising on both sides (flexible ring)",
    "fig12_flexible_less_sensitive": "Fig. 12: the flexible ring is less sensitive to the error",
}


def shown(claim: str, data: Mapping[str, Any]) -> str:
    """The number behind ``claim`` on one variant, in words for the table."""
    fig5, stress, dist = data["fig5"]["metrics"], data["ring"]["stress"], data["ring"]["distribution"]
    if claim == "table3":
        return f"{_table3_hits(data)}/10 within {100 * TABLE3_TOLERANCE:.0f} %"
    if claim.startswith("fig5"):
        key = {"fig5_ring_planet_lowered": ("dynamic_factor", "ring_planet"),
               "fig5_sun_planet_rises_slightly": ("dynamic_factor", "sun_planet")}.get(claim)
        value = (lambda r: fig5[r][key[0]][key[1]]) if key else (lambda r: fig5[r]["load_sharing_coefficient"])
        return f"{value('rigid'):.5f} → {value('flexible'):.5f}"
    if claim.startswith("fig6"):
        if claim == "fig6_spectra_fm_2fm":
            return "harmonics " + ", ".join(f"{k} {[round(l['harmonic']) for l in stress[k]['lines'][:2]]}" for k in ("pitch", "root"))
        return " / ".join(f"{stress[k]['max_von_mises_Pa'] / 1e6:.3g}" for k in ("pitch", "root")) + " MPa (pitch / root)"
    if claim == "fig9_deformation_level":
        return f"{dist['surface']['max_deformation_m'] * 1e6:.3g} µm"
    if claim.startswith("fig7_9"):
        mid, mid_u = dist["midpoint_max_von_mises_Pa"], dist["midpoint_max_deformation_m"]
        if "stress_peaks" in claim:
            return "max at x/B " + " / ".join(f"{dist['stress_along_width'][k]['x_of_max_over_B']:.2f}" for k in ("pitch", "root", "tip"))
        if "ends" in claim:
            return "max at x/B " + " / ".join(f"{dist['deformation_along_width'][k]['x_of_max_over_B']:.2f}" for k in ("pitch", "tip"))
        if "stress_grows" in claim:
            return "tip / pitch / root " + " / ".join(f"{mid[k] / 1e6:.3g}" for k in ("tip", "pitch", "root")) + " MPa"
        return "root / pitch / tip " + " / ".join(f"{mid_u[k] * 1e6:.3g}" for k in ("root", "pitch", "tip")) + " µm"
    if claim.startswith("fig10"):
        if data["thickness"] is None:
            return "not run"
        flex = data["thickness"]["numbers"]["flexible"]
        return "spread " + " / ".join(f"{flex[s]['spread']:.4f}" for s in PAPER_SUPPORTS) + " (low / medium / high)"
    if claim.startswith("fig11"):
        n = data["pin_error"]["numbers"]
        return "rise " + " / ".join(f"{n['flexible'][d]['rise']:.4f}" for d in DIRECTIONS) + " (flexible: r / t / a)"
    n = data["transmission_error"]["numbers"]
    return (f"min at {n['rigid']['minimum_at_m'] * 1e3:.3f} / {n['flexible']['minimum_at_m'] * 1e3:.3f} mm, range "
            f"{n['rigid']['range']:.4f} / {n['flexible']['range']:.4f} (rigid / flexible)")


def deciding_departures(verdicts: Mapping[str, bool | None]) -> dict[str, Any]:
    """The paper reading's and the default's verdicts and the departures that decide a claim (module docstring)."""
    paper, default = verdicts["paper"], verdicts["default"]
    out = {"verdicts": dict(verdicts), "paper": paper, "default": default, "sufficient": [], "necessary": []}
    if paper is not None and default is not None and paper != default:
        out["sufficient"] = [d for d in DEPARTURES if verdicts[f"default + {d}"] == paper]
        out["necessary"] = [d for d in DEPARTURES if verdicts[f"paper − {d}"] == default]
    return out


def claim_table(results: Mapping[str, Mapping[str, Any]]) -> dict[str, dict[str, Any]]:
    """claim → its statement, the numbers shown on the paper reading and the default, verdicts and deciding departures."""
    verdicts = {name: claim_verdicts(data) for name, data in results.items()}
    table = {}
    for claim, statement in CLAIMS.items():
        entry = deciding_departures({name: v[claim] for name, v in verdicts.items()})
        entry.update({"statement": statement, "paper_number": shown(claim, results["paper"]),
                      "default_number": shown(claim, results["default"]),
                      "reproduced_on": [name for name, v in verdicts.items() if v[claim]]})
        table[claim] = entry
    return table


# ------------------------------------------------------------------------------ convergence within n = 1
def convergence(resolution: Resolution) -> list[dict[str, Any]]:
    """The paper reading's numbers over G = Q within n = 1, and at G = Q = 4 with the full (unreduced) ring."""
    paper = Variant("paper", DEPARTURES)
    rows = []
    for order, reduced in [(g, True) for g in resolution.orders] + [(4, False)]:
        start = time.perf_counter()
        spec, _ = read_spec(DEFAULT_CONFIG, paper.overrides({"ring.axial_order": order, "ring.radial_order": order}),
                            ring="flexible")
        unreduced = replace(spec.ring, cutoff=None, design=None, basis_tolerance=None)  # a box belongs to a reduction
        model = load(spec if reduced else replace(spec, ring=unreduced))
        state = HarmonicRunner(model, resolution.harmonics).state(paper.values)
        stress = ring_stress(state).numbers()
        surface = distribution(state, resolution.quick)[2]["surface"]
        rows.append({"order": order, "reduced": reduced, "coordinates": model.model.size,
                     "frequencies_hz": [r["frequency_hz"] for r in mode_rows(model.modes(paper.values), 10)],
                     **gear_metrics(state),
                     "stress_MPa": {k: stress[k]["max_von_mises_Pa"] / 1e6 for k in ("pitch", "root", "tip")},
                     "max_deformation_um": surface["max_deformation_m"] * 1e6,
                     "seconds": time.perf_counter() - start})
    return rows


# ------------------------------------------------------------------------------ what a departure does
def departure_effects(results: Mapping[str, Mapping[str, Any]]) -> dict[str, dict[str, dict[str, float]]]:
    """Per departure, on the default (default + d against default) and on the paper reading (paper against
    paper − d): the ratios of the midpoint stress maxima, of their static part (q̄ alone), means and peak-to-peaks,
    the static part's share of the maximum (without, with d), the ratio of the maximum deformation, and the ring's
    largest modal strain share (without, with d)."""
    out: dict[str, dict[str, dict[str, float]]] = {}
    for d in DEPARTURES:
        out[d] = {}
        for base, (with_d, without) in {"default": (f"default + {d}", "default"), "paper": ("paper", f"paper − {d}")}.items():
            a, b = results[with_d], results[without]
            sa, sb = a["ring"]["stress"], b["ring"]["stress"]
            entry = {}
            for line in ("pitch", "root"):
                entry[f"{line}_static_ratio"] = a["ring"]["static_stress_Pa"][line] / b["ring"]["static_stress_Pa"][line]
                entry[f"{line}_static_share"] = (b["ring"]["static_stress_Pa"][line] / sb[line]["max_von_mises_Pa"],
                                                 a["ring"]["static_stress_Pa"][line] / sa[line]["max_von_mises_Pa"])
                entry[f"{line}_max_ratio"] = sa[line]["max_von_mises_Pa"] / sb[line]["max_von_mises_Pa"]
                entry[f"{line}_mean_ratio"] = sa[line]["mean_von_mises_Pa"] / sb[line]["mean_von_mises_Pa"]
                entry[f"{line}_peak_to_peak_ratio"] = sa[line]["peak_to_peak_Pa"] / sb[line]["peak_to_peak_Pa"]
            entry["deformation_ratio"] = (a["ring"]["distribution"]["surface"]["max_deformation_m"]
                                          / b["ring"]["distribution"]["surface"]["max_deformation_m"])
            entry["ring_strain_share"] = (b["ring_strain_share_max"], a["ring_strain_share_max"])
            out[d][base] = entry
    return out


def stated_stress_ratio(departure: str, base: str) -> dict[str, float] | None:
    """The departure's stated effect on the midpoint stress maxima (pitch, root), or None where none is stated:
    the torque scales the static load by 48,800 / 4.2105e6; the contact's measured ratios (:data:`STATED_CONTACT_RATIO`)."""
    if departure == "torque":
        ratio = PRINTED_TORQUE / RATED_TORQUE
        return {"pitch": ratio, "root": ratio}
    if departure == "contact":
        return STATED_CONTACT_RATIO[base]
    return None


#: The static displacement "does not stress" the ring where its stress is below this share of the maximum.
NEGLIGIBLE_SHARE = 1e-6


def _torque_trace(effect: Mapping[str, Any], line: str, stated: float) -> str:
    """Why the torque moves the midpoint stress by other than the load's ratio: the static part and the dynamic part.

    In the linear model the static displacement is proportional to the torque; the dynamic part is excited by the
    mesh-stiffness variation acting on the static deflection (∝ torque) and by the transmission error (independent of
    it), so its ratio lies between the two when both act.
    """
    share, static = effect[f"{line}_static_share"], effect[f"{line}_static_ratio"]
    if max(share) < NEGLIGIBLE_SHARE:
        text = (f" The static displacement alone stresses the ring there by at most {100 * max(share):.1e} % of the "
                "maximum (the equal static loads of the planets have no part the ring's field takes): all of its stress is "
                "dynamic.")
    else:
        follows = abs(static / stated - 1) <= STATED_EFFECT_TOLERANCE
        text = (f" The stress of the static displacement alone changes by ×{static:.3g}"
                + (" (as the load)" if follows else "")
                + f", {100 * share[0]:.1f} % of the maximum at the rated torque and {100 * share[1]:.1f} % at the printed one.")
    p2p = effect[f"{line}_peak_to_peak_ratio"]
    if stated < p2p < 1:
        text += (f" The peak-to-peak changes by ×{p2p:.3g}, between the load's ×{stated:.3g} (the mesh-stiffness variation "
                 "acting on the static deflection) and ×1 (the transmission error, whose amplitude does not depend on the "
                 "torque): at the printed torque the transmission error's share of the excitation grows.")
    return text


def effect_sentences(effects: Mapping[str, Mapping[str, Mapping[str, float]]]) -> list[str]:
    """A sentence for every departure whose measured stress ratio departs from its stated one, with the load path."""
    out = []
    for d, bases in effects.items():
        for base, e in bases.items():
            stated = stated_stress_ratio(d, base)
            if stated is None:
                continue
            off = [line for line in ("pitch", "root")
                   if abs(e[f"{line}_max_ratio"] / stated[line] - 1) > STATED_EFFECT_TOLERANCE]
            if not off:
                continue
            line = off[0]
            text = (f"* **{d}** on the {'default' if base == 'default' else 'paper reading'}: the {line} midpoint stress "
                    f"changes by ×{e[f'{line}_max_ratio']:.3g}, stated ×{stated[line]:.3g}. Its time mean changes by "
                    f"×{e[f'{line}_mean_ratio']:.3g} and its peak-to-peak by ×{e[f'{line}_peak_to_peak_ratio']:.3g}")
            if d == "torque":
                text += "." + _torque_trace(e, line, stated[line])
            else:
                share = e["ring_strain_share"]
                text += (f"; the ring's largest modal strain share {direction(share[1] - share[0], 1e-3)} "
                         f"({share[0]:.3f} → {share[1]:.3f}).")
            out.append(text)
    return out


# ------------------------------------------------------------------------------ report
def _word(value: bool | None) -> str:
    return "not decidable (contact lost or not run)" if value is None else "reproduced" if value else "not reproduced"


def summary(results: Mapping[str, Mapping[str, Any]], table: Mapping[str, Mapping[str, Any]], rows: Sequence[Mapping[str, Any]],
            effects: Mapping[str, Any], resolution: Resolution, seconds: float) -> str:
    """The markdown report: the claim table, the numbers per model, the convergence within n = 1, the departures."""
    md = ["# The seed paper's claims on its own reading of the model", "",
          f"{'Quick' if resolution.quick else 'Full'} run: harmonic-balance steady state in {resolution.harmonics} harmonics "
          f"(the Fig. 5 change counts beyond the H/2 → H difference); models: the default `{DEFAULT_CONFIG}` with the "
          f"departures as overrides (`default + d`: one; `paper − d`: all but d; `paper` = `{PAPER_CONFIG}`).", "",
          "Departures: " + "; ".join(f"**{d}** — {DEPARTURE_TEXT[d]}" for d in DEPARTURES) + ".", "",
          "## Claim by claim", "",
          "| claim | paper reading | default | decided by (sufficient alone / necessary in the reading) | reproduced on |",
          "|:---|:---|:---|:---|:---|"]
    for entry in table.values():
        if entry["paper"] is None or entry["default"] is None or entry["paper"] == entry["default"]:
            decision = "—: the same verdict on both" if entry["paper"] == entry["default"] else "—"
        else:
            decision = f"{', '.join(entry['sufficient']) or 'none alone'} / {', '.join(entry['necessary']) or 'none alone'}"
        md.append(f"| {entry['statement']} | {_word(entry['paper'])}: {entry['paper_number']} | "
                  f"{_word(entry['default'])}: {entry['default_number']} | {decision} | "
                  f"{', '.join(entry['reproduced_on']) or 'none'} |")
    paper_yes = [e["statement"] for e in table.values() if e["paper"]]
    default_yes = [e["statement"] for e in table.values() if e["default"]]
    decidable = {base: sum(e[base] is not None for e in table.values()) for base in ("paper", "default")}
    md += ["", f"The paper reading reproduces {len(paper_yes)} of the {decidable['paper']} claims decidable on it, the "
           f"default {len(default_yes)} of {decidable['default']} (of {len(table)}); reproduced by the paper reading and "
           "not by the default: "
           + ("; ".join(e["statement"] for e in table.values() if e["paper"] and not e["default"]) or "none") + "."]
    md += ["", "## Numbers per model", "",
           "| model | coordinates | f₁…f₃ [Hz] | ring strain share (max, first ten) | K_v rp rigid → flex | K_v sp rigid → flex | "
           "LS rigid → flex | H/2 → H | min F/F̄ | σ pitch / root [MPa] | max \\|u\\| [µm] | s |",
           "|:---|---:|:---|---:|:---|:---|:---|---:|---:|:---|---:|---:|"]
    for name, d in results.items():
        m, s = d["fig5"]["metrics"], d["ring"]["stress"]
        lowest = ", ".join(f"{r['frequency_hz']:.1f}" for r in d["table3"][:3])
        md.append(
            f"| {name} | {d['coordinates']} | {lowest} | "
            f"{d['ring_strain_share_max']:.3f} | "
            + " | ".join(f"{m['rigid']['dynamic_factor'][k]:.5f} → {m['flexible']['dynamic_factor'][k]:.5f}"
                         for k in ("ring_planet", "sun_planet"))
            + f" | {m['rigid']['load_sharing_coefficient']:.5f} → {m['flexible']['load_sharing_coefficient']:.5f} | "
            f"{d['fig5']['truncation_error']:.1e} | {d['fig5']['contact_margin']:.3f} | "
            f"{s['pitch']['max_von_mises_Pa'] / 1e6:.4g} / {s['root']['max_von_mises_Pa'] / 1e6:.4g} | "
            f"{d['ring']['distribution']['surface']['max_deformation_m'] * 1e6:.4g} | {d['seconds']:.0f} |")
    md += ["", "## The paper reading over G = Q within n = 1", "",
           "| G = Q | ring | coordinates | f₁…f₅ [Hz] | K_v rp / sp (flex) | LS | σ pitch / root / tip [MPa] | max \\|u\\| [µm] |",
           "|---:|:---|---:|:---|:---|---:|:---|---:|"]
    for r in rows:
        md.append(f"| {r['order']} | {'reduced' if r['reduced'] else 'full'} | {r['coordinates']} | "
                  f"{', '.join(f'{f:.1f}' for f in r['frequencies_hz'][:5])} | "
                  f"{r['dynamic_factor']['ring_planet']:.5f} / {r['dynamic_factor']['sun_planet']:.5f} | "
                  f"{r['load_sharing_coefficient']:.5f} | "
                  + " / ".join(f"{r['stress_MPa'][k]:.4g}" for k in ("pitch", "root", "tip"))
                  + f" | {r['max_deformation_um']:.4g} |")
    md += ["", _convergence_sentence(rows)]
    md += ["", "## What each departure does to the ring's midpoint stress", "",
           "| departure | on | σ_max pitch, root | σ(q̄) pitch, root | σ mean pitch, root | σ peak-to-peak pitch, root | "
           "max \\|u\\| | stated |",
           "|:---|:---|:---|:---|:---|:---|---:|:---|"]
    for dep, bases in effects.items():
        for base, e in bases.items():
            stated = stated_stress_ratio(dep, base)
            md.append(f"| {dep} | {base} | ×{e['pitch_max_ratio']:.3g}, ×{e['root_max_ratio']:.3g} | "
                      f"{_static_ratio(e, 'pitch')}, {_static_ratio(e, 'root')} | "
                      f"×{e['pitch_mean_ratio']:.3g}, ×{e['root_mean_ratio']:.3g} | "
                      f"×{e['pitch_peak_to_peak_ratio']:.3g}, ×{e['root_peak_to_peak_ratio']:.3g} | ×{e['deformation_ratio']:.3g} | "
                      + (f"×{stated['pitch']:.3g}, ×{stated['root']:.3g}" if stated else "—") + " |")
    sentences = effect_sentences(effects)
    if sentences:
        md += ["", "Where the measured effect departs from the stated one:", ""] + sentences
    md += ["", f"Wall time: {seconds:.0f} s on {platform.machine()} ({platform.python_implementation()} "
           f"{platform.python_version()}), {'quick' if resolution.quick else 'full'} run."]
    return "\n".join(md) + "\n"


def _static_ratio(effect: Mapping[str, Any], line: str) -> str:
    """The static stress's ratio, or "≈ 0" where the static displacement does not stress the ring (with the departure,
    or on both models: then the ratio is one of round-off)."""
    without, with_d = effect[f"{line}_static_share"]
    if with_d < NEGLIGIBLE_SHARE:
        return "≈ 0 on both" if without < NEGLIGIBLE_SHARE else "→ ≈ 0"
    return f"×{effect[f'{line}_static_ratio']:.3g}"


def _convergence_sentence(rows: Sequence[Mapping[str, Any]]) -> str:
    """How much the paper reading's numbers move over the orders, and the reduction against the full ring."""
    reduced = [r for r in rows if r["reduced"]]
    full = next(r for r in rows if not r["reduced"])
    at4 = next((r for r in reduced if r["order"] == 4), reduced[-1])
    spread = {k: max(r["stress_MPa"][k] for r in reduced) / min(r["stress_MPa"][k] for r in reduced) for k in ("pitch", "root")}
    f1 = [r["frequencies_hz"][0] for r in reduced]
    return (f"Over G = Q = {reduced[0]['order']} … {reduced[-1]['order']} the midpoint stress changes by a factor "
            f"{spread['pitch']:.3g} (pitch) and {spread['root']:.3g} (root), the first frequency from {f1[0]:.2f} to "
            f"{f1[-1]:.2f} Hz, the load-sharing coefficient by {max(r['load_sharing_coefficient'] for r in reduced) - min(r['load_sharing_coefficient'] for r in reduced):.1e}. "
            f"The reduced ring at G = Q = 4 against the full one: pitch stress {at4['stress_MPa']['pitch']:.4g} against "
            f"{full['stress_MPa']['pitch']:.4g} MPa ({percent_change(at4['stress_MPa']['pitch'], full['stress_MPa']['pitch'])}), "
            f"K_v rp {at4['dynamic_factor']['ring_planet']:.5f} against {full['dynamic_factor']['ring_planet']:.5f}.")


def study_numbers(resolution: Resolution, progress: bool = True) -> dict[str, Any]:
    """Every number of the study: the models, the claim table, the convergence within n = 1, the departures."""
    results = measure_all(resolution, progress)
    return {"models": results, "claims": claim_table(results), "convergence": convergence(resolution),
            "departure_effects": departure_effects(results), "quick": resolution.quick}


def run(out: Path, quick: bool = False) -> StudyReport:
    """Measure every model and write paper_reading.json and paper_reading.md into ``out``."""
    start = time.perf_counter()
    resolution = QUICK if quick else FULL
    numbers = study_numbers(resolution)
    seconds = time.perf_counter() - start
    numbers["seconds"] = seconds
    numbers["machine"] = {"machine": platform.machine(), "python": platform.python_version()}
    text = summary(numbers["models"], numbers["claims"], numbers["convergence"], numbers["departure_effects"],
                   resolution, seconds)
    out.mkdir(parents=True, exist_ok=True)
    files = [write_json_atomic(out / "paper_reading.json", numbers), write_text_atomic(out / "paper_reading.md", text)]
    return StudyReport("paper_reading", text, files, numbers, seconds)
