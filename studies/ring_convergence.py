"""Convergence of the flexible ring in G, Q and n_max for the 5-MW ring — the study behind the defaults.

Ring: the seed paper's 5-MW ring gear (Table 1: 91 teeth, m_n = 23 mm, β = 5°, B = 505 mm), bore at the
tip radius R0 = pitch − m_n = 1050.5 − 23 = 1027.5 mm, γ = 1.1 (R1 = 1130.25 mm), steel (docs/paper-gaps.md, §3),
Table 4 medium supports K_t = 18e10 N/m, K_a = 6e10 N/m. Quantities:

* the first 20 natural frequencies (rigid-body-like modes on the springs included);
* the rim deflection under five equal radial loads (100 kN each, outwards) distributed along the
  pitch-line contact lines (r = 1050.5 mm, x = 0…B, spur lines) at the planet angles 2πi/5: the radial
  displacement of the rim — the outer surface r = R1 — at mid-width behind planet 1;
* for information, the contact-line deflection: the radial displacement averaged along the loaded
  contact line itself. It includes the local indentation under a line load, logarithmically singular
  in 2-D elasticity, so it keeps growing with n_max (the remaining tail is local contact
  deformation, which the mesh stiffness already contains: docs/ring-notes.md, §Point loads); it is not a convergence target.

Each row is compared with a reference resolution; errors are relative (frequencies: the largest over
the 20). ``ring_convergence`` returns the rows, and prints them or writes CSV on request. Run:
``python -m studies.ring_convergence`` (full grid, several minutes) or ``--quick``; ``--benchmark``
times the build of the 5-MW ring at the defaults (:func:`benchmark_build`).
"""

from __future__ import annotations

import argparse
import csv
import time
from collections.abc import Iterable, Sequence
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np

from components.ring import FlexibleRing, ReducedRing, RingRecovery, lowest_frequencies, ring_modes, static_response
from gearsym import System, modal_analysis

#: The 5-MW ring: geometry from the seed paper's Table 1, supports from its Table 4 (medium).
FIVE_MW_RING = {
    "inner_radius": 1.0275,  # m: tip radius = pitch radius 1050.5 mm − m_n 23 mm
    "face_width": 0.505,  # m
    "gamma": 1.1,
    "support_transverse": 18e10,  # N/m
    "support_axial": 6e10,  # N/m
}
PITCH_RADIUS = 1.0505  # m: z_r m_t / 2 = 91 · 23.088 mm / 2
PLANETS = 5
MESH_LOAD = 1e5  # N per planet, radial, outwards
FREQUENCY_COUNT = 20

#: The reference resolution and the default grid: one-at-a-time sweeps about the reference, plus candidates.
REFERENCE = (8, 8, 80)
FULL_GRID = (
    [(g, 8, 80) for g in (2, 3, 4, 5, 6)]
    + [(8, q, 80) for q in (2, 3, 4, 5, 6)]
    + [(8, 8, n) for n in (10, 20, 30, 40, 50, 60)]
    + [(g, g, n) for g in (3, 4) for n in (20, 30, 40)]
)
QUICK_REFERENCE = (4, 4, 20)
QUICK_GRID = [(2, 2, 10), (3, 3, 10), (3, 3, 20)]


@dataclass(frozen=True)
class ConvergenceRow:
    """One resolution (G, Q, n_max): unknowns, seconds, the quantities and their errors against the reference."""

    axial_order: int
    radial_order: int
    max_wave: int
    unknowns: int
    seconds: float
    frequencies_hz: tuple[float, ...]
    rim_deflection: float
    contact_line_deflection: float
    frequency_error: float = float("nan")
    rim_error: float = float("nan")
    contact_line_error: float = float("nan")

    def compared(self, reference: ConvergenceRow) -> ConvergenceRow:
        """This row with its relative errors against ``reference``."""
        f, f_ref = np.array(self.frequencies_hz), np.array(reference.frequencies_hz)
        return ConvergenceRow(
            **{**asdict(self), "frequency_error": float(np.max(np.abs(f / f_ref - 1))),
               "rim_error": abs(self.rim_deflection / reference.rim_deflection - 1),
               "contact_line_error": abs(self.contact_line_deflection / reference.contact_line_deflection - 1)}
        )


def evaluate(axial_order: int, radial_order: int, max_wave: int) -> ConvergenceRow:
    """Frequencies and deflections of the 5-MW ring at one resolution (numeric, block by block)."""
    start = time.perf_counter()
    ring = FlexibleRing("ring", **FIVE_MW_RING, axial_order=axial_order, radial_order=radial_order, max_wave=max_wave)
    modes = ring_modes(ring)
    angles = 2 * np.pi * np.arange(PLANETS) / PLANETS
    lines = [ring.contact_line(theta, radius=PITCH_RADIUS) for theta in angles]
    force = sum(
        ring.site_operator(line).T @ (MESH_LOAD * np.array([np.cos(t), np.sin(t), 0.0])) for line, t in zip(lines, angles)
    )
    q = static_response(modes, force)
    r1 = ring.inner_radius * ring.values()["gamma"]
    rim = RingRecovery(ring, ring.face_width() / 2, 0.0, r1 - ring.inner_radius).displacements(q)["u_r"][0]
    line = ring.site_operator(lines[0])[0] @ q  # X component behind planet 1 at θ = 0: the radial one
    return ConvergenceRow(
        axial_order, radial_order, max_wave, ring.layout.size, time.perf_counter() - start,
        tuple(float(f) for f in lowest_frequencies(modes, FREQUENCY_COUNT)), float(rim), float(line),
    )


def ring_convergence(
    grid: Iterable[tuple[int, int, int]] = FULL_GRID,
    reference: tuple[int, int, int] = REFERENCE,
    *,
    csv_path: str | Path | None = None,
    echo: bool = False,
) -> list[ConvergenceRow]:
    """The convergence table: the reference row first, then every (G, Q, n_max) of ``grid`` with its errors."""
    base = evaluate(*reference)
    rows = [base.compared(base)] + [evaluate(*point).compared(base) for point in grid]
    if csv_path is not None:
        write_csv(rows, csv_path)
    if echo:
        print(format_table(rows))
    return rows


def write_csv(rows: Sequence[ConvergenceRow], path: str | Path) -> None:
    """Write the table as CSV (frequencies as f1 … f20 columns)."""
    with Path(path).open("w", newline="") as handle:
        writer = csv.writer(handle)
        scalar = [k for k in asdict(rows[0]) if k != "frequencies_hz"]
        writer.writerow(scalar + [f"f{i + 1}_hz" for i in range(len(rows[0].frequencies_hz))])
        for row in rows:
            data = asdict(row)
            writer.writerow([data[k] for k in scalar] + list(row.frequencies_hz))


def format_table(rows: Sequence[ConvergenceRow]) -> str:
    """The table as text: resolution, size, time, f1, f20, errors, deflections [µm]."""
    lines = ["  G  Q  n_max  unknowns   time[s]    f1[Hz]   f20[Hz]  max f err   rim[µm]  rim err  line[µm] line err"]
    for r in rows:
        lines.append(
            f"{r.axial_order:3d}{r.radial_order:3d}{r.max_wave:7d}{r.unknowns:10d}{r.seconds:10.2f}"
            f"{r.frequencies_hz[0]:10.2f}{r.frequencies_hz[-1]:10.2f}{r.frequency_error:11.2e}"
            f"{r.rim_deflection * 1e6:10.4f}{r.rim_error:9.2e}{r.contact_line_deflection * 1e6:10.4f}{r.contact_line_error:9.2e}"
        )
    return "\n".join(lines)


def benchmark_build(repeats: int = 3, cutoff: float = 5000.0) -> dict[str, float]:
    """Median wall times [s] of building the default 5-MW ring and using it through the kernel.

    Steps: the component (FlexibleRing, default G, Q, n_max), System.assemble (M, K, C Functions),
    evaluating K̄ and M at the default parameters, modal_analysis of the 20 lowest modes, and a
    ReducedRing below ``cutoff`` with static corrections for the five pitch-line contact lines.
    """
    times: dict[str, list[float]] = {}

    def timed(label, action):
        start = time.perf_counter()
        value = action()
        times.setdefault(label, []).append(time.perf_counter() - start)
        return value

    for _ in range(repeats):
        ring = timed("component", lambda: FlexibleRing("ring", **FIVE_MW_RING))
        system = System()
        system.add(ring)
        model = timed("assemble", system.assemble)
        timed("evaluate K and M", model.static_matrices)
        timed("modal analysis (20 modes)", lambda: modal_analysis(model, count=FREQUENCY_COUNT))
        lines = [ring.contact_line(t, radius=PITCH_RADIUS) for t in 2 * np.pi * np.arange(PLANETS) / PLANETS]
        timed(f"reduced ring (cutoff {cutoff:g} Hz)", lambda: ReducedRing(ring, cutoff=cutoff, loads=lines))
    return {label: float(np.median(values)) for label, values in times.items()}


def main(argv: Sequence[str] | None = None) -> None:
    """Command line: the full (default) or quick grid, printed and optionally written as CSV; or the build benchmark."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="small grid against a coarse reference (seconds)")
    parser.add_argument("--csv", help="write the table to this CSV file")
    parser.add_argument("--benchmark", action="store_true", help="time the build of the default 5-MW ring instead")
    args = parser.parse_args(argv)
    if args.benchmark:
        for label, seconds in benchmark_build().items():
            print(f"{label:32s} {seconds:8.3f} s")
        return
    grid, reference = (QUICK_GRID, QUICK_REFERENCE) if args.quick else (FULL_GRID, REFERENCE)
    ring_convergence(grid, reference, csv_path=args.csv, echo=True)


if __name__ == "__main__":
    main()
