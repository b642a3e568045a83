"""The sentences under the main job's figures, computed from the numbers the figures show.

Each function reads a result of the planetary API and says what its figure shows — which modes the sheet holds,
which mesh harmonics lead the mesh forces, where the ring is deformed, which sideband orders the fixed sensor
sees and which vanish and why — so that a caption never says what the data no longer show
(:mod:`studies.report_text`). Sources of the rules the sentences apply: Lin & Parker (1999), J. Vib. Acoust.
121:316–321 (mode types and multiplicities); McFadden & Smith (1985), Proc. IMechE 199(C1):65–70 (equally spaced
planets: only orders that N divides; sequential phasing suppresses the mesh order); Inalpolat & Kahraman (2010),
J. Sound Vib. 329:371–393 (unequal planet loads add the other orders).
"""

from __future__ import annotations

import math
from collections import Counter

import numpy as np

from components.planetary.drawing import MemberDrawing
from components.planetary.results import ModesResult, SensorSignalResult, SteadyState
from components.planetary.spec import MESH_TYPES

#: Mesh harmonics named as leading a mesh-force spectrum.
LEADING_HARMONICS = 2
#: Spectra compared over the mesh harmonics 1 … this.
COMPARED_HARMONICS = 8
#: Planets' lines that differ by less than this fraction of the largest are called equal.
EQUAL_LINES = 1e-3


def _kinds(counts: Counter, multiplicity: dict[str, int]) -> str:
    """'4 rotational-axial modes, 6 translational-tilting modes (in pairs) and 2 planet modes (in pairs)'."""
    parts = []
    for kind, count in counts.items():
        m = multiplicity[kind]
        parts.append(f"{count} {kind} mode{'' if count == 1 else 's'}"
                     + ("" if m == 1 else " (in pairs)" if m == 2 else f" (in sets of {m})"))
    return parts[0] if len(parts) == 1 else ", ".join(parts[:-1]) + " and " + parts[-1]


def mode_sheet_caption(modes: ModesResult, count: int) -> str:
    """The frequency range and types of the first ``count`` modes, and where the lowest elastic one stores its energy."""
    table = modes.table()[:count]
    elastic = [r for r in table if not r["rigid"]]
    counts = Counter(r["type"] for r in table)
    multiplicity = {r["type"]: r["multiplicity"] for r in table}
    text = (f"The sheet draws the first {len(table)} modes, {table[0]['frequency_hz']:.1f} to {table[-1]['frequency_hz']:.1f} Hz: "
            f"{_kinds(counts, multiplicity)}.")
    planets = modes.configuration.planets
    if "planet" in counts and planets > 3:
        text += (f" Planet modes come in sets of N − 3 = {planets - 3} for {planets} planets and leave the central members"
                 " at rest (Lin & Parker 1999).")
    if elastic:
        lowest = elastic[0]
        shares = {g: v for g, v in lowest["strain_energy_share"].items() if v is not None}
        if shares:
            group, share = max(shares.items(), key=lambda item: item[1])
            text += (f" The lowest elastic mode, {lowest['frequency_hz']:.1f} Hz ({lowest['type']}), stores"
                     f" {100 * share:.0f} % of its strain energy in the {group}.")
    return text


def _leading(amplitudes: np.ndarray, fundamental: float) -> str:
    order = np.argsort(amplitudes)[::-1][:LEADING_HARMONICS]
    return " and ".join(f"{k + 1} f_m ({(k + 1) * fundamental:.1f} Hz, {amplitudes[k] / 1e3:.3g} kN)" for k in order)


def mesh_spectra_caption(state: SteadyState) -> str:
    """Which mesh harmonics lead each mesh type's force, and whether the planets' lines are equal."""
    spectra = state.mesh_force_spectra()
    sentences = []
    spreads = []
    for kind in MESH_TYPES:
        spectrum = spectra[kind]
        harmonics = spectrum.at_harmonics(COMPARED_HARMONICS)
        largest = float(harmonics.max())
        spreads.append(float((harmonics.max(axis=1) - harmonics.min(axis=1)).max()) / largest if largest > 0 else 0.0)
        sentences.append(f"the {kind.replace('_', '–')} force by {_leading(harmonics[:, 0], spectrum.fundamental)}")
    text = "Planet 1's dynamic mesh force is led, " + "; ".join(sentences) + "."
    spread = max(spreads)
    if spread < EQUAL_LINES:
        text += f" Every planet has the same lines (within {100 * EQUAL_LINES:.1g} % of the largest): the planets share the load alike."
    else:
        text += f" The planets' lines differ by up to {100 * spread:.1f} % of the largest: the planets do not share the load alike."
    return text


def ring_stress_caption(state: SteadyState) -> str:
    """The largest dynamic line of the ring's stress and on which tooth line it lies."""
    spectrum = state.ring_stress_spectrum()
    harmonics = spectrum.at_harmonics(COMPARED_HARMONICS)
    k, line = np.unravel_index(int(np.argmax(harmonics)), harmonics.shape)
    mean = spectrum.amplitudes[0]
    return (f"The ring's von Mises stress at planet 1's mesh (mid-face) varies most at {k + 1} f_m, by"
            f" {harmonics[k, line] / 1e6:.3g} MPa at the {spectrum.labels[line]} line, about its mean of"
            f" {mean[line] / 1e6:.3g} MPa there.")


def _dominant_wave(ring: MemberDrawing) -> tuple[int, float]:
    """The circumferential wave n ≥ 1 of largest amplitude in u_r(θ), and that amplitude [m]."""
    coefficients = 2 * np.abs(np.fft.rfft(ring.radial_displacement)) / ring.radial_displacement.size
    n = 1 + int(np.argmax(coefficients[1:]))
    return n, float(coefficients[n])


def ring_deformation_caption(state: SteadyState) -> str:
    """The range of the ring's radial deformation at the drawn instant and its dominant circumferential wave."""
    instant = state.deformation_instant()
    ring = state.ring_deformation(instant)
    u = ring.radial_displacement
    n, amplitude = _dominant_wave(ring)
    planets = state.configuration.planets
    why = (f": one lobe per planet mesh" if n == planets else
           ": the ring moves as a whole, off centre" if n == 1 else "")
    return (f"At t = {state.response.times[instant]:.4g} s, the instant of planet 1's largest ring–planet force, the"
            f" ring's radial displacement ranges from {u.min() * 1e6:.3g} to {u.max() * 1e6:.3g} µm; its largest"
            f" circumferential wave is n = {n} ({amplitude * 1e6:.3g} µm){why}.")


def _orders(orders: list[int]) -> str:
    shown = ", ".join(str(p) for p in orders[:8])
    return shown + (f" and {len(orders) - 8} more" if len(orders) > 8 else "")


def sensor_caption(signal: SensorSignalResult, floor: float) -> str:
    """Which orders the sensor sees near the mesh frequency, which vanish, and the rule that says why."""
    spectrum = signal.spectrum()
    pattern = signal.sideband_pattern(floor)
    planets, teeth = pattern.planets, pattern.ring_teeth
    text = (f"A sensor fixed at {math.degrees(signal.sensor_angle):.0f}° sees, over {signal.revolutions} carrier"
            f" revolution{'s' if signal.revolutions > 1 else ''} (f_c = {spectrum.carrier_frequency:.4g} Hz,"
            f" f_m = {teeth} f_c = {spectrum.mesh_frequency:.4g} Hz), lines above {floor:g} of the largest")
    near = [teeth + k for k in pattern.sidebands[1]]
    text += (f" at the orders {_orders(near)} around the mesh order {teeth}" if near else
             f" none around the mesh order {teeth}")
    if not pattern.off_rule_orders:
        text += (f", and anywhere only at orders that {planets} divides: the rule of {planets} equally spaced, equally"
                 " loaded planets (McFadden & Smith 1985).")
    else:
        text += (f". Lines at orders {planets} does not divide are present ({_orders(pattern.off_rule_orders)}): the"
                 " planets' forces differ, which breaks the cancellation of the equal-spacing rule (Inalpolat &"
                 " Kahraman 2010).")
    if pattern.mesh_harmonic_present(1):
        phasing = (f" The mesh order {teeth} itself is present" +
                   (f": {planets} divides {teeth}, the meshes are in phase." if pattern.in_phase else
                    " although the meshes are sequentially phased: the planets' forces differ."))
    else:
        phasing = (f" The mesh order {teeth} itself is absent: {planets} does not divide {teeth}, the meshes are"
                   " sequentially phased and their contributions cancel there." if not pattern.in_phase else
                   f" The mesh order {teeth} itself is below the floor.")
    text += phasing
    strongest = pattern.strongest_order
    if strongest < teeth / 2:
        text += (f" The largest line is at the low order {strongest} ({strongest * spectrum.carrier_frequency:.3g} Hz):"
                 " the planets carrying their static mesh load past the sensor.")
    else:
        text += f" The largest line is at the order {strongest}."
    return text
