"""Model updating: fit parameters of a model to target natural frequencies by a bounded least squares.

**Problem.** Free parameters v_j in bounds [l_j, u_j] — each one model parameter, or several tied to one value by a
pattern (``planet*.mass``: every parameter the shell-style pattern matches takes the same value) — and target
frequencies f*_i (:class:`gearsym.mode_pairing.FrequencyTarget`). The residuals are relative and weighted,

    r_i(v) = √w_i · (f_i(v) − f*_i) / f*_i,        minimise ½ Σ_i r_i²,

with f_i the frequency of the cluster of modes target i pairs with (:func:`gearsym.mode_pairing.pair_targets`: by
label and order, or by MAC), re-paired at every evaluation so that mode crossings during the fit do not break it.
A fit that ends with a pair by shape below :data:`MAC_THRESHOLD` is reported as not converged: from a distant start
and with shapes on few coordinates, MAC pairing can settle on a wrong assignment (give the targets types as well).

**Scaling.** Each free parameter is fitted in a scaled variable s_j that is 0 at its start v⁰_j:

* ``log`` (the default when l_j > 0: positive physical parameters — stiffnesses, masses, inertias):
  s = ln(v / v⁰), so a step is a relative change and ∂r/∂s = v ∂r/∂v is the logarithmic sensitivity;
* ``linear`` (the default otherwise): s = (v − v⁰) / (u − l).

**Jacobian.** Exact: ∂f_i/∂p from :func:`gearsym.sensitivity.cluster_frequency_sensitivities` (Fox & Kapoor; for a
repeated eigenvalue the derivative of its mean, the trace of Φᵀ(K̄' − λM')Φ over its space), summed over tied
parameters and multiplied by ∂v/∂s.

**Solver.** SciPy ``least_squares``, trust-region reflective (``trf``: Branch, Coleman & Li, SIAM J. Sci. Comput.
21(1):1–23, 1999) with the analytic Jacobian and the bounds. Chosen over IPOPT because each residual comes from a
numeric eigen-solve and a re-pairing of modes (not a CasADi expression graph IPOPT could differentiate), the
problems are small and dense (tens of residuals and parameters), and a Gauss–Newton-type method converges fast on
the small-residual problems of model updating.

**Identifiability.** With J = ∂r/∂s and its singular values σ_1 ≥ … ≥ σ_n, the targets determine
r = #{k : σ_k > τ σ_1} combinations of the free parameters; τ is the identifiability tolerance (default
:data:`IDENTIFIABILITY_TOLERANCE` = 1e-3: along a direction below it an e-fold change of the parameters moves the
weighted relative frequencies a thousand times less than along the best-determined one — below the accuracy of
measured natural frequencies). Which parameters are fitted is chosen by subset selection with the SVD (Golub,
Klema & Stewart, Stanford report STAN-CS-76-559, 1976; Golub & Van Loan, *Matrix Computations*, 4th ed., §5.4.6):
QR with column pivoting of V_rᵀ, the first r right singular vectors, picks r parameters. The others are NOT
identifiable: they are held at their start and named in the report with the combinations the data cannot fix
(the right singular vectors of the small singular values). The selection is made at the start and checked at the
solution; if it changed there, the fit is redone with the new selection (dropped parameters back at their start).

The result is a :class:`gearsym.calibration_report.CalibrationReport`.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass

import numpy as np
import scipy.linalg as la
from scipy.optimize import least_squares
from threadpoolctl import threadpool_limits

from gearsym.calibration_report import CalibrationReport, ParameterResult, TargetResult
from gearsym.design_space import tied_members
from gearsym.errors import ModelError
from gearsym.modal import ModalResult, modal_analysis
from gearsym.mode_pairing import FrequencyTarget, Pair, check_targets, pair_targets, shape_vectors
from gearsym.model import Model
from gearsym.sensitivity import cluster_frequency_sensitivities

#: Default relative threshold τ on the singular values of the scaled sensitivity matrix (module docstring).
IDENTIFIABILITY_TOLERANCE = 1e-3
#: Times the selection of identifiable parameters may be redone at a solution before the fit stops.
MAX_SELECTION_ROUNDS = 3
#: A pair by shape with a smaller MAC at the solution is not a correlated pair (Allemang, "The modal assurance
#: criterion — twenty years of use and abuse", Sound and Vibration 37(8):14–23, 2003: consistent shapes above 0.9):
#: the calibration is then reported as not converged.
MAC_THRESHOLD = 0.9
#: Termination tolerances of ``least_squares`` (relative cost change, step, scaled gradient).
SOLVER_TOLERANCE = 1e-12
SCALINGS = ("log", "linear")

#: A mode classifier: one label per mode of a modal result (e.g. the mode type).
Labeller = Callable[[ModalResult], Sequence[str]]


@dataclass(frozen=True)
class FreeParameter:
    """A parameter to fit: a model parameter's name or a pattern tying several to one value, its bounds, start, scaling.

    Rules: lower < upper, both finite; start (default: the model's value) within them; ``scaling`` "log" (needs
    lower > 0; the default then) or "linear" (the default otherwise).
    """

    name: str
    lower: float
    upper: float
    start: float | None = None
    scaling: str | None = None

    def __post_init__(self) -> None:
        for key in ("lower", "upper"):
            value = getattr(self, key)
            if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
                raise ModelError(f"free parameter {self.name}: {key} bound {value!r} must be a finite number")
        if not self.lower < self.upper:
            raise ModelError(f"free parameter {self.name}: bounds [{self.lower:g}, {self.upper:g}] break the rule lower < upper")
        if self.scaling is not None and self.scaling not in SCALINGS:
            raise ModelError(f"free parameter {self.name}: scaling {self.scaling!r} must be one of {list(SCALINGS)}")
        if self.scaling == "log" and self.lower <= 0:
            raise ModelError(f"free parameter {self.name}: log scaling needs lower > 0, got lower = {self.lower:g}")
        if self.start is not None and not self.lower <= self.start <= self.upper:
            raise ModelError(f"free parameter {self.name}: start {self.start:g} lies outside its bounds"
                             f" [{self.lower:g}, {self.upper:g}]")

    @property
    def log(self) -> bool:
        """True if fitted in s = ln(v / v⁰)."""
        return self.scaling == "log" or (self.scaling is None and self.lower > 0)


@dataclass
class _Evaluation:
    modes: ModalResult
    pairs: list[Pair]
    frequencies: np.ndarray


class _Problem:
    """The fit's residuals and Jacobian in the scaled parameters s (module docstring)."""

    def __init__(self, model: Model, targets: Sequence[FrequencyTarget], free: Sequence[FreeParameter],
                 values: Mapping[str, float] | None, labeller: Labeller | None) -> None:
        if not targets:
            raise ModelError("calibration: no target frequencies")
        if not free:
            raise ModelError("calibration: no free parameters")
        check_targets(targets)
        self.model = model
        self.targets = list(targets)
        self.free = list(free)
        self.fixed = dict(values or {})
        model.parameter_values(self.fixed)
        self.labeller = labeller
        self.members = _members(model, self.free)
        self.start = np.array([self._start(parameter, members) for parameter, members in zip(self.free, self.members)])
        self.span = np.array([p.upper - p.lower for p in self.free])
        self.log = np.array([p.log for p in self.free])
        self.lower = np.array([self.scaled(j, p.lower) for j, p in enumerate(self.free)])
        self.upper = np.array([self.scaled(j, p.upper) for j, p in enumerate(self.free)])
        self.shapes = shape_vectors(model, self.targets) if any(t.shape is not None for t in self.targets) else None
        self.reference = np.array([t.frequency_hz for t in self.targets])
        self.root_weight = np.sqrt([t.weight for t in self.targets])
        self.names = [name for members in self.members for name in members]
        self.evaluations = 0
        self.jacobians = 0
        self._last: tuple[bytes, _Evaluation] | None = None

    def _start(self, parameter: FreeParameter, members: tuple[str, ...]) -> float:
        defaults = self.model.parameter_values(self.fixed)
        current = {name: float(defaults[self.model.parameters.index(self.model.parameter(name))]) for name in members}
        start = parameter.start
        if start is None:
            if len(set(current.values())) > 1:
                listed = ", ".join(f"{n} = {v:g}" for n, v in current.items())
                raise ModelError(f"free parameter {parameter.name} ties parameters of different values ({listed}): give a start")
            start = next(iter(current.values()))
            if not parameter.lower <= start <= parameter.upper:
                raise ModelError(f"free parameter {parameter.name}: its start (the model's value {start:g}) lies outside"
                                 f" its bounds [{parameter.lower:g}, {parameter.upper:g}]")
        for name in members:
            for bound in (parameter.lower, parameter.upper):
                try:
                    self.model.parameter(name).check(bound)
                except ModelError as error:
                    raise ModelError(f"free parameter {parameter.name}: bound {bound:g} is outside the valid range of"
                                     f" {name}: {error}") from None
        return float(start)

    def scaled(self, j: int, value: float) -> float:
        """s_j of a value of free parameter j."""
        return math.log(value / self.start[j]) if self.log[j] else (value - self.start[j]) / self.span[j]

    def free_values(self, s: np.ndarray) -> np.ndarray:
        """v(s), clipped to the bounds (rounding of exp)."""
        v = np.where(self.log, self.start * np.exp(s), self.start + s * self.span)
        return np.clip(v, [p.lower for p in self.free], [p.upper for p in self.free])

    def values(self, s: np.ndarray) -> dict[str, float]:
        """The model's parameter values at s: the fixed ones and every member of the free ones."""
        out = dict(self.fixed)
        for value, members in zip(self.free_values(s), self.members):
            out.update({name: float(value) for name in members})
        return out

    def evaluate(self, s: np.ndarray) -> _Evaluation:
        """Modes, labels, pairs and paired frequencies at s (the last evaluation is kept)."""
        key = np.asarray(s, dtype=float).tobytes()
        if self._last is not None and self._last[0] == key:
            return self._last[1]
        modes = modal_analysis(self.model, self.values(s))
        labels = list(self.labeller(modes)) if self.labeller is not None else None
        pairs = pair_targets(self.targets, modes, labels, self.shapes)
        evaluation = _Evaluation(modes, pairs, np.array([p.cluster.frequency_hz for p in pairs]))
        self.evaluations += 1
        self._last = (key, evaluation)
        return evaluation

    def residuals(self, s: np.ndarray) -> np.ndarray:
        """r(s) = √w (f − f*)/f*."""
        return self.root_weight * (self.evaluate(s).frequencies - self.reference) / self.reference

    def jacobian(self, s: np.ndarray) -> np.ndarray:
        """∂r/∂s for every free parameter (targets × free parameters)."""
        evaluation = self.evaluate(s)
        self.jacobians += 1
        clusters = [p.cluster.repeated for p in evaluation.pairs]
        distinct = list(dict.fromkeys(clusters))
        rows = cluster_frequency_sensitivities(self.model, evaluation.modes, distinct, self.names)
        per_member = rows[[distinct.index(c) for c in clusters]]
        d_f = np.zeros((len(self.targets), len(self.free)))
        column = 0
        for j, members in enumerate(self.members):
            d_f[:, j] = per_member[:, column : column + len(members)].sum(axis=1)
            column += len(members)
        d_v = np.where(self.log, self.free_values(s), self.span)
        return (self.root_weight / self.reference)[:, None] * d_f * d_v[None, :]


def _members(model: Model, free: Sequence[FreeParameter]) -> list[tuple[str, ...]]:
    """The model parameters each free parameter sets; unknown names, empty patterns and overlaps are refused."""
    return tied_members([p.name for p in free], model.parameters, what="free parameter", owner=f"model {model.name}",
                        lookup=model.parameter)


def _identifiable(jacobian: np.ndarray, tolerance: float, keep: list[int] | None = None) -> list[int]:
    """Indices of the parameters to fit: subset selection by the SVD (module docstring); ``keep`` is returned
    unchanged if it is still a well-determined selection of the right size."""
    sigma, vt = la.svd(jacobian, full_matrices=False)[1:]
    if sigma.size == 0 or sigma[0] == 0.0:
        return []
    rank = int(np.sum(sigma > tolerance * sigma[0]))
    if keep is not None and len(keep) == rank and rank > 0:
        kept = la.svdvals(jacobian[:, keep])
        if kept[-1] > tolerance * sigma[0]:
            return keep
    pivots = la.qr(vt[:rank], pivoting=True, mode="r")[1]
    return sorted(int(j) for j in pivots[:rank])


def _weak_directions(jacobian: np.ndarray, tolerance: float, names: list[str]) -> list[dict[str, float]]:
    """The combinations of scaled parameters with singular values below the threshold (components ≥ 0.05)."""
    _, sigma, vt = la.svd(jacobian, full_matrices=True)
    top = sigma[0] if sigma.size else 0.0
    out = []
    for k in range(vt.shape[0]):
        if k < sigma.size and top > 0 and sigma[k] > tolerance * top:
            continue
        vector = vt[k] * np.sign(vt[k][np.argmax(np.abs(vt[k]))])
        out.append({names[j]: float(vector[j]) for j in np.argsort(-np.abs(vector)) if abs(vector[j]) >= 0.05})
    return out


def calibrate(
    model: Model,
    targets: Sequence[FrequencyTarget],
    free: Sequence[FreeParameter],
    *,
    values: Mapping[str, float] | None = None,
    labeller: Labeller | None = None,
    identifiability_tolerance: float = IDENTIFIABILITY_TOLERANCE,
    max_evaluations: int | None = None,
) -> CalibrationReport:
    """Fit the ``free`` parameters of ``model`` to the ``targets`` (module docstring).

    ``values``: the other parameters' values (default the model's); ``labeller``: gives the modes the labels that
    labelled targets pair with; ``max_evaluations``: of the eigen-solve per fit (default SciPy's, 100 per parameter).
    The calibrated parameter values are ``report.values`` (for ``model.parameter_values``).
    """
    if not 0 < identifiability_tolerance < 1:
        raise ModelError(f"identifiability_tolerance = {identifiability_tolerance!r} must lie in (0, 1)")
    start_time = time.perf_counter()
    problem = _Problem(model, targets, free, values, labeller)
    with threadpool_limits(1):  # small dense eigenproblems: one BLAS thread is faster on a shared machine
        s = np.zeros(len(problem.free))
        start = problem.evaluate(s)
        active = _identifiable(problem.jacobian(s), identifiability_tolerance)
        converged, message, optimality, rounds = True, "no identifiable parameter: nothing fitted", 0.0, 0
        while True:
            rounds += 1
            if active:
                converged, message, optimality, s[active] = _solve(problem, s, active, max_evaluations)
            jacobian = problem.jacobian(s)
            chosen = _identifiable(jacobian, identifiability_tolerance, keep=active)
            if chosen == active or rounds == MAX_SELECTION_ROUNDS:
                if chosen != active:
                    converged, message = False, f"the identifiable set still changed after {rounds} rounds: {message}"
                break
            s[[j for j in range(len(s)) if j not in chosen]] = 0.0
            active = chosen
        end = problem.evaluate(s)
    poor = [problem.targets[p.target].name for p in end.pairs if p.mac is not None and p.mac < MAC_THRESHOLD]
    if poor:
        converged = False
        message = f"poorly correlated pairs (MAC < {MAC_THRESHOLD}) at the solution: {', '.join(poor)}; {message}"
    return _report(problem, s, active, start, end, jacobian, identifiability_tolerance,
                   (converged, message, optimality, rounds), time.perf_counter() - start_time)


def _solve(problem: _Problem, s: np.ndarray, active: list[int], max_evaluations: int | None
           ) -> tuple[bool, str, float, np.ndarray]:
    def embed(x: np.ndarray) -> np.ndarray:
        full = s.copy()
        full[active] = x
        return full

    solution = least_squares(
        lambda x: problem.residuals(embed(x)),
        s[active],
        jac=lambda x: problem.jacobian(embed(x))[:, active],
        bounds=(problem.lower[active], problem.upper[active]),
        method="trf",
        x_scale=1.0,
        ftol=SOLVER_TOLERANCE,
        xtol=SOLVER_TOLERANCE,
        gtol=SOLVER_TOLERANCE,
        max_nfev=max_evaluations,
    )
    return bool(solution.status > 0), str(solution.message), float(solution.optimality), solution.x


def _report(problem: _Problem, s: np.ndarray, active: list[int], start: _Evaluation, end: _Evaluation,
            jacobian: np.ndarray, tolerance: float, convergence: tuple[bool, str, float, int], seconds: float
            ) -> CalibrationReport:
    start_by_target = {p.target: p.cluster.frequency_hz for p in start.pairs}
    targets = []
    for pair in end.pairs:
        t = problem.targets[pair.target]
        f = pair.cluster.frequency_hz
        targets.append(TargetResult(t.name, t.label, t.frequency_hz, start_by_target[pair.target], f,
                                    (f - t.frequency_hz) / t.frequency_hz, t.weight, pair.cluster.modes,
                                    pair.cluster.label, pair.mac))
    fitted = problem.free_values(s)
    parameters = []
    for j, (parameter, members) in enumerate(zip(problem.free, problem.members)):
        value = float(fitted[j])
        bound = "lower" if np.isclose(value, parameter.lower, rtol=1e-9, atol=0) else (
            "upper" if np.isclose(value, parameter.upper, rtol=1e-9, atol=0) else None)
        parameters.append(ParameterResult(
            parameter.name, members, problem.model.parameter(members[0]).unit, "log" if parameter.log else "linear",
            parameter.lower, parameter.upper, float(problem.start[j]), value, j in active,
            float(np.linalg.norm(jacobian[:, j])), bound))
    converged, message, optimality, rounds = convergence
    return CalibrationReport(
        model=problem.model.name,
        targets=targets,
        parameters=parameters,
        singular_values=[float(x) for x in la.svdvals(jacobian)],
        identifiability_tolerance=tolerance,
        weak_directions=_weak_directions(jacobian, tolerance, [p.name for p in problem.free]),
        converged=converged,
        message=message,
        evaluations=problem.evaluations,
        jacobians=problem.jacobians,
        rounds=rounds,
        optimality=optimality,
        seconds=seconds,
        values={name: value for name, value in problem.values(s).items()},
    )
