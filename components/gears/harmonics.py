"""Mesh harmonics cos(hΩt), sin(hΩt) shared by all meshes, and numeric evaluation of time expressions.

All meshes of a planetary stage run at the same mesh frequency f_m, so their Fourier-series
stiffnesses and transmission errors are sums of the *same* time functions cos(hΩt), sin(hΩt),
Ω = 2π f_m, h = 1 … H, weighted by phase-dependent coefficients. :class:`MeshHarmonics` builds those
functions once, as CasADi SX expressions of the time symbol ``gearsym.TIME``; every mesh built from
the same object refers to the same nodes, so the generated code evaluates them once per step for
all meshes rather than once per mesh (docs/casadi-notes.md, §Symbolic differentiation).
By default only cos(Ωt) and sin(Ωt) are evaluated; the higher harmonics follow by the angle-addition
recurrence

    cos((h+1)x) = cos(hx) cos x − sin(hx) sin x,     sin((h+1)x) = sin(hx) cos x + cos(hx) sin x,

(4 products and 2 sums per harmonic; rounding grows like h·ε, about 1e-14 at h = 50).

:func:`evaluate` and :func:`period_mean` evaluate such expressions numerically (tests, plots).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence

import numpy as np

from gearsym import TIME, ModelError, ca

__all__ = ["MeshHarmonics", "evaluate", "period_mean", "phase_harmonics"]


def _angle_multiples(cos1: ca.SX, sin1: ca.SX, count: int) -> tuple[list[ca.SX], list[ca.SX]]:
    cosines, sines = [cos1], [sin1]
    for _ in range(count - 1):
        c, s = cosines[-1], sines[-1]
        cosines.append(c * cos1 - s * sin1)
        sines.append(s * cos1 + c * sin1)
    return cosines, sines


class MeshHarmonics:
    """cos(hΩt) and sin(hΩt), h = 1 … ``count``, Ω = 2π ``frequency``, as shared SX expressions.

    ``frequency`` f_m [Hz]: a float or an SX (a parameter symbol, so that the speed stays symbolic);
    ``time``: the time symbol (default ``gearsym.TIME``); ``recurrence``: build h ≥ 2 by angle addition
    (default) rather than by calling cos/sin for each h.
    """

    def __init__(
        self, frequency: ca.SX | float, count: int, *, time: ca.SX = TIME, recurrence: bool = True
    ) -> None:
        if isinstance(count, bool) or int(count) != count or count < 1:
            raise ModelError(f"harmonics: count = {count!r} breaks the rule count ≥ 1 (an integer)")
        if not isinstance(frequency, ca.SX) and not float(frequency) > 0.0:
            raise ModelError(f"harmonics: frequency = {frequency!r} Hz breaks the rule f_m > 0")
        self.frequency = frequency
        self.count = int(count)
        self.time = time
        self.angle = 2.0 * math.pi * frequency * time  # Ωt
        if recurrence:
            self._cos, self._sin = _angle_multiples(ca.cos(self.angle), ca.sin(self.angle), self.count)
        else:
            self._cos = [ca.cos(h * self.angle) for h in range(1, self.count + 1)]
            self._sin = [ca.sin(h * self.angle) for h in range(1, self.count + 1)]

    def cos(self, h: int) -> ca.SX:
        """cos(hΩt), 1 ≤ h ≤ count."""
        return self._cos[self._index(h)]

    def sin(self, h: int) -> ca.SX:
        """sin(hΩt), 1 ≤ h ≤ count."""
        return self._sin[self._index(h)]

    def _index(self, h: int) -> int:
        if not 1 <= h <= self.count:
            raise ModelError(f"harmonics: h = {h} breaks the rule 1 ≤ h ≤ {self.count}")
        return h - 1


def phase_harmonics(phase: ca.SX | float, count: int) -> tuple[list, list]:
    """cos(2πhγ), sin(2πhγ), h = 1 … count, for a mesh phase γ (numbers if γ is a number)."""
    if isinstance(phase, ca.SX):
        return _angle_multiples(ca.cos(2 * math.pi * phase), ca.sin(2 * math.pi * phase), count)
    gamma = float(phase)
    return ([math.cos(2 * math.pi * h * gamma) for h in range(1, count + 1)],
            [math.sin(2 * math.pi * h * gamma) for h in range(1, count + 1)])


def evaluate(
    expression: ca.SX | float,
    times: Sequence[float] | np.ndarray,
    values: Mapping[ca.SX, float] | None = None,
    *,
    time: ca.SX = TIME,
) -> np.ndarray:
    """The scalar ``expression`` of ``time`` evaluated at ``times`` [s] with ``values`` for its other symbols.

    ``values`` maps each other symbol (an SX scalar such as a Parameter's ``symbol``) to a number;
    a symbol left without a value raises ModelError naming it.
    """
    expression = ca.SX(expression)
    if expression.shape != (1, 1):
        raise ModelError(f"evaluate: the expression must be a scalar, got shape {expression.shape}")
    pairs = [(ca.SX(symbol), float(value)) for symbol, value in dict(values or {}).items()]
    symbols = [s for s in ca.symvar(expression) if not ca.is_equal(s, time)]
    inputs, numbers, missing = [], [], []
    for symbol in symbols:
        match = [value for key, value in pairs if ca.is_equal(key, symbol)]
        if match:
            inputs.append(symbol)
            numbers.append(match[0])
        else:
            missing.append(symbol.name())
    if missing:
        raise ModelError(f"evaluate: no value given for the symbol(s) {missing}")
    function = ca.Function("evaluate", [time, *inputs], [expression])
    t = np.asarray(times, dtype=float).ravel()
    mapped = function.map(max(1, t.size))
    result = mapped(ca.DM(t).T, *numbers)
    return np.array(ca.DM(result).full(), dtype=float).ravel()


def period_mean(
    expression: ca.SX | float,
    period: float,
    values: Mapping[ca.SX, float] | None = None,
    *,
    samples: int = 20000,
    start: float = 0.0,
    time: ca.SX = TIME,
) -> float:
    """(1/T) ∫_start^{start+T} expression dt by the midpoint rule on ``samples`` points.

    Exact (to rounding) for trigonometric polynomials of degree < samples; for a rectangular wave the
    error is below (jump)/samples.
    """
    if not period > 0.0:
        raise ModelError(f"period_mean: period = {period!r} s breaks the rule T > 0")
    t = start + (np.arange(samples) + 0.5) * period / samples
    return float(np.mean(evaluate(expression, t, values, time=time)))
