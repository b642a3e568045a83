"""Natural frequencies as a differentiable function of the design, and their separation from excitation harmonics.

**Frequencies.** :func:`natural_frequency_function` gives a :class:`gearsym.metric_registry.DesignFunction`
v → (f̄_1, …, f̄_m) [Hz]: at every evaluation the modes are solved (:func:`gearsym.modal_analysis`) and a
*selector* picks m clusters of modes (:class:`gearsym.mode_pairing.ModeCluster`: the modes of one repeated
eigenvalue, or those of one label within it). A cluster's frequency is f̄ = √λ̄ / 2π with λ̄ the mean eigenvalue of
its repeated eigenvalue's modes — smooth where the individual modes of a repeated eigenvalue are not — and its
derivative is exact: the trace formula of Fox & Kapoor's for the mean of a repeated eigenvalue
(:func:`gearsym.sensitivity.cluster_frequency_sensitivities`; Fox & Kapoor, AIAA J. 6(12):2426–2429, 1968;
Seyranian, Lund & Olhoff, Struct. Optim. 8:207–227, 1994), summed over tied parameters. It is a CasADi Callback
with its own Jacobian (a second Callback); it has no second derivatives (optimise with a quasi-Newton Hessian).
Values and Jacobians are kept per point, so the objective, the constraints and their derivatives at one iterate
cost one eigen-solve. Selectors: :func:`lowest_clusters` (the m lowest distinct frequencies: the k-th lowest is
continuous where two different frequencies cross, with a kink there, and jumps only on the set where two of them
coincide within the repeated-eigenvalue tolerance, 1e-6) or any function of the modes (e.g. by mode type and
order). An evaluation that fails (a value the model refuses, too few modes) returns NaN, which IPOPT treats as a
failed evaluation (it shortens the step), and records its message in the function's ``errors``.

**Separation.** :func:`frequency_separation_function` keeps every selected frequency f_j at least a fraction x
away from every harmonic k f_e of an excitation frequency f_e (k = 1 … K), smoothly:

    c_jk = ((f_j / (k f_e) − 1) / x)² − 1 ≥ 0,

i.e. |f_j/(k f_e) − 1| ≥ x, scaled so that c = 0 on the band's edge and c = −1 at the harmonic. The feasible set
of one pair is two intervals, one on each side of the harmonic; inside the band the linearised constraint points
out of it to the nearer side, so a Newton-type optimiser keeps the mode on the side it is on (a mode crosses a
harmonic only where a step leaps the whole band). Its derivatives are those of f_j and f_e.
"""

from __future__ import annotations

from collections import OrderedDict
from collections.abc import Callable, Sequence

import numpy as np
from threadpoolctl import threadpool_limits

from gearsym.casadi_setup import ca
from gearsym.design_space import DesignSpace
from gearsym.errors import AnalysisError, GearsymError, ModelError
from gearsym.metric_registry import DesignFunction, callback_function, function_name
from gearsym.modal import ModalResult, modal_analysis
from gearsym.mode_pairing import ModeCluster, mode_clusters
from gearsym.model import Model
from gearsym.sensitivity import cluster_frequency_sensitivities

#: A selector: the clusters of a modal solution to report, always the same number of them.
ClusterSelector = Callable[[ModalResult], Sequence[ModeCluster]]
#: Points whose values and Jacobians are kept.
KEPT_POINTS = 4096
#: Modes solved beyond those the start's clusters need (the rest are solved only when a selection needs them).
EXTRA_MODES = 12


def lowest_clusters(count: int) -> ClusterSelector:
    """The ``count`` lowest distinct elastic natural frequencies (clusters of repeated eigenvalues)."""
    if isinstance(count, bool) or not isinstance(count, int) or count < 1:
        raise ModelError(f"modes = {count!r}: the number of natural frequencies must be an integer ≥ 1")

    def select(modes: ModalResult) -> list[ModeCluster]:
        clusters = mode_clusters(modes)
        if len(clusters) < count:
            raise AnalysisError(f"the model has {len(clusters)} distinct elastic natural frequencies, fewer than {count}")
        return clusters[:count]

    return select


class _FrequencyEngine:
    """Modes, selected clusters, frequencies and their Jacobian at design values v (kept per point)."""

    def __init__(self, model: Model, space: DesignSpace, selector: ClusterSelector, count: int, name: str) -> None:
        self.model, self.space, self.selector, self.count, self.name = model, space, selector, count, name
        self.expansion = space.expansion()
        self.values: OrderedDict[bytes, np.ndarray] = OrderedDict()
        self.jacobians: OrderedDict[bytes, np.ndarray] = OrderedDict()
        self._modes: OrderedDict[bytes, tuple[ModalResult, list[ModeCluster]]] = OrderedDict()
        self.solves = 0
        self.errors: list[str] = []
        self.mode_count: int | None = None
        _, clusters = self._analysis(space.start)
        needed = 1 + max(max(c.repeated) for c in clusters)
        self.mode_count = min(model.size, needed + EXTRA_MODES)

    def _solve(self, v: np.ndarray, count: int | None) -> tuple[ModalResult, list[ModeCluster]]:
        values = self.space.parameter_values(self.space.clip(v))
        with threadpool_limits(1):  # small dense eigenproblems: one BLAS thread is faster on a shared machine
            modes = modal_analysis(self.model, {**self._fixed(), **values}, count=count)
        self.solves += 1
        clusters = list(self.selector(modes))
        if len(clusters) != self.count:
            raise AnalysisError(f"metric {self.name}: the selection gave {len(clusters)} frequencies, not {self.count}")
        return modes, clusters

    def _fixed(self) -> dict[str, float]:
        space = self.space
        return {p.name: float(space.base[i]) for i, p in enumerate(space.parameters)}

    def _analysis(self, v: np.ndarray) -> tuple[ModalResult, list[ModeCluster]]:
        key = np.asarray(v, dtype=float).tobytes()
        if key in self._modes:
            self._modes.move_to_end(key)
            return self._modes[key]
        result = None
        if self.mode_count is not None and self.mode_count < self.model.size:
            try:
                result = self._solve(v, self.mode_count)
                if max(max(c.repeated) for c in result[1]) >= self.mode_count - 1:
                    result = None  # the last solved mode may have an unsolved partner: solve them all
            except AnalysisError:
                result = None
        if result is None:
            result = self._solve(v, None)
        self._modes[key] = result
        while len(self._modes) > 2:
            self._modes.popitem(last=False)
        return result

    @staticmethod
    def _keep(store: OrderedDict, key: bytes, value: np.ndarray) -> np.ndarray:
        store[key] = value
        while len(store) > KEPT_POINTS:
            store.popitem(last=False)
        return value

    def _guarded(self, compute: Callable[[], np.ndarray], shape: tuple[int, ...], v: np.ndarray) -> np.ndarray:
        """``compute()``, or NaN with the message recorded if the analysis fails."""
        try:
            return compute()
        except GearsymError as error:
            self.errors.append(f"at {self.space.design_values(v)}: {error}")
            return np.full(shape, np.nan)

    def frequencies(self, v: np.ndarray) -> np.ndarray:
        key = np.asarray(v, dtype=float).tobytes()
        if key not in self.values:
            def compute() -> np.ndarray:
                return np.array([c.frequency_hz for c in self._analysis(v)[1]])

            self._keep(self.values, key, self._guarded(compute, (self.count,), v))
        return self.values[key]

    def jacobian(self, v: np.ndarray) -> np.ndarray:
        key = np.asarray(v, dtype=float).tobytes()
        if key not in self.jacobians:
            def compute() -> np.ndarray:
                modes, clusters = self._analysis(v)
                rows = cluster_frequency_sensitivities(self.model, modes, [c.repeated for c in clusters],
                                                       self.space.member_names)
                return rows @ self.expansion

            self._keep(self.jacobians, key, self._guarded(compute, (self.count, self.space.size), v))
        return self.jacobians[key]


def natural_frequency_function(
    model: Model,
    space: DesignSpace,
    selector: ClusterSelector,
    count: int,
    name: str,
    labels: Sequence[str] = (),
    description: str = "",
) -> DesignFunction:
    """v → the frequencies [Hz] of the ``count`` clusters ``selector`` picks (module docstring)."""
    engine = _FrequencyEngine(model, space, selector, count, name)
    function, callback = callback_function(function_name(name), space.size, count, engine.frequencies, engine.jacobian)
    return DesignFunction(name, function, "Hz", tuple(labels), second_derivatives=False, description=description,
                          reference=lambda values: np.array([c.frequency_hz for c in selector(_all_modes(model, values))]),
                          reference_name="a fresh modal analysis of every mode", reference_tolerance=1e-9,
                          parts=(callback, engine), errors=engine.errors)


def _all_modes(model: Model, values) -> ModalResult:
    with threadpool_limits(1):
        return modal_analysis(model, values)


def every_frequency(model: Model) -> Callable[[dict[str, float]], np.ndarray]:
    """values → every distinct elastic natural frequency of the model [Hz] (a fresh modal analysis of all modes)."""
    return lambda values: np.array([c.frequency_hz for c in mode_clusters(_all_modes(model, values))])


def frequency_separation_function(
    frequencies: DesignFunction,
    excitation: DesignFunction,
    harmonics: int,
    separation: float,
    name: str = "frequency_separation",
    spectrum: Callable[[dict[str, float]], np.ndarray] | None = None,
) -> DesignFunction:
    """v → c_jk = ((f_j/(k f_e) − 1)/x)² − 1 for every frequency j and harmonic k = 1 … K (module docstring); ≥ 0.

    ``spectrum``: the frequencies its reference re-checks at parameter values (default: the same frequencies by a
    fresh analysis; :func:`every_frequency` re-checks every mode, so a mode outside the selection is caught too).
    """
    if isinstance(harmonics, bool) or not isinstance(harmonics, int) or harmonics < 1:
        raise ModelError(f"harmonics = {harmonics!r}: the number of excitation harmonics K must be an integer ≥ 1")
    if not 0 < separation < 1:
        raise ModelError(f"separation = {separation!r}: the relative separation x must lie in (0, 1)")
    if excitation.size != 1:
        raise ModelError(f"metric {name}: the excitation frequency must be one value, got {excitation.size}")
    v = ca.MX.sym("v", frequencies.function.size1_in(0))
    f = frequencies.function(v)
    fe = excitation.function(v)
    values, labels = [], []
    for k in range(1, harmonics + 1):
        ratio = f / (k * fe)
        values.append(((ratio - 1) / separation) ** 2 - 1)
        labels += [f"{label} vs {k}·f_e" for label in frequencies.labels]
    function = ca.Function(function_name(name), [v], [ca.vertcat(*values)], ["v"], ["value"])
    spectrum = spectrum or frequencies.reference
    reference = None
    if spectrum is not None and excitation.reference is not None:
        def reference(point):
            ratio = np.outer(1.0 / (np.arange(1, harmonics + 1) * excitation.reference(point)[0]), spectrum(point))
            return (((ratio - 1) / separation) ** 2 - 1).ravel()

    return DesignFunction(
        name, function, "1", tuple(labels), second_derivatives=frequencies.second_derivatives and excitation.second_derivatives,
        implied_bounds=(0.0, np.inf),
        description=f"separation of the natural frequencies from the harmonics k·f_e, k = 1…{harmonics}, by at least"
                    f" {100 * separation:g} %: ((f/(k f_e) − 1)/x)² − 1 ≥ 0",
        reference=reference, reference_name=frequencies.reference_name, reference_tolerance=1e-6,
        parts=(frequencies, excitation), errors=frequencies.errors)


__all__ = ["ClusterSelector", "every_frequency", "frequency_separation_function", "lowest_clusters",
           "natural_frequency_function"]
