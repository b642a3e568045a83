"""The periodic steady state of a model by harmonic balance: numbers, and CasADi expressions of the parameters p.

A :class:`PeriodicSteadyState` is built once per model, excitation period T(p) (a number, or an expression of
the model's parameter symbols, e.g. of a speed) and number of harmonics H. It states the split equations of
:mod:`gearsym.dynamics` symbolically — M(p), C(p), K̄(p), ω(p) = 2π/T(p), the directions a_i(p) of the springs
whose stiffness or offset varies in time, Δk_i(t_j, p) = k_i − k̄_i and g_i = k_i(e_i + s_i) − k̄_i(ē_i + s_i) at the
N instants t_j = jT/N, s = Aᵀq̄ with q̄ = K̄⁻¹F̄ (a symbolic sparse solve), the blocks ΔH_j(t_j, p) of the other
time-varying elements with their forcing ΔH_j E_jᵀq̄ (channels P = [A | E]), and the time-varying loads
ΔL(t_j, p) — and passes them to the harmonic-balance solve (:class:`gearsym.harmonic_callbacks.HarmonicSolveFunction`), whose
exact derivatives make every quantity read off the steady state a differentiable CasADi expression of p:

    x(t) = Σ_{|h| ≤ H} c_h e^{ihωt}   (about q̄),     F_i(t) = k_i(t)(s_i + a_iᵀx + e_i(t)) + c_i a_iᵀẋ,

the spring forces of :mod:`gearsym.dynamics` (bilateral: the harmonic balance solves the linear model). Because
the instants are fractions of the period, a change of T moves them with it: the excitation is sampled at fixed
phases, so derivatives with respect to a speed are those of the response at fixed phase.

:meth:`PeriodicSteadyState.solve` gives the numbers at one parameter set (:class:`HarmonicSteadyState`, with time
histories on the N instants and the Floquet check of :mod:`gearsym.floquet`); :meth:`PeriodicSteadyState.expressions`
gives the symbolic harmonics, channel deflections and spring forces for a parameter vector (an MX), from which
CasADi Functions of any metric and their gradients are built. The number of harmonics H sets the accuracy: the
spring-force error falls ≈ H^-2.4 for the 5-MW stage's contact-line stiffness (its harmonics decay as 1/h²; study
``harmonic_convergence`` and docs/numerics.md, §Frequency-domain steady state).
"""

from __future__ import annotations

import math
import time
from collections.abc import Mapping
from dataclasses import dataclass, field

import numpy as np

from gearsym.casadi_setup import ca, dense
from gearsym.dynamics import ExcitedElements, ExcitedSprings, excited_elements, excited_springs, load_variation_function
from gearsym.elements import TIME
from gearsym.errors import AnalysisError
from gearsym.floquet import DEFAULT_STEPS, FloquetResult, floquet_multipliers
from gearsym.harmonic_balance import SOLVER_TOLERANCE, HarmonicBalance, HarmonicGrid
from gearsym.harmonic_callbacks import (BufferedFunction, HarmonicSolveFunction, SampledFunction, SynthesisFunction,
                                       one_blas_thread)
from gearsym.model import Model
from gearsym.simulation import TimeResponse

#: Default number of harmonics: the spring forces of the 5-MW stage within 0.1 % of their dynamic part
#: max|F − F̄| (study harmonic_convergence).
DEFAULT_HARMONICS = 256


@dataclass
class HarmonicSteadyState:
    """The periodic steady state at one parameter set: harmonics, samples on the N instants t_j = jT/N, Floquet.

    ``harmonics``: c_h (H + 1 × n, complex) of x = q − q̄; ``response``: the samples x(t_j), ẋ(t_j) and the forces
    F_i(t_j) of the excited springs as a :class:`gearsym.simulation.TimeResponse` (so that post-processing written
    for time-domain runs applies unchanged).
    """

    grid: HarmonicGrid
    period: float
    parameter_values: np.ndarray
    harmonics: np.ndarray
    response: TimeResponse
    floquet: FloquetResult | None
    iterations: list[int]
    seconds: dict[str, float] = field(default_factory=dict)


@dataclass(frozen=True)
class SteadyStateExpressions:
    """Symbolic steady state for one parameter vector ``p`` (MX): harmonics and samples on the N instants.

    ``X``: real-stacked harmonics of x (n × (2H + 1)); ``deflection``: those of y = Aᵀx (springs × (2H + 1));
    ``spring_forces``: F_i(t_j) (springs × N); ``stiffness``, ``offset``: k_i(t_j), e_i(t_j); ``static_deflection``:
    s = Aᵀq̄; ``static_displacement``: q̄; ``omega``: 2π/T; ``period``: T.
    """

    p: ca.MX
    X: ca.MX
    deflection: ca.MX
    spring_forces: ca.MX
    stiffness: ca.MX
    offset: ca.MX
    static_deflection: ca.MX
    static_displacement: ca.MX
    omega: ca.MX
    period: ca.MX


def _period_function(model: Model, period: float | ca.SX) -> ca.Function:
    """T(p) as a Function of the model's parameters (a number, or an SX in their symbols)."""
    if isinstance(period, ca.SX):
        if period.shape != (1, 1):
            raise AnalysisError(f"period: the expression must be a scalar, got shape {period.shape}")
        known = {model.p[i].name() for i in range(model.p.shape[0])}
        unknown = [s.name() for s in ca.symvar(period) if s.name() not in known]
        if unknown:
            raise AnalysisError(f"period: the expression uses {unknown}, which are not parameters of model {model.name}")
        return ca.Function("period", [model.p], [period])
    value = float(period)
    if not (math.isfinite(value) and value > 0):
        raise AnalysisError(f"period = {period!r} s breaks the rule T > 0")
    return ca.Function("period", [model.p], [ca.SX(value)])


class PeriodicSteadyState:
    """Harmonic-balance steady state of ``model`` excited with period ``period`` in ``harmonics`` harmonics.

    ``samples``: instants N per period (default the smallest power of two ≥ 8H); ``check_stability``: compute
    the Floquet multipliers at every new solve and refuse an unstable design (:class:`AnalysisError`);
    ``floquet_steps``: ETD steps per period of that check (a divisor of N is used); ``tolerance``: relative residual
    of the reduced linear solves (:data:`gearsym.harmonic_balance.SOLVER_TOLERANCE`).
    """

    def __init__(self, model: Model, period: float | ca.SX, harmonics: int = DEFAULT_HARMONICS, *,
                 samples: int | None = None, check_stability: bool = True, floquet_steps: int = DEFAULT_STEPS,
                 tolerance: float = SOLVER_TOLERANCE) -> None:
        self.model = model
        self.grid = HarmonicGrid.for_harmonics(harmonics, samples)
        self.springs: ExcitedSprings = excited_springs(model)
        self.elements: ExcitedElements = excited_elements(model)
        if self.springs.count == 0 and self.elements.count == 0:
            raise AnalysisError(f"model {model.name}: no stiffness or spring offset varies in time; nothing is periodic")
        if self.springs.unilateral.any():
            names = [n for n, u in zip(self.springs.names, self.springs.unilateral) if u]
            raise AnalysisError(
                f"harmonic balance solves the linear model; springs with loss of contact ({names}) need a time-domain"
                " simulation (gearsym.simulation.Simulator with scheme 'rk4')"
            )
        self.period_function = _period_function(model, period)
        self._load = load_variation_function(model)
        self.loads_vary = bool(ca.depends_on(self._load(TIME, model.p), TIME))
        self.floquet_steps = floquet_steps
        patterns = {"M": model.M.sparsity_out(0), "C": model.C.sparsity_out(0), "K": model.K_static.sparsity_out(0)}
        stability = self._floquet if check_stability else None
        blocks = (1,) * self.springs.count + self.elements.block_sizes
        self.solve_function = HarmonicSolveFunction("harmonic_balance", self.grid, patterns, blocks, self.loads_vary,
                                                    stability, tolerance)
        self._synthesis: dict[tuple[int, bool], SynthesisFunction] = {}
        self._keep: list = []
        self._excitation = SampledFunction(self.springs.excitation, self.grid.samples, "excitation_samples")
        self._load_samples = SampledFunction(self._load, self.grid.samples, "load_samples") if self.loads_vary else None
        self._element_samples = (SampledFunction(self._element_variation(), self.grid.samples, "element_samples")
                                 if self.elements.count else None)
        self.data_function = self._data_function()
        self._numeric_data: BufferedFunction | None = None

    # ------------------------------------------------------------------ symbolic data
    def _data_function(self) -> ca.Function:
        model, grid, springs, elements = self.model, self.grid, self.springs, self.elements
        n_p = model.p.shape[0]
        p = ca.MX.sym("p", n_p)
        chosen = [model.springs[i] for i in springs.indices]
        column = ca.SX(0, 1)
        parts = ca.Function("spring_parts", [model.p], [
            ca.vertcat(*[s.direction for s in chosen]) if chosen else ca.SX(0, model.size),
            ca.vertcat(*[s.mean_stiffness for s in chosen]) if chosen else column,
            ca.vertcat(*[s.mean_offset for s in chosen]) if chosen else column,
            ca.vertcat(*[s.damping for s in chosen]) if chosen else column,
        ])
        directions_t, k_mean, e_mean, damping = parts(p)
        directions = ca.densify(directions_t.T)
        M, C, K = model.M(p), model.C(p), model.K_static(p)
        static = ca.solve(K, ca.densify(model.F_static(p)), "qr")
        period = self.period_function(p)
        omega = 2 * math.pi / period
        k, e = self._excitation(period, p)
        s = ca.mtimes(directions.T, static)
        N = grid.samples
        variation = k - ca.repmat(k_mean, 1, N)
        g = k * (e + ca.repmat(s, 1, N)) - ca.repmat(k_mean * (e_mean + s), 1, N)
        P = directions
        if elements.count:  # the elements' blocks ΔH_j(t) and their forcing g_j = ΔH_j(t) E_jᵀq̄
            blocks = self._element_samples(period, p)
            variation = ca.vertcat(variation, blocks)
            g = ca.vertcat(g, self._block_products(blocks, static[elements.index.tolist()]))
            P = ca.horzcat(P, ca.DM(elements.selection(model.size).toarray()))
        outputs = {"M": M, "C": C, "K": K, "omega": omega, "P": P, "dH": variation, "g": g}
        if self.loads_vary:
            outputs["load"] = self._load_samples(period, p)
        outputs.update(A=directions, k=k, e=e, s=s, damping=damping, static=static, period=period)
        return ca.Function("periodic_data", [p], list(outputs.values()), ["p"], list(outputs.keys()))

    def _element_variation(self) -> ca.Function:
        """(t, p) → the nonzeros of the elements' blocks ΔH_j(t), each block column-major (the solver's layout)."""
        t, p = ca.MX.sym("t"), ca.MX.sym("p", self.model.p.shape[0])
        full = ca.densify(self.elements.variation(t, p))
        values, start = [], 0
        for size in self.elements.block_sizes:
            values.append(ca.vec(full[start:start + size, start:start + size]))
            start += size
        return ca.Function("element_variation_values", [t, p], [ca.vertcat(*values)], ["t", "p"], ["dH"])

    def _block_products(self, blocks: ca.MX, vector: ca.MX) -> ca.MX:
        """ΔH_j(t_j) v_j for every block (rows of ``blocks``: each block's column-major nonzeros) → (r_E × N)."""
        out, row, start = [], 0, 0
        for size in self.elements.block_sizes:
            product = 0
            for c in range(size):
                product = product + blocks[row + c * size:row + (c + 1) * size, :] * vector[start + c]
            out.append(product)
            row += size * size
            start += size
        return ca.vertcat(*out)

    def _floquet(self, balance: HarmonicBalance, steps: int | None = None) -> FloquetResult:
        """The Floquet multipliers of the solver's system with ``steps`` ETD steps (a divisor of N; default the option)."""
        system = balance.system
        samples = self.grid.samples
        stride = max(1, samples // (steps or self.floquet_steps))
        stride = stride if samples % stride == 0 else 1
        with one_blas_thread():
            return floquet_multipliers(balance.modes, system.directions, system.variation[::stride], 2 * math.pi / system.omega)

    def floquet(self, values: Mapping[str, float] | None = None, steps: int | None = None) -> FloquetResult:
        """The dominant Floquet multipliers at ``values`` (:mod:`gearsym.floquet`), without solving the steady state."""
        data = self.numeric_data(self.model.parameter_values(values))
        return self._floquet(self.solve_function.balance([data[name] for name in self.solver_inputs]), steps)

    def numeric_data(self, p: np.ndarray) -> dict[str, np.ndarray]:
        """The data Function's outputs at the parameter vector p, as dense NumPy arrays (by name)."""
        if self._numeric_data is None:
            self._numeric_data = BufferedFunction(self.data_function)
        return self._numeric_data.named(p)

    @property
    def solver_inputs(self) -> tuple[str, ...]:
        """Names of the data the harmonic-balance solve takes, in order."""
        return self.solve_function.names

    # ------------------------------------------------------------------ symbolic steady state
    def synthesize(self, harmonics: ca.MX) -> ca.MX:
        """Samples at the N instants (rows × N) of real-stacked harmonics (rows × (2H + 1)), as an MX."""
        rows = harmonics.shape[0]
        key = (rows, False)
        if key not in self._synthesis:
            self._synthesis[key] = SynthesisFunction(self.grid, rows, keep=self._keep)
        return self._synthesis[key](harmonics)

    def derivative_matrix(self) -> ca.DM:
        """𝔇 with X𝔇 the real-stacked harmonics of dx/d(ωt): Re' = −h Im, Im' = h Re."""
        H = self.grid.harmonics
        rows, cols, values = [], [], []
        for h in range(1, H + 1):
            re, im = h, H + h
            rows += [im, re]
            cols += [re, im]
            values += [-float(h), float(h)]
        size = self.grid.real_size
        return ca.DM.triplet(rows, cols, ca.DM(values), size, size)

    def expressions(self, p: ca.MX) -> SteadyStateExpressions:
        """The steady state for the parameter vector ``p`` (an MX of the model's parameter count), symbolically."""
        data = self.data_function(p=p)
        X = self.solve_function(*[data[name] for name in self.solver_inputs])
        deflection = ca.mtimes(data["A"].T, X)
        y = self.synthesize(deflection)
        y_rate = data["omega"] * self.synthesize(ca.mtimes(deflection, self.derivative_matrix()))
        N = self.grid.samples
        forces = data["k"] * (ca.repmat(data["s"], 1, N) + y + data["e"]) + ca.repmat(data["damping"], 1, N) * y_rate
        return SteadyStateExpressions(p, X, deflection, forces, data["k"], data["e"], data["s"], data["static"],
                                      data["omega"], data["period"])

    def parameter_vector(self, names: list[str] | tuple[str, ...], values: Mapping[str, float] | None = None
                         ) -> tuple[ca.MX, ca.MX]:
        """(z, p): a symbol z for the parameters ``names`` and the full vector p with the others at ``values``."""
        base = self.model.parameter_values(values)
        z = ca.MX.sym("z", len(names))
        index = [self.model.parameters.index(self.model.parameter(name)) for name in names]
        selector = np.zeros((len(base), len(names)))
        selector[index, np.arange(len(names))] = 1.0
        keep = np.ones(len(base))
        keep[index] = 0.0
        return z, ca.DM(base * keep) + ca.mtimes(ca.DM(selector), z)

    # ------------------------------------------------------------------ numbers
    def solve(self, values: Mapping[str, float] | None = None) -> HarmonicSteadyState:
        """The steady state at ``values`` (parameter name → value; others at their defaults)."""
        seconds = {}
        start = time.perf_counter()
        p = self.model.parameter_values(values)
        data = self.numeric_data(p)
        seconds["data"] = time.perf_counter() - start
        start = time.perf_counter()
        balance, c, _ = self.solve_function.solver([data[name] for name in self.solver_inputs])
        seconds.update(self.solve_function.last_seconds)
        grid = self.grid
        omega = float(data["omega"][0, 0])
        x = grid.synthesize(c[:, :, 0])
        v = grid.synthesize(grid.derivative(c[:, :, 0], omega))
        P = data["A"]
        k, e, s, damping = (data[name] for name in ("k", "e", "s", "damping"))
        forces = (k * (s + (x @ P).T + e) + damping * (v @ P).T).T
        static = data["static"].ravel()
        period = float(data["period"][0, 0])
        spring_forces = dense(self.model.static_spring_forces(static, p)).ravel()
        floquet = self.solve_function.last_floquet
        info = {"method": "harmonic balance", "harmonics": grid.harmonics, "samples": grid.samples,
                "gmres_iterations": list(balance.iterations)}
        if floquet is not None:
            info["floquet_multiplier_max"] = floquet.largest
        response = TimeResponse(period * np.arange(grid.samples) / grid.samples, x, v, forces, list(self.springs.names),
                                self.model.coordinate_names, static, dict(zip(self.model.spring_names, spring_forces)),
                                "harmonic_balance", period / grid.samples, sum(seconds.values()), 0.0, info)
        return HarmonicSteadyState(grid, period, p, c[:, :, 0], response, floquet, list(balance.iterations), seconds)


def _series_at(result: HarmonicSteadyState, times: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """x(t), ẋ(t) (times × coordinates) of the truncated series x(t) = Σ_h w_h Re(c_h e^{ihωt}) at any instants."""
    omega = 2 * math.pi / result.period
    grid = result.grid
    basis = np.exp(1j * omega * np.outer(times, grid.orders)) * grid.weights
    return (basis @ result.harmonics).real, (basis @ grid.derivative(result.harmonics, omega)).real


def spring_forces_at(steady_state: PeriodicSteadyState, result: HarmonicSteadyState, times: np.ndarray) -> np.ndarray:
    """F_i(t) of the excited springs at any instants ``times`` [s] (rows) from the harmonics of ``result``.

    x(t) = Σ_h w_h Re(c_h e^{ihωt}) is summed directly and k(t), e(t) evaluated exactly, so the forces are those of
    the truncated series between the N instants too (e.g. to compare solutions of different H on one grid).
    """
    times = np.asarray(times, dtype=float).ravel()
    x, v = _series_at(result, times)
    return _spring_forces(steady_state, result, times, x, v)


def _spring_forces(steady_state: PeriodicSteadyState, result: HarmonicSteadyState, times: np.ndarray,
                   x: np.ndarray, v: np.ndarray) -> np.ndarray:
    data = steady_state.numeric_data(result.parameter_values)
    P, s, damping = (data[name] for name in ("A", "s", "damping"))
    k, e = (dense(a) for a in steady_state.springs.excitation.map(len(times))(ca.DM(times).T, result.parameter_values))
    return k.T * (s.T + x @ P + e.T) + damping.T * (v @ P)


def response_at(steady_state: PeriodicSteadyState, result: HarmonicSteadyState, times: np.ndarray) -> TimeResponse:
    """The steady state ``result`` as a :class:`gearsym.simulation.TimeResponse` at any instants ``times`` [s]
    (e.g. several periods at a chosen output rate): x, ẋ and the spring forces of the truncated series there."""
    times = np.asarray(times, dtype=float).ravel()
    x, v = _series_at(result, times)
    record = result.response
    step = float(times[1] - times[0]) if len(times) > 1 else record.step
    return TimeResponse(times, x, v, _spring_forces(steady_state, result, times, x, v), list(record.spring_names),
                        list(record.coordinate_names), record.static_displacement, dict(record.static_spring_forces),
                        record.scheme, step, record.run_seconds, record.compile_seconds, dict(record.info))


def harmonic_steady_state(model: Model, values: Mapping[str, float] | None = None, period: float | ca.SX = 1.0,
                          harmonics: int = DEFAULT_HARMONICS, **options) -> HarmonicSteadyState:
    """The periodic steady state of ``model`` at ``values`` with excitation period ``period`` [s] (module docstring).

    ``options``: those of :class:`PeriodicSteadyState` (samples, check_stability, floquet_steps, tolerance). To evaluate many
    parameter sets or differentiate, build the :class:`PeriodicSteadyState` once instead.
    """
    return PeriodicSteadyState(model, period, harmonics, **options).solve(values)


__all__ = ["DEFAULT_HARMONICS", "HarmonicSteadyState", "PeriodicSteadyState", "SteadyStateExpressions",
           "harmonic_steady_state", "response_at", "spring_forces_at"]
