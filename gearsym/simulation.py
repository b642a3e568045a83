"""Time response of a model about its static equilibrium, integrated in compiled C.

A :class:`Simulator` compiles the step of one scheme for one model once (the patterns of the
matrices and the symbolic excitation fix the code; numbers are run-time data) and then runs it for
any parameter values, step and duration.

* :meth:`Simulator.run` starts at rest in the static equilibrium under the mean loads; ``discard``
  seconds of start-up transient are integrated without being stored.
* :meth:`Simulator.periodic` gives the steady state of a system excited with period T (all meshes at
  one mesh frequency) without any transient: the one-period map of the (linear) discrete scheme is
  affine, y(T) = Φ y(0) + y_f, so the periodic state is y* = (I − Φ)⁻¹ y_f, from 2n + 1 one-period
  runs (in parallel on the threads :mod:`gearsym.parallel` grants). The eigenvalues of Φ are the Floquet multipliers: all |μ| < 1 means the
  periodic response is stable; otherwise the system is parametrically unstable and has none
  (Floquet theory, e.g. Nayfeh & Mook, Nonlinear Oscillations, 1979, §5.2). Lightly damped modes,
  whose start-up transients would otherwise need many seconds to decay, cost nothing extra.
"""

from __future__ import annotations

import math
import time
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from threadpoolctl import threadpool_limits

from gearsym.codegen import DEFAULT_FLAGS
from gearsym.dynamics import LinearDynamics, linear_dynamics
from gearsym.errors import AnalysisError
from gearsym.integrators import (
    initial_state,
    observe,
    rk4_stability_limit,
    step_data,
    step_function,
    step_layout,
)
from gearsym.model import Model
from gearsym.parallel import map_threads
from gearsym.runner import CompiledRun

#: The explicit step is chosen as this fraction of the RK4 stability limit when none is given.
RK4_SAFETY = 0.9


@dataclass
class TimeResponse:
    """Stored time histories of a run.

    ``displacement``/``velocity`` are x = q − q̄ and ẋ (rows: times; columns: coordinates);
    ``spring_forces`` are the forces of the excited springs (columns: ``spring_names``).
    """

    times: np.ndarray
    displacement: np.ndarray
    velocity: np.ndarray
    spring_forces: np.ndarray
    spring_names: list[str]
    coordinate_names: list[str]
    static_displacement: np.ndarray
    static_spring_forces: dict[str, float]
    scheme: str
    step: float
    run_seconds: float
    compile_seconds: float
    info: dict = field(default_factory=dict)

    def coordinate(self, name: str, absolute: bool = True) -> np.ndarray:
        """Time history of one coordinate: q̄ + x (``absolute``) or x."""
        i = self.coordinate_names.index(name)
        return self.displacement[:, i] + (self.static_displacement[i] if absolute else 0.0)

    def force(self, spring: str) -> np.ndarray:
        """Time history of one excited spring's force [N]."""
        return self.spring_forces[:, self.spring_names.index(spring)]


class Simulator:
    """Compiled fixed-step integration of one model with one scheme ("rk4" or "hht")."""

    def __init__(self, model: Model, scheme: str = "hht", *, flags: tuple[str, ...] = DEFAULT_FLAGS,
                 cache: Path | None = None, values: Mapping[str, float] | None = None) -> None:
        self.model = model
        self.scheme = scheme
        reference = linear_dynamics(model, values)
        self.layout = step_layout(reference, scheme)
        self.compiled = CompiledRun(step_function(self.layout), observe(self.layout), flags=flags, folder=cache)
        self._reference = reference
        self._limits: dict[tuple, tuple[float, float]] = {}

    @property
    def compile_seconds(self) -> float:
        """Seconds spent compiling C (0 when the library came from the cache)."""
        return self.compiled.compile_seconds

    def dynamics(self, values: Mapping[str, float] | None = None) -> LinearDynamics:
        """The numeric equations about the static equilibrium at ``values`` (default values: cached)."""
        return self._reference if not values else linear_dynamics(self.model, values)

    def stability_limit(self, dynamics: LinearDynamics, period: float | None = None) -> tuple[float, float]:
        """(RK4 step limit [s], highest natural frequency [Hz]) at the stiffest point of the excitation (cached).

        Over 257 instants of a ``period``: each excited spring at its largest stiffness, and each
        time-varying element's block ΔH_j bounded by λ_j I, λ_j the largest eigenvalue of ΔH_j(t) at
        any instant (clipped at 0), so that K̄ + P ΔH_bound Pᵀ ≥ K(t) there. Without a period: the means.
        """
        key = (dynamics.parameter_values.tobytes(), period)
        if key not in self._limits:
            stiffest, bound = None, None
            if period is not None:
                samples = np.linspace(0.0, period, 257)
                if dynamics.springs.count:
                    stiffest = np.array([dynamics.excitation(t)[0] for t in samples]).max(axis=0)
                if dynamics.elements.count:
                    bound = _element_bound(dynamics, samples)
            with threadpool_limits(1):
                self._limits[key] = rk4_stability_limit(dynamics, stiffest, bound)
        return self._limits[key]

    def run(
        self,
        duration: float,
        *,
        values: Mapping[str, float] | None = None,
        step: float | None = None,
        output_interval: float | None = None,
        discard: float = 0.0,
        t0: float = 0.0,
        alpha: float = 0.0,
        period: float | None = None,
        initial_displacement: np.ndarray | None = None,
        initial_velocity: np.ndarray | None = None,
    ) -> TimeResponse:
        """Integrate ``discard + duration`` seconds and store the last ``duration``.

        ``step``: HHT needs it (accuracy is the caller's choice, e.g. a fraction of the excitation
        period); RK4 defaults to 0.9 × its stability limit and refuses a step above the limit.
        ``output_interval`` is rounded to a whole number of steps (default: every step).
        ``period``: the excitation period, used to find the stiffest instant for the RK4 limit.
        ``initial_displacement``/``initial_velocity``: x(t0), ẋ(t0) about the equilibrium (default 0).
        """
        if not duration > 0:
            raise AnalysisError(f"duration must be > 0 s, got {duration}")
        if discard < 0:
            raise AnalysisError(f"discard must be ≥ 0 s, got {discard}")
        dynamics = self.dynamics(values)
        info: dict = {}
        if step is None and self.scheme == "rk4":
            step = RK4_SAFETY * self._rk4_limit(dynamics, period, info)[0]
        elif step is None:
            raise AnalysisError("the HHT/Newmark scheme needs a step (s): choose it for accuracy, e.g. period/500")
        self._check_step(dynamics, step, period, info)
        decimation = max(1, round((output_interval or step) / step))
        with threadpool_limits(1):  # small dense matrices: one BLAS thread is faster and deterministic
            data = step_data(self.layout, dynamics, step, alpha)
            z = initial_state(self.layout, dynamics, t0, initial_displacement, initial_velocity)
        start = time.perf_counter()
        t = t0
        if discard > 0:
            n_discard = math.ceil(discard / step)
            z = self.compiled.run(z, t, step, n_discard, n_discard, data).final_state
            t = t0 + n_discard * step
        n_steps = max(decimation, decimation * round(duration / (step * decimation)))
        trace = self.compiled.run(z, t, step, n_steps, decimation, data)
        n = dynamics.size
        return self._response(dynamics, trace.times, trace.states[:, :n], trace.states[:, n:2 * n], trace.observations,
                              step, time.perf_counter() - start, info)

    def _rk4_limit(self, dynamics: LinearDynamics, period: float | None, info: dict) -> tuple[float, float]:
        limit, f_max = self.stability_limit(dynamics, period)
        info.update(stability_limit=limit, highest_frequency_hz=f_max)
        return limit, f_max

    def _check_step(self, dynamics: LinearDynamics, step: float, period: float | None, info: dict) -> None:
        """Refuse a non-positive step, and an RK4 step above the stability limit (naming the limit)."""
        if not step > 0:
            raise AnalysisError(f"step must be > 0 s, got {step}")
        if self.scheme == "rk4":
            limit, f_max = self._rk4_limit(dynamics, period, info)
            if step > limit:
                raise AnalysisError(
                    f"RK4 step {step:.4g} s exceeds its stability limit {limit:.4g} s (highest natural frequency"
                    f" {f_max:.5g} Hz); use a step ≤ {limit:.4g} s or the implicit scheme 'hht'"
                )

    def _response(self, dynamics: LinearDynamics, times: np.ndarray, displacement: np.ndarray, velocity: np.ndarray,
                  forces: np.ndarray, step: float, seconds: float, info: dict) -> TimeResponse:
        return TimeResponse(
            times=times,
            displacement=displacement,
            velocity=velocity,
            spring_forces=forces,
            spring_names=list(dynamics.springs.names),
            coordinate_names=self.model.coordinate_names,
            static_displacement=dynamics.static.displacement,
            static_spring_forces=dict(zip(dynamics.static.spring_names, dynamics.static.spring_forces)),
            scheme=self.scheme,
            step=step,
            run_seconds=seconds,
            compile_seconds=self.compiled.compile_seconds,
            info=info,
        )

    def periodic(
        self,
        period: float,
        *,
        values: Mapping[str, float] | None = None,
        step: float | None = None,
        steps_per_period: int | None = None,
        periods: int = 1,
        outputs_per_period: int = 128,
        alpha: float = 0.0,
        t0: float = 0.0,
        threads: int | None = None,
    ) -> TimeResponse:
        """The periodic steady state over ``periods`` excitation periods (see the module docstring).

        The step is ``period / steps_per_period`` (a whole number of steps per period is required);
        by default RK4 takes the smallest count within 0.9 × its stability limit and HHT needs one.
        Outputs are stored ``outputs_per_period`` times per period (a divisor of the step count).
        The 2n + 1 one-period runs share ``threads`` threads (default: the process's budget, see
        :mod:`gearsym.parallel`; never more than it grants; ``info["threads"]`` says how many ran).
        Raises :class:`AnalysisError` if a Floquet multiplier has |μ| ≥ 1 (no stable periodic state).
        """
        if not period > 0:
            raise AnalysisError(f"period must be > 0 s, got {period}")
        if periods < 1:
            raise AnalysisError(f"periods must be ≥ 1, got {periods}")
        dynamics = self.dynamics(values)
        info: dict = {}
        if steps_per_period is None and step is not None:
            steps_per_period = round(period / step)
        if steps_per_period is None:
            if self.scheme != "rk4":
                raise AnalysisError("the HHT/Newmark scheme needs steps_per_period (or step): choose it for accuracy")
            steps_per_period = math.ceil(period / (RK4_SAFETY * self._rk4_limit(dynamics, period, info)[0]))
        steps_per_period = int(math.ceil(steps_per_period / outputs_per_period) * outputs_per_period)
        h = period / steps_per_period
        self._check_step(dynamics, h, period, info)
        with threadpool_limits(1):  # small dense matrices: one BLAS thread is faster and deterministic
            data = step_data(self.layout, dynamics, h, alpha)
        n = dynamics.size
        start = time.perf_counter()

        def one_period(x0: np.ndarray, v0: np.ndarray) -> np.ndarray:
            z = initial_state(self.layout, dynamics, t0, x0, v0)
            return self.compiled.run(z, t0, h, steps_per_period, steps_per_period, data).final_state[: 2 * n]

        zeros = np.zeros(n)
        unit = np.eye(n)
        starts = [(unit[i], zeros) if i < n else (zeros, unit[i - n]) for i in range(2 * n)] + [(zeros, zeros)]
        runs, threads = map_threads(lambda start: one_period(*start), starts, threads)
        columns, y_f = runs[:-1], runs[-1]
        Phi = np.column_stack(columns) - y_f[:, None]
        with threadpool_limits(1):
            multipliers = np.linalg.eigvals(Phi)
            y_star = np.linalg.solve(np.eye(2 * n) - Phi, y_f)
        largest = float(np.abs(multipliers).max())
        info.update(floquet_multiplier_max=largest, steps_per_period=steps_per_period, threads=threads)
        if largest >= 1.0:
            raise AnalysisError(
                f"no stable periodic response: the largest Floquet multiplier has |μ| = {largest:.6g} ≥ 1"
                " (parametric instability, or an undamped free motion)"
            )
        z = initial_state(self.layout, dynamics, t0, y_star[:n], y_star[n:])
        decimation = steps_per_period // outputs_per_period
        trace = self.compiled.run(z, t0, h, periods * steps_per_period, decimation, data)
        info["periodicity_error"] = float(np.abs(trace.final_state[: 2 * n] - y_star).max() / max(np.abs(y_star).max(), 1e-300))
        first = dynamics.spring_forces(t0, y_star[:n], y_star[n:]) if dynamics.springs.count else np.zeros(0)
        return self._response(dynamics, np.concatenate([[t0], trace.times[:-1]]),
                              np.vstack([y_star[:n], trace.states[:-1, :n]]), np.vstack([y_star[n:], trace.states[:-1, n:2 * n]]),
                              np.vstack([first, trace.observations[:-1]]), h, time.perf_counter() - start, info)


def _element_bound(dynamics: LinearDynamics, samples: np.ndarray) -> np.ndarray:
    """blockdiag(λ_j I): λ_j ≥ 0 the largest eigenvalue of block ΔH_j(t) over the sampled instants."""
    sizes = dynamics.elements.block_sizes
    starts = np.concatenate([[0], np.cumsum(sizes)])
    largest = np.zeros(len(sizes))
    for t in samples:
        variation = dynamics.element_variation(t)
        for j, (a, b) in enumerate(zip(starts[:-1], starts[1:])):
            block = variation[a:b, a:b]
            largest[j] = max(largest[j], float(np.linalg.eigvalsh(0.5 * (block + block.T)).max()))
    return np.diag(np.repeat(largest, sizes))
