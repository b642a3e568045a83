"""The harmonic-balance solve and the periodic synthesis as CasADi Functions with exact derivatives.

:class:`HarmonicSolveFunction` is a ``casadi.Callback``: data → X, the real-stacked harmonics (n × (2H + 1),
:meth:`gearsym.harmonic_balance.HarmonicGrid.to_real`) of the periodic response of

    M ẍ + C ẋ + K̄ x + P(Δk(t) ∘ Pᵀx) = −P g(t) + ΔL(t),

data = (M, C, K̄ (their sparsity patterns), ω, P (n × r), ΔH(t_j) (the nonzeros of its block-diagonal pattern, in
column-major order, × N), g(t_j) (r × N)[, ΔL(t_j) (n × N)]): r channels in blocks — a scalar spring's 1 × 1
(Δk = k(t) − k̄, g = k(e + s) − k̄(ē + s)), an element's |I_j| × |I_j| (ΔH_j(t), g_j = ΔH_j(t) s_j,
s_j = E_jᵀq̄; :mod:`gearsym.dynamics`). The model's forcing is then r(t) = −P g(t) + ΔL(t). It is solved numerically by
:class:`gearsym.harmonic_balance.HarmonicBalance`; its derivatives are *not* finite differences and not CasADi's
AD through the iteration, but the implicit function theorem on the residual R(X; data) = 0: forward
Ẋ = −J⁻¹(∂R/∂data)ḋata and reverse d̄ata = −(∂R/∂data)ᵀJ⁻ᵀX̄, with ∂R/∂data written out and J, Jᵀ inverted by
the same reduced solves (:meth:`HarmonicBalance.tangent`, :meth:`HarmonicBalance.adjoint`). The numeric solver
of the last few data sets is kept, so a derivative call at the point just solved reuses its factorisation, and so
is the modal decomposition of the last few (M, C, K): a new load, error, excitation or speed does not repeat it.
Composed with a symbolic data Function of the parameters p, CasADi's AD then gives exact dX/dp; second
derivatives are not provided (optimise with a quasi-Newton Hessian).

:class:`SynthesisFunction` maps harmonics (rows × (2H + 1)) to time samples (rows × N) by an inverse FFT, and its
transpose; being linear, each is the other's reverse derivative and its own forward one.
"""

from __future__ import annotations

import hashlib
import time
from collections import OrderedDict
from collections.abc import Callable

import numpy as np
from threadpoolctl import ThreadpoolController

from gearsym.casadi_setup import ca
from gearsym.floquet import FloquetResult
from gearsym.state_space import StateSpaceModes
from gearsym.harmonic_balance import SOLVER_TOLERANCE, HarmonicBalance, HarmonicGrid, PeriodicSystem, SystemTangent

#: Numeric solvers kept for derivative calls (by a hash of their data).
KEPT_SOLVERS = 4

INPUT_NAMES = ("M", "C", "K", "omega", "P", "dH", "g", "load")

_THREADPOOLS = ThreadpoolController()


def one_blas_thread():
    """A context with the BLAS pools on one thread: the solves use small dense matrices (n ≈ 100), for which a
    second thread on a loaded 2-core machine made an eigendecomposition ≈ 10× slower (measured)."""
    return _THREADPOOLS.limit(limits=1, user_api="blas")


def _blocks(dense: np.ndarray, cols: int, count: int) -> np.ndarray:
    """A (rows, cols·count) array as (count, rows, cols) blocks."""
    rows = dense.shape[0]
    return dense.reshape(rows, count, cols).transpose(1, 0, 2)


def _columns(blocks: np.ndarray) -> np.ndarray:
    """(count, rows, cols) blocks side by side: (rows, cols·count)."""
    return np.concatenate(list(blocks), axis=1) if blocks.shape[0] else np.zeros((blocks.shape[1], 0))


class BufferedFunction:
    """Numeric evaluation of a CasADi Function through ``Function.buffer()``: NumPy arrays in and out, no DM copies.

    Calling a Function with DMs from Python converts every argument and result (for the excitation sampled at 2048
    instants, 21 ms against 6 ms through the buffer, measured); here inputs are copied into preallocated arrays
    (nonzeros, column-major) and outputs returned as dense arrays. Not re-entrant: one buffer per object.
    """

    def __init__(self, function: ca.Function) -> None:
        self.function = function
        self.names = [function.name_out(i) for i in range(function.n_out())]
        self._buffer, self._evaluate = function.buffer()
        self._inputs = [np.zeros(max(function.nnz_in(i), 1)) for i in range(function.n_in())]
        self._outputs = [np.zeros(max(function.nnz_out(i), 1)) for i in range(function.n_out())]
        for i, array in enumerate(self._inputs):
            self._buffer.set_arg(i, memoryview(array))
        for i, array in enumerate(self._outputs):
            self._buffer.set_res(i, memoryview(array))
        self._in = [function.sparsity_in(i) for i in range(function.n_in())]
        self._out = [function.sparsity_out(i) for i in range(function.n_out())]
        self._triplets = [tuple(np.array(a, dtype=int) for a in sparsity.get_triplet()) for sparsity in self._in + self._out]

    def __call__(self, *args: np.ndarray | float) -> list[np.ndarray]:
        for k, (target, value, sparsity) in enumerate(zip(self._inputs, args, self._in)):
            value = np.asarray(value, dtype=float).reshape(sparsity.shape)
            rows, cols = self._triplets[k]
            target[: sparsity.nnz()] = value[rows, cols]
        self._evaluate()
        out = []
        for k, (values, sparsity) in enumerate(zip(self._outputs, self._out)):
            rows, cols = self._triplets[len(self._in) + k]
            if sparsity.is_dense():
                out.append(values[: sparsity.nnz()].reshape(sparsity.size2(), sparsity.size1()).T.copy())
            else:
                dense = np.zeros(sparsity.shape)
                dense[rows, cols] = values[: sparsity.nnz()]
                out.append(dense)
        return out

    def nonzeros(self, index: int) -> np.ndarray:
        """The nonzeros of output ``index`` of the last evaluation (a copy, column-major)."""
        return self._outputs[index][: self._out[index].nnz()].copy()

    def named(self, *args: np.ndarray | float) -> dict[str, np.ndarray]:
        """The outputs by name."""
        return dict(zip(self.names, self(*args)))


def block_pattern(blocks: tuple[int, ...]) -> tuple[np.ndarray, np.ndarray]:
    """(rows, columns) of the nonzeros of a block-diagonal matrix with square blocks ``blocks``, column-major."""
    rows, cols, start = [], [], 0
    for size in blocks:
        for c in range(size):
            rows += list(range(start, start + size))
            cols += [start + c] * size
        start += size
    return np.array(rows, dtype=int), np.array(cols, dtype=int)


class BufferCallback(ca.Callback):
    """A Callback that reads its inputs and writes its outputs as NumPy views of CasADi's buffers (no DM copies).

    Subclasses give :meth:`layouts` (input and output sparsities) and :meth:`compute` (dense inputs → dense
    outputs); structural zeros of a sparse input read as 0, and only the pattern's entries of an output are written.
    """

    def construct_with(self, name: str) -> None:
        inputs, outputs = self.layouts()
        self._inputs, self._outputs = inputs, outputs
        self._triplets = {}
        for sparsity in inputs + outputs:
            if not sparsity.is_dense():
                rows, cols = sparsity.get_triplet()
                self._triplets[id(sparsity)] = (np.array(rows, dtype=int), np.array(cols, dtype=int))
        self.construct(name, {})

    def layouts(self) -> tuple[list[ca.Sparsity], list[ca.Sparsity]]:
        raise NotImplementedError

    def compute(self, inputs: list[np.ndarray]) -> list[np.ndarray]:
        raise NotImplementedError

    def get_n_in(self) -> int:
        return len(self._inputs)

    def get_n_out(self) -> int:
        return len(self._outputs)

    def get_sparsity_in(self, i: int) -> ca.Sparsity:
        return self._inputs[i]

    def get_sparsity_out(self, i: int) -> ca.Sparsity:
        return self._outputs[i]

    def has_eval_buffer(self) -> bool:
        return True

    def eval_buffer(self, arg, res) -> int:
        inputs = []
        for buffer, sparsity in zip(arg, self._inputs):
            values = np.frombuffer(buffer, dtype=np.float64) if sparsity.nnz() else np.zeros(0)
            if sparsity.is_dense():
                inputs.append(values.reshape(sparsity.size2(), sparsity.size1()).T)
            else:
                dense = np.zeros(sparsity.shape)
                rows, cols = self._triplets[id(sparsity)]
                dense[rows, cols] = values
                inputs.append(dense)
        for buffer, sparsity, value in zip(res, self._outputs, self.compute(inputs)):
            if not sparsity.nnz():
                continue
            out = np.frombuffer(buffer, dtype=np.float64)
            if sparsity.is_dense():
                out[:] = np.asarray(value, dtype=float).ravel(order="F")
            else:
                rows, cols = self._triplets[id(sparsity)]
                out[:] = np.asarray(value, dtype=float)[rows, cols]
        return 0


class HarmonicSolveFunction(BufferCallback):
    """data → X (module docstring). ``stability``: a check run on every new solve (e.g. Floquet), or None;
    ``tolerance``: relative residual of the reduced solves."""

    def __init__(self, name: str, grid: HarmonicGrid, patterns: dict[str, ca.Sparsity], blocks: tuple[int, ...],
                 loads: bool, stability: Callable[[HarmonicBalance], FloquetResult] | None = None,
                 tolerance: float = SOLVER_TOLERANCE) -> None:
        ca.Callback.__init__(self)
        self.grid = grid
        self.tolerance = tolerance
        self.n = patterns["M"].size1()
        self.r = int(sum(blocks))
        #: (row, column) of each nonzero of the block-diagonal ΔH, in column-major order
        self.variation_rows, self.variation_cols = block_pattern(blocks)
        self.patterns = patterns
        self.names = INPUT_NAMES if loads else INPUT_NAMES[:-1]
        self.stability = stability
        self.last_floquet: FloquetResult | None = None
        #: wall times [s] of the last new solve: "modes" (decomposition and receptances), "floquet", "solve"
        self.last_seconds: dict[str, float] = {}
        self._solvers: OrderedDict[bytes, dict] = OrderedDict()
        #: modal decompositions by M, C, K: a change of loads, errors, excitation or speed reuses them
        self._modes: OrderedDict[bytes, StateSpaceModes] = OrderedDict()
        self._derivatives: list[ca.Callback] = []
        self.construct_with(name)

    # ------------------------------------------------------------------ layout
    def input_shape(self, name: str) -> tuple[int, int]:
        n, r, N = self.n, self.r, self.grid.samples
        return {"M": (n, n), "C": (n, n), "K": (n, n), "omega": (1, 1), "P": (n, r), "dH": (len(self.variation_rows), N),
                "g": (r, N), "load": (n, N)}[name]

    def input_sparsity(self, name: str, count: int = 1) -> ca.Sparsity:
        if name in ("M", "C", "K"):
            return ca.repmat(self.patterns[name], 1, count)
        rows, cols = self.input_shape(name)
        return ca.Sparsity.dense(rows, cols * count)

    def output_sparsity(self, count: int = 1) -> ca.Sparsity:
        return ca.Sparsity.dense(self.n, self.grid.real_size * count)

    def layouts(self) -> tuple[list[ca.Sparsity], list[ca.Sparsity]]:
        return [self.input_sparsity(name) for name in self.names], [self.output_sparsity()]

    def get_name_in(self, i: int) -> str:
        return self.names[i]

    def get_name_out(self, i: int) -> str:
        return "X"

    # ------------------------------------------------------------------ numbers
    def _entry(self, inputs: list[np.ndarray]) -> dict:
        """The kept solver for these data (equal to rounding: a derivative graph may recompute them), or a new one."""
        data = {name: np.array(value) for name, value in zip(self.names, inputs)}
        key = hashlib.blake2b(b"".join(np.ascontiguousarray(data[k]).tobytes() for k in self.names), digest_size=16).digest()
        if key in self._solvers:
            self._solvers.move_to_end(key)
            return self._solvers[key]
        fingerprint = np.array([np.abs(data[k]).sum() for k in self.names])
        order = sorted(self.names, key=lambda k: data[k].size)  # small data first: a new parameter set exits early
        for entry in reversed(self._solvers.values()):
            if (np.allclose(entry["fingerprint"], fingerprint, rtol=1e-12, atol=0.0)
                    and all(np.allclose(entry["data"][k], data[k], rtol=1e-13, atol=0.0) for k in order)):
                return entry
        start = time.perf_counter()
        forcing = -(data["g"].T @ data["P"].T)
        if "load" in data:
            forcing = forcing + data["load"].T
        variation = np.zeros((self.grid.samples, self.r, self.r))
        variation[:, self.variation_rows, self.variation_cols] = data["dH"].T
        system = PeriodicSystem(data["M"], data["C"], data["K"], float(data["omega"][0, 0]), data["P"], variation, forcing)
        matrices = hashlib.blake2b(b"".join(data[k].tobytes() for k in ("M", "C", "K")), digest_size=16).digest()
        modes = self._modes.get(matrices)
        balance = HarmonicBalance(system, self.grid, modes=modes, tolerance=self.tolerance)
        self._modes[matrices] = balance.modes
        while len(self._modes) > KEPT_SOLVERS:
            self._modes.popitem(last=False)
        entry = {"balance": balance, "data": data, "solution": None,
                 "fingerprint": fingerprint,
                 "seconds": {"modes": time.perf_counter() - start}}
        self._solvers[key] = entry
        while len(self._solvers) > KEPT_SOLVERS:
            self._solvers.popitem(last=False)
        return entry

    def solver(self, inputs: list[np.ndarray]) -> tuple[HarmonicBalance, np.ndarray, dict]:
        """The numeric solver, solution c (H + 1, n, 1) and data for dense ``inputs`` (solved once, then kept).

        A new solution runs the stability check first (refusing an unstable design) and records the wall times
        in :attr:`last_seconds`.
        """
        with one_blas_thread():
            entry = self._entry(inputs)
            if entry["solution"] is None:
                seconds = entry["seconds"]
                balance = entry["balance"]
                if self.stability is not None:
                    self.last_floquet = self.stability(balance)
                    seconds["floquet"] = self.last_floquet.seconds
                    self.last_floquet.check()
                start = time.perf_counter()
                entry["solution"] = balance.solve()
                seconds["solve"] = time.perf_counter() - start
                self.last_seconds = dict(seconds)
        return entry["balance"], entry["solution"], entry["data"]

    def compute(self, inputs: list[np.ndarray]) -> list[np.ndarray]:
        _, c, _ = self.solver(inputs)
        return [self.grid.to_real(c)[:, :, 0]]

    def balance(self, inputs: list[np.ndarray]) -> HarmonicBalance:
        """The numeric harmonic balance (modes and receptances, not yet solved) for dense ``inputs``."""
        with one_blas_thread():
            return self._entry(inputs)["balance"]

    def _linearisation(self, inputs: list[np.ndarray], X: np.ndarray) -> tuple[HarmonicBalance, np.ndarray, dict]:
        """The solver at the nominal data and the nominal solution, from the nominal output X (no new solve)."""
        entry = self._entry(inputs)
        return entry["balance"], self.grid.from_real(X[:, :, None]), entry["data"]

    # ------------------------------------------------------------------ derivatives
    def has_forward(self, nfwd: int) -> bool:
        return True

    def has_reverse(self, nadj: int) -> bool:
        return True

    def get_forward(self, nfwd: int, name: str, inames, onames, opts) -> ca.Function:
        function = _HarmonicTangentFunction(name, self, nfwd)
        self._derivatives.append(function)
        return function

    def get_reverse(self, nadj: int, name: str, inames, onames, opts) -> ca.Function:
        function = _HarmonicAdjointFunction(name, self, nadj)
        self._derivatives.append(function)
        return function

    # tangents and adjoints of (P, g, load) ↔ the forcing r = −P g + ΔL of the numeric solver
    def tangent(self, inputs: list[np.ndarray], X: np.ndarray, seeds: list[np.ndarray], count: int) -> np.ndarray:
        """Ẋ (n, (2H + 1)·count) for forward seeds of every input, at the nominal inputs and output ``X``."""
        with one_blas_thread():
            balance, c, data = self._linearisation(inputs, X)
            r = self.r
            d = {name: _blocks(seed, self.input_shape(name)[1], count) for name, seed in zip(self.names, seeds)}
            variation = np.zeros((self.grid.samples, r, r, count))
            variation[:, self.variation_rows, self.variation_cols, :] = d["dH"].transpose(2, 1, 0)
            forcing = -(np.einsum("qnr,rj->jnq", d["P"], data["g"], optimize=True)
                        + np.einsum("nr,qrj->jnq", data["P"], d["g"], optimize=True))
            if "load" in d:
                forcing = forcing + d["load"].transpose(2, 1, 0)
            tangent = SystemTangent(d["M"], d["C"], d["K"], d["omega"][:, 0, 0], d["P"], variation, forcing)
            dx = self.grid.to_real(balance.tangent(c, tangent))  # (n, 2H + 1, count)
        return _columns(dx.transpose(2, 0, 1))

    def adjoint(self, inputs: list[np.ndarray], X: np.ndarray, seed: np.ndarray, count: int) -> list[np.ndarray]:
        """The adjoints of every input (each (rows, cols·count)) for ``count`` reverse seeds of X."""
        with one_blas_thread():
            balance, c, data = self._linearisation(inputs, X)
            seeds = _blocks(seed, self.grid.real_size, count).transpose(1, 2, 0)  # (n, 2H + 1, count)
            bar = balance.adjoint(c, self.grid.from_real(seeds))
            forcing = bar.forcing  # (N, n, count): adjoint of r(t_j)
            out = {
                "M": _columns(bar.M), "C": _columns(bar.C), "K": _columns(bar.K),
                "omega": bar.omega.reshape(1, count),
                "P": _columns(bar.directions - np.einsum("jnq,rj->qnr", forcing, data["g"], optimize=True)),
                "dH": _columns(bar.variation[:, self.variation_rows, self.variation_cols, :].transpose(2, 1, 0)),
                "g": _columns(-np.einsum("jnq,nr->qrj", forcing, data["P"], optimize=True)),
                "load": _columns(forcing.transpose(2, 1, 0)),
            }
        return [out[name] for name in self.names]


class _HarmonicDerivative(BufferCallback):
    """A derivative of a :class:`HarmonicSolveFunction` for ``count`` seeds."""

    def __init__(self, name: str, solve: HarmonicSolveFunction, count: int) -> None:
        ca.Callback.__init__(self)
        self.solve, self.count = solve, count
        self.construct_with(name)


class _HarmonicTangentFunction(_HarmonicDerivative):
    """(data, X, ḋata) → Ẋ for ``count`` forward directions."""

    def layouts(self) -> tuple[list[ca.Sparsity], list[ca.Sparsity]]:
        names = self.solve.names
        inputs = [self.solve.input_sparsity(n) for n in names] + [self.solve.output_sparsity()]
        inputs += [self.solve.input_sparsity(n, self.count) for n in names]
        return inputs, [self.solve.output_sparsity(self.count)]

    def compute(self, inputs: list[np.ndarray]) -> list[np.ndarray]:
        k = len(self.solve.names)
        return [self.solve.tangent(inputs[:k], inputs[k], inputs[k + 1 :], self.count)]


class _HarmonicAdjointFunction(_HarmonicDerivative):
    """(data, X, X̄) → d̄ata for ``count`` reverse seeds."""

    def layouts(self) -> tuple[list[ca.Sparsity], list[ca.Sparsity]]:
        names = self.solve.names
        inputs = [self.solve.input_sparsity(n) for n in names]
        inputs += [self.solve.output_sparsity(), self.solve.output_sparsity(self.count)]
        return inputs, [self.solve.input_sparsity(n, self.count) for n in names]

    def compute(self, inputs: list[np.ndarray]) -> list[np.ndarray]:
        k = len(self.solve.names)
        return self.solve.adjoint(inputs[:k], inputs[k], inputs[k + 1], self.count)


class SampledFunction(BufferCallback):
    """(T, p) → f(t_j, p) at the N instants t_j = jT/N of the period, for a Function f(t, p) with vector outputs.

    Each output is (rows × N); the samples of the last few (T, the parameters f depends on) are kept. Its derivatives come from the sampled sparse Jacobian [∂f/∂t, ∂f/∂p](t_j, p) —
    one mapped evaluation per parameter set, kept — contracted with the seeds:
    ḟ_j = ∂f/∂t(t_j)·(j/N)·Ṫ + ∂f/∂p(t_j)·ṗ and T̄ = Σ_j (j/N) ∂f/∂tᵀ f̄_j, p̄ = Σ_j ∂f/∂pᵀ f̄_j. For an excitation that
    depends on a few parameters per output (a mesh's mean stiffness, error amplitude, the speed) a reverse sweep
    then costs a sparse product instead of a reverse pass through N evaluations of f per seed.
    """

    def __init__(self, function: ca.Function, samples: int, name: str = "sampled") -> None:
        ca.Callback.__init__(self)
        self.function, self.samples = function, samples
        self.sizes = [function.numel_out(i) for i in range(function.n_out())]
        self.parameters = function.numel_in(1)
        t, p = function.sx_in() if function.is_a("SXFunction") else function.mx_in()
        outputs = function.call([t, p])
        jacobian = ca.Function(f"{function.name()}_jacobian", [t, p], [ca.vertcat(*[ca.jacobian(y, t) for y in outputs]),
                                                                      ca.vertcat(*[ca.jacobian(y, p) for y in outputs])])
        pattern = ca.vertcat(*[ca.jacobian(y, p) for y in outputs]).sparsity()
        self._rows, self._cols = (np.array(a, dtype=int) for a in pattern.get_triplet())
        #: the parameters f depends on (structurally): the kept samples are looked up by these alone, so a change of
        #: any other parameter (a bearing stiffness for a mesh's excitation) reuses them
        self._relevant = np.unique(self._cols)
        self.fractions = np.arange(samples) / samples
        period, parameters = ca.MX.sym("T"), ca.MX.sym("p", self.parameters)
        times = period * ca.DM(self.fractions).T
        self._values = BufferedFunction(ca.Function(f"{name}_values", [period, parameters],
                                                    function.map(samples).call([times, parameters])))
        self._jacobian = BufferedFunction(ca.Function(f"{name}_jacobian", [period, parameters],
                                                      jacobian.map(samples).call([times, parameters])))
        self._kept: OrderedDict[bytes, object] = OrderedDict()  # nominal samples and Jacobians by (T, p)
        self._derivatives: list[ca.Callback] = []
        self.construct_with(name)

    def layouts(self) -> tuple[list[ca.Sparsity], list[ca.Sparsity]]:
        return ([ca.Sparsity.dense(1, 1), ca.Sparsity.dense(self.parameters, 1)],
                [ca.Sparsity.dense(size, self.samples) for size in self.sizes])

    def compute(self, inputs: list[np.ndarray]) -> list[np.ndarray]:
        period, p = float(inputs[0][0, 0]), inputs[1]
        key = b"values" + self._key(period, p)
        if key not in self._kept:
            self._keep(key, self._values(period, p))
        return self._kept[key]

    def _key(self, period: float, p: np.ndarray) -> bytes:
        return np.concatenate([[period], np.asarray(p, dtype=float).ravel()[self._relevant]]).tobytes()

    def _keep(self, key: bytes, value) -> None:
        self._kept[key] = value
        while len(self._kept) > 2 * KEPT_SOLVERS:
            self._kept.popitem(last=False)

    def jacobians(self, period: float, p: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(∂f/∂t at the instants (outputs × N), ∂f/∂p nonzeros (nonzeros × N)) for the Jacobian pattern."""
        key = b"jacobians" + self._key(period, p)
        if key not in self._kept:
            d_t = self._jacobian(period, p)[0]
            self._keep(key, (d_t, self._jacobian.nonzeros(1).reshape(self.samples, -1).T))
        return self._kept[key]

    def tangent(self, period: float, p: np.ndarray, period_dot: np.ndarray, p_dot: np.ndarray) -> np.ndarray:
        """ḟ (outputs stacked, N, q) for q directions (Ṫ (q,), ṗ (parameters, q))."""
        d_t, d_p = self.jacobians(period, p)
        out = d_t[:, :, None] * (self.fractions[None, :, None] * period_dot[None, None, :])
        contribution = d_p[:, :, None] * p_dot[self._cols][:, None, :]  # (nonzeros, N, q)
        np.add.at(out, self._rows, contribution)
        return out

    def adjoint(self, period: float, p: np.ndarray, seed: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(T̄ (q,), p̄ (parameters, q)) for seeds of the stacked outputs (outputs, N, q)."""
        d_t, d_p = self.jacobians(period, p)
        bar_period = np.einsum("oj,j,ojq->q", d_t, self.fractions, seed)
        bar_p = np.zeros((self.parameters, seed.shape[2]))
        np.add.at(bar_p, self._cols, np.einsum("zj,zjq->zq", d_p, seed[self._rows]))
        return bar_period, bar_p

    def has_forward(self, nfwd: int) -> bool:
        return True

    def has_reverse(self, nadj: int) -> bool:
        return True

    def get_forward(self, nfwd: int, name: str, inames, onames, opts) -> ca.Function:
        function = _SampledDerivative(name, self, nfwd, reverse=False)
        self._derivatives.append(function)
        return function

    def get_reverse(self, nadj: int, name: str, inames, onames, opts) -> ca.Function:
        function = _SampledDerivative(name, self, nadj, reverse=True)
        self._derivatives.append(function)
        return function


class _SampledDerivative(BufferCallback):
    """Forward (T, p, f, Ṫ, ṗ) → ḟ or reverse (T, p, f, f̄) → (T̄, p̄) of a :class:`SampledFunction`, ``count`` seeds."""

    def __init__(self, name: str, sampled: SampledFunction, count: int, reverse: bool) -> None:
        ca.Callback.__init__(self)
        self.sampled, self.count, self.reverse = sampled, count, reverse
        self.construct_with(name)

    def layouts(self) -> tuple[list[ca.Sparsity], list[ca.Sparsity]]:
        s, q = self.sampled, self.count
        nominal = [ca.Sparsity.dense(1, 1), ca.Sparsity.dense(s.parameters, 1)]
        outputs = [ca.Sparsity.dense(size, s.samples) for size in s.sizes]
        seeds_out = [ca.Sparsity.dense(size, s.samples * q) for size in s.sizes]
        seeds_in = [ca.Sparsity.dense(1, q), ca.Sparsity.dense(s.parameters, q)]
        if self.reverse:
            return nominal + outputs + seeds_out, seeds_in
        return nominal + outputs + seeds_in, seeds_out

    def compute(self, inputs: list[np.ndarray]) -> list[np.ndarray]:
        s, q = self.sampled, self.count
        period, p = float(inputs[0][0, 0]), inputs[1]
        k = 2 + len(s.sizes)
        if self.reverse:
            seed = np.concatenate([block.reshape(block.shape[0], q, s.samples).transpose(0, 2, 1) for block in inputs[k:]])
            bar_period, bar_p = s.adjoint(period, p, seed)
            return [bar_period.reshape(1, q), bar_p]
        dot = s.tangent(period, p, inputs[k].ravel(), inputs[k + 1])  # (outputs, N, q)
        out, start = [], 0
        for size in s.sizes:
            out.append(dot[start:start + size].transpose(0, 2, 1).reshape(size, q * s.samples))
            start += size
        return out


class SynthesisFunction(BufferCallback):
    """Harmonics (rows × (2H + 1)·blocks) → samples (rows × N·blocks), or with ``transpose`` the transposed map."""

    def __init__(self, grid: HarmonicGrid, rows: int, blocks: int = 1, transpose: bool = False,
                 keep: list | None = None) -> None:
        ca.Callback.__init__(self)
        self.grid, self.rows, self.blocks, self.transpose = grid, rows, blocks, transpose
        self._keep = keep if keep is not None else []
        self.construct_with(f"{'synthesis_transpose' if transpose else 'synthesis'}_{rows}x{blocks}")

    def _sizes(self) -> tuple[int, int]:
        size, samples = self.grid.real_size, self.grid.samples
        return (samples, size) if self.transpose else (size, samples)

    def layouts(self) -> tuple[list[ca.Sparsity], list[ca.Sparsity]]:
        size_in, size_out = self._sizes()
        return ([ca.Sparsity.dense(self.rows, size_in * self.blocks)],
                [ca.Sparsity.dense(self.rows, size_out * self.blocks)])

    def compute(self, inputs: list[np.ndarray]) -> list[np.ndarray]:
        size_in, _ = self._sizes()
        x = inputs[0].reshape(self.rows, self.blocks, size_in)
        grid = self.grid
        if self.transpose:
            out = np.moveaxis(grid.to_real(grid.synthesize_transpose(np.moveaxis(x, 2, 0))), 1, 2)  # rows, blocks, 2H+1
        else:
            out = np.moveaxis(grid.synthesize(grid.from_real(np.moveaxis(x, 1, 2))), 0, 2)  # rows, blocks, N
        return [out.reshape(self.rows, -1)]

    def _linear(self, count: int, transpose: bool, name: str) -> ca.Function:
        other = SynthesisFunction(self.grid, self.rows, self.blocks * count, transpose, self._keep)
        self._keep.append(other)
        size_in, size_out = self._sizes()
        x = ca.MX.sym("x", self.rows, size_in * self.blocks)
        y = ca.MX.sym("y", self.rows, size_out * self.blocks)
        seed = ca.MX.sym("seed", self.rows, (size_in if transpose == self.transpose else size_out) * self.blocks * count)
        return ca.Function(name, [x, y, seed], [other(seed)])

    def has_forward(self, nfwd: int) -> bool:
        return True

    def has_reverse(self, nadj: int) -> bool:
        return True

    def get_forward(self, nfwd: int, name: str, inames, onames, opts) -> ca.Function:
        return self._linear(nfwd, self.transpose, name)

    def get_reverse(self, nadj: int, name: str, inames, onames, opts) -> ca.Function:
        return self._linear(nadj, not self.transpose, name)


__all__ = ["BufferedFunction", "HarmonicSolveFunction", "SampledFunction", "SynthesisFunction", "block_pattern"]
