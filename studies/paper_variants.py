"""The models of the study ``paper_reading``: our default 5-MW stage, the seed paper's own reading, and the steps between.

Our model (``five_mw``) departs from the seed paper's print in four stated ways; the configuration
``five_mw_paper_reading`` follows the print in all four (each documented in that file):

* ``waves``   — the ring's field in one circumferential wave, n = 1, cos family (seed eq. 6), not n = 0 … 40 in both;
* ``measure`` — the end springs over eq. (4)'s printed measure dθ dr̄, Table 4 read as densities (N/m²), not totals;
* ``contact`` — the mesh at the midpoint of the ring's pitch line (eq. 9), not averaged along the contact line;
* ``torque``  — the printed 48,800 N·m, not the rated 4.2105 MN·m (docs/paper-gaps.md, §1).

A :class:`Variant` is the default configuration with a set of these departures: the default (none), each departure
alone ("default + d"), the paper reading (all four) and the paper reading with one departure undone ("paper − d").
Three departures change what is built (configuration overrides); the torque is a parameter value of the built model,
so a variant is a built model (:attr:`Variant.build`) and the parameter values it runs at (:attr:`Variant.values`).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

from studies.printed_torque import PRINTED_TORQUE

#: Our default configuration, and the one that follows the print (the default with all of :data:`DEPARTURES`).
DEFAULT_CONFIG, PAPER_CONFIG = "five_mw", "five_mw_paper_reading"
#: The departures of the model that change what is built: the configuration overrides that make the default follow
#: the print in each.
BUILD_DEPARTURES: dict[str, dict[str, Any]] = {
    "waves": {"ring.waves": [1], "ring.families": ["cos"]},
    "measure": {"ring.support_measure": "printed"},
    "contact": {"ring_planet.contact": "point"},
}
#: The departure that is a parameter value of the built model: the printed input torque [N·m].
VALUE_DEPARTURES: dict[str, dict[str, float]] = {"torque": {"operating.carrier_torque": PRINTED_TORQUE}}
#: Every departure, in the order of the tables.
DEPARTURES: tuple[str, ...] = (*BUILD_DEPARTURES, *VALUE_DEPARTURES)
#: What each departure does, in words (the tables' legend).
DEPARTURE_TEXT = {
    "waves": "one circumferential wave n = 1, cos family (eq. 6) instead of n = 0 … 40, both families",
    "measure": "end springs over eq. (4)'s printed dθ dr̄, Table 4 as densities [N/m²] instead of totals [N/m]",
    "contact": "mesh at the pitch-line midpoint x = B/2 (eq. 9) instead of along the contact line",
    "torque": "the printed 48,800 N·m instead of the rated 4.2105 MN·m",
}


@dataclass(frozen=True)
class Variant:
    """A model of the study: the default configuration with the named departures (a subset of :data:`DEPARTURES`)."""

    name: str
    departures: tuple[str, ...]

    def __post_init__(self) -> None:
        unknown = [d for d in self.departures if d not in DEPARTURES]
        if unknown:
            raise ValueError(f"variant {self.name}: unknown departures {unknown}; the departures are {list(DEPARTURES)}")

    @property
    def build(self) -> tuple[str, ...]:
        """The departures that change the built model, in the order of :data:`BUILD_DEPARTURES`."""
        return tuple(d for d in BUILD_DEPARTURES if d in self.departures)

    def overrides(self, extra: Mapping[str, Any] | None = None) -> dict[str, Any]:
        """The configuration overrides of the built model (and ``extra``, e.g. a γ or the orders)."""
        out: dict[str, Any] = {}
        for d in self.build:
            out.update(BUILD_DEPARTURES[d])
        return {**out, **(extra or {})}

    @property
    def values(self) -> dict[str, float]:
        """The parameter values the variant runs at (the printed torque, if it departs there)."""
        out: dict[str, float] = {}
        for d in VALUE_DEPARTURES:
            if d in self.departures:
                out.update(VALUE_DEPARTURES[d])
        return out

    @property
    def single_wave(self) -> bool:
        """True if the ring keeps only n = 1 (cheap to rebuild)."""
        return "waves" in self.departures


def variants() -> list[Variant]:
    """Default, each departure alone, the paper reading, the paper reading with each departure undone."""
    out = [Variant("default", ())]
    out += [Variant(f"default + {d}", (d,)) for d in DEPARTURES]
    out.append(Variant("paper", DEPARTURES))
    out += [Variant(f"paper − {d}", tuple(n for n in DEPARTURES if n != d)) for d in DEPARTURES]
    return out


def variant(name: str) -> Variant:
    """The variant called ``name`` (one of :func:`variants`)."""
    found = {v.name: v for v in variants()}
    if name not in found:
        raise ValueError(f"unknown variant {name!r}; the variants are {list(found)}")
    return found[name]
