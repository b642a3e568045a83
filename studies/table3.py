"""Seed Table 3: the first ten non-zero natural frequencies of the 5-MW stage, rigid and flexible ring.

For each ring model the stage of the default configuration is assembled (the flexible ring reduced to its
modes below the default cutoff plus the static corrections of the mesh loads), its modes computed
(:func:`gearsym.modal_analysis`) and classified (:func:`components.planetary.mode_types.classify_modes`),
and the share of strain energy of each component group given. They are set beside the paper's three
columns (Present, Zhai, MASTA), which come from a model whose masses, inertias and bearing stiffnesses
are not published: the comparison is of magnitudes and mode sequence, not a validation.
"""

from __future__ import annotations

import time
from pathlib import Path

from components.planetary import ModesResult, load
from gearsym.results import write_csv_atomic, write_text_atomic
from studies.registry import StudyReport

#: Seed Table 3 (Hz): order → (Present, Zhai et al. 2016, MASTA).
PAPER_TABLE3 = [(27, 31, 27), (63, 70, 61), (69, 72, 69), (82, 88, 85), (95, 103, 101),
                (122, 134, 123), (166, 185, 173), (202, 202, 201), (231, 240, 226), (237, 244, 231)]
COUNT = 10


def mode_rows(result: ModesResult, count: int) -> list[dict]:
    """The first ``count`` non-zero modes: frequency [Hz], type, multiplicity and the three largest strain-energy shares."""
    groups, shares = result.modes.group_share("strain")
    rows = []
    for t in result.types:
        if result.modes.rigid[t.index]:
            continue
        top = sorted(((shares[t.index, j], g) for j, g in enumerate(groups)), reverse=True)[:3]
        rows.append({"frequency_hz": t.frequency_hz, "type": t.type, "multiplicity": t.multiplicity,
                     "strain_energy": {g: float(s) for s, g in top}})
        if len(rows) == count:
            break
    return rows


def table3(config: str = "five_mw", count: int = COUNT) -> dict[str, list[dict]]:
    """Rows (frequency, type, multiplicity, largest strain-energy shares) per ring model."""
    return {ring: mode_rows(load(config, ring=ring).modes(), count) for ring in ("rigid", "flexible")}


#: A group "governs" a mode when it holds more than this share of the mode's strain energy.
GOVERNING_SHARE = 0.5


def _summary(rows: dict[str, list[dict]], lines: list[list]) -> str:
    """The table beside the paper's, and what our lowest modes are, from their types and strain-energy shares."""
    md = ["# Table 3: natural frequencies of the 5-MW stage", "",
          "| order | paper present | Zhai | MASTA | ours, rigid ring | type | ours, flexible ring | type |",
          "|---:|---:|---:|---:|---:|:---|---:|:---|"]
    for k, line in enumerate(lines):
        md.append(f"| {k + 1} | {line[1]} | {line[2]} | {line[3]} | {float(line[4]):.1f} | {line[5]} | {float(line[7]):.1f} | {line[8]} |")
    distinct = []
    for r in rows["rigid"]:
        if not distinct or abs(r["frequency_hz"] - distinct[-1]["frequency_hz"]) > 1e-6 * r["frequency_hz"]:
            distinct.append(r)
    lowest = []
    for r in distinct[:3]:
        group, share = max(r["strain_energy"].items(), key=lambda item: item[1])
        repeated = f" (×{r['multiplicity']})" if r["multiplicity"] > 1 else ""
        lowest.append(f"{r['frequency_hz']:.1f} Hz {r['type']}{repeated}, {100 * share:.0f} % of its strain energy in the {group}")
    md += ["", "Strain-energy shares (largest three groups) are in table3.csv.", "",
           "The paper's masses, inertias and bearing stiffnesses are not published; ours come from the gear geometry and",
           "the NREL 5-MW bearing set (components/planetary/configs/five_mw.toml), so the frequencies differ in detail: the comparison",
           "is of magnitudes and of the kind of modes, not a validation. Our lowest modes (rigid ring): "
           + "; ".join(lowest) + "."]
    shaft = [(s, r) for r in rows["rigid"] for g, s in r["strain_energy"].items() if "shaft" in g.lower()]
    if shaft:
        share, r = max(shaft, key=lambda item: item[0])
        md.append(f"Of the {len(rows['rigid'])} modes, the sun shaft holds the most strain energy in the {r['frequency_hz']:.1f} Hz "
                  f"{r['type']} mode ({100 * share:.0f} %)"
                  + (", which it governs." if share > GOVERNING_SHARE else "; it governs none of them."))
    return "\n".join(md)


def run(out: Path, quick: bool = False) -> StudyReport:
    """Compute Table 3 for both ring models, write ``table3.csv`` and ``table3.md`` (``quick``: the same)."""
    start = time.perf_counter()
    rows = table3()
    header = ["order", "paper_present_hz", "paper_zhai_hz", "paper_masta_hz"]
    for ring in rows:
        header += [f"{ring}_hz", f"{ring}_type", f"{ring}_strain_energy"]
    lines = []
    for k in range(COUNT):
        line = [k + 1, *PAPER_TABLE3[k]]
        for ring in rows:
            r = rows[ring][k]
            line += [f"{r['frequency_hz']:.2f}", r["type"], "; ".join(f"{g} {s:.2f}" for g, s in r["strain_energy"].items())]
        lines.append(line)
    files = [write_csv_atomic(out / "table3.csv", header, lines)]
    summary = _summary(rows, lines)
    files.append(write_text_atomic(out / "table3.md", summary + "\n"))
    return StudyReport("table3", summary, files, {"rows": rows}, time.perf_counter() - start)
