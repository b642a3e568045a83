"""Amplitude spectra of periodic histories: a component a·cos(2πf_k t + φ) on a bin reads a (the DFT of whole periods)."""

from __future__ import annotations

import numpy as np
import pytest

from components.planetary.spectra import amplitude_spectrum, sampling_step
from gearsym import AnalysisError


def test_amplitudes_of_a_sum_of_harmonics():
    """Mean, harmonics 1, 3, 7 and the Nyquist bin of a 64-sample period read back exactly (1e-12)."""
    n, period = 64, 0.05
    t = np.arange(n) * period / n
    values = 3.0 + 2.0 * np.cos(2 * np.pi * t / period + 0.4) + 0.5 * np.sin(2 * np.pi * 3 * t / period) \
        - 0.25 * np.cos(2 * np.pi * 7 * t / period - 1.0) + 0.1 * np.cos(np.pi * n * t / period)
    spectrum = amplitude_spectrum(t, np.column_stack([values, 2 * values]), ["a", "b"], "N", fundamental=1 / period)
    expected = np.zeros(n // 2 + 1)
    expected[[0, 1, 3, 7, n // 2]] = [3.0, 2.0, 0.5, 0.25, 0.1]
    np.testing.assert_allclose(spectrum.channel("a"), expected, atol=1e-12)
    np.testing.assert_allclose(spectrum.channel("b"), 2 * expected, atol=1e-12)
    np.testing.assert_allclose(spectrum.frequencies[[1, 3]], [1 / period, 3 / period], rtol=1e-12)
    np.testing.assert_allclose(spectrum.at_harmonics(3)[:, 0], [2.0, 0.0, 0.5], atol=1e-12)
    records = spectrum.records(relative_floor=0.2)  # above 0.2 × 4 N, the largest line (channel b at 20 Hz)
    assert {(r["channel"], round(r["frequency_hz"])) for r in records} == {("a", 20), ("b", 20), ("b", 60)}


def test_several_periods_put_the_lines_on_every_periods_th_bin():
    """Three periods of the same signal: the same amplitudes on bins 3k, nothing between (1e-12)."""
    n, period = 32, 1.0
    t = np.arange(3 * n) * period / n
    values = np.cos(2 * np.pi * t / period) + 0.3 * np.cos(4 * np.pi * t / period)
    spectrum = amplitude_spectrum(t, values, ["x"], "m")
    amplitudes = spectrum.channel("x")
    assert amplitudes[3] == pytest.approx(1.0) and amplitudes[6] == pytest.approx(0.3)
    assert np.delete(amplitudes, [3, 6]).max() < 1e-12


def test_bad_histories_are_refused():
    """Non-uniform times and values that do not match the times and channels name the rule."""
    with pytest.raises(AnalysisError, match="uniformly sampled"):
        sampling_step(np.array([0.0, 1.0, 2.5]))
    with pytest.raises(AnalysisError, match="at least 2"):
        sampling_step(np.array([0.0]))
    with pytest.raises(AnalysisError, match="do not match"):
        amplitude_spectrum(np.arange(4.0), np.ones((4, 2)), ["a"], "N")
