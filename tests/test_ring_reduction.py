"""The reduced ring against the full one: frequencies below the cutoff and the static rim deflection.

Source of the method: modal truncation with static correction ("modal truncation augmentation"),
Craig & Kurdila, *Fundamentals of Structural Dynamics* (2006), §14.6; docs/ring-notes.md, §Reduced ring (fixed numeric
basis, symbolic ΦᵀK(p)Φ). Facts checked: at the basis' parameter values the kept frequencies are the
full ring's and the static response to the correction load patterns is exact (the basis spans K⁻¹F);
a basis computed at one point is first-order only (at γ = 1.105 already ~0.5 % off: the Ritz unknowns are
amplitudes of functions of r̄/h, so a fixed Φ stretches radially with γ), while a basis sampled at the
ends of a range (γ ∈ {1.05, 1.2}, K_t ∈ {6, 30}·1e10 N/m, Table 4 low/high) stays within 1 % inside it
(γ = 1.15 with K_t = 6e10 N/m); the reduced ring's ports and stresses are the full ring's of q = Φη.

Ring: the 5-MW ring (R0 = 1027.5 mm, B = 505 mm, γ = 1.1, Table 4 medium supports) at G = Q = 3,
n_max = 10, reduced below 2500 Hz with corrections for five contact lines at the pitch radius 1050.5 mm.
"""

from __future__ import annotations

import numpy as np
import pytest

from components.ring import (
    FlexibleRing, ReducedRing, RingRecovery, lowest_frequencies, ring_modes, static_response,
)
from gearsym import ModelError, System, ca, modal_analysis

PITCH, R0, WIDTH = 1.0505, 1.0275, 0.505
ANGLES = 2 * np.pi * np.arange(5) / 5
LOAD = 1e5


SAMPLES = [{"ring.gamma": 1.05}, {"ring.gamma": 1.2}, {"ring.support_transverse": 6e10}, {"ring.support_transverse": 30e10}]


def _reduced(full, lines, samples=()):
    reduced = ReducedRing(full, cutoff=2500.0, loads=lines, samples=samples)
    system = System()
    system.add(reduced)
    return reduced, system.assemble()


@pytest.fixture(scope="module")
def pair():
    full = FlexibleRing("ring", inner_radius=R0, face_width=WIDTH, axial_order=3, radial_order=3, max_wave=10)
    lines = [full.contact_line(t, radius=PITCH) for t in ANGLES]
    return full, lines, _reduced(full, lines), _reduced(full, lines, SAMPLES)


def _rim_deflection(ring, q, values=None):
    """u_r at the outer surface, mid-width, behind planet 1."""
    h = ring.thickness(values)
    return RingRecovery(ring, WIDTH / 2, 0.0, h, values).displacements(q)["u_r"][0]


def _loads(ring, lines, values=None):
    return sum(ring.site_operator(line, "displacement", values).T @ (LOAD * np.array([np.cos(t), np.sin(t), 0.0]))
               for line, t in zip(lines, ANGLES))


@pytest.mark.parametrize("sampled, values, frequency_tol, rim_tol", [
    (False, None, 1e-9, 1e-8),
    (True, None, 1e-6, 1e-8),
    (True, {"ring.gamma": 1.15, "ring.support_transverse": 6e10}, 1e-2, 5e-3),
    (True, {"ring.gamma": 1.105}, 1e-3, 1e-4),
])
def test_ring_reduced_matches_full_frequencies_and_rim_deflection(pair, sampled, values, frequency_tol, rim_tol):
    """Frequencies below the cutoff and the static rim deflection under five contact-line loads, reduced vs full."""
    full, lines, single, multi = pair
    reduced, model = multi if sampled else single
    modes = ring_modes(full, values)
    kept = int(np.sum(single[0].frequencies_hz < single[0].cutoff))
    reduced_hz = modal_analysis(model, values, count=kept).frequencies_hz
    full_hz = lowest_frequencies(modes, kept)
    np.testing.assert_allclose(reduced_hz[full_hz > 0], full_hz[full_hz > 0], rtol=frequency_tol)

    q_full = static_response(modes, _loads(full, lines, values))
    matrices = model.static_matrices(values)
    eta = np.linalg.solve(matrices.K.toarray(), reduced.basis.T @ _loads(full, lines, values))
    assert _rim_deflection(reduced, eta, values) == pytest.approx(_rim_deflection(full, q_full, values), rel=rim_tol)


def test_ring_single_point_basis_is_first_order_only(pair):
    """Without samples, γ = 1.105 (0.5 % off the basis) already puts some kept frequency more than 0.2 % off."""
    full, _, (reduced, model), _ = pair
    values = {"ring.gamma": 1.105}
    kept = int(np.sum(reduced.frequencies_hz < reduced.cutoff))
    full_hz = lowest_frequencies(ring_modes(full, values), kept)
    assert np.max(np.abs(modal_analysis(model, values, count=kept).frequencies_hz / full_hz - 1)) > 2e-3


def test_ring_reduced_ports_and_stresses_are_those_of_the_expanded_field(pair):
    """Reduced port u(η) and stresses(η) equal the full ring's at q = Φη."""
    full, lines, (reduced, _), _ = pair
    eta = np.random.default_rng(5).standard_normal(len(reduced.coordinates))
    port_r, port_f = reduced.site_port(lines[2]), full.site_port(lines[2])
    p = [full.values()[role] for role in full.symbol]
    f_r = ca.Function("r", [ca.vertcat(*[c.q for c in reduced.coordinates]), ca.vertcat(*reduced.symbol.values())], [port_r.u])
    f_f = ca.Function("f", [ca.vertcat(*[c.q for c in full.coordinates]), ca.vertcat(*full.symbol.values())], [port_f.u])
    np.testing.assert_allclose(np.asarray(f_r(eta, p)), np.asarray(f_f(reduced.expand(eta), p)), rtol=1e-10, atol=1e-16)
    points = (np.array([0.0, 0.2, 0.5]), np.array([0.1, 1.0, 2.0]), np.array([0.023, 0.05, 0.09]))
    np.testing.assert_allclose(RingRecovery(reduced, *points).von_mises(eta),
                               RingRecovery(full, *points).von_mises(reduced.expand(eta)), rtol=1e-10)


def test_ring_cutoff_below_the_first_mode_is_refused(pair):
    """A cutoff at or below the first natural frequency keeps nothing: ModelError stating the rule."""
    full = pair[0]
    first = lowest_frequencies(ring_modes(full), 1)[0]
    with pytest.raises(ModelError, match="below the first mode"):
        ReducedRing(full, cutoff=0.9 * first)
    with pytest.raises(ModelError, match="must be a finite number > 0"):
        ReducedRing(full, cutoff=-1.0)
