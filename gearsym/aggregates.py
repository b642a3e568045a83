"""Maxima of sampled quantities as CasADi expressions: the exact maximum and a smooth Kreisselmeier–Steinhauser one.

* :func:`sample_maximum` — max_j v_j. Its derivative is that of the maximal sample (the envelope theorem: the
  maximiser may move, but to first order only the value at it changes), exact where the maximiser is unique;
  where two samples tie it is a one-sided derivative (the maximum is not differentiable there).
* :func:`ks_maximum` — the Kreisselmeier–Steinhauser aggregate in its mean form,

      KS_ρ(v) = s · (1/ρ) ln( (1/n) Σ_j exp(ρ v_j / s) ),   s = (1/n) Σ_j |v_j|,

  smooth in every sample, a lower bound of max_j v_j that approaches it as ρ → ∞ (Kreisselmeier & Steinhauser,
  "Systematic control design by optimizing a vector performance index", IFAC Proc. 12(7):113–117, 1979).
  The mean (rather than the sum) makes it a quadrature of (1/T)∫exp(ρv/s)dt, independent of the sampling once
  that is fine; the scale s makes ρ dimensionless: the gap to the maximum is at most (s/ρ)·ln(n/n*), n* the
  samples within s/ρ of the maximum. It is evaluated shifted by the exact maximum for overflow safety (the
  value and its derivatives do not depend on the shift).
"""

from __future__ import annotations

from gearsym.casadi_setup import ca
from gearsym.errors import AnalysisError

#: Default sharpness ρ of :func:`ks_maximum` (the gap to the maximum is about (scale/ρ)·ln of the peak's share).
KS_SHARPNESS = 2000.0


def sample_maximum(values: ca.MX) -> ca.MX:
    """max over all entries of ``values`` (module docstring)."""
    return ca.mmax(values)


def ks_maximum(values: ca.MX, sharpness: float = KS_SHARPNESS) -> ca.MX:
    """The mean-form Kreisselmeier–Steinhauser aggregate of all entries of ``values`` (module docstring)."""
    if not sharpness > 0:
        raise AnalysisError(f"KS aggregate: sharpness ρ = {sharpness} breaks the rule ρ > 0")
    flat = ca.vec(values)
    count = flat.numel()
    scale = ca.sum1(ca.fabs(flat)) / count
    shift = ca.mmax(flat)
    return shift + scale / sharpness * ca.log(ca.sum1(ca.exp(sharpness * (flat - shift) / scale)) / count)


__all__ = ["KS_SHARPNESS", "ks_maximum", "sample_maximum"]
