"""Convergence of the 5-MW ring in G, Q, n_max (studies/ring_convergence.py), and the defaults it justifies.

Source: the study's own reference resolution (G = Q = 8, n_max = 80). The bases are nested in G, Q and
n_max, so a Ritz model converges monotonically: frequencies from above (Rayleigh–Ritz bound) and the
compliance Fᵀq from below — here Fᵀq = 5F × the contact-line deflection, by the loads' symmetry (a
pointwise value such as the rim deflection has no such bound); docs/ring-notes.md, §Point loads, on the
contact-line deflection (local, logarithmically singular part). The criterion: the first 20
frequencies and the rim deflection under five equal radial pitch-line loads converged to 0.5 % at the
defaults. The fast test runs a small grid; the slow one the full grid.
"""

from __future__ import annotations

import numpy as np
import pytest

from components.ring.flexible import DEFAULT_AXIAL_ORDER, DEFAULT_MAX_WAVE, DEFAULT_RADIAL_ORDER
from studies.ring_convergence import FULL_GRID, QUICK_GRID, QUICK_REFERENCE, REFERENCE, ring_convergence


def test_ring_convergence_quick_grid(tmp_path):
    """Nested grid up to (4, 4, 20): frequencies fall and the compliance grows monotonically; CSV written."""
    path = tmp_path / "ring_convergence.csv"
    rows = ring_convergence(QUICK_GRID, QUICK_REFERENCE, csv_path=path)
    reference, others = rows[0], rows[1:]
    assert (reference.axial_order, reference.radial_order, reference.max_wave) == QUICK_REFERENCE
    assert reference.frequency_error == 0.0 and reference.rim_error == 0.0
    nested = others + [reference]  # (2, 2, 10) ⊂ (3, 3, 10) ⊂ (3, 3, 20) ⊂ (4, 4, 20)
    for coarse, fine in zip(nested, nested[1:]):
        assert np.all(np.array(fine.frequencies_hz) <= np.array(coarse.frequencies_hz) * (1 + 1e-10))
        assert fine.contact_line_deflection > coarse.contact_line_deflection
    assert others[-1].rim_error < others[0].rim_error  # n_max 10 → 20
    assert len(path.read_text().splitlines()) == len(rows) + 1


@pytest.mark.slow
def test_ring_convergence_full_grid_justifies_the_defaults():
    """Full grid against (8, 8, 80): the default (G, Q, n_max) is within 0.5 % in the first 20 frequencies and the rim deflection."""
    rows = ring_convergence(FULL_GRID, REFERENCE)
    default = next(r for r in rows if (r.axial_order, r.radial_order, r.max_wave)
                   == (DEFAULT_AXIAL_ORDER, DEFAULT_RADIAL_ORDER, DEFAULT_MAX_WAVE))
    assert default.frequency_error < 5e-3
    assert default.rim_error < 5e-3
