"""Seed Figs. 7–9: the flexible ring's stress and deformation along the face width and over the tooth surface.

From the periodic steady state of the default 5-MW stage with the reduced flexible ring
(:meth:`components.planetary.PlanetaryModel.simulate`, two mesh periods) the von Mises stress and the deformation |u| are
recovered (:class:`components.ring.recovery.RingRecovery`) at planet 1's mesh:

* along the face width x ∈ [0, B] at the tooth tip (the bore R0), the pitch line and the tooth root, at every
  stored instant (Figs. 7 and 8: colour maps over time × width);
* on the "tooth surface", a grid of face width × radius from the tip circle to the root circle, at t = T/2
  (Fig. 9).

The paper's claims (seed §4): stress peaks at mid-width and falls symmetrically toward both ends, the root
stress above the pitch stress, and on the surface the stress grows from tip to root; deformation grows from
the root to the tip, is symmetric about mid-width and largest at both ends (316 µm); stress and deformation
are periodic with the mesh period, smallest at t = 0, T and largest at T/2, 3T/2. Each is measured on our
data (:func:`width_profile`), and the summary says what our model does where it differs and why. The full
run adds the paper's own contact assumption (the mesh acting at the pitch-line midpoint, its Eq. (9)) as a
second variant, to show whether the contact model is the cause.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from components.planetary.ring_fields import LINES, RingFields, ring_fields
from components.ring.recovery import RingRecovery
from components.planetary import SteadyState, load
from gearsym.results import write_csv_atomic, write_json_atomic, write_text_atomic
from studies.registry import StudyReport
from studies.report_text import partial_verdict, times, verdict
from studies.ring_figures import tooth_surface_figure, width_time_figure

#: Seed §4, Fig. 9: maximum deformation at both ends of the tooth top [µm]; maximum stress at the root midpoint [MPa].
PAPER_MAX_DEFORMATION_UM = 316.0
PAPER_MAX_ROOT_STRESS_MPA = 485.0
PERIODS = 2
#: Points across the face width and from the tip to the root circle (full, quick).
WIDTH_POINTS = {False: 41, True: 21}
RADIUS_POINTS = {False: 21, True: 9}
#: A profile "peaks at mid-width" if its maximum lies within this distance of B/2 (fraction of B) ...
MID_BAND = 0.1
#: ... and it is "symmetric" if max |f(x) − f(B − x)| / max f stays below this.
SYMMETRY_TOLERANCE = 0.05


def width_profile(x: np.ndarray, values: np.ndarray) -> dict:
    """Where a profile along the face width has its extremes, how symmetric it is and how it falls to the ends.

    ``x`` [m] equally spaced from 0 to B with an odd count (a point at B/2). Returns positions as fractions of B,
    ``mid_over_max`` and ``ends_over_max`` (ratios to the maximum), ``asymmetry`` = max |f(x) − f(B − x)| / max f,
    ``falls_to_ends``: non-increasing from the maximum outward to each end (one hump), and ``peaks_mid_symmetric``:
    the paper's shape (one hump whose top lies within ``MID_BAND`` of B/2, asymmetry within ``SYMMETRY_TOLERANCE``).
    """
    width = x[-1] - x[0]
    mid = len(x) // 2
    peak = float(values.max())
    top = int(np.argmax(values))
    left, right = values[: top + 1][::-1], values[top:]
    tolerance = 1e-9 * peak
    falls = bool(np.all(np.diff(left) <= tolerance) and np.all(np.diff(right) <= tolerance))
    data = {
        "x_of_max_over_B": float((x[np.argmax(values)] - x[0]) / width),
        "x_of_min_over_B": float((x[np.argmin(values)] - x[0]) / width),
        "max": peak, "min": float(values.min()), "mid": float(values[mid]),
        "mid_over_max": float(values[mid] / peak),
        "ends_over_max": float(0.5 * (values[0] + values[-1]) / peak),
        "asymmetry": float(np.abs(values - values[::-1]).max() / peak),
        "falls_to_ends": falls,
    }
    data["peaks_mid_symmetric"] = bool(abs(data["x_of_max_over_B"] - 0.5) <= MID_BAND and falls
                                       and data["asymmetry"] <= SYMMETRY_TOLERANCE)
    return data


@dataclass
class ToothSurface:
    """Stress [Pa] and deformation [m] on a grid (radius × face width) at one instant, with its stress components."""

    time: float
    x: np.ndarray
    radius: np.ndarray
    von_mises: np.ndarray
    deformation: np.ndarray
    stresses: dict[str, np.ndarray]
    displacements: dict[str, np.ndarray]


def tooth_surface(simulation: SteadyState, radii: dict[str, float], index: int, width_points: int,
                  radius_points: int) -> ToothSurface:
    """The ring's fields on face width × radius (tip circle to root circle) at planet 1's mesh, at output ``index``."""
    stage, response = simulation.stage, simulation.response.response
    ring = stage.ring
    names = response.coordinate_names
    columns = [names.index(c.name) for c in ring.coordinates]
    q = response.displacement[index, columns] + response.static_displacement[columns]
    ring_values = {k: v for k, v in simulation.values.items() if k in {p.name for p in ring.parameters}}
    x = np.linspace(0.0, ring.face_width(ring_values), width_points)
    radius = np.linspace(radii["tip"], radii["root"], radius_points)
    X, R = np.meshgrid(x, radius)
    recovery = RingRecovery(ring, X.ravel(), np.full(X.size, stage.planet_angles[0]), R.ravel() - ring.inner_radius,
                            ring_values)
    shape = X.shape
    return ToothSurface(
        float(response.times[index]), x, radius,
        recovery.von_mises(q).reshape(shape), recovery.deformation(q).reshape(shape),
        {k: v.reshape(shape) for k, v in recovery.stresses(q).items()},
        {k: v.reshape(shape) for k, v in recovery.displacements(q).items()},
    )


def _time_extremes(fields: RingFields, period: float) -> dict:
    """t/T (mod 1) of the maximum and minimum of each midpoint history, and the periodicity error."""
    out = {}
    tau = (fields.times - fields.times[0]) / period
    per = int(round(period / (fields.times[1] - fields.times[0])))
    for name in ("von_mises", "deformation"):
        for line in LINES:
            y = fields.midpoint(line, name)
            out[f"{name}_{line}"] = {
                "max_at_t_over_T": float(tau[np.argmax(y)] % 1.0), "min_at_t_over_T": float(tau[np.argmin(y)] % 1.0),
                "relative_fluctuation": float((y.max() - y.min()) / y.max()),
                "periodicity_error": float(np.abs(y[per:] - y[:-per]).max() / y.max()) if len(y) > per else float("nan"),
            }
    return out


def distribution(simulation: SteadyState, quick: bool) -> tuple[RingFields, ToothSurface, dict]:
    """The width–time fields, the T/2 tooth surface and every measured claim."""
    period = 1.0 / simulation.mesh_frequency_hz
    fields = ring_fields(simulation.stage, simulation.response.response, points=WIDTH_POINTS[quick],
                         values=simulation.values or None)
    tau = (fields.times - fields.times[0]) / period
    half = int(np.argmin(np.abs(tau - 0.5)))
    surface = tooth_surface(simulation, fields.radii, half, WIDTH_POINTS[quick], RADIUS_POINTS[quick])
    numbers: dict = {"period_s": period, "t_half_over_T": float(tau[half]), "width_points": len(fields.x),
                     "radius_points": len(surface.radius), "radii_m": dict(fields.radii)}
    # Figs. 7–8: the envelope (maximum over time at each x) of every line
    numbers["stress_along_width"] = {line: width_profile(fields.x, fields.von_mises[line].max(axis=0)) for line in LINES}
    numbers["deformation_along_width"] = {line: width_profile(fields.x, fields.deformation[line].max(axis=0)) for line in LINES}
    numbers["time"] = _time_extremes(fields, period)
    mid = {line: float(fields.midpoint(line).max()) for line in LINES}
    mid_u = {line: float(fields.midpoint(line, "deformation").max()) for line in LINES}
    numbers["midpoint_max_von_mises_Pa"] = mid
    numbers["midpoint_max_deformation_m"] = mid_u
    numbers["root_stress_exceeds_pitch"] = mid["root"] > mid["pitch"]
    numbers["deformation_grows_root_to_tip"] = mid_u["root"] < mid_u["pitch"] < mid_u["tip"]
    # Fig. 9: the tooth surface at T/2, rows from the tip (row 0) to the root (last row)
    s, u = surface.von_mises, surface.deformation
    centre = len(surface.x) // 2
    numbers["surface"] = {
        "max_von_mises_Pa": float(s.max()),
        "max_von_mises_at": {"x_over_B": float(surface.x[np.unravel_index(s.argmax(), s.shape)[1]] / surface.x[-1]),
                             "radius_m": float(surface.radius[np.unravel_index(s.argmax(), s.shape)[0]])},
        "max_deformation_m": float(u.max()),
        "max_deformation_at": {"x_over_B": float(surface.x[np.unravel_index(u.argmax(), u.shape)[1]] / surface.x[-1]),
                               "radius_m": float(surface.radius[np.unravel_index(u.argmax(), u.shape)[0]])},
        "share_above_250um": float((u > 250e-6).mean()),
        # per column (x): does the field change monotonically from the tip to the root?
        "stress_grows_tip_to_root_share": float(np.mean(np.all(np.diff(s, axis=0) >= 0, axis=0))),
        "deformation_grows_root_to_tip_share": float(np.mean(np.all(np.diff(u, axis=0) <= 0, axis=0))),
        "deformation_tip_above_root_share": float(np.mean(u[0] > u[-1])),
        "deformation_max_inside_bore_excess_m": float((u.max(axis=0) - u[0]).max()),
        "stress_along_width_at_root": width_profile(surface.x, s[-1]),
        "deformation_along_width_at_tip": width_profile(surface.x, u[0]),
    }
    # What the stress is made of at the pitch line (mid-width and the two ends) and where the displacement goes
    pitch_row = int(np.argmin(np.abs(surface.radius - fields.radii["pitch"])))
    numbers["pitch_line_components_T2_Pa"] = {
        where: {k: float(v[pitch_row, j]) for k, v in surface.stresses.items()}
        | {"mean_stress": float(sum(surface.stresses[k][pitch_row, j] for k in ("s_r", "s_theta", "s_x")) / 3),
           "von_mises": float(s[pitch_row, j])}
        for where, j in (("x=0", 0), ("x=B/2", centre), ("x=B", -1))
    }
    numbers["tip_displacement_components_T2_m"] = {
        where: {k: float(v[0, j]) for k, v in surface.displacements.items()}
        for where, j in (("x=0", 0), ("x=B/2", centre), ("x=B", -1))
    }
    return fields, surface, numbers


def _profile_row(label: str, p: dict, scale: float) -> str:
    return (f"| {label} | {p['max'] * scale:.2f} | {p['x_of_max_over_B']:.2f} | {p['mid'] * scale:.2f} | "
            f"{p['ends_over_max']:.2f} | {p['x_of_min_over_B']:.2f} | {p['asymmetry']:.3f} | {'yes' if p['peaks_mid_symmetric'] else 'no'} |")


#: "Periodic": a period-to-period difference below this share of the maximum. "Varies by only": below this share.
PERIODICITY_TOLERANCE, SMALL_FLUCTUATION = 1e-3, 0.05
#: A time of a maximum or minimum "at" t/T = a: within this of a (mod 1).
PHASE_TOLERANCE = 0.05


def _near_mid(x_over_b: float) -> bool:
    return abs(x_over_b - 0.5) <= MID_BAND


def _at_phase(t_over_t: float, phase: float) -> bool:
    return min(abs(t_over_t - phase) % 1.0, 1 - abs(t_over_t - phase) % 1.0) <= PHASE_TOLERANCE


def _order(values: dict[str, float], lines: tuple[str, ...], scale: float) -> str:
    """``a (root) < b (pitch) > c (tip)``: the values in the order of ``lines`` with the true relation signs."""
    text = f"{values[lines[0]] * scale:.1f} ({lines[0]})"
    for before, line in zip(lines, lines[1:]):
        sign = "<" if values[before] < values[line] else ">" if values[before] > values[line] else "="
        text += f" {sign} {values[line] * scale:.1f} ({line})"
    return text


#: The deformation is "largest at the ends" where its maximum lies farther than this from B/2 (fraction of B).
END_DISTANCE = 0.4


def stress_peak_lines(numbers: dict) -> list[str]:
    """The tooth lines whose stress along the width peaks at mid-width and falls symmetrically (:func:`width_profile`)."""
    return [line for line in ("pitch", "root", "tip") if numbers["stress_along_width"][line]["peaks_mid_symmetric"]]


def deformation_end_lines(numbers: dict) -> list[str]:
    """The lines (pitch, tip) whose deformation along the width is largest at an end of the face (:data:`END_DISTANCE`)."""
    return [line for line in ("pitch", "tip")
            if abs(numbers["deformation_along_width"][line]["x_of_max_over_B"] - 0.5) > END_DISTANCE]


def distribution_claims(numbers: dict) -> dict[str, bool]:
    """The verdicts of seed Figs. 7–9's claims on the numbers of :func:`distribution`.

    ``stress_peaks_mid_width`` (Fig. 7): on the tip, pitch and root lines the stress peaks at mid-width and falls
    symmetrically to the ends; ``root_stress_exceeds_pitch``: at the midpoints; ``stress_grows_tip_to_root`` (Fig. 9): on
    the T/2 surface monotonically in most columns x; ``deformation_grows_root_to_tip``: at the midpoints;
    ``deformation_largest_at_ends`` (Fig. 8): on the pitch and tip lines.
    """
    return {"stress_peaks_mid_width": len(stress_peak_lines(numbers)) == 3,
            "root_stress_exceeds_pitch": bool(numbers["root_stress_exceeds_pitch"]),
            "stress_grows_tip_to_root": numbers["surface"]["stress_grows_tip_to_root_share"] > 0.5,
            "deformation_grows_root_to_tip": bool(numbers["deformation_grows_root_to_tip"]),
            "deformation_largest_at_ends": len(deformation_end_lines(numbers)) == 2}


def _claims(numbers: dict, point: dict | None) -> list[str]:
    """The bullets of "The paper's claims on our data": verdicts, descriptions and explanations from the numbers."""
    sw, dw, surf = numbers["stress_along_width"], numbers["deformation_along_width"], numbers["surface"]
    mid, mid_u = numbers["midpoint_max_von_mises_Pa"], numbers["midpoint_max_deformation_m"]
    comp, disp, history = numbers["pitch_line_components_T2_Pa"], numbers["tip_displacement_components_T2_m"], numbers["time"]
    out = []
    claims = distribution_claims(numbers)
    peaks = stress_peak_lines(numbers)
    status = partial_verdict(len(peaks), 3)
    if 0 < len(peaks) < 3:
        status = f"reproduced only on the {', '.join(peaks)}"
    pitch_valley = _near_mid(sw["pitch"]["x_of_min_over_B"]) and sw["pitch"]["ends_over_max"] > sw["pitch"]["mid_over_max"]
    text = (f"* **Stress peaks at mid-width and falls symmetrically toward both ends** — {status}: on the pitch line the "
            f"stress is {'lowest near mid-width' if pitch_valley else 'lowest'} (minimum at x/B = "
            f"{sw['pitch']['x_of_min_over_B']:.2f}, {sw['pitch']['mid'] / 1e6:.2f} MPa at B/2)"
            + (" and rises toward the ends" if pitch_valley else "")
            + f" ({sw['pitch']['ends_over_max']:.2f} of its maximum on average at x = 0 and B, maximum at x/B = "
            f"{sw['pitch']['x_of_max_over_B']:.2f}); the root has its minimum at x/B = {sw['root']['x_of_min_over_B']:.2f}; the "
            f"tip circle (the bore) has its maximum at x/B = {sw['tip']['x_of_max_over_B']:.2f} (asymmetry "
            f"{sw['tip']['asymmetry']:.2f}")
    text += ("; the mesh is helical, its contact line runs diagonally and its force has an axial component)."
             if sw["tip"]["asymmetry"] > SYMMETRY_TOLERANCE else ").")
    if not peaks and pitch_valley:
        text += (" Why: the mesh load is spread along the contact line over the whole width, not concentrated at B/2, and "
                 "the ring is held only by the boundary springs on its end faces (seed eq. (4), Table 4). At the pitch line "
                 "under the load the state is nearly hydrostatic compression (σ_r, σ_θ, σ_x = "
                 f"{comp['x=B/2']['s_r'] / 1e6:.1f}, {comp['x=B/2']['s_theta'] / 1e6:.1f}, {comp['x=B/2']['s_x'] / 1e6:.1f} MPa "
                 f"at B/2, T/2), whose von Mises stress is small ({comp['x=B/2']['von_mises'] / 1e6:.1f} MPa); toward the end "
                 f"faces σ_x relaxes and the shear of the load's path into the end supports grows (τ_rx = "
                 f"{comp['x=0']['t_rx'] / 1e6:.1f} / {comp['x=B']['t_rx'] / 1e6:.1f} MPa, τ_θx = "
                 f"{comp['x=0']['t_thetax'] / 1e6:.1f} / {comp['x=B']['t_thetax'] / 1e6:.1f} MPa at x = 0 / B), so σ_vM rises "
                 "there. The teeth, where a point load at B/2 would bend a beam-like tooth most at mid-width, are not "
                 "modelled (see ring_stress).")
    out.append(text)
    if point is not None:
        ps = point["stress_along_width"]
        same = not any(ps[line]["peaks_mid_symmetric"] for line in ("pitch", "root")) and not peaks
        out.append(
            f"  With the paper's point contact at x = B/2 (its eq. (9); full run) the picture is "
            f"{'the same' if same else 'different'}: pitch minimum at x/B = {ps['pitch']['x_of_min_over_B']:.2f}, root minimum "
            f"at x/B = {ps['root']['x_of_min_over_B']:.2f}, tip maximum at x/B = {ps['tip']['x_of_max_over_B']:.2f} (asymmetry "
            f"{ps['tip']['asymmetry']:.2f}); max σ_vM pitch / root / tip {ps['pitch']['max'] / 1e6:.2f} / "
            f"{ps['root']['max'] / 1e6:.2f} / {ps['tip']['max'] / 1e6:.2f} MPa."
            + (" The contact model is therefore not what makes our distribution differ: the smooth Ritz field of the rim "
               "cannot concentrate stress under a load." if same else ""))
    out.append(f"* **Root stress above pitch stress** — {verdict(claims['root_stress_exceeds_pitch'])} at the midpoints "
               f"({mid['root'] / 1e6:.2f} vs {mid['pitch'] / 1e6:.2f} MPa).")
    grows = claims["stress_grows_tip_to_root"]
    text = (f"* **On the surface the stress grows from the tip to the root** (criterion: monotonically in most columns x) — "
            f"{verdict(grows)}: it does so in {100 * surf['stress_grows_tip_to_root_share']:.0f} % of the columns")
    if not grows and mid["tip"] > mid["root"]:
        text += (f"; ours is largest at the tip circle ({mid['tip'] / 1e6:.2f} MPa at B/2), the bore of our annulus, where the "
                 "rim's hoop bending stress is greatest; it falls toward the root circle, which lies at mid-thickness of the "
                 f"rim ({numbers['radii_m']['root'] * 1e3:.1f} mm against a mid-radius of the annulus of "
                 f"{numbers['rim_mid_radius_m'] * 1e3:.1f} mm), near the rim's neutral surface. In a toothed ring the tip is "
                 "the free end of a tooth (no bending stress) and the root its clamped section; our ring has no teeth.")
    else:
        text += "."
    out.append(text)
    share = surf["deformation_grows_root_to_tip_share"]
    text = (f"* **Deformation grows from the root to the tip** — {verdict(claims['deformation_grows_root_to_tip'])}: at "
            f"x = B/2 {_order(mid_u, ('root', 'pitch', 'tip'), 1e6)} µm, and on the T/2 surface the tip exceeds the root in "
            f"{100 * surf['deformation_tip_above_root_share']:.0f} % of the columns x; |u| grows monotonically from root to "
            f"tip in {100 * share:.0f} % of them")
    if share < 1 and surf["deformation_max_inside_bore_excess_m"] > 0:
        text += (f", elsewhere it has a maximum just inside the bore, at most "
                 f"{surf['deformation_max_inside_bore_excess_m'] * 1e6:.2f} µm above the tip value")
    out.append(text + ".")
    ends = deformation_end_lines(numbers)
    bulges = _near_mid(dw["pitch"]["x_of_max_over_B"]) and _near_mid(dw["tip"]["x_of_max_over_B"])
    symmetric = dw["tip"]["asymmetry"] <= SYMMETRY_TOLERANCE
    text = (f"* **Maximum deformation at both ends of the face, symmetric about B/2** — {verdict(claims['deformation_largest_at_ends'])}: ours is "
            f"largest at pitch x/B = {dw['pitch']['x_of_max_over_B']:.2f}, tip x/B = {dw['tip']['x_of_max_over_B']:.2f}"
            f"{' (mid-width)' if bulges else ''}, {dw['tip']['ends_over_max']:.2f} of the maximum at the ends, "
            f"{'nearly symmetric' if symmetric else 'not symmetric'} (asymmetry {dw['tip']['asymmetry']:.3f}).")
    if len(ends) < 2 and bulges:
        text += (" Why: the end faces are where the ring is held (the boundary springs), so they move least; between them "
                 "the rim bulges outward under the planet's radial push like a beam between two supports (u_r = "
                 f"{disp['x=0']['u_r'] * 1e6:.1f} / {disp['x=B/2']['u_r'] * 1e6:.1f} / {disp['x=B']['u_r'] * 1e6:.1f} µm at "
                 "x = 0 / B/2 / B on the tip circle at T/2), on top of a nearly uniform tangential wind-up on the supports "
                 f"(u_θ = {disp['x=B/2']['u_theta'] * 1e6:.1f} µm). The paper's maximum at the ends, where its boundary springs "
                 "also act, is not explained by its equations.")
    text += (f" Its {PAPER_MAX_DEFORMATION_UM:.0f} µm is "
             f"{times(PAPER_MAX_DEFORMATION_UM, surf['max_deformation_m'] * 1e6, ('above', 'below'))} our maximum.")
    out.append(text)
    st = history["von_mises_pitch"]
    periodic = st["periodicity_error"] < PERIODICITY_TOLERANCE
    phase = _at_phase(st["max_at_t_over_T"], 0.5) and _at_phase(st["min_at_t_over_T"], 0.0)
    small = st["relative_fluctuation"] < SMALL_FLUCTUATION
    out.append(
        f"* **Periodic with the mesh period, smallest at 0 and T, largest at T/2 and 3T/2** — "
        f"{partial_verdict(periodic + phase, 2)}: periodic {'to' if periodic else 'only to'} a period-to-period difference "
        f"of {st['periodicity_error']:.1e} of the maximum; the pitch midpoint stress is largest at t/T = "
        f"{st['max_at_t_over_T']:.2f} and smallest at t/T = {st['min_at_t_over_T']:.2f} of each period"
        + ("" if phase else " (t = 0: planet 1's mesh phase zero; the paper does not define its time origin)")
        + f" and varies by {'only ' if small else ''}{100 * st['relative_fluctuation']:.1f} % (deformation "
        f"{100 * history['deformation_pitch']['relative_fluctuation']:.1f} %)"
        + (", since the static load dominates." if small else "."))
    return out


def _summary(numbers: dict, quick: bool, point: dict | None) -> str:
    """The study's markdown: the width profiles, the T/2 surface, and each claim of the paper with its verdict."""
    sw, dw, surf = numbers["stress_along_width"], numbers["deformation_along_width"], numbers["surface"]
    header = ["| line | max [{u}] | at x/B | at B/2 [{u}] | ends / max | min at x/B | asymmetry | peaks at B/2, symmetric |",
              "|:---|---:|---:|---:|---:|---:|---:|:---|"]
    md = ["# Figs. 7–9: ring stress and deformation along the face width and over the tooth surface", "",
          f"Default 5-MW stage (rated torque, reduced flexible ring, contact averaged along the contact line), periodic steady "
          f"state over {PERIODS} mesh periods, read at planet 1's mesh; {numbers['width_points']} points across the face width, "
          f"{numbers['radius_points']} from the tip to the root circle.{' Quick resolution.' if quick else ''}", "",
          "## Along the face width (maximum over time at each x; Figs. 7 and 8)", "",
          "von Mises stress:", "", header[0].format(u="MPa"), header[1]]
    md += [_profile_row(line, sw[line], 1e-6) for line in ("pitch", "root", "tip")]
    md += ["", "Deformation |u|:", "", header[0].format(u="µm"), header[1]]
    md += [_profile_row(line, dw[line], 1e6) for line in ("pitch", "tip", "root")]
    md += ["", "## Tooth surface at t = T/2 (Fig. 9)", "",
           f"* max σ_vM {surf['max_von_mises_Pa'] / 1e6:.2f} MPa at x/B = {surf['max_von_mises_at']['x_over_B']:.2f}, "
           f"r = {surf['max_von_mises_at']['radius_m'] * 1e3:.1f} mm (tip {numbers['radii_m']['tip'] * 1e3:.1f}, pitch "
           f"{numbers['radii_m']['pitch'] * 1e3:.1f}, root {numbers['radii_m']['root'] * 1e3:.1f} mm); paper 485 MPa at the root midpoint;",
           f"* max |u| {surf['max_deformation_m'] * 1e6:.1f} µm at x/B = {surf['max_deformation_at']['x_over_B']:.2f}, "
           f"r = {surf['max_deformation_at']['radius_m'] * 1e3:.1f} mm; paper 316 µm at both ends of the tooth top, "
           f"> 250 µm on about 25 % of the surface (ours: {100 * surf['share_above_250um']:.0f} %);",
           f"* stress grows monotonically from tip to root in {100 * surf['stress_grows_tip_to_root_share']:.0f} % of the "
           f"columns x; deformation grows monotonically from root to tip in {100 * surf['deformation_grows_root_to_tip_share']:.0f} %.",
           "", "## The paper's claims on our data", ""]
    md += _claims(numbers, point)
    md += ["", "Files: ring_width_time.csv (time × width × line), tooth_surface_T2.csv (face width × radius at T/2), "
           "ring_distribution.json (every number above), fig7_stress_width_time.png, fig8_deformation_width_time.png "
           "(and *_fluctuation_width_time.png: the same with each point's time mean removed), fig9_tooth_surface.png."]
    return "\n".join(md)


def report(simulation: SteadyState, out: Path, quick: bool = False, start: float | None = None,
           point_contact: SteadyState | None = None) -> StudyReport:
    """Write the data, figures and summary for a flexible-ring simulation (``run`` builds it)."""
    start = time.perf_counter() if start is None else start
    fields, surface, numbers = distribution(simulation, quick)
    ring = simulation.stage.ring
    numbers["rim_mid_radius_m"] = ring.inner_radius + 0.5 * ring.thickness(simulation.values or None)
    period = numbers["period_s"]
    tau = (fields.times - fields.times[0]) / period
    rows = ([float(t), float(tt), line, float(xx), float(fields.von_mises[line][i, j]), float(fields.deformation[line][i, j])]
            for line in LINES for i, (t, tt) in enumerate(zip(fields.times, tau)) for j, xx in enumerate(fields.x))
    files = [write_csv_atomic(out / "ring_width_time.csv",
                              ["time_s", "t_over_T", "line", "x_m", "von_mises_Pa", "deformation_m"], rows)]
    X, R = np.meshgrid(surface.x, surface.radius)
    rows = np.column_stack([X.ravel(), R.ravel(), R.ravel() - ring.inner_radius, surface.von_mises.ravel(),
                            surface.deformation.ravel()]
                           + [surface.stresses[k].ravel() for k in surface.stresses]
                           + [surface.displacements[k].ravel() for k in surface.displacements])
    header = (["x_m", "radius_m", "rbar_m", "von_mises_Pa", "deformation_m"] + [f"{k}_Pa" for k in surface.stresses]
              + [f"{k}_m" for k in surface.displacements])
    files.append(write_csv_atomic(out / "tooth_surface_T2.csv", header, (list(map(float, r)) for r in rows)))
    files.append(width_time_figure(fields.times, fields.x, {line: fields.von_mises[line] for line in ("pitch", "root", "tip")},
                                   out / "fig7_stress_width_time.png", period=period, quantity="σ_vM", unit="MPa", scale=1e-6))
    files.append(width_time_figure(fields.times, fields.x, {line: fields.deformation[line] for line in ("pitch", "tip", "root")},
                                   out / "fig8_deformation_width_time.png", period=period, quantity="|u|", unit="µm", scale=1e6))
    # the same maps with each point's time mean removed: the periodic variation the total maps hide
    files.append(width_time_figure(fields.times, fields.x,
                                   {line: fields.von_mises[line] - fields.von_mises[line].mean(axis=0) for line in ("pitch", "root", "tip")},
                                   out / "fig7_stress_fluctuation_width_time.png", period=period,
                                   quantity="σ_vM − its time mean", unit="kPa", scale=1e-3, cmap="RdBu_r", centred=True))
    files.append(width_time_figure(fields.times, fields.x,
                                   {line: fields.deformation[line] - fields.deformation[line].mean(axis=0) for line in ("pitch", "tip", "root")},
                                   out / "fig8_deformation_fluctuation_width_time.png", period=period,
                                   quantity="|u| − its time mean", unit="µm", scale=1e6, cmap="RdBu_r", centred=True))
    files.append(tooth_surface_figure(surface.x, surface.radius, surface.von_mises, surface.deformation,
                                      out / "fig9_tooth_surface.png", fields.radii))
    point = None
    if point_contact is not None:
        _, _, point = distribution(point_contact, quick)
        numbers["point_contact"] = {k: point[k] for k in ("stress_along_width", "deformation_along_width",
                                                           "midpoint_max_von_mises_Pa", "midpoint_max_deformation_m")}
    numbers["paper"] = {"max_deformation_um": PAPER_MAX_DEFORMATION_UM, "max_root_stress_MPa": PAPER_MAX_ROOT_STRESS_MPA}
    summary = _summary(numbers, quick, point)
    seconds = time.perf_counter() - start
    numbers["seconds"] = seconds
    summary += f"\n\nWall time: {seconds:.1f} s ({'quick' if quick else 'full'} run).\n"
    files.append(write_json_atomic(out / "ring_distribution.json", numbers))
    files.append(write_text_atomic(out / "ring_distribution.md", summary))
    return StudyReport("ring_distribution", summary, files, numbers, seconds)


def stage_simulation(contact: str | None = None, config: str = "five_mw") -> SteadyState:
    """The default stage's flexible-ring periodic steady state over two periods (``contact``: "line" or "point")."""
    overrides = {"ring_planet.contact": contact} if contact else None
    return load(config, overrides, ring="flexible").simulate(periods=PERIODS)


def run(out: Path, quick: bool = False) -> StudyReport:
    """Figs. 7–9 (``quick``: coarser grids and no point-contact variant)."""
    start = time.perf_counter()
    simulation = stage_simulation()
    point = None if quick else stage_simulation("point")
    return report(simulation, out, quick, start, point)
