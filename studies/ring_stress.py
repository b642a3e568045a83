"""Seed Fig. 6: the flexible ring's von Mises stress at the midpoints of the pitch line and the tooth root.

The periodic steady state of the default 5-MW stage with the reduced flexible ring
(:meth:`components.planetary.PlanetaryModel.simulate`) gives the ring's coordinates over whole mesh periods; the von Mises
stress at x = B/2 on the pitch line, the tooth root (and the tooth tip, the bore) at planet 1's mesh follows
from :mod:`components.planetary.ring_fields`. Its single-sided amplitude spectrum is the FFT over whole
periods (so every line falls on a bin k f_m / P), with the mean reported apart.

The paper's claims (seed §4, Fig. 6): maximum stress 366 MPa (pitch) and 485 MPa (root); root stress above
pitch stress ("like a beam"); spectra dominated by f_m and 2 f_m, f_m = 17.2 Hz. What the model reproduces
and why it does not reproduce the rest is stated in the summary the study writes (no parameter is tuned).
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from components.planetary.response import mesh_names
from components.planetary import PlanetaryModel, SteadyState, load
from gearsym.results import write_csv_atomic, write_json_atomic, write_text_atomic
from studies.registry import StudyReport
from studies.report_text import times, verdict
from studies.ring_figures import stress_history_figure, stress_spectrum_figure

#: Seed §4, Fig. 6: maximum von Mises stress at the midpoints [MPa] and the mesh frequency [Hz].
PAPER_MAX_STRESS_MPA = {"pitch": 366.0, "root": 485.0}
PAPER_MESH_FREQUENCY_HZ = 17.2
#: Lines read at x = B/2 (the paper's two, and the tip circle = the ring's bore for reference).
LINES = ("pitch", "root", "tip")
PERIODS, QUICK_PERIODS = 6, 2
#: Spectral lines listed per signal.
TOP_LINES = 4


def amplitude_spectrum(values: np.ndarray, step: float, samples_per_period: int) -> tuple[np.ndarray, np.ndarray, float]:
    """(frequencies [Hz], single-sided amplitudes of the fluctuation, mean) of ``values`` over whole periods.

    The record is cut to a whole number of periods so that a periodic signal's harmonics fall on bins.
    """
    count = (len(values) // samples_per_period) * samples_per_period
    if count == 0:
        raise ValueError("the record is shorter than one period")
    y = np.asarray(values[:count], dtype=float)
    mean = float(y.mean())
    spectrum = np.abs(np.fft.rfft(y - mean)) / count
    spectrum[1:] *= 2.0
    if count % 2 == 0:
        spectrum[-1] /= 2.0  # the Nyquist bin is not doubled
    return np.fft.rfftfreq(count, step), spectrum, mean


def dominant_lines(frequencies: np.ndarray, amplitudes: np.ndarray, mesh_frequency: float, count: int = TOP_LINES) -> list[dict]:
    """The ``count`` largest spectral lines (mean excluded): frequency [Hz], harmonic order f/f_m, amplitude."""
    order = np.argsort(amplitudes[1:])[::-1][:count] + 1
    return [{"frequency_hz": float(frequencies[i]), "harmonic": float(frequencies[i] / mesh_frequency),
             "amplitude": float(amplitudes[i])} for i in order]


@dataclass
class RingStress:
    """Midpoint stress histories [Pa] per line, their spectra and the planet-1 ring–planet force spectrum."""

    times: np.ndarray
    period: float
    periods: int
    mesh_frequency: float
    stress: dict[str, np.ndarray]
    frequencies: np.ndarray
    amplitude: dict[str, np.ndarray]
    mean: dict[str, float]
    force: np.ndarray
    force_amplitude: np.ndarray
    static_force: float

    def numbers(self) -> dict:
        """Maxima, means, peak-to-peak values and the dominant spectral lines, as JSON-ready data."""
        data = {"mesh_frequency_hz": self.mesh_frequency, "periods": self.periods}
        for line in LINES:
            s = self.stress[line]
            data[line] = {
                "max_von_mises_Pa": float(s.max()), "min_von_mises_Pa": float(s.min()), "mean_von_mises_Pa": self.mean[line],
                "peak_to_peak_Pa": float(s.max() - s.min()),
                "time_of_max_over_T": float(((self.times[np.argmax(s)] - self.times[0]) / self.period) % 1.0),
                "time_of_min_over_T": float(((self.times[np.argmin(s)] - self.times[0]) / self.period) % 1.0),
                "lines": dominant_lines(self.frequencies, self.amplitude[line], self.mesh_frequency),
            }
            data[line]["fm_amplitude_Pa"] = float(np.interp(self.mesh_frequency, self.frequencies, self.amplitude[line]))
        data["root_exceeds_pitch"] = bool(data["root"]["max_von_mises_Pa"] > data["pitch"]["max_von_mises_Pa"])
        data["spectra_dominated_by_fm_and_2fm"] = all(
            sorted(round(l["harmonic"]) for l in data[line]["lines"][:2]) == [1, 2] for line in ("pitch", "root"))
        data["ring_planet1_force"] = {"static_N": self.static_force, "max_N": float(self.force.max()),
                                      "lines": dominant_lines(self.frequencies, self.force_amplitude, self.mesh_frequency)}
        return data


def ring_stress(simulation: SteadyState) -> RingStress:
    """Midpoint stresses and spectra from a flexible-ring steady state over whole mesh periods."""
    fields = simulation.fields
    if fields is None:
        raise ValueError("the ring stress study needs the flexible ring")
    times = fields.times
    step = float(times[1] - times[0])
    period = 1.0 / simulation.mesh_frequency_hz
    per_period = int(round(period / step))
    stress, amplitude, mean = {}, {}, {}
    frequencies = None
    for line in LINES:
        stress[line] = fields.midpoint(line)
        frequencies, amplitude[line], mean[line] = amplitude_spectrum(stress[line], step, per_period)
    force = simulation.response.forces["ring_planet"][:, 0]
    _, force_amplitude, _ = amplitude_spectrum(force, step, per_period)
    return RingStress(times, period, simulation.periods, 1.0 / period, stress, frequencies, amplitude, mean, force, force_amplitude,
                      simulation.response.static_force["ring_planet"])


def excitation_harmonics(model: PlanetaryModel, simulation: SteadyState, harmonics: int = 4,
                         samples: int = 256) -> dict[str, list[float]]:
    """Planet 1's ring–planet mesh excitation: stiffness harmonics |k_h| / k̄ and transmission-error harmonics [m], h = 1…"""
    dynamics = model.simulator().dynamics(simulation.values or None)
    index = list(dynamics.springs.names).index(mesh_names(simulation.stage)["ring_planet"][0])
    period = 1.0 / simulation.mesh_frequency_hz
    k, e = np.array([[dynamics.excitation(t)[j][index] for j in (0, 1)] for t in np.arange(samples) * period / samples]).T
    K, E = (2 * np.abs(np.fft.rfft(y)) / samples for y in (k, e))
    return {"stiffness_over_mean": [float(K[h] / k.mean()) for h in range(1, harmonics + 1)],
            "transmission_error_m": [float(E[h]) for h in range(1, harmonics + 1)]}


def ring_model(simulation: SteadyState) -> str:
    """How the flexible ring is resolved, in words: waves, axial/radial set sizes, cutoff and kept coordinates."""
    ring = simulation.stage.ring
    layout = ring.layout
    text = (f"circumferential waves n ≤ {layout.max_wave}, {layout.axial_size} axial × {layout.radial_size} radial "
            "functions per wave")
    cutoff = getattr(ring, "cutoff", None)
    if cutoff is not None:
        text += f", reduced to its modes below {cutoff:g} Hz plus static corrections ({len(ring.coordinates)} coordinates)"
    return text


def _rim_section_stress(simulation: SteadyState, static_force: float) -> float:
    """The static ring–planet mesh force over the rim's section B·(R1 − R0) [Pa]: the nominal stress of the annulus."""
    ring = simulation.stage.ring
    values = simulation.values or None
    return static_force / (ring.face_width(values) * ring.thickness(values))


#: "Of the order" of a scale: within this factor of it (either way). "Small" fluctuation: below this share of the mean.
ORDER_FACTOR, SMALL_FLUCTUATION = 3.0, 0.05


def _summary(data: RingStress, numbers: dict, nominal: float, quick: bool) -> str:
    """The study's markdown: the stress table, the dominant lines, and each claim of the paper with its verdict.

    Every verdict, comparison and explanation follows from ``numbers`` (:meth:`RingStress.numbers` and what
    :func:`report` adds): an explanation of a difference is written only when the numbers show it.
    """
    fm = data.mesh_frequency
    pitch, root, tip = (numbers[k] for k in LINES)

    def lines(entry: dict, unit: float, label: str) -> str:
        return ", ".join(f"{l['harmonic']:.0f} f_m ({l['frequency_hz']:.1f} Hz): {l['amplitude'] / unit:.1f} {label}"
                         for l in entry["lines"][:3])

    md = [
        "# Fig. 6: ring stress at the midpoints of the pitch line and the tooth root",
        "",
        f"Default 5-MW stage (rated carrier torque 4.21 MN·m, reduced flexible ring), periodic steady state over "
        f"{numbers['periods']} mesh periods (f_m = {fm:.3f} Hz, paper {PAPER_MESH_FREQUENCY_HZ} Hz), read at planet 1's "
        f"mesh, x = B/2.{' Quick resolution.' if quick else ''}",
        "",
        "| line (x = B/2) | max σ_vM [MPa] | paper max [MPa] | mean [MPa] | peak-to-peak [kPa] | max at t/T | min at t/T |",
        "|:---|---:|---:|---:|---:|---:|---:|",
    ]
    for line in LINES:
        n = numbers[line]
        paper = f"{PAPER_MAX_STRESS_MPA[line]:.0f}" if line in PAPER_MAX_STRESS_MPA else "—"
        md.append(f"| {line} | {n['max_von_mises_Pa'] / 1e6:.3f} | {paper} | {n['mean_von_mises_Pa'] / 1e6:.3f} | "
                  f"{n['peak_to_peak_Pa'] / 1e3:.1f} | {n['time_of_max_over_T']:.3f} | {n['time_of_min_over_T']:.3f} |")
    md += [
        "",
        "Dominant spectral lines of the fluctuation (mean removed):",
        "",
        f"* pitch line: {lines(pitch, 1e3, 'kPa')}",
        f"* tooth root: {lines(root, 1e3, 'kPa')}",
        f"* tooth tip (bore): {lines(tip, 1e3, 'kPa')}",
        f"* ring–planet 1 mesh force: {lines(numbers['ring_planet1_force'], 1e3, 'kN')} "
        f"(static {data.static_force / 1e3:.1f} kN)",
        "",
        "## The paper's claims on our data",
        "",
        _root_claim(pitch, root, tip),
        _spectrum_claim(numbers),
        _magnitude_claim(pitch, root, nominal, numbers["ring_model"]),
        _fluctuation(root, pitch, numbers["ring_planet1_force"]),
        "",
        "Files: ring_stress_history.csv (time histories), ring_stress_spectrum.csv (spectra), ring_stress.json (numbers),",
        "fig6_stress_history.png, fig6_stress_spectrum.png.",
    ]
    return "\n".join(md)


def _root_claim(pitch: dict, root: dict, tip: dict) -> str:
    """Root stress above pitch stress (seed Fig. 6), and where the tip circle stands."""
    ratio = root["max_von_mises_Pa"] / pitch["max_von_mises_Pa"]
    text = (f"* **Root stress exceeds pitch stress** (criterion: the larger maximum at the root midpoint) — "
            f"{verdict(root['max_von_mises_Pa'] > pitch['max_von_mises_Pa'])}: {root['max_von_mises_Pa'] / 1e6:.2f} MPa "
            f"against {pitch['max_von_mises_Pa'] / 1e6:.2f} MPa at x = B/2 (ratio {ratio:.2f}; paper "
            f"{PAPER_MAX_STRESS_MPA['root']:.0f}/{PAPER_MAX_STRESS_MPA['pitch']:.0f} = "
            f"{PAPER_MAX_STRESS_MPA['root'] / PAPER_MAX_STRESS_MPA['pitch']:.2f}).")
    if tip["max_von_mises_Pa"] > max(root["max_von_mises_Pa"], pitch["max_von_mises_Pa"]):
        text += (f" The tip circle (the ring's bore) carries more, {tip['max_von_mises_Pa'] / 1e6:.2f} MPa: the rim's hoop "
                 "bending stress is largest at its inner surface and small near its mid-thickness, where the root circle "
                 "lies (see ring_distribution).")
    return text


def _spectrum_claim(numbers: dict) -> str:
    """Spectra dominated by f_m and 2 f_m (seed Fig. 6); if not, what dominates and why, as far as the numbers show."""
    pitch, root = numbers["pitch"], numbers["root"]
    top_two = {line: sorted(round(l["harmonic"]) for l in numbers[line]["lines"][:2]) for line in ("pitch", "root")}
    head = "* **Spectra dominated by f_m and 2 f_m** (criterion: the two largest lines of both signals are f_m and 2 f_m) — "
    if numbers["spectra_dominated_by_fm_and_2fm"]:
        return head + f"{verdict(True)}: the two largest lines are f_m and 2 f_m for both lines."
    text = (head + f"{verdict(False)}: the two largest lines are {top_two['pitch'][0]} f_m and {top_two['pitch'][1]} f_m "
            f"(pitch), {top_two['root'][0]} f_m and {top_two['root'][1]} f_m (root)")
    if 1 in top_two["pitch"] or 1 in top_two["root"]:
        return text + "."
    text += f"; f_m is weaker ({pitch['fm_amplitude_Pa'] / 1e3:.1f} kPa pitch, {root['fm_amplitude_Pa'] / 1e3:.1f} kPa root)."
    harmonics = [l["harmonic"] for line in ("pitch", "root") for l in numbers[line]["lines"]]
    if all(abs(h - round(h)) < 1e-6 for h in harmonics):
        text += " Every line is a multiple of f_m"
        force_top = sorted(round(l["harmonic"]) for l in numbers["ring_planet1_force"]["lines"][:2])
        text += (", and the stress follows planet 1's ring–planet force (its lines above)." if force_top == top_two["root"]
                 else ".")
    excitation = numbers["ring_planet1_excitation"]
    stiffness, error = excitation["stiffness_over_mean"], excitation["transmission_error_m"]
    if stiffness[0] >= max(stiffness) and error[0] > 0 and max(error[1:], default=0.0) < 1e-3 * error[0]:
        stage = numbers["stage"]
        text += (" The excitation itself is dominated by f_m: the contact-line stiffness wave's harmonics are "
                 f"{', '.join(f'{100 * v:.1f}' for v in stiffness[:3])} % of the mean stiffness at f_m, 2 f_m, 3 f_m and the "
                 f"transmission error is a pure f_m sine; but with {stage['planets']} planets, Z_s = {stage['sun_teeth']} and "
                 f"Z_r = {stage['ring_teeth']} the f_m harmonics of the meshes are phased as a translational pattern (l = 1 "
                 "excites only translational modes; docs/validation.md §7): the floating sun whirls and the planets turn on "
                 "their pins and take it up almost without mesh force (printed_torque measures this), while the 2 f_m and "
                 "3 f_m harmonics (planet-mode patterns, l = 2, 3) have no free member to take them and load the meshes. "
                 "The paper's model is not published in enough detail (sun support, phasing) to say which difference "
                 "matters there.")
    return text


def _magnitude_claim(pitch: dict, root: dict, nominal: float, ring_model_text: str) -> str:
    """Our maximum stresses against the paper's 366 and 485 MPa, and their scale."""
    ours = {"pitch": pitch["max_von_mises_Pa"] / 1e6, "root": root["max_von_mises_Pa"] / 1e6}
    text = (f"* **Magnitude: {PAPER_MAX_STRESS_MPA['pitch']:.0f} MPa (pitch) and {PAPER_MAX_STRESS_MPA['root']:.0f} MPa "
            f"(root)** — ours are {times(ours['pitch'], PAPER_MAX_STRESS_MPA['pitch'])} and "
            f"{times(ours['root'], PAPER_MAX_STRESS_MPA['root'])} than the paper's, at the rated torque (the paper prints "
            "48.8 kN·m, 86× less torque). We do not tune anything to close this gap; it comes from what is modelled.")
    scale = max(ours.values()) / (nominal / 1e6)
    order = ("and our stresses are of that order" if 1 / ORDER_FACTOR <= scale <= ORDER_FACTOR
             else f"and our largest stress is {scale:.1f} times that")
    text += (" Our ring is the annulus R0…R1 (R0 the tip circle) under the mesh load averaged along the contact line across "
             "the face width (components/ring/recovery.py); the teeth are not modelled, so the pitch and root \"lines\" are "
             "radii inside a solid rim, and the stress is the rim's global stress, resolved by a Fourier–Ritz basis "
             f"({ring_model_text}) that cannot form a contact or fillet concentration. Its scale is the mesh force over the "
             f"rim's section, F/(B·(R1 − R0)) = {nominal / 1e6:.1f} MPa, {order}.")
    if min(PAPER_MAX_STRESS_MPA[k] / ours[k] for k in ours) > ORDER_FACTOR:
        text += (" The paper's hundreds of MPa are of the order of a tooth's root bending stress under a concentrated load (a "
                 "beam-like tooth: \"like a beam, the stress of the tooth root is larger\"), which its model presumably adds; "
                 "its equations (3)–(9) do not show how.")
    return text


def _fluctuation(root: dict, pitch: dict, force: dict) -> str:
    """The size of the stress fluctuation against the mean and against planet 1's mesh force."""
    share = root["peak_to_peak_Pa"] / root["mean_von_mises_Pa"]
    return (f"* The fluctuation is {'small' if share < SMALL_FLUCTUATION else 'not small'}: peak-to-peak "
            f"{pitch['peak_to_peak_Pa'] / 1e3:.0f} kPa (pitch) and {root['peak_to_peak_Pa'] / 1e3:.0f} kPa (root), about "
            f"{100 * share:.1f} % of the mean; planet 1's ring–planet force peaks at {force['max_N'] / force['static_N']:.3f} "
            "times its static value.")


def report(model: PlanetaryModel, simulation: SteadyState, out: Path, quick: bool = False,
           start: float | None = None) -> StudyReport:
    """Write the study's data, figures and summary for a flexible-ring steady state of ``model`` (``run`` makes it)."""
    start = time.perf_counter() if start is None else start
    data = ring_stress(simulation)
    numbers = data.numbers()
    nominal = _rim_section_stress(simulation, data.static_force)
    numbers["rim_section_stress_Pa"] = nominal
    numbers["paper_max_von_mises_MPa"] = dict(PAPER_MAX_STRESS_MPA)
    numbers["ring_planet1_excitation"] = excitation_harmonics(model, simulation)
    numbers["ring_model"] = ring_model(simulation)
    spec = simulation.stage.spec
    numbers["stage"] = {"planets": spec.planets, "sun_teeth": spec.gears.sun.teeth, "ring_teeth": spec.gears.ring.teeth}
    header = ["time_s", "t_over_T"] + [f"von_mises_{line}_mid_Pa" for line in LINES] + ["force_ring_planet1_N"]
    tau = (data.times - data.times[0]) / data.period
    rows = np.column_stack([data.times, tau] + [data.stress[line] for line in LINES] + [data.force])
    files = [write_csv_atomic(out / "ring_stress_history.csv", header, (list(map(float, r)) for r in rows))]
    header = ["frequency_hz", "harmonic_f_over_fm"] + [f"amplitude_{line}_Pa" for line in LINES] + ["amplitude_force_ring_planet1_N"]
    rows = np.column_stack([data.frequencies, data.frequencies / data.mesh_frequency]
                           + [data.amplitude[line] for line in LINES] + [data.force_amplitude])
    files.append(write_csv_atomic(out / "ring_stress_spectrum.csv", header, (list(map(float, r)) for r in rows)))
    pair = {line: data.stress[line] for line in ("pitch", "root")}
    files.append(stress_history_figure(data.times, pair, out / "fig6_stress_history.png", data.period))
    files.append(stress_spectrum_figure(data.frequencies, {line: data.amplitude[line] for line in pair},
                                        out / "fig6_stress_spectrum.png", data.mesh_frequency))
    summary = _summary(data, numbers, nominal, quick)
    seconds = time.perf_counter() - start
    numbers["seconds"] = seconds
    summary += f"\n\nWall time: {seconds:.1f} s ({'quick' if quick else 'full'} run).\n"
    files.append(write_json_atomic(out / "ring_stress.json", numbers))
    files.append(write_text_atomic(out / "ring_stress.md", summary))
    return StudyReport("ring_stress", summary, files, numbers, seconds)


def stage_simulation(quick: bool, config: str = "five_mw") -> tuple[PlanetaryModel, SteadyState]:
    """The default stage with the flexible ring and its periodic steady state over the study's number of periods."""
    model = load(config, ring="flexible")
    return model, model.simulate(periods=QUICK_PERIODS if quick else PERIODS)


def run(out: Path, quick: bool = False) -> StudyReport:
    """Fig. 6: midpoint stress histories and spectra (``quick``: two periods instead of six)."""
    start = time.perf_counter()
    return report(*stage_simulation(quick), out, quick, start)
