"""Axial and torsional vibration of a uniform shaft: exact rod frequencies and convergence, both mass rules.

Exact (standard; e.g. S. S. Rao, Vibration of Continuous Systems, Wiley 2007): with wave speed c = √(E/ρ) (axial)
or c = √(G/ρ) (torsion of a circular section, J the torsion constant), free–free f_n = n c/(2L),
fixed–free f_n = (2n − 1) c/(4L).

Two-node linear elements on a uniform mesh have the discrete modes of the continuum (sampled cosines and
sines, also at a free end), so their frequencies follow the discrete dispersion relation at the continuum
wave numbers k:

* consistent mass ρAh/6·[2 1; 1 2]: ω_h² = (6c²/h²)(1 − cos kh)/(2 + cos kh), ω_h/ω = 1 + (kh)²/24 + …,
  second order: with 10 elements 0.41 %, 1.65 %, 3.73 % (free–free) and 0.10 %, 0.93 %, 2.59 % (fixed–free)
  for modes 1–3;
* blended mass ρAh/12·[5 1; 1 5] (components/shaft/timoshenko.py: Marfurt 1984, Ainsworth &
  Wajid 2010): ω_h² = (12c²/h²)(1 − cos kh)/(5 + cos kh), ω_h/ω = 1 − (kh)⁴/480 + …, fourth order: with
  10 elements −0.002 %, −0.033 %, −0.17 % (free–free) and −0.0001 %, −0.010 %, −0.081 % (fixed–free).
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np
import pytest

from components.shaft import ShaftMaterial, ShaftSegment, TimoshenkoShaft
from gearsym import System, modal_analysis

E, NU, RHO = 206e9, 0.3, 7850.0
G = E / (2 * (1 + NU))
LENGTH, OUTER, INNER = 1.5, 0.12, 0.06
COORDINATE = {"axial": "z", "torsion": "theta_z"}
SPEED = {"axial": np.sqrt(E / RHO), "torsion": np.sqrt(G / RHO)}


@lru_cache(maxsize=None)
def rod_frequencies(motion: str, support: str, elements: int, mass: str = "blended") -> np.ndarray:
    """Non-zero natural frequencies [Hz] of the shaft with only the ``motion`` coordinates free."""
    shaft = TimoshenkoShaft("rod", [ShaftSegment(LENGTH, OUTER, INNER, elements)], ShaftMaterial(E, NU, RHO),
                            mass=mass)
    system = System()
    system.add(shaft)
    kept = COORDINATE[motion]
    grounded = [c for c in shaft.coordinates if not c.name.endswith(f".{kept}")]
    if support == "fixed-free":
        grounded.append(shaft.node_coordinate(1, kept))
    system.ground(*grounded)
    result = modal_analysis(system.assemble([]))
    assert result.rigid_body_count == (1 if support == "free-free" else 0)
    return result.frequencies_hz[~result.rigid]


def exact_frequencies(motion: str, support: str, count: int = 3) -> np.ndarray:
    n = np.arange(1, count + 1)
    c = SPEED[motion]
    return n * c / (2 * LENGTH) if support == "free-free" else (2 * n - 1) * c / (4 * LENGTH)


def wave_numbers_times_h(support: str, elements: int, count: int = 3) -> np.ndarray:
    n = np.arange(1, count + 1)
    return (n * np.pi if support == "free-free" else (2 * n - 1) * np.pi / 2) / elements


def errors(motion: str, support: str, elements: int, mass: str = "blended") -> np.ndarray:
    """Relative errors of modes 1–3 against the exact formulas."""
    return rod_frequencies(motion, support, elements, mass)[:3] / exact_frequencies(motion, support) - 1


CASES = [(m, s) for m in ("axial", "torsion") for s in ("free-free", "fixed-free")]
DISPERSION = {  # (ω h / c)² as a function of kh (module doc)
    "consistent": lambda kh: 6 * (1 - np.cos(kh)) / (2 + np.cos(kh)),
    "blended": lambda kh: 12 * (1 - np.cos(kh)) / (5 + np.cos(kh)),
}


@pytest.mark.parametrize("mass", ["blended", "consistent"])
@pytest.mark.parametrize("motion, support", CASES)
def test_rod_frequencies_equal_the_discrete_dispersion_relation(motion, support, mass):
    """10 elements: f_h = (c/2πh) √(dispersion(kh)) at the exact k, to 1e-10, for either mass (module doc)."""
    h = LENGTH / 10
    kh = wave_numbers_times_h(support, 10)
    discrete = SPEED[motion] / (2 * np.pi * h) * np.sqrt(DISPERSION[mass](kh))
    assert np.allclose(rod_frequencies(motion, support, 10, mass)[:3], discrete, rtol=1e-10, atol=0)


@pytest.mark.parametrize("motion, support", CASES)
def test_rod_frequencies_against_exact_formulas_10_elements(motion, support):
    """Blended mass, 10 elements: modes 1–3 within 0.5 % of the exact formulas (the required accuracy),
    below them (the blended mass lags), and each error within 5 % of the predicted −(kh)⁴/480."""
    error = errors(motion, support, 10)
    assert np.all(np.abs(error) < 0.005), error
    assert np.all(error < 0)
    predicted = -wave_numbers_times_h(support, 10) ** 4 / 480
    assert np.allclose(error, predicted, rtol=0.05), (error, predicted)


@pytest.mark.parametrize("motion, support", CASES)
def test_rod_frequency_convergence_is_fourth_order(motion, support):
    """Blended mass: observed order log2(e_n / e_2n) for 10 → 20 → 40 elements, modes 1–3: 4 within 0.1."""
    e = [errors(motion, support, n) for n in (10, 20, 40)]
    for coarse, fine in zip(e, e[1:]):
        order = np.log2(coarse / fine)
        assert np.all(np.abs(order - 4.0) < 0.1), order


@pytest.mark.parametrize("motion, support", CASES)
def test_consistent_mass_rod_frequencies_against_exact_formulas(motion, support):
    """mass="consistent": 10 elements: mode 1 within 0.5 %, each mode's error within 2 % of the predicted
    (kh)²/24 (above the exact: consistent mass is stiff); modes 1–3 within 0.5 % only from 40 elements."""
    error_10 = errors(motion, support, 10, "consistent")
    assert abs(error_10[0]) < 0.005
    assert np.all(error_10 > 0)
    assert np.allclose(error_10, wave_numbers_times_h(support, 10) ** 2 / 24, rtol=0.02)
    assert np.abs(error_10).max() > 0.005  # the consistent option misses the target at 10 elements
    assert np.all(np.abs(errors(motion, support, 40, "consistent")) < 0.005)


@pytest.mark.parametrize("motion, support", CASES)
def test_consistent_mass_rod_frequency_convergence_is_second_order(motion, support):
    """mass="consistent": observed order log2(e_n / e_2n), 10 → 20 → 40 elements, modes 1–3: 2 within 0.05."""
    e = [errors(motion, support, n, "consistent") for n in (10, 20, 40)]
    for coarse, fine in zip(e, e[1:]):
        order = np.log2(coarse / fine)
        assert np.all(np.abs(order - 2.0) < 0.05), order
