"""Frequency sensitivities from the symbolic model against central finite differences.

Source of the formula: Fox & Kapoor, AIAA J. 6(12):2426–2429 (1968): ∂ω/∂p = φᵀ(∂K/∂p − ω²∂M/∂p)φ / 2ω.
The oracle is a central difference of the recomputed frequency (relative step 1e-5).
"""

from __future__ import annotations

import numpy as np
import pytest

from gearsym import AnalysisError, modal_analysis
from gearsym.sensitivity import frequency_sensitivities
from components.planetary import load

PARAMETERS = [
    "sun_planet1.stiffness",
    "ring_planet2.stiffness",
    "planet1.mass",
    "planet3.inertia_zz",
    "carrier.inertia_zz",
    "ring_support.kappa_z",
    "planet2_bearing.k_y",
    "sun_support.k_x",
]


def _central_difference(model, mode: int, name: str, step: float = 1e-5) -> float:
    value = model.parameter(name).value
    h = step * value
    up = modal_analysis(model, {name: value + h}).frequencies_hz[mode]
    down = modal_analysis(model, {name: value - h}).frequencies_hz[mode]
    return (up - down) / (2 * h)


def test_frequency_sensitivities_match_finite_differences(lin_parker_config):
    """Simple (rotational) modes of LP99 with N = 4 planets, for masses, inertias, mesh and bearing stiffnesses."""
    model = load(lin_parker_config, {"stage.planets": 4}).model
    modes = modal_analysis(model)
    simple = [k for k in range(len(modes)) if not modes.rigid[k]
              and np.sum(np.abs(modes.eigenvalues - modes.eigenvalues[k]) < 1e-6 * modes.eigenvalues[k]) == 1]
    assert len(simple) >= 8
    chosen = simple[:3] + simple[-2:]
    derivative = frequency_sensitivities(model, modes, chosen, PARAMETERS)
    for row, k in enumerate(chosen):
        for col, name in enumerate(PARAMETERS):
            fd = _central_difference(model, k, name)
            scale = max(abs(fd), 1e-6 * modes.frequencies_hz[k] / model.parameter(name).value)
            assert abs(derivative[row, col] - fd) <= 1e-4 * scale, (k, name, derivative[row, col], fd)


def test_repeated_frequency_is_refused(lin_parker_config):
    """A translational (double) mode has no unique derivative: the call says so instead of returning one."""
    model = load(lin_parker_config, {"stage.planets": 4}).model
    modes = modal_analysis(model)
    double = next(k for k in range(1, len(modes)) if abs(modes.eigenvalues[k] - modes.eigenvalues[k + 1]) < 1e-8 * modes.eigenvalues[k])
    with pytest.raises(AnalysisError, match="repeated"):
        frequency_sensitivities(model, modes, [double], PARAMETERS[:1])
