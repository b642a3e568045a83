"""``gearsym bench``: gearsym's compiled runs against SciPy and CVODES on the same equations, in one process.

One span of simulated time (default 1 s) of a configured stage (default: the full flexible 5-MW model),
integrated by every method — and by the reference — from the same initial state, the **start**:

* ``steady`` (default, the headline): the periodic steady state x*(0), ẋ*(0) — the operating response a user
  integrates. It is computed once by :meth:`gearsym.simulation.Simulator.periodic` (HHT at T_m/2048, from the
  one-period map, no transient), *not* inside the timed runs (its wall time is ``steady_state_solve_s``), and
  checked: one mesh period of the reference scheme from it returns to it (``steady_state.check``);
* ``rest``: rest in the static equilibrium under the mean loads, where the sudden time-varying stiffness and
  transmission error ring every mode — the start-up transient, the hardest part for every method.

By default both starts are run (the other one is reported under ``other_starts``, with the same keys, and
labelled in the table); ``both_starts=False`` runs only the chosen one. The methods:

* **gearsym HHT** (Newmark average acceleration, α = 0) and **gearsym RK4** — the compiled C runs of
  :class:`gearsym.simulation.Simulator`; RK4 at ≈ 0.9 × its stability limit, HHT at the largest step of
  T_m/256 … T_m/4096 (T_m the mesh period) whose mesh forces agree with the reference (below);
* **SciPy** ``solve_ivp`` **RK45** and **Radau** (implicit, with the analytic sparse Jacobian) on the same
  split equations (:mod:`gearsym.dynamics`) in first-order form with a vectorised NumPy right-hand side
  (:class:`NumpyEquations`);
* **CasADi CVODES** BDF and Adams (:func:`gearsym.cvodes.cvodes_response`).

Every method is timed as the median of ``repeats`` runs in this process; speed is reported as ratios
against gearsym HHT, *paired*: each timed run of another method follows one HHT run, and the ratio is the
median over those pairs (so a machine whose load drifts over the minutes of the benchmark still gives
like-for-like ratios; the ratio of the medians is reported too). *Equal accuracy*: every timed method's mesh
forces agree with a tight reference from the same start within ``tolerance`` (default 0.5 % — the agreement
the project requires of RK4, HHT and CVODES, docs/numerics.md, §The adaptive reference) of the peak mesh force, over the whole run; each adaptive method runs at
the loosest tolerance of a ladder (rtol 1e-3, 1e-4, …) that meets it. The reference is gearsym RK4 at a
quarter of its stability limit (cheap, fourth order), cross-checked against CVODES Adams at rtol 1e-10 over
the first ``crosscheck_span`` seconds; its periodicity over the run, max |F(t + T_m) − F(t)|, is reported
(small from the steady state; the start-up transient from rest). From the steady state the dynamic part of the
mesh forces, max |F − F_static|, is small (about 1 % of the peak force for the 5-MW stage), so 0.5 % of the peak
force bounds it loosely: each method's error is reported against the dynamic part too, and HHT's accuracy over
its whole step list (``accuracy_ladder``, untimed) for a reader who needs a tighter bound.

A baseline whose runs would exceed ``budget_s`` is run over a shorter span from the same start (a whole
number of output intervals); its time per simulated second is then an extrapolation, labelled as such
(``extrapolated: true``; from rest the start-up is the hardest part, so the extrapolation may overstate an
adaptive method's cost — the span is reported).

Besides: the first compile in a fresh cache folder and a cached second construction (which must
compile nothing); the cost of one HHT step against the model's bare sparse matrix–vector products
(one product each with M, C, K̄), both as SciPy sparse products and as the same products in generated C
through the same compiled driver; the machine (CPU, cores, load, versions, compiler, BLAS threads).

``python -m studies.bench [--start steady|rest] [--one-start] …`` runs it with the start as an option
(:func:`add_arguments`, :func:`handle`: the same options as ``gearsym bench`` plus the start).
"""

from __future__ import annotations

import math
import os
import platform
import subprocess
import tempfile
import time
from collections.abc import Callable, Mapping, Sequence
from contextlib import nullcontext
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import scipy
import scipy.sparse as sp
from scipy.integrate import solve_ivp

from components.planetary import PlanetaryModel
from components.planetary.api import read_spec
from components.planetary.spec import StageSpec
from gearsym import AnalysisError
from gearsym.casadi_setup import ca
from gearsym.codegen import DEFAULT_FLAGS, compiler
from gearsym.cvodes import cvodes_response
from gearsym.dynamics import LinearDynamics
from gearsym.integrators import block_inverse
from gearsym.runner import CompiledRun
from gearsym.simulation import RK4_SAFETY, Simulator

#: Equal accuracy: max |F − F_ref| over the run ≤ this fraction of the peak mesh force.
TOLERANCE = 5e-3
#: Stored outputs per mesh period (every method is compared on this grid).
OUTPUTS_PER_PERIOD = 128
#: HHT steps per mesh period tried, coarsest first; the first that meets the tolerance is timed.
HHT_STEPS_PER_PERIOD = (256, 512, 1024, 2048, 4096)
#: The reference: gearsym RK4 at this fraction of its stability limit.
REFERENCE_FRACTION = 0.25
#: rtol ladder of the adaptive baselines, loosest first (atol = rtol × the reference's displacement/velocity scale).
RTOL_LADDER = (1e-3, 1e-4, 1e-5, 1e-6, 1e-7, 1e-8)
#: Wall-clock budget [s] for all runs of one baseline method (beyond it the span is shortened).
DEFAULT_BUDGET_S = 75.0
#: Span [s] (from the run's start) on which an adaptive baseline's rtol ladder is tried first.
PILOT_SPAN = 0.06
#: CVODES Adams cross-check of the reference: rtol and span [s].
CROSSCHECK_RTOL = 1e-10
CROSSCHECK_SPAN = 0.1
#: Initial states: the periodic steady state (default) or rest in the static equilibrium.
STARTS = ("steady", "rest")
START_LABELS = {"steady": "the periodic steady state", "rest": "rest in the static equilibrium"}
#: The steady state: Simulator.periodic with HHT at T_m / this (its one-period return under the reference is checked).
STEADY_STATE_STEPS_PER_PERIOD = 2048
#: Bound of that check: max |F(T_m) − F(0)| under the reference, as a fraction of the peak steady mesh force.
STEADY_STATE_CHECK = 1e-4
#: The timed methods, in report order.
METHODS = ("gearsym_hht", "gearsym_rk4", "scipy_rk45", "scipy_radau", "cvodes_bdf", "cvodes_adams")
LABELS = {
    "gearsym_hht": "gearsym HHT (α=0)", "gearsym_rk4": "gearsym RK4", "scipy_rk45": "SciPy RK45",
    "scipy_radau": "SciPy Radau", "cvodes_bdf": "CVODES BDF", "cvodes_adams": "CVODES Adams",
}
#: The benchmark's targets (the project's speed requirements).
TARGET_SPEEDUP_VS_RK45 = 100.0
TARGET_STEP_OVER_MATVEC = 3.0
TARGET_COMPILE_S = 30.0


# --------------------------------------------------------------------------- machine
def machine_info(blas_threads: int | None = None) -> dict[str, Any]:
    """CPU model, cores, load, Python/NumPy/SciPy/CasADi versions, the C compiler and its flags."""
    cpu = platform.processor() or "unknown"
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.lower().startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    try:
        version = subprocess.run([compiler(), "--version"], capture_output=True, text=True, timeout=20).stdout.splitlines()[0]
    except (OSError, IndexError, subprocess.SubprocessError):
        version = "unknown"
    try:
        load = [round(x, 2) for x in os.getloadavg()]
    except OSError:
        load = None
    return {
        "cpu": cpu,
        "cores": os.cpu_count(),
        "cores_available": len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count(),
        "load_average_1_5_15min": load,
        "platform": platform.platform(),
        "python": platform.python_version(),
        "numpy": np.__version__,
        "scipy": scipy.__version__,
        "casadi": ca.__version__,
        "compiler": f"{compiler()}: {version}",
        "flags": " ".join(DEFAULT_FLAGS),
        "blas_threads": blas_threads if blas_threads else "library default",
    }


def _blas_limit(threads: int | None):
    """Limit the BLAS thread pools (threadpoolctl, if installed); a no-op context otherwise."""
    if not threads:
        return nullcontext()
    try:
        from threadpoolctl import threadpool_limits
    except ImportError:  # pragma: no cover - threadpoolctl is a test extra
        return nullcontext()
    return threadpool_limits(limits=threads, user_api="blas")


# --------------------------------------------------------------------------- the NumPy baseline equations
class NumpyEquations:
    """The split equations of :mod:`gearsym.dynamics` in first-order form, y = (x, ẋ), in NumPy.

        ẍ = M⁻¹(−[K̄ C] y − A w),   w = k(t)∘(e(t) + s) − k̄∘(ē + s) + Δk(t)∘(Aᵀx)   (+ M⁻¹ΔL(t) if loads vary)

    which is r − K̄x − Cẋ − A(Δk ∘ Aᵀx) with r = ΔL − A g regrouped into one product with A. M⁻¹ is the
    block inverse; each product uses whichever of the sparse or dense form of its matrix is faster on
    this machine (timed at construction; see :attr:`choices`). k(t), e(t) come from the model's CasADi
    Function ``dynamics.springs.excitation``, evaluated numerically through its buffer interface (no
    Python-side DM conversions, ≈ 1.5 µs). ``__call__`` is vectorised: y may be (2n,) or (2n, K).
    :meth:`jacobian` is the exact sparse Jacobian [[0, I], [−M⁻¹(K̄ + A diag(Δk) Aᵀ), −M⁻¹C]].
    """

    def __init__(self, dynamics: LinearDynamics) -> None:
        if dynamics.springs.unilateral.any():
            raise AnalysisError("the NumPy baseline integrates the linear (bilateral) model; this one has loss of contact")
        if dynamics.elements.count:
            raise AnalysisError(f"the NumPy baseline knows time-varying stiffness only in scalar springs; this model has "
                                f"{dynamics.elements.count} other time-varying element(s) "
                                f"({', '.join(dynamics.elements.names)})")
        n = dynamics.size
        self.n = n
        self.dynamics = dynamics
        M_inv = block_inverse(dynamics.M).tocsr()
        stiffness_damping = sp.hstack([dynamics.K, dynamics.C]).tocsr()
        self.choices: dict[str, str] = {}
        self.M_inv = self._faster("M_inv", M_inv, n)
        self.KC = self._faster("K_C", stiffness_damping, 2 * n)
        self.A = np.ascontiguousarray(dynamics.A)
        self.At = np.ascontiguousarray(dynamics.A.T)
        self.s = dynamics.static_deflection.copy()
        self.k_mean = dynamics.mean_stiffness.copy()
        self.g_mean = self.k_mean * (dynamics.mean_offset + self.s)
        self.c = dynamics.damping.copy()
        self._excite = _buffered(dynamics.springs.excitation, [np.zeros(1), np.asarray(dynamics.parameter_values, float)])
        self._loads = (_buffered(dynamics.load_variation, [np.zeros(1), np.asarray(dynamics.parameter_values, float)])
                       if dynamics.loads_vary else None)
        # Jacobian parts: J0 = [[0, I], [−M⁻¹K̄, −M⁻¹C]], and the rank-m part −[0; M⁻¹A] diag(Δk) [Aᵀ 0].
        zero = sp.csr_matrix((n, n))
        self._J0 = sp.bmat([[zero, sp.identity(n, format="csr")], [-(M_inv @ dynamics.K), -(M_inv @ dynamics.C)]]).tocsc()
        self._MA = sp.csr_matrix(M_inv @ dynamics.A)
        self._At_sparse = sp.csr_matrix(dynamics.A.T)
        self._pad = sp.csr_matrix((n, n))
        self.rhs_us = self._time_rhs()

    def _faster(self, name: str, matrix: sp.csr_matrix, columns: int):
        """The sparse or dense form of ``matrix``, whichever multiplies a vector faster here."""
        dense = matrix.toarray()
        v = np.random.default_rng(0).standard_normal(columns)
        sparse_us, dense_us = _time_us(lambda: matrix @ v, 400), _time_us(lambda: dense @ v, 400)
        self.choices[name] = "sparse" if sparse_us <= dense_us else "dense"
        return matrix if sparse_us <= dense_us else dense

    def excitation(self, t: float) -> tuple[np.ndarray, np.ndarray]:
        """(k(t), e(t)) — copies."""
        k, e = self._excite(t)
        return k.copy(), e.copy()

    def __call__(self, t: float, y: np.ndarray) -> np.ndarray:
        n = self.n
        k, e = self._excite(t)
        x, v = y[:n], y[n:]
        if y.ndim == 1:
            w = k * (e + self.s) - self.g_mean + (k - self.k_mean) * (self.At @ x)
        else:
            w = (k * (e + self.s) - self.g_mean)[:, None] + (k - self.k_mean)[:, None] * (self.At @ x)
        force = -(self.KC @ y) - self.A @ w
        if self._loads is not None:
            load = self._loads(t)[0]
            force = force + (load if y.ndim == 1 else load[:, None])
        return np.concatenate([v, self.M_inv @ force])

    def jacobian(self, t: float, y: np.ndarray) -> sp.csc_matrix:
        k, _ = self._excite(t)
        low_rank = self._MA @ sp.diags(k - self.k_mean) @ self._At_sparse
        return (self._J0 - sp.bmat([[self._pad, None], [low_rank, self._pad]])).tocsc()

    def spring_forces(self, times: np.ndarray, y: np.ndarray) -> np.ndarray:
        """F_i = k_i(t)(s_i + a_iᵀx + e_i(t)) + c_i a_iᵀẋ at each time (rows), from states y (2n × times)."""
        n = self.n
        out = np.empty((len(times), self.A.shape[1]))
        ax, av = self.At @ y[:n], self.At @ y[n:]
        for j, t in enumerate(times):
            k, e = self._excite(t)
            out[j] = k * (self.s + ax[:, j] + e) + self.c * av[:, j]
        return out

    def _time_rhs(self) -> float:
        y = np.random.default_rng(1).standard_normal(2 * self.n) * 1e-6
        return _time_us(lambda: self(0.0123, y), 400)


def _buffered(function: ca.Function, inputs: list[np.ndarray]) -> Callable[[float], tuple[np.ndarray, ...]]:
    """Evaluate a CasADi Function of (t, …) through ``Function.buffer()``: f(t) → its outputs (views, reused)."""
    buffer, evaluate = function.buffer()
    arrays = [np.ascontiguousarray(a, dtype=float) for a in inputs]
    for i, a in enumerate(arrays):
        buffer.set_arg(i, memoryview(a))
    outputs = tuple(np.zeros(function.nnz_out(i)) for i in range(function.n_out()))
    for i, a in enumerate(outputs):
        buffer.set_res(i, memoryview(a))
    if any(not function.sparsity_out(i).is_dense() for i in range(function.n_out())):
        raise AnalysisError(f"{function.name()}: the NumPy baseline needs dense outputs")
    time_input = arrays[0]

    def evaluate_at(t: float) -> tuple[np.ndarray, ...]:
        time_input[0] = t
        evaluate()
        return outputs

    evaluate_at.keepalive = (buffer, arrays)  # the buffer must outlive its memoryviews
    return evaluate_at


def _time_us(call: Callable[[], Any], number: int, blocks: int = 7) -> float:
    """Median over ``blocks`` of the mean time of ``number`` calls [µs]."""
    call()
    samples = []
    for _ in range(blocks):
        start = time.perf_counter()
        for _ in range(number):
            call()
        samples.append((time.perf_counter() - start) / number)
    return float(np.median(samples) * 1e6)


# --------------------------------------------------------------------------- bare mat-vecs
def _sparsity(matrix: sp.spmatrix) -> tuple[ca.Sparsity, np.ndarray]:
    csc = sp.csc_matrix(matrix, copy=True)
    csc.sort_indices()
    csc.sum_duplicates()
    return ca.Sparsity(csc.shape[0], csc.shape[1], csc.indptr.tolist(), csc.indices.tolist()), csc.data.copy()


class BareMatvec:
    """The model's bare sparse matrix–vector products: one product each with M, C and K̄.

    Timed two ways: SciPy sparse (CSR) products called from Python, and the same products in generated C —
    a 'step' z = (x, ẋ, a) → (x, ẋ, a + 10⁻³⁰⁰ (M a + C ẋ + K̄ x)) repeated by the same compiled driver
    (:class:`gearsym.runner.CompiledRun`), compiler and flags as the gearsym schemes, so the driver's per-step
    overhead counts alike; the tiny factor keeps the state (and the cache) fixed while the products are still
    computed. Each timing is short (≈ 0.1–0.3 s) so that it can be interleaved with the runs it is compared to.
    """

    def __init__(self, dynamics: LinearDynamics, cache: Path, steps: int = 20_000) -> None:
        n = dynamics.size
        self.steps = steps
        self.nnz = {"M": int(dynamics.M.nnz), "C": int(dynamics.C.nnz), "K": int(dynamics.K.nnz)}
        self._csr = [sp.csr_matrix(m) for m in (dynamics.M, dynamics.C, dynamics.K)]
        rng = np.random.default_rng(2)
        self._vectors = [rng.standard_normal(n) for _ in range(3)]  # a, ẋ, x
        patterns = [_sparsity(m) for m in (dynamics.M, dynamics.C, dynamics.K)]
        symbols = [ca.MX.sym(name, pattern) for name, (pattern, _) in zip("MCK", patterns)]
        z, t, h = ca.MX.sym("z", 3 * n), ca.MX.sym("t"), ca.MX.sym("h")
        xs, vs, acc = z[:n], z[n:2 * n], z[2 * n:]
        y = ca.mtimes(symbols[0], acc) + ca.mtimes(symbols[1], vs) + ca.mtimes(symbols[2], xs)
        step = ca.Function("gearsym_step", [z, t, h, *symbols], [ca.densify(ca.vertcat(xs, vs, acc + 1e-300 * y))])
        observe = ca.Function("gearsym_observe", [z, t, *symbols], [ca.densify(z[0])])
        self._run = CompiledRun(step, observe, folder=cache)
        self._data = [values for _, values in patterns]
        a, v, x = self._vectors
        self._z0 = np.concatenate([x, v, a])
        self._run.run(self._z0, 0.0, 1.0, steps // 10, steps // 10, self._data)

    def c_us(self, blocks: int = 3) -> float:
        """Generated C: µs per set of the three products (median of ``blocks`` runs of ``steps``)."""
        samples = []
        for _ in range(blocks):
            start = time.perf_counter()
            self._run.run(self._z0, 0.0, 1.0, self.steps, self.steps, self._data)
            samples.append((time.perf_counter() - start) / self.steps)
        return float(np.median(samples) * 1e6)

    def scipy_us(self) -> float:
        """SciPy CSR: µs per set of the three products."""
        (M, C, K), (a, v, x) = self._csr, self._vectors

        def products():
            M @ a
            C @ v
            K @ x

        return _time_us(products, 300, blocks=5)


def operation_counts(dynamics: LinearDynamics) -> dict[str, Any]:
    """Multiply–adds per step of the compiled schemes, by part, against the bare M, C, K̄ products.

    As :mod:`gearsym.integrators` builds them: the HHT step multiplies by the dense S̄⁻¹ (n²), by M, C, K̄ once
    each, and five times by the mesh directions A (passed dense, n × m): A g, A(Δk ∘ Aᵀx), Aᵀx, Aᵀy, U c;
    plus an m × m solve. An RK4 step evaluates four right-hand sides, each M⁻¹ (block pattern), C, K̄ and
    three products with A. The ratio of these counts is what the step costs against the bare products if
    the generated code runs at the same rate per multiply–add.
    """
    n, m = dynamics.size, dynamics.springs.count
    nnz = {"M": int(dynamics.M.nnz), "C": int(dynamics.C.nnz), "K": int(dynamics.K.nnz)}
    bare = sum(nnz.values())
    hht = {"S_inverse_dense": n * n, **nnz, "A_products_dense": 5 * n * m, "small_solve": m ** 3}
    m_inverse = int(block_inverse(dynamics.M).nnz)
    rk4 = {"M_inverse_block": 4 * m_inverse, "C": 4 * nnz["C"], "K": 4 * nnz["K"], "A_products_dense": 12 * n * m}
    return {
        "bare": bare,
        "hht_step": hht,
        "hht_step_total": sum(hht.values()),
        "hht_over_bare": sum(hht.values()) / bare,
        "rk4_step": rk4,
        "rk4_step_total": sum(rk4.values()),
        "rk4_over_bare": sum(rk4.values()) / bare,
        "A_nonzeros": int(np.count_nonzero(dynamics.A)),
        "A_entries": n * m,
    }


# --------------------------------------------------------------------------- helpers
def _agreement(forces: np.ndarray, reference: np.ndarray, peak: float) -> float:
    """max |F − F_ref| over times and meshes, relative to the peak reference mesh force."""
    if forces.shape != reference.shape:
        raise AnalysisError(f"mesh forces of shape {forces.shape} do not match the reference's {reference.shape}")
    return float(np.abs(forces - reference).max() / peak)


def _agreements(forces: np.ndarray, reference: np.ndarray, times: np.ndarray, peak: float, dynamic_peak: float) -> dict[str, float]:
    """Agreement over the run, relative to the peak and to the peak dynamic part; over its second half; worst time."""
    _agreement(forces, reference, peak)
    error = np.abs(forces - reference).max(axis=1)
    half = len(error) // 2
    return {
        "agreement": float(error.max() / peak),
        "agreement_vs_dynamic_part": float(error.max() / dynamic_peak),
        "agreement_second_half": float(error[half:].max() / peak),
        "worst_time_s": float(times[error.argmax()]),
    }


def _median(values: Sequence[float]) -> float:
    return float(np.median(np.asarray(values, dtype=float)))


def _fmt(x: float | None, spec: str = ".3g") -> str:
    return "—" if x is None else format(x, spec)


class _Clock:
    """Elapsed wall time since construction, for the log."""

    def __init__(self) -> None:
        self.start = time.perf_counter()

    def __call__(self) -> float:
        return time.perf_counter() - self.start


# --------------------------------------------------------------------------- the benchmark
def run_benchmark(
    config: str | Path = "five_mw",
    ring: str | None = "flexible",
    duration: float = 1.0,
    repeats: int = 3,
    *,
    start: str = "steady",
    both_starts: bool = True,
    quick: bool = False,
    tolerance: float = TOLERANCE,
    budget_s: float = DEFAULT_BUDGET_S,
    methods: Sequence[str] = METHODS,
    overrides: Mapping[str, Any] | None = None,
    blas_threads: int | None = 1,
    crosscheck_span: float = CROSSCHECK_SPAN,
    steady_state: bool = True,
    log: Callable[[str], None] | None = None,
) -> dict[str, Any]:
    """Run the benchmark (module docstring) and return its data.

    ``start``: the initial state of every method and of the reference — ``"steady"`` (the periodic steady
    state, the operating response a user integrates; default) or ``"rest"`` (rest in the static equilibrium,
    the start-up transient). Its figures are the top-level keys. ``both_starts``: also run the other start,
    reported under ``other_starts`` (same keys) with the same compile, cache and bare products.
    ``quick``: duration ≤ 0.1 s, one repeat, budget ≤ 20 s per baseline, cross-check ≤ 0.03 s (for CI).
    ``methods``: a subset of :data:`METHODS` (gearsym HHT is always run: the ratios are against it).
    ``blas_threads``: limit of the BLAS thread pools during the benchmark (None: leave them); on a loaded
    2-core machine multi-threaded OpenBLAS made a 152 × 152 inverse ~1000× slower.
    ``steady_state``: also benchmark the periodic steady state (harmonic balance against the monodromy and SciPy
    RK45 to periodicity, :func:`studies.bench_steady_state.run_steady_state_benchmark`, same quick mode), under
    the key ``periodic_steady_state``.
    """
    if start not in STARTS:
        raise AnalysisError(f"unknown start {start!r}; use one of {list(STARTS)}")
    if not duration > 0:
        raise AnalysisError(f"--duration must be > 0 s, got {duration}")
    if repeats < 1:
        raise AnalysisError(f"--repeats must be ≥ 1, got {repeats}")
    if not 0 < tolerance < 1:
        raise AnalysisError(f"tolerance must be in (0, 1) of the peak force, got {tolerance}")
    unknown = [m for m in methods if m not in METHODS]
    if unknown:
        raise AnalysisError(f"unknown benchmark methods {unknown}; use some of {list(METHODS)}")
    spec, source = read_spec(config, overrides, ring=ring)  # bad input fails here, before anything runs
    if quick:
        duration, repeats, budget_s = min(duration, 0.1), 1, min(budget_s, 20.0)
        crosscheck_span = min(crosscheck_span, 0.03)
    starts = [start] + ([s for s in STARTS if s != start] if both_starts else [])
    say = log or (lambda message: None)
    clock = _Clock()
    with _blas_limit(blas_threads), tempfile.TemporaryDirectory(prefix="gearsym-bench-") as folder:
        data = _benchmark(spec, source, duration, repeats, tolerance, budget_s, set(methods) | {"gearsym_hht"},
                          crosscheck_span, Path(folder), lambda m: say(f"[{clock():6.1f} s] {m}"), starts)
        if steady_state:
            from studies.bench_steady_state import run_steady_state_benchmark

            data["periodic_steady_state"] = run_steady_state_benchmark(
                str(config), ring, quick=quick, overrides=overrides, log=lambda m: say(f"[{clock():6.1f} s] {m}"))
        data["machine"] = machine_info(blas_threads)  # load average at the end too
        data["machine"]["load_average_at_start"] = data.pop("_load_at_start")
    data["quick"] = quick
    data["total_s"] = clock()
    return data


@dataclass
class _Setup:
    """What every start shares: the model, its compiled runs, the comparison grid, the bare products, the baselines' equations."""

    dynamics: LinearDynamics
    hht: Simulator
    rk4: Simulator
    period: float
    interval: float
    grid: np.ndarray
    limit: float
    ref_step: float
    ref_divisions: int
    duration: float
    repeats: int
    tolerance: float
    budget_s: float
    methods: set[str]
    crosscheck_span: float
    bare: BareMatvec
    equations: NumpyEquations
    say: Callable[[str], None]


def _benchmark(spec: StageSpec, source: str, duration: float, repeats: int, tolerance: float, budget_s: float,
               methods: set[str], crosscheck_span: float, cache: Path, say: Callable[[str], None],
               starts: Sequence[str]) -> dict:
    load_at_start = machine_info()["load_average_1_5_15min"]
    say(f"building {Path(source).stem} ({getattr(spec.ring, 'model', 'rigid')} ring)")
    planetary = PlanetaryModel(spec, source, cache=False)  # the build is what is timed
    stage, model, build_s = planetary.stage, planetary.model, planetary.build_seconds
    period = 1.0 / planetary.mesh_frequency()
    interval = period / OUTPUTS_PER_PERIOD
    count = max(1, round(duration / interval))
    grid = interval * np.arange(1, count + 1)

    # --- compile: fresh cache, then cached
    say("compiling the HHT and RK4 runs in a fresh cache folder")
    compiles: dict[str, dict] = {}
    simulators: dict[str, Simulator] = {}
    for scheme in ("hht", "rk4"):
        start = time.perf_counter()
        simulator = Simulator(model, scheme, cache=cache)
        construct = time.perf_counter() - start
        start = time.perf_counter()
        again = Simulator(model, scheme, cache=cache)
        construct_again = time.perf_counter() - start
        compiles[scheme] = {
            "compile_s": simulator.compiled.compile_seconds + simulator.compiled.generate_seconds,
            "c_compile_s": simulator.compiled.compile_seconds,
            "generate_s": simulator.compiled.generate_seconds,
            "compiled_first": bool(simulator.compiled.compiled),
            "construct_s": construct,
            "source_bytes": simulator.compiled.source_bytes,
            "cached_compile_s": again.compiled.compile_seconds + again.compiled.generate_seconds,
            "cached_construct_s": construct_again,
            "cached_compiled_nothing": again.compiled.compiled is False,
        }
        simulators[scheme] = simulator
    hht, rk4 = simulators["hht"], simulators["rk4"]
    dynamics = hht.dynamics()
    limit, f_max = rk4.stability_limit(dynamics, period)
    ref_divisions = math.ceil(interval / (REFERENCE_FRACTION * limit))
    say("compiling the bare M, C, K̄ products")
    bare = BareMatvec(dynamics, cache)
    equations = NumpyEquations(dynamics)
    setup = _Setup(dynamics, hht, rk4, period, interval, grid, limit, interval / ref_divisions, ref_divisions, duration,
                   repeats, tolerance, budget_s, methods, crosscheck_span, bare, equations, say)

    # --- the periodic steady state, once (not timed with the runs)
    steady_state, initial = None, {"rest": (None, None)}
    if "steady" in starts:
        x0, v0, steady_state = _steady_state(setup)
        initial["steady"] = (x0, v0)

    blocks = {name: _start_run(setup, name, *initial[name]) for name in starts}
    chosen = blocks[starts[0]]

    compile_s = compiles["hht"]["compile_s"]
    matvec = chosen["matvec"]
    targets = {
        "speedup_vs_scipy_rk45": chosen["target_speedup_vs_scipy_rk45"],
        "hht_step_over_bare_matvec": _target(max(matvec["hht_step_over_c_matvec"], matvec["hht_step_over_scipy_matvec"]),
                                             TARGET_STEP_OVER_MATVEC, "≤"),
        "compile_s": _target(max(c["compile_s"] for c in compiles.values()), TARGET_COMPILE_S, "≤"),
        "cached_run_compiles_nothing": {"value": all(c["cached_compiled_nothing"] for c in compiles.values()),
                                        "met": all(c["cached_compiled_nothing"] for c in compiles.values())},
    }
    return {
        "config": source,
        "_load_at_start": load_at_start,
        "model": {
            "name": model.name,
            "ring": "flexible" if stage.flexible_ring else "rigid",
            "coordinates": dynamics.size,
            "meshes": dynamics.springs.count,
            "mesh_frequency_hz": 1.0 / period,
            "mesh_period_s": period,
            "highest_frequency_hz": f_max,
            "rk4_stability_limit_s": limit,
            "nnz": {"M": int(dynamics.M.nnz), "C": int(dynamics.C.nnz), "K": int(dynamics.K.nnz), "A": int(np.count_nonzero(dynamics.A))},
            "build_s": build_s,
        },
        "duration_s": float(grid[-1]),
        "output_interval_s": interval,
        "repeats": repeats,
        "tolerance": tolerance,
        "starts_run": list(starts),
        "speedup_vs_scipy_rk45_by_start": {name: block.get("speedup_vs_scipy_rk45") for name, block in blocks.items()},
        "steady_state": steady_state,
        "steady_state_solve_s": steady_state["steady_state_solve_s"] if steady_state else None,
        "compile": compiles,
        "compile_s": compile_s,
        "cached_compile_s": compiles["hht"]["cached_compile_s"],
        "cached_compiled_nothing": targets["cached_run_compiles_nothing"]["value"],
        **chosen,
        "other_starts": {name: block for name, block in blocks.items() if block is not chosen},
        "numpy_rhs": {"us_per_evaluation": equations.rhs_us, "product_forms": equations.choices},
        "targets": targets,
    }


def _steady_state(setup: _Setup) -> tuple[np.ndarray, np.ndarray, dict[str, Any]]:
    """x*, ẋ* at t = 0 of the periodic steady state (:meth:`Simulator.periodic`, HHT at T_m/2048), and its check.

    The check: one mesh period of the reference scheme (RK4 at a quarter of its limit) from x*, ẋ* returns
    to them, and the mesh forces at T_m to those at 0 (relative to the peak steady mesh force).
    """
    period, divisions = setup.period, STEADY_STATE_STEPS_PER_PERIOD
    setup.say(f"periodic steady state: gearsym HHT at T_m/{divisions} (Simulator.periodic, {2 * setup.dynamics.size + 1} "
              "one-period runs)")
    start = time.perf_counter()
    response = setup.hht.periodic(period, steps_per_period=divisions, outputs_per_period=OUTPUTS_PER_PERIOD)
    solve_s = time.perf_counter() - start
    x0, v0 = response.displacement[0].copy(), response.velocity[0].copy()
    setup.say(f"check of the steady state: one period of the reference (RK4 at h = {setup.ref_step:.4g} s) from it")
    start = time.perf_counter()
    back = setup.rk4.run(period, step=setup.ref_step, output_interval=setup.interval, period=period,
                         initial_displacement=x0, initial_velocity=v0)
    check_s = time.perf_counter() - start
    if abs(back.times[-1] - period) > 1e-9 * period:
        raise AnalysisError("the steady-state check did not end after one mesh period")
    peak = float(np.abs(response.spring_forces).max())
    force_return = float(np.abs(back.spring_forces[-1] - response.spring_forces[0]).max() / peak)
    info = {
        "method": f"gearsym HHT (α=0) periodic steady state (Simulator.periodic), h = T_m/{divisions}",
        "steps_per_period": divisions,
        "steady_state_solve_s": solve_s,
        "floquet_multiplier_max": response.info["floquet_multiplier_max"],
        "periodicity_error_own_scheme": response.info["periodicity_error"],
        "check": {
            "what": ("one mesh period of the reference (gearsym RK4 at a quarter of its limit) from x*, ẋ*: "
                     "max |x(T_m) − x*| / max |x*|, the same for ẋ, and max |F(T_m) − F(0)| / peak steady mesh force"),
            "displacement_return": float(np.abs(back.displacement[-1] - x0).max() / max(np.abs(x0).max(), 1e-300)),
            "velocity_return": float(np.abs(back.velocity[-1] - v0).max() / max(np.abs(v0).max(), 1e-300)),
            "mesh_force_return": force_return,
            "bound": STEADY_STATE_CHECK,
            "met": bool(force_return <= STEADY_STATE_CHECK),
            "seconds": check_s,
        },
        "peak_mesh_force_N": peak,
    }
    return x0, v0, info


def _start_run(setup: _Setup, start: str, x0: np.ndarray | None, v0: np.ndarray | None) -> dict[str, Any]:
    """The reference, every timed method and the ratios, all from one initial state (x0, v0; None: rest)."""
    d, hht, rk4, say = setup.dynamics, setup.hht, setup.rk4, setup.say
    period, interval, grid, limit, duration = setup.period, setup.interval, setup.grid, setup.limit, setup.duration
    repeats, tolerance, methods = setup.repeats, setup.tolerance, setup.methods
    count = len(grid)
    initial = {"initial_displacement": x0, "initial_velocity": v0}
    tag = f"[{start}] "
    log = lambda message: say(tag + message)

    # --- reference: gearsym RK4 at a quarter of its limit, cross-checked against CVODES Adams
    ref_step = setup.ref_step
    log(f"reference: gearsym RK4 at h = {ref_step:.4g} s ({ref_step / limit:.3f}× its limit) over {count * interval:.4g} s")
    t = time.perf_counter()
    reference_run = rk4.run(duration, step=ref_step, output_interval=interval, period=period, **initial)
    reference_s = time.perf_counter() - t
    _check_grid(reference_run.times, grid, "the reference")
    reference = reference_run.spring_forces
    peak = float(np.abs(reference).max())
    static = np.array([d.static.force(name) for name in d.springs.names])
    dynamic_peak = float(np.abs(reference - static).max()) or peak
    x_scale = float(np.abs(reference_run.displacement).max()) or 1.0
    v_scale = float(np.abs(reference_run.velocity).max()) or 1.0
    cross_count = max(1, min(count, round(setup.crosscheck_span / interval)))
    log(f"cross-check of the reference: CVODES Adams rtol {CROSSCHECK_RTOL:g} over {cross_count * interval:.4g} s")
    cross = cvodes_response(d, grid[:cross_count], method="adams", rtol=CROSSCHECK_RTOL, atol=CROSSCHECK_RTOL * x_scale, **initial)
    reference_info = {
        "method": f"gearsym RK4 (compiled), from {START_LABELS[start]}",
        "step_s": ref_step,
        "fraction_of_stability_limit": ref_step / limit,
        "steps": int(round(count * setup.ref_divisions)),
        "seconds": reference_s,
        "peak_mesh_force_N": peak,
        "peak_dynamic_mesh_force_N": dynamic_peak,
        "displacement_scale_m": x_scale,
        "velocity_scale_m_s": v_scale,
        "periodicity": _periodicity(reference, peak),
        "crosscheck": {
            "method": f"CVODES Adams rtol {CROSSCHECK_RTOL:g}, atol {CROSSCHECK_RTOL * x_scale:.3g}",
            "span_s": float(grid[cross_count - 1]),
            "seconds": cross.seconds,
            "agreement": _agreement(cross.spring_forces, reference[:cross_count], peak),
        },
    }

    results: dict[str, dict] = {}

    # --- gearsym HHT: the largest step of the list that meets the tolerance
    selection = []
    for divisions in HHT_STEPS_PER_PERIOD:
        step = period / divisions
        log(f"gearsym HHT at T_m/{divisions}")
        t = time.perf_counter()
        run = hht.run(duration, step=step, output_interval=interval, **initial)
        wall = time.perf_counter() - t
        _check_grid(run.times, grid, "gearsym HHT")
        agreement = _agreements(run.spring_forces, reference, grid, peak, dynamic_peak)
        selection.append({"steps_per_period": divisions, "step_s": step, "seconds": wall, **agreement})
        if agreement["agreement"] <= tolerance:
            break
    divisions = selection[-1]["steps_per_period"]
    hht_options = dict(step=period / divisions, output_interval=interval, **initial)
    # the rest of the list too (untimed, for the accuracy against the dynamic part of the forces)
    ladder = [{key: s[key] for key in ("steps_per_period", "step_s", "agreement", "agreement_vs_dynamic_part",
                                       "agreement_second_half")} for s in selection]
    for finer in HHT_STEPS_PER_PERIOD[len(selection):]:
        log(f"gearsym HHT at T_m/{finer} (accuracy ladder, untimed)")
        run = hht.run(duration, step=period / finer, output_interval=interval, **initial)
        _check_grid(run.times, grid, "gearsym HHT")
        agreement = _agreements(run.spring_forces, reference, grid, peak, dynamic_peak)
        ladder.append({"steps_per_period": finer, "step_s": period / finer,
                       **{key: agreement[key] for key in ("agreement", "agreement_vs_dynamic_part", "agreement_second_half")}})

    def hht_once() -> float:
        """One gearsym HHT run at the chosen step: wall seconds per simulated second (paired with each baseline run)."""
        t = time.perf_counter()
        run = hht.run(duration, **hht_options)
        return (time.perf_counter() - t) / float(run.times[-1])

    bare = setup.bare
    results["gearsym_hht"] = _gearsym_timing(
        hht, hht_options, duration, repeats, reference, peak, dynamic_peak,
        setting=f"h = T_m/{divisions} = {period / divisions:.4g} s", say=log, label="gearsym HHT",
        extra={"steps_per_period": divisions, "step_selection": selection, "accuracy_ladder": ladder, "alpha": 0.0},
        after=lambda: (bare.c_us(), bare.scipy_us()))
    hht_result = results["gearsym_hht"]
    c_us = [pair[0] for pair in hht_result["paired_after"]]
    scipy_us = [pair[1] for pair in hht_result["paired_after"]]
    steps_us = hht_result["us_per_step_runs"]
    matvec = {
        "generated_c_us": _median(c_us),
        "scipy_sparse_us": _median(scipy_us),
        "generated_c_us_runs": c_us,
        "scipy_sparse_us_runs": scipy_us,
        "hht_step_over_c_matvec": _median([a / b for a, b in zip(steps_us, c_us)]),
        "hht_step_over_scipy_matvec": _median([a / b for a, b in zip(steps_us, scipy_us)]),
        "nnz": bare.nnz,
        "operation_counts": operation_counts(d),
        "what": ("one product each with M, C, K̄ (SciPy CSR; and generated C through gearsym's compiled driver), each "
                 "timed right after one timed HHT run; ratios are medians of those pairs"),
    }

    # from rest: the same, if only the second half of the run (after the start-up transient) had to be accurate
    after_startup = None
    if start == "rest":
        late = next(s for s in selection if s["agreement_second_half"] <= tolerance or s is selection[-1])
        if late["steps_per_period"] == divisions:
            after_startup = dict(hht_result, paired_before=[hht_result["seconds_per_simulated_second"]] * repeats)
        else:
            after_startup = _gearsym_timing(
                hht, dict(step=late["step_s"], output_interval=interval, **initial), duration, repeats, reference, peak,
                dynamic_peak, setting=f"h = T_m/{late['steps_per_period']}", say=log, label="gearsym HHT (after start-up)",
                extra={"steps_per_period": late["steps_per_period"]}, before=hht_once)

    # --- gearsym RK4 at (just under) 0.9 × its limit, on the output grid
    if "gearsym_rk4" in methods:
        rk4_divisions = math.ceil(interval / (RK4_SAFETY * limit))
        rk4_step = interval / rk4_divisions
        results["gearsym_rk4"] = _gearsym_timing(
            rk4, dict(step=rk4_step, output_interval=interval, period=period, **initial), duration, repeats, reference,
            peak, dynamic_peak, setting=f"h = {rk4_step:.4g} s = {rk4_step / limit:.3f}× limit", say=log,
            label="gearsym RK4", extra={"fraction_of_stability_limit": rk4_step / limit}, before=hht_once)
        matvec["rk4_step_over_c_matvec"] = results["gearsym_rk4"]["us_per_step"] / matvec["generated_c_us"]

    # --- the baselines, from the same state
    equations = setup.equations
    n = d.size
    y0 = np.concatenate([np.zeros(n) if x0 is None else x0, np.zeros(n) if v0 is None else v0])
    atol_of = lambda rtol: np.concatenate([np.full(n, rtol * x_scale), np.full(n, rtol * v_scale)])

    def scipy_solver(method: str):
        def solve(span_count: int, rtol: float):
            times = grid[:span_count]
            options = {"jac": equations.jacobian} if method == "Radau" else {}
            t = time.perf_counter()
            solution = solve_ivp(equations, (0.0, float(times[-1])), y0, method=method, t_eval=times, rtol=rtol,
                                 atol=atol_of(rtol), **options)
            seconds = time.perf_counter() - t
            if not solution.success:
                raise AnalysisError(f"SciPy {method} failed: {solution.message}")
            info = {"nfev": int(solution.nfev), "njev": int(solution.njev), "nlu": int(solution.nlu)}
            if method == "RK45":
                info["steps_estimate"] = int(round((solution.nfev - 2) / 6))
            return seconds, equations.spring_forces(times, solution.y), info
        return solve

    def cvodes_solver(method: str):
        def solve(span_count: int, rtol: float):
            response = cvodes_response(d, grid[:span_count], method=method, rtol=rtol, atol=rtol * x_scale, **initial)
            return response.seconds, response.spring_forces, {}
        return solve

    baselines = {
        "scipy_rk45": (scipy_solver("RK45"), "vectorised NumPy RHS, atol = rtol × (x, ẋ) scale"),
        "scipy_radau": (scipy_solver("Radau"), "vectorised NumPy RHS, analytic sparse Jacobian (splu)"),
        "cvodes_bdf": (cvodes_solver("bdf"), "CasADi CVODES BDF (Newton), atol = rtol × x scale"),
        "cvodes_adams": (cvodes_solver("adams"), "CasADi CVODES Adams (functional iteration), atol = rtol × x scale"),
    }
    for name, (solve, what) in baselines.items():
        if name not in methods:
            continue
        results[name] = _baseline_timing(name, solve, what, grid, interval, repeats, setup.budget_s, reference, peak,
                                         dynamic_peak, tolerance, log, before=hht_once, start=START_LABELS[start])

    # --- ratios (paired: each run against the HHT run just before it)
    hht_per_s = hht_result["seconds_per_simulated_second"]
    hht_result["slowdown_vs_gearsym_hht"] = 1.0
    hht_result["ratio_of_medians_vs_gearsym_hht"] = 1.0
    for name, result in results.items():
        if name == "gearsym_hht":
            continue
        per_s = [r / result["span_s"] for r in result["runs_s"]]
        result["slowdown_vs_gearsym_hht"] = _median([a / b for a, b in zip(per_s, result["paired_before"])])
        result["ratio_of_medians_vs_gearsym_hht"] = result["seconds_per_simulated_second"] / hht_per_s
        result["paired_gearsym_hht_s_per_simulated_s"] = result.pop("paired_before")
    speedups = {f"speedup_vs_{name}": results[name]["slowdown_vs_gearsym_hht"] for name in results if name != "gearsym_hht"}
    equal = {name: bool(result["agreement"] <= tolerance) for name, result in results.items()}
    block = {
        "start": start,
        "start_description": START_LABELS[start] + (
            ": x(0), ẋ(0) of the periodic response (Simulator.periodic; see steady_state), the operating response"
            if start == "steady" else ": x(0) = ẋ(0) = 0 about the static equilibrium under the mean loads (start-up transient)"),
        "tolerance_definition": f"max over times and meshes of |F − F_ref| / max |F_ref| (peak mesh force), whole run from {START_LABELS[start]}",
        "reference": reference_info,
        "us_per_step": hht_result["us_per_step"],
        "steps": hht_result["steps"],
        "step_s": hht_result["step_s"],
        **speedups,
        "target_speedup_vs_scipy_rk45": _target(speedups.get("speedup_vs_scipy_rk45"), TARGET_SPEEDUP_VS_RK45, "≥",
                                                equal.get("scipy_rk45", False) and equal["gearsym_hht"]),
        "equal_accuracy": equal,
        "methods": results,
        "matvec": matvec,
    }
    if after_startup is not None:
        late_block = {
            "what": ("HHT at the largest step whose mesh forces meet the tolerance over the second half of the run only "
                     "(after the start-up transient), against SciPy RK45's whole-run time (its cost is set by its stability "
                     "limit, not its tolerance: at the loosest rtol it is far more accurate than needed)"),
            **{key: after_startup[key] for key in ("steps_per_period", "step_s", "steps", "median_s", "us_per_step",
                                                   "agreement", "agreement_second_half")},
        }
        coarse_per_s = [r / after_startup["span_s"] for r in after_startup["runs_s"]]
        late_block["time_over_gearsym_hht"] = _median([a / b for a, b in zip(coarse_per_s, after_startup["paired_before"])])
        if "scipy_rk45" in results:
            late_block["speedup_vs_scipy_rk45"] = results["scipy_rk45"]["slowdown_vs_gearsym_hht"] / late_block["time_over_gearsym_hht"]
        block["after_startup"] = late_block
    return block


def _periodicity(forces: np.ndarray, peak: float) -> dict[str, float] | None:
    """max |F(t + T_m) − F(t)| / peak over the run and over its second half (None if the run is under two periods)."""
    if len(forces) <= OUTPUTS_PER_PERIOD:
        return None
    change = np.abs(forces[OUTPUTS_PER_PERIOD:] - forces[:-OUTPUTS_PER_PERIOD]).max(axis=1) / peak
    return {"whole_run": float(change.max()), "second_half": float(change[len(change) // 2:].max())}


def _target(value: float | None, bound: float, relation: str, valid: bool = True) -> dict[str, Any]:
    if value is None:
        return {"value": None, "bound": bound, "relation": relation, "met": None}
    met = value >= bound if relation == "≥" else value <= bound
    return {"value": value, "bound": bound, "relation": relation, "met": bool(met and valid), "at_equal_accuracy": valid}


def _check_grid(times: np.ndarray, grid: np.ndarray, what: str) -> None:
    if times.shape != grid.shape or np.abs(times - grid).max() > 1e-9 * max(1.0, grid[-1]):
        raise AnalysisError(f"{what}: output times do not match the comparison grid")


def _gearsym_timing(simulator: Simulator, options: dict, duration: float, repeats: int, reference: np.ndarray,
                    peak: float, dynamic_peak: float, *, setting: str, say, label: str, extra: dict,
                    before: Callable[[], Any] | None = None, after: Callable[[], Any] | None = None) -> dict:
    """Median wall time of ``Simulator.run`` (setup included) and of its compiled loop alone.

    ``before``/``after`` are called around each run (paired measurements: their results are returned in
    ``paired_before``/``paired_after``, one per run, so that a ratio can be formed under the same machine load).
    """
    walls, loops, paired_before, paired_after = [], [], [], []
    run = None
    for i in range(repeats):
        say(f"{label}: run {i + 1} of {repeats}")
        if before is not None:
            paired_before.append(before())
        start = time.perf_counter()
        run = simulator.run(duration, **options)
        walls.append(time.perf_counter() - start)
        loops.append(run.run_seconds)
        if after is not None:
            paired_after.append(after())
    steps = int(round(run.times[-1] / run.step))
    span = float(run.times[-1])
    result = {
        "setting": setting,
        "step_s": run.step,
        "steps": steps,
        "span_s": span,
        "extrapolated": False,
        "median_s": _median(walls),
        "runs_s": walls,
        "median_loop_s": _median(loops),
        "loop_runs_s": loops,
        "seconds_per_simulated_second": _median(walls) / span,
        "us_per_step": _median(loops) / steps * 1e6,
        "us_per_step_runs": [s / steps * 1e6 for s in loops],
        "timed": "the whole Simulator.run call (step data, initial state; RK4: its stability check) — median_loop_s: the compiled loop alone",
        **_agreements(run.spring_forces, reference, run.times, peak, dynamic_peak),
        **extra,
    }
    if paired_before:
        result["paired_before"] = paired_before
    if paired_after:
        result["paired_after"] = paired_after
    return result


def _baseline_timing(name: str, solve, what: str, grid: np.ndarray, interval: float, repeats: int, budget_s: float,
                     reference: np.ndarray, peak: float, dynamic_peak: float, tolerance: float, say,
                     before: Callable[[], float], start: str = "rest in the static equilibrium") -> dict:
    """Loosest rtol of the ladder meeting the tolerance (tried on a pilot span), span within the budget, repeats.

    ``before()`` runs just before each timed run (gearsym HHT's time per simulated second: the paired ratio).
    """
    count = len(grid)
    pilot = max(1, min(count, round(PILOT_SPAN / interval)))
    trials = []
    rtol, seconds = RTOL_LADDER[-1], None
    for candidate in RTOL_LADDER:
        say(f"{LABELS[name]}: rtol {candidate:g} over {grid[pilot - 1]:.4g} s (pilot)")
        seconds, forces, _ = solve(pilot, candidate)
        agreement = _agreement(forces, reference[:pilot], peak)
        trials.append({"rtol": candidate, "span_s": float(grid[pilot - 1]), "seconds": seconds, "agreement": agreement})
        rtol = candidate
        if agreement <= tolerance:
            break
        if seconds > budget_s:
            break
    per_simulated_second = seconds / grid[pilot - 1]
    affordable = budget_s / (repeats * per_simulated_second)
    span_count = max(pilot, min(count, int(affordable / interval)))
    while True:
        runs, pairs = [], []
        info: dict = {}
        forces = None
        for i in range(repeats):
            say(f"{LABELS[name]}: rtol {rtol:g} over {grid[span_count - 1]:.4g} s, run {i + 1} of {repeats}")
            pairs.append(before())
            s, f, info = solve(span_count, rtol)
            runs.append(s)
            forces = f if forces is None else forces
            if i == 0:
                agreement = _agreement(f, reference[:span_count], peak)
                if agreement > tolerance and rtol != RTOL_LADDER[-1] and span_count > pilot:
                    trials.append({"rtol": rtol, "span_s": float(grid[span_count - 1]), "seconds": s, "agreement": agreement})
                    break
        else:
            break
        rtol = RTOL_LADDER[RTOL_LADDER.index(rtol) + 1]
    span = float(grid[span_count - 1])
    result = {
        "setting": f"rtol {rtol:g}",
        "what": what,
        "rtol": rtol,
        "span_s": span,
        "extrapolated": span_count < count,
        "median_s": _median(runs),
        "runs_s": runs,
        "seconds_per_simulated_second": _median(runs) / span,
        "paired_before": pairs,
        "rtol_trials": trials,
        **info,
        **_agreements(forces, reference[:span_count], grid[:span_count], peak, dynamic_peak),
    }
    if span_count < count:
        result["note"] = (f"run over {span:.4g} s from {start} (the budget of {budget_s:g} s for {repeats} runs); "
                          f"seconds_per_simulated_second is extrapolated from that span")
    return result


# --------------------------------------------------------------------------- report
def _steps(result: dict[str, Any]) -> str:
    if "steps" in result:
        return str(result["steps"])
    return f"~{result['steps_estimate']}" if "steps_estimate" in result else "—"


def format_report(data: dict[str, Any]) -> str:
    """The benchmark as a readable table: one section per start (the chosen one first), then what they share."""
    m, mach = data["model"], data["machine"]
    starts = [data["start"]] + list(data.get("other_starts", {}))
    lines = [
        f"gearsym bench — {Path(data['config']).stem}, {m['ring']} ring: {m['coordinates']} coordinates, {m['meshes']} meshes, "
        f"f_m = {m['mesh_frequency_hz']:.4g} Hz (T_m = {m['mesh_period_s'] * 1e3:.3f} ms), highest natural frequency "
        f"{m['highest_frequency_hz']:.5g} Hz, RK4 limit {m['rk4_stability_limit_s']:.4g} s",
        f"machine: {mach['cpu']}, {mach['cores']} cores (load {mach['load_average_at_start']} at start, "
        f"{mach['load_average_1_5_15min']} at end); Python {mach['python']}, NumPy {mach['numpy']}, SciPy {mach['scipy']}, "
        f"CasADi {mach['casadi']}; {mach['compiler']} {mach['flags']}; BLAS threads {mach['blas_threads']}",
        f"simulated {data['duration_s']:.4g} s from each start ({', '.join(starts)}; headline: {data['start']}); medians of "
        f"{data['repeats']} run(s) in one process{' (quick mode)' if data.get('quick') else ''}; model built in {m['build_s']:.1f} s",
    ]
    ss = data.get("steady_state")
    if ss:
        check = ss["check"]
        lines.append(
            f"steady state: {ss['method']}: {ss['steady_state_solve_s']:.2f} s (not in the timed runs), largest Floquet "
            f"multiplier {ss['floquet_multiplier_max']:.4f}; one period of the reference from it returns to it: x "
            f"{check['displacement_return']:.1e}, ẋ {check['velocity_return']:.1e} (of their maxima), mesh forces "
            f"{check['mesh_force_return']:.1e} of the peak{'' if check['met'] else ' ! (bound ' + format(check['bound'], 'g') + ')'}")
    lines.append(f"equal accuracy: max |F − F_ref| ≤ {data['tolerance'] * 100:g} % of the peak mesh force over the whole run, "
                 "every method and the reference from the same initial state")
    for start in starts:
        lines += [""] + _start_section(data if start == data["start"] else data["other_starts"][start], data["tolerance"],
                                       headline=start == data["start"])
    c, mv = data["compile"], data["matvec"]
    lines += [
        "",
        f"compile (fresh cache): HHT {c['hht']['compile_s']:.2f} s, RK4 {c['rk4']['compile_s']:.2f} s (C source "
        f"{c['hht']['source_bytes'] / 1e3:.0f} / {c['rk4']['source_bytes'] / 1e3:.0f} kB); cached: {data['cached_compile_s']:.3f} s, "
        f"compiled nothing: {'yes' if data['cached_compiled_nothing'] else 'NO'}",
        f"one HHT step {data['us_per_step']:.1f} µs = {mv['hht_step_over_c_matvec']:.2f}× the bare M, C, K̄ products in generated C "
        f"({mv['generated_c_us']:.1f} µs), {mv['hht_step_over_scipy_matvec']:.2f}× with SciPy sparse ({mv['scipy_sparse_us']:.1f} µs); "
        f"NumPy RHS {data['numpy_rhs']['us_per_evaluation']:.1f} µs per evaluation",
        f"  multiply–adds per HHT step / bare products: {mv['operation_counts']['hht_over_bare']:.2f} (dense S̄⁻¹ "
        f"{mv['operation_counts']['hht_step']['S_inverse_dense']}, M+C+K̄ {mv['operation_counts']['bare']}, dense A "
        f"{mv['operation_counts']['hht_step']['A_products_dense']} of which nonzero "
        f"{mv['operation_counts']['A_nonzeros'] / mv['operation_counts']['A_entries']:.0%}); RK4 step: "
        f"{mv['operation_counts']['rk4_over_bare']:.2f}",
        "",
        f"targets (start: {data['start']}):",
    ]
    t = data["targets"]
    describe = {
        "speedup_vs_scipy_rk45": f"faster than SciPy RK45 at equal accuracy (from {START_LABELS[data['start']]})",
        "hht_step_over_bare_matvec": "one step / bare sparse mat-vecs (the larger of C and SciPy ratios)",
        "compile_s": "first compile in a fresh cache [s] (the larger of HHT and RK4)",
    }
    for key, text in describe.items():
        v = t[key]
        lines.append(f"  {text:<68} {_fmt(v['value'], '.3g'):>8} {v['relation']} {v['bound']:g}: "
                     f"{'met' if v['met'] else 'NOT met'}")
    for start, block in data.get("other_starts", {}).items():
        v = block["target_speedup_vs_scipy_rk45"]
        lines.append(f"  {'  the same from ' + START_LABELS[start] + ' (not the headline)':<68} {_fmt(v['value'], '.3g'):>8} "
                     f"{v['relation']} {v['bound']:g}: {'met' if v['met'] else 'NOT met'}")
    lines.append(f"  {'a cached run compiles nothing':<68} {'yes' if t['cached_run_compiles_nothing']['value'] else 'no':>8}: "
                 f"{'met' if t['cached_run_compiles_nothing']['met'] else 'NOT met'}")
    if "periodic_steady_state" in data:
        from studies.bench_steady_state import format_report as steady_state_report

        lines.append(steady_state_report(data["periodic_steady_state"]))
    lines.append(f"total {data['total_s']:.0f} s")
    return "\n".join(lines)


def _start_section(block: dict[str, Any], tolerance: float, headline: bool) -> list[str]:
    """The table of one start: reference, every method, the HHT step selection, the RK45 ratio."""
    ref = block["reference"]
    periodic = ref.get("periodicity")
    lines = [
        f"── from {START_LABELS[block['start']]}{' (headline)' if headline else ''}",
        f"reference: {ref['method']} at h = {ref['step_s']:.4g} s ({ref['fraction_of_stability_limit']:.3f}× limit), "
        f"peak mesh force {ref['peak_mesh_force_N'] / 1e3:.1f} kN (dynamic part {ref['peak_dynamic_mesh_force_N'] / 1e3:.1f} kN); "
        f"cross-check {ref['crosscheck']['method']} over {ref['crosscheck']['span_s']:.3g} s: {ref['crosscheck']['agreement']:.2e}"
        + (f"; max |F(t+T_m) − F(t)| {periodic['whole_run']:.1e} of the peak ({periodic['second_half']:.1e} in the 2nd half)"
           if periodic else ""),
        f"{'method':<19} {'setting':<30} {'span s':>7} {'median s':>9} {'s per sim. s':>13} {'steps':>8} {'µs/step':>8} "
        f"{'agreement':>10} {'2nd half':>9} {'of dyn.':>8} {'× HHT':>8}",
    ]
    for name in METHODS:
        r = block["methods"].get(name)
        if r is None:
            continue
        flag = "" if r["agreement"] <= tolerance else " !"
        lines.append(
            f"{LABELS[name]:<19} {r['setting'][:30]:<30} {r['span_s']:>7.3g} {r['median_s']:>9.3g} "
            f"{r['seconds_per_simulated_second']:>12.4g}{'*' if r['extrapolated'] else ' '} {_steps(r):>8} "
            f"{_fmt(r.get('us_per_step'), '.1f'):>8} {r['agreement']:>10.2e} {r['agreement_second_half']:>9.1e} "
            f"{r['agreement_vs_dynamic_part']:>8.1e} {r['slowdown_vs_gearsym_hht']:>8.3g}{flag}"
        )
    lines.append("  * extrapolated from the span run (budget); ! not within the tolerance; ~ (nfev − 2)/6; of dyn.: the error "
                 "relative to the peak dynamic part max |F − F_static| instead of the peak force; "
                 "× HHT: time per simulated second / gearsym HHT's (median of paired runs)")
    sel = block["methods"]["gearsym_hht"]["step_selection"]
    lines.append("  HHT step selection (agreement over the run / its second half): "
                 + ", ".join(f"T_m/{s['steps_per_period']}: {s['agreement']:.2e} / {s['agreement_second_half']:.1e}" for s in sel))
    ladder = block["methods"]["gearsym_hht"].get("accuracy_ladder", [])
    if ladder:
        lines.append("  HHT accuracy by step, untimed (agreement of the peak force / of the peak dynamic part): "
                     + ", ".join(f"T_m/{s['steps_per_period']}: {s['agreement']:.1e} / {s['agreement_vs_dynamic_part']:.1e}"
                                 for s in ladder))
    a = block.get("after_startup")
    if a and "speedup_vs_scipy_rk45" in a:
        lines.append(f"  if only the second half had to be accurate: HHT at T_m/{a['steps_per_period']} ({a['steps']} steps, "
                     f"{a['median_s']:.3g} s, second half {a['agreement_second_half']:.1e}) — {a['speedup_vs_scipy_rk45']:.3g}× faster than SciPy RK45")
    if "speedup_vs_scipy_rk45" in block:
        lines.append(f"  gearsym HHT is {block['speedup_vs_scipy_rk45']:.3g}× faster than SciPy RK45 at equal accuracy "
                     f"from {START_LABELS[block['start']]}")
    return lines


def write_benchmark(data: dict[str, Any], out: Path) -> Path:
    """Write ``bench.json`` into ``out`` atomically."""
    from gearsym.results import write_json_atomic

    return write_json_atomic(Path(out) / "bench.json", data)


# --------------------------------------------------------------------------- command line
def add_arguments(parser) -> None:
    """The options of ``gearsym bench`` and the start (``--start steady|rest``, ``--one-start``)."""
    parser.add_argument("--config", default="five_mw", metavar="PATH", help="configuration file or built-in name (default five_mw)")
    parser.add_argument("--set", metavar="KEY=VALUE", action="append", help="override a configuration key")
    parser.add_argument("--ring", default="flexible", help="ring model: flexible | rigid (default flexible)")
    parser.add_argument("--duration", type=float, default=1.0, metavar="S", help="simulated seconds (default 1)")
    parser.add_argument("--repeats", type=int, default=3, metavar="N", help="timed runs per method, medians reported (default 3)")
    parser.add_argument("--start", default="steady", choices=STARTS,
                        help="initial state of every method: the periodic steady state (default) or rest in the static equilibrium")
    parser.add_argument("--one-start", action="store_true", help="run only --start (default: the other start too, reported alongside)")
    parser.add_argument("--quick", action="store_true", help="CI mode: duration <= 0.1 s, one repeat, short budgets")
    parser.add_argument("--no-steady-state", action="store_true",
                        help="skip the periodic-steady-state benchmark (harmonic balance vs monodromy and RK45)")
    parser.add_argument("--json", action="store_true", help="print the benchmark data as one JSON object")
    parser.add_argument("--out", metavar="DIR", help="write bench.json into DIR")


def handle(args) -> int:
    """Run the benchmark from parsed :func:`add_arguments` options; print the table (or JSON), optionally write it."""
    import json
    import sys

    from gearsym.config import parse_override

    overrides = dict(parse_override(text) for text in (args.set or []))
    data = run_benchmark(args.config, args.ring, args.duration, args.repeats, start=getattr(args, "start", "steady"),
                         both_starts=not getattr(args, "one_start", False), quick=args.quick, overrides=overrides,
                         steady_state=not getattr(args, "no_steady_state", False), log=lambda message: print(message, file=sys.stderr, flush=True))
    written = write_benchmark(data, Path(args.out)) if args.out else None
    print(json.dumps(data, indent=2, default=float) if args.json else format_report(data))
    if written and not args.json:
        print(f"written: {written}")
    return 0


def main(argv: Sequence[str] | None = None) -> int:
    """``python -m studies.bench``: the benchmark with ``--start``; bad input exits with status 2 and one line."""
    import argparse
    import sys

    from gearsym import GearsymError

    parser = argparse.ArgumentParser(prog="python -m studies.bench", description=__doc__.split("\n", 1)[0])
    add_arguments(parser)
    args = parser.parse_args(argv)
    try:
        return handle(args)
    except GearsymError as error:
        print(f"error: {error}", file=sys.stderr)
        return 2


__all__ = ["BareMatvec", "NumpyEquations", "STARTS", "add_arguments", "format_report", "handle", "machine_info", "main",
           "run_benchmark", "write_benchmark"]


if __name__ == "__main__":
    raise SystemExit(main())
