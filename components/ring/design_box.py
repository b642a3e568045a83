"""A design box of ring parameters: the ranges a reduced ring must be valid over, and points in it.

A box maps full parameter names of a ring (``"ring.gamma"``, ``"ring.support_transverse"``, …) to closed
ranges [lower, upper]. Points of the box are dicts {full name: value} over its names.

* :meth:`DesignBox.chebyshev_grid` — the training points of a reduction basis: the tensor grid of the
  Chebyshev points of the first kind, x_j = ½(1 − cos((2j − 1)π / 2m)), j = 1 … m, on every axis. The
  span of snapshots at these points contains the tensor Chebyshev interpolant of the parameter-to-vector
  map, whose error decays geometrically with m for a map analytic over the box (Trefethen, *Approximation
  Theory and Approximation Practice*, 2013, ch. 8); the points cluster towards the faces, where a fixed
  basis is hardest to keep accurate, and none lies on a face or at a corner.
* :meth:`DesignBox.test_points` — where the accuracy of a box model is measured: every corner (2^d of them,
  the worst place for a basis sampled inside) and interior points of a scrambled Halton sequence (Owen 2017,
  scipy.stats.qmc), none of which is a Chebyshev training point.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field

import numpy as np
from scipy.stats import qmc

from gearsym import ModelError

#: Seed of the scrambled Halton sequence of :meth:`DesignBox.test_points` (fixed: the same points every run).
TEST_POINT_SEED = 11


@dataclass(frozen=True)
class DesignBox:
    """Closed ranges of named parameters: ``ranges[name] = (lower, upper)``, lower < upper, both finite.

    ``logarithmic`` maps names to an origin c: points along that axis are spaced evenly in log(value − c)
    (scale quantities — a thickness h ∝ γ − 1, a stiffness, a modulus — whose effects follow ratios, not
    differences; c < lower). Other axes are spaced evenly in the value.
    """

    ranges: Mapping[str, tuple[float, float]]
    logarithmic: Mapping[str, float] = field(default_factory=dict)

    def __post_init__(self) -> None:
        checked = {}
        for name, bounds in self.ranges.items():
            try:
                lower, upper = (float(b) for b in bounds)
            except (TypeError, ValueError):
                raise ModelError(f"design box: {name} = {bounds!r} must be a pair (lower, upper) of numbers") from None
            if not (math.isfinite(lower) and math.isfinite(upper) and lower < upper):
                raise ModelError(f"design box: {name} = [{lower:g}, {upper:g}] must be finite with lower < upper")
            checked[name] = (lower, upper)
        if not checked:
            raise ModelError("design box: give at least one parameter range (name → (lower, upper))")
        origins = {name: float(c) for name, c in self.logarithmic.items() if name in checked}
        for name, origin in origins.items():
            if not origin < checked[name][0]:
                raise ModelError(f"design box: the log origin {origin:g} of {name} must lie below its range {checked[name]}")
        object.__setattr__(self, "ranges", checked)
        object.__setattr__(self, "logarithmic", origins)

    @property
    def names(self) -> list[str]:
        """The parameter names, in the order given."""
        return list(self.ranges)

    @property
    def dimension(self) -> int:
        """Number of parameters the box spans."""
        return len(self.ranges)

    def point(self, fractions: Iterable[float]) -> dict[str, float]:
        """The point at ``fractions`` ∈ [0, 1] of each axis (in :attr:`names` order; log axes in log(value − c))."""
        out = {}
        for (name, (lower, upper)), f in zip(self.ranges.items(), fractions):
            if name in self.logarithmic:
                c = self.logarithmic[name]
                out[name] = c + (lower - c) * ((upper - c) / (lower - c)) ** f
            else:
                out[name] = lower + f * (upper - lower)
        return out

    def enlarged(self, fraction: float) -> DesignBox:
        """The box with every axis extended by ``fraction`` of its length on both sides (log axes in log(value − c))."""
        extended = self.point([-fraction] * self.dimension), self.point([1 + fraction] * self.dimension)
        return DesignBox({n: (extended[0][n], extended[1][n]) for n in self.names}, self.logarithmic)

    def contains(self, values: Mapping[str, float]) -> bool:
        """True if every boxed parameter in ``values`` lies in its range."""
        return all(lower <= values[n] <= upper for n, (lower, upper) in self.ranges.items() if n in values)

    def centre(self) -> dict[str, float]:
        """The centre of the box."""
        return self.point([0.5] * self.dimension)

    def corners(self) -> list[dict[str, float]]:
        """The 2^d corners."""
        return [self.point(c) for c in itertools.product((0.0, 1.0), repeat=self.dimension)]

    def chebyshev_grid(self, points: int | Mapping[str, int]) -> list[dict[str, float]]:
        """The tensor grid of first-kind Chebyshev points, ``points`` per axis (an int, or name → count)."""
        counts = {n: points for n in self.names} if isinstance(points, int) else dict(points)
        missing = [n for n in self.names if n not in counts]
        if missing or any(not isinstance(counts[n], int) or counts[n] < 1 for n in self.names):
            raise ModelError(f"design box: points per axis {counts!r} must give an integer ≥ 1 for each of {self.names}")
        axes = [0.5 * (1 - np.cos((2 * np.arange(1, counts[n] + 1) - 1) * np.pi / (2 * counts[n]))) for n in self.names]
        return [self.point(f) for f in itertools.product(*axes)]

    def test_points(self, interior: int) -> list[dict[str, float]]:
        """Every corner, then ``interior`` points of a scrambled Halton sequence (fixed seed) inside the box."""
        sequence = qmc.Halton(d=self.dimension, scramble=True, seed=TEST_POINT_SEED).random(interior) if interior else []
        return self.corners() + [self.point(f) for f in sequence]
