"""The adaptive reference: CasADi's CVODES (SUNDIALS) on the equations about the static equilibrium.

First-order form y = (x, ẋ), ẏ = (ẋ, M⁻¹(r(t) − Cẋ − K̄x − P ΔH(t) Pᵀx)), the same split equations
the compiled schemes integrate (:mod:`gearsym.dynamics`), with the numeric matrices of one parameter
set as constants. Used to check the fixed-step schemes and as a baseline; not code-generated (CVODES
cannot be). Source: Hindmarsh et al., "SUNDIALS", ACM TOMS 31(3):363–396, 2005.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np

from gearsym.casadi_setup import ca, dense, to_dm
from gearsym.dynamics import LinearDynamics
from gearsym.errors import AnalysisError
from gearsym.integrators import block_inverse


@dataclass(frozen=True)
class ReferenceResponse:
    """States and excited-spring forces at the requested times, and the wall time of the solve."""

    times: np.ndarray
    displacement: np.ndarray
    velocity: np.ndarray
    spring_forces: np.ndarray
    seconds: float


def cvodes_response(
    dynamics: LinearDynamics,
    times: np.ndarray,
    *,
    method: str = "bdf",
    rtol: float = 1e-9,
    atol: float = 1e-12,
    t0: float = 0.0,
    max_steps: int = 10_000_000,
    initial_displacement: np.ndarray | None = None,
    initial_velocity: np.ndarray | None = None,
) -> ReferenceResponse:
    """Integrate from x(t0), ẋ(t0) (default: rest in the static equilibrium) and report at ``times`` (> t0)."""
    times = np.asarray(times, dtype=float)
    if times.size == 0 or np.any(np.diff(times) <= 0) or times[0] <= t0:
        raise AnalysisError("reference output times must increase and follow t0")
    if method not in ("bdf", "adams"):
        raise AnalysisError(f"unknown CVODES method {method!r}; use 'bdf' or 'adams'")
    n = dynamics.size
    y = ca.MX.sym("y", 2 * n)
    t = ca.MX.sym("t")
    x, v = y[:n], y[n:]
    p = ca.DM(dynamics.parameter_values)
    A = ca.DM(dynamics.A)
    k, e = dynamics.springs.excitation(t, p)
    s, k_mean, e_mean = (ca.DM(a) for a in (dynamics.static_deflection, dynamics.mean_stiffness, dynamics.mean_offset))
    ax = ca.mtimes(A.T, x)
    g = k * (e + s) - k_mean * (e_mean + s)
    weights = (k - k_mean) * ax
    unilateral = ca.DM(dynamics.springs.unilateral.astype(float))
    if dynamics.springs.unilateral.any():
        delta = s + ax + e
        weights = weights - unilateral * (delta < 0) * (k * delta + ca.DM(dynamics.damping) * ca.mtimes(A.T, v))
    r = -ca.mtimes(A, g)
    if dynamics.loads_vary:
        r = r + dynamics.load_variation(t, p)
    residual = r - ca.mtimes(to_dm(dynamics.C), v) - ca.mtimes(to_dm(dynamics.K), x) - ca.mtimes(A, weights)
    if dynamics.elements.count:  # − E ΔH_E(t)(Eᵀx + s_E): the time-varying elements' stiffness and forcing
        E = to_dm(dynamics.elements.selection(n))
        gathered = x[dynamics.elements.index.tolist()] + ca.DM(dynamics.element_deflection)
        residual = residual - ca.mtimes(E, ca.mtimes(dynamics.elements.variation(t, p), gathered))
    acceleration = ca.mtimes(to_dm(block_inverse(dynamics.M)), residual)
    options = {"abstol": atol, "reltol": rtol, "max_num_steps": max_steps,
               "linear_multistep_method": method, "nonlinear_solver_iteration": "newton" if method == "bdf" else "functional"}
    solver = ca.integrator("reference", "cvodes", {"x": y, "t": t, "ode": ca.vertcat(v, acceleration)}, t0, list(times), options)
    start = time.perf_counter()
    y0 = np.concatenate([np.zeros(n) if initial_displacement is None else initial_displacement,
                         np.zeros(n) if initial_velocity is None else initial_velocity])
    states = dense(solver(x0=y0)["xf"])
    seconds = time.perf_counter() - start
    X, V = states[:n].T, states[n:].T
    forces = np.array([dynamics.spring_forces(tk, X[j], V[j]) for j, tk in enumerate(times)]) if dynamics.springs.count else np.zeros((len(times), 0))
    if dynamics.springs.unilateral.any():
        for j, tk in enumerate(times):
            _, e = dynamics.excitation(tk)
            delta = dynamics.static_deflection + dynamics.A.T @ X[j] + e
            forces[j] = np.where(dynamics.springs.unilateral, np.where(delta > 0, np.maximum(forces[j], 0), 0), forces[j])
    return ReferenceResponse(times, X, V, forces, seconds)
