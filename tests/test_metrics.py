"""Dynamic factor and load-sharing coefficient on force histories with known answers (definitions: docs/validation.md, §11)."""

from __future__ import annotations

import numpy as np
import pytest

from components.planetary.metrics import dynamic_factor, load_sharing, load_sharing_coefficient
from gearsym import AnalysisError


def test_equal_sharing_is_one_and_an_error_shows():
    t = np.linspace(0, 1, 201)
    equal = np.tile(1000 * (1 + 0.05 * np.sin(2 * np.pi * t))[:, None], (1, 5))
    assert load_sharing_coefficient(equal) == pytest.approx(1.0, abs=1e-14)
    assert dynamic_factor(equal, 1000.0) == pytest.approx(1.05, rel=1e-4)
    skewed = equal.copy()
    skewed[:, 2] *= 1.1  # one planet carries 10 % more: L = 5·1.1/(4 + 1.1)
    assert load_sharing_coefficient(skewed) == pytest.approx(5 * 1.1 / 5.1, rel=1e-12)
    np.testing.assert_allclose(load_sharing(skewed).sum(axis=1), 5.0)


def test_bad_inputs():
    with pytest.raises(AnalysisError, match="static mesh force must be > 0"):
        dynamic_factor(np.ones((3, 2)), 0.0)
    with pytest.raises(AnalysisError, match="positive total"):
        load_sharing(np.zeros((3, 2)))
