"""The planetary API: load a stage, then ask it for its modes, its steady state, sweeps — results that remember.

    import components.planetary as planetary

    model = planetary.load("five_mw")                    # a built-in name, a TOML path or a StageSpec
    modes = model.modes()                                # natural frequencies, mode types, energy shares
    state = model.simulate(values={"ring.gamma": 1.15})  # parameter values: no rebuild
    print(state.metrics()["dynamic_factor"])             # the state knows the values it was computed at
    finer = planetary.load("five_mw", {"ring.cutoff": 3000.0})     # configuration overrides: a rebuild

:func:`load` reads the specification (:class:`~components.planetary.spec.StageSpec`; every rule checked,
every bad key named, before anything is built), applies the configuration ``overrides`` by their dotted
keys and the ``ring`` model option, and builds the model once (:func:`build`, the one place a model is
made). :class:`PlanetaryModel` holds the spec, the built stage and the assembled :class:`gearsym.Model`.
Parameter values (``values={"operating.carrier_speed": -1.0}``) change a built model without rebuilding;
configuration overrides (``{"ring.cutoff": 3000.0}``, ``{"stage.planets": 4}``) change what is built. A value
outside a parameter's valid range (the flexible ring's design box ``[ring.design]``) is refused naming it.

Build once, reuse: the built stage and its assembled model are kept in the on-disk model cache
(:mod:`gearsym.model_cache`, folder ``$GEARSYM_CACHE/models``) under a hash of the configuration (the typed
spec as its canonical configuration table, :func:`model_cache_key`) and of the code version, so that a
second process or a sweep worker loads the model instead of building it; :attr:`PlanetaryModel.provenance`
says which happened. ``load(..., cache=False)`` or ``GEARSYM_MODEL_CACHE=off`` builds without the cache.

The steady state is computed by a method registered in :data:`STEADY_STATE_METHODS`:

* ``"harmonic"`` (the default): harmonic balance in the mesh harmonics
  (:func:`components.planetary.steady_state.harmonic_method`, docs/numerics.md, §Frequency-domain steady state).
  It is the default because it is both faster and more accurate: on the flexible 5-MW stage its mesh forces are
  within 0.15 % of their dynamic part of HHT at 4096 steps per period, where the time-domain default (HHT at
  1024 steps) is 0.8 % off, at about 1/85 of the monodromy's time; and its results are differentiable
  (:meth:`PlanetaryModel.sensitivity`). It solves the linear model: meshes with loss of contact need ``"time"``.
* ``"time"``: the periodic solution of the time-domain dynamics by the one-period monodromy
  (:meth:`gearsym.simulation.Simulator.periodic`).

A method is a function ``(model, values, *, periods, outputs_per_period, **options) -> (StageResponse, settings)``.

The built-in configurations ship in ``components/planetary/configs`` (:func:`builtin_configurations`).
"""

from __future__ import annotations

import functools
import inspect
import math
import threading
import time
from collections import OrderedDict
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any, Protocol

from components.planetary.mode_types import classified_stage_modes
from components.planetary.response import StageResponse, stage_response
from components.planetary.results import ModesResult, SteadyState
from components.planetary.sensitivity import SensitivityResult, steady_state_sensitivity
from components.planetary.spec import LumpedRingSpec, StageSpec
from components.planetary.config import load_stage
from components.planetary.stage import PlanetaryStage, build_stage
from components.planetary.steady_metrics import SteadyMetrics
from components.planetary.steady_state import StageSteadyState, harmonic_method
from gearsym import AnalysisError, ConfigError, Model, ModelError, modal_analysis
from gearsym.model_cache import load_or_build
from gearsym.config import packaged_tomls, toml_source
from gearsym.parallel import single_threaded_blas
from gearsym.periodic_steady_state import DEFAULT_HARMONICS
from gearsym.simulation import Simulator

#: The configuration used when none is named (``gearsym run``, ``gearsym modes`` …).
DEFAULT_CONFIGURATION = "five_mw"
RING_MODELS = ("flexible", "rigid")
#: Cutoff of the reduced flexible ring [Hz] when the configuration gives none. From the study
#: ``reduction_convergence``: against 8000 Hz the mesh forces, ring stress and deformation differ by ≤ 5.4e-5 at
#: 2000 Hz (≤ 2e-4 at 1000 Hz); 2000 Hz keeps a margin for the unequal loads of the error studies.
DEFAULT_RING_CUTOFF = 2000.0
#: HHT steps per mesh period of the time-domain steady state: the error of the mesh forces is 0.8 % of their
#: dynamic part max|F − F_static| at 1024 (3.2 % at 512, 0.2 % at 2048; gearsym bench's accuracy ladder, 5-MW model).
DEFAULT_STEPS_PER_PERIOD = 1024
#: Mesh periods of a steady state when neither ``periods`` nor ``duration`` is given.
DEFAULT_PERIODS = 2
#: The steady-state method when none is named (module docstring: faster and more accurate than "time").
DEFAULT_STEADY_STATE_METHOD = "harmonic"
#: Options only the time-domain method takes: given without a ``method``, they choose ``"time"``.
TIME_DOMAIN_OPTIONS = frozenset({"scheme", "steps_per_period", "alpha", "threads"})


# ------------------------------------------------------------------------------ configurations
def builtin_configurations() -> list[str]:
    """Names of the shipped configurations (file stems of ``components/planetary/configs``)."""
    return packaged_tomls("components.planetary", "configs")


def configuration_path(name_or_path: str | Path | None = None) -> Path:
    """The file of a configuration: a path to a TOML file, a built-in name, or None for the default."""
    name = str(name_or_path or DEFAULT_CONFIGURATION)
    path, packaged = toml_source(name, "components.planetary", "configs")
    if not path.is_file():
        raise ConfigError(f"configuration {name!r}: no such file and no built-in configuration; "
                          f"built-in: {builtin_configurations()}" if packaged else f"{path}: configuration file not found")
    return path


def with_ring_model(spec: StageSpec, ring: str | None) -> StageSpec:
    """The spec with its ring component's model set: "rigid", or "flexible" reduced at its cutoff (default
    :data:`DEFAULT_RING_CUTOFF`); None leaves it as configured."""
    if ring is None:
        return spec
    if ring not in RING_MODELS:
        raise ConfigError(f"ring {ring!r}: unknown ring option; use one of {list(RING_MODELS)}")
    if isinstance(spec.ring, LumpedRingSpec):
        raise ConfigError("ring: this stage's ring is a lumped rigid body (no [gears]); the ring option chooses "
                          "the model of a ring component")
    cutoff = spec.ring.cutoff if spec.ring.cutoff is not None or ring == "rigid" else DEFAULT_RING_CUTOFF
    return replace(spec, ring=replace(spec.ring, model=ring, cutoff=cutoff))


def read_spec(source: str | Path | StageSpec, overrides: Mapping[str, Any] | None = None, *,
              ring: str | None = None) -> tuple[StageSpec, str]:
    """(spec, where it came from) of a built-in name, a TOML path or a spec, with overrides and the ring option."""
    if isinstance(source, StageSpec):
        return with_ring_model(source.with_overrides(overrides or {}), ring), source.source or "python"
    if not isinstance(source, (str, Path)):
        raise ConfigError(f"load: source must be a built-in name, a TOML path or a StageSpec, got {type(source).__name__}")
    path = configuration_path(source)
    return with_ring_model(load_stage(path, overrides), ring), str(path)


def build(spec: StageSpec) -> tuple[PlanetaryStage, Model]:
    """Build the stage of ``spec`` and assemble its model: the one place a planetary model is made."""
    stage = build_stage(spec)
    return stage, stage.system.assemble()


#: File-name prefix of the planetary models' entries in the model cache.
CACHE_ENTRY_NAME = "planetary"


def model_cache_key(spec: StageSpec) -> dict[str, Any]:
    """What identifies the model of ``spec`` in the model cache besides the code version: the spec as its
    configuration table (:meth:`gearsym.spec.Spec.to_mapping`; equal specs give equal tables, whatever file or
    overrides they came from). :func:`gearsym.model_cache.entry_key` canonicalises and hashes it."""
    return {"model": "components.planetary stage", "configuration": spec.to_mapping()}


def load(source: str | Path | StageSpec = DEFAULT_CONFIGURATION, overrides: Mapping[str, Any] | None = None, *,
         ring: str | None = None, cache: bool = True) -> PlanetaryModel:
    """The model of a stage: ``source`` a built-in name ("five_mw", "lin_parker_1999"), a TOML path or a
    :class:`StageSpec`; ``overrides`` configuration keys (``{"ring.cutoff": 3000.0}``); ``ring`` "rigid" or
    "flexible"; ``cache`` False builds without the model cache (module docstring)."""
    spec, origin = read_spec(source, overrides, ring=ring)
    return PlanetaryModel(spec, origin, cache=cache)


# ------------------------------------------------------------------------------ the model
@dataclass(frozen=True)
class ParameterInfo:
    """A symbolic parameter of the model: its value, SI unit, bounds (``lower`` exclusive if not
    ``lower_inclusive``) and meaning."""

    name: str
    value: float
    unit: str
    lower: float
    upper: float
    lower_inclusive: bool
    description: str


class SteadyStateMethod(Protocol):
    """How a steady state is computed: the periodic response of ``model`` at ``values`` and the method's settings."""

    def __call__(self, model: PlanetaryModel, values: Mapping[str, float], *, periods: int, outputs_per_period: int,
                 **options: Any) -> tuple[StageResponse, dict[str, Any]]: ...


class PlanetaryModel:
    """A built planetary stage: its spec, the stage's components and the assembled model (module docstring).

    ``cache``: take the stage and model from the model cache, building and saving them on a miss (True), or
    build them here (False). :attr:`provenance` says which happened.
    """

    def __init__(self, spec: StageSpec, source: str = "python", *, cache: bool = True) -> None:
        start = time.perf_counter()
        self.spec = spec
        self.source = source
        if cache:
            obtained = load_or_build(model_cache_key(spec), functools.partial(build, spec), name=CACHE_ENTRY_NAME)
            (self.stage, self.model), loaded, entry = obtained.value, obtained.loaded, obtained.path
        else:
            (self.stage, self.model), loaded, entry = build(spec), False, None
        self.build_seconds = time.perf_counter() - start
        self.provenance: dict[str, Any] = {"loaded_from_cache": loaded, "cache_entry": None if entry is None else str(entry),
                                           "seconds": self.build_seconds}
        """How the model was obtained: ``loaded_from_cache`` (False: built in this process), the cache entry
        (None: the cache was off) and the wall time [s] of building or loading."""
        self._simulators: dict[str, Simulator] = {}
        self._harmonic: dict[tuple[Any, ...], StageSteadyState] = {}
        self._steady_metrics: dict[int, SteadyMetrics] = {}

    def __repr__(self) -> str:
        return f"PlanetaryModel({self.spec.name!r} from {self.source}: {self.model.size} coordinates)"

    # -------------------------------------------------------------- parameters
    @property
    def parameters(self) -> list[ParameterInfo]:
        """The model's symbolic parameters (what ``values=`` may change without a rebuild)."""
        return [ParameterInfo(p.name, p.value, p.unit, p.lower, p.upper, p.lower_inclusive, p.description)
                for p in self.model.parameters]

    def checked_values(self, values: Mapping[str, float] | None) -> dict[str, float]:
        """``values`` as floats, each checked against its parameter's name and bounds (:class:`ModelError`)."""
        values = {name: float(value) for name, value in (values or {}).items()}
        self.model.parameter_values(values)
        return values

    def checked_points(self, points: Sequence[Mapping[str, float]]) -> list[dict[str, float]]:
        """:meth:`checked_values` of every point of a sweep; the first bad one is named (:class:`ModelError`)."""
        checked = []
        for i, point in enumerate(points):
            try:
                checked.append(self.checked_values(point))
            except ModelError as error:
                raise ModelError(f"sweep point {i} {dict(point)}: {error}") from None
        return checked

    def mesh_frequency(self, values: Mapping[str, float] | None = None) -> float:
        """f_m = Z_r |Ω_c| / 2π [Hz] at the parameter values (the carrier speed may be among them)."""
        return self.stage.mesh_frequency(self.checked_values(values))

    def simulator(self, scheme: str = "hht") -> Simulator:
        """The compiled time integrator of the model (compiled once per scheme, the library cached on disk)."""
        if scheme not in self._simulators:
            self._simulators[scheme] = Simulator(self.model, scheme)
        return self._simulators[scheme]

    def harmonic_steady_state(self, harmonics: int | None = None, **options: Any) -> StageSteadyState:
        """The stage's harmonic-balance steady state in ``harmonics`` harmonics (default
        :data:`gearsym.periodic_steady_state.DEFAULT_HARMONICS`), built once per H and ``options`` (those of
        :class:`gearsym.periodic_steady_state.PeriodicSteadyState`: check_stability, tolerance, samples …)."""
        key = (harmonics or DEFAULT_HARMONICS, tuple(sorted(options.items())))
        if key not in self._harmonic:
            self._harmonic[key] = StageSteadyState(self.stage, self.model, key[0], **options)
        return self._harmonic[key]

    def steady_metrics(self, harmonics: int | None = None) -> SteadyMetrics:
        """The steady-state metrics as CasADi Functions of the parameters (:class:`SteadyMetrics`), on the
        Floquet-checked harmonic-balance steady state in ``harmonics`` harmonics; built once per H."""
        key = harmonics or DEFAULT_HARMONICS
        if key not in self._steady_metrics:
            self._steady_metrics[key] = SteadyMetrics(self.harmonic_steady_state(key))
        return self._steady_metrics[key]

    # -------------------------------------------------------------- analyses
    def modes(self, values: Mapping[str, float] | None = None, count: int | None = None) -> ModesResult:
        """The lowest ``count`` modes (all if None) at the parameter values, classified by type (repeated modes in the
        symmetry-adapted basis their types are decided on, :func:`~components.planetary.mode_types.classify`)."""
        values = self.checked_values(values)
        modes, types = classified_stage_modes(self.stage, self.model, modal_analysis(self.model, values, count=count))
        return ModesResult(self.spec, self.source, values, self.model.name, self.model.size, modes, types,
                           stage=self.stage, model=self.model)

    def simulate(self, values: Mapping[str, float] | None = None, *, periods: int | None = None,
                 duration: float | None = None, method: str | None = None, outputs_per_period: int = 128,
                 **options: Any) -> SteadyState:
        """The periodic steady state at the parameter values, recorded over ``periods`` mesh periods (default 2)
        or at least ``duration`` seconds; ``method`` from :data:`STEADY_STATE_METHODS`, ``options`` its own
        (``"harmonic"``: ``harmonics``, ``check_stability``, ``tolerance``; ``"time"``: ``scheme`` "hht" | "rk4",
        ``steps_per_period``, ``alpha``, ``threads``). ``method`` None: ``"time"`` if a time-domain option
        (:data:`TIME_DOMAIN_OPTIONS`) is given, else :data:`DEFAULT_STEADY_STATE_METHOD`."""
        if method is None:
            method = "time" if TIME_DOMAIN_OPTIONS & set(options) else DEFAULT_STEADY_STATE_METHOD
        if method not in STEADY_STATE_METHODS:
            raise AnalysisError(f"method {method!r}: unknown steady-state method; use one of {sorted(STEADY_STATE_METHODS)}")
        accepted = method_options(STEADY_STATE_METHODS[method])
        unknown = sorted(set(options) - accepted)
        if unknown:
            raise AnalysisError(f"options {unknown} are not options of the steady-state method {method!r}; "
                                f"its options: {sorted(accepted)}")
        if periods is not None and duration is not None:
            raise AnalysisError("give periods or duration, not both")
        if duration is not None and not duration > 0:
            raise AnalysisError(f"duration must be > 0 s, got {duration}")
        if periods is not None and periods < 1:
            raise AnalysisError(f"periods must be ≥ 1, got {periods}")
        values = self.checked_values(values)
        frequency = self.mesh_frequency(values)
        if duration is not None:
            periods = max(1, math.ceil(duration * frequency - 1e-9))
        periods = periods or DEFAULT_PERIODS
        start = time.perf_counter()
        response, settings = STEADY_STATE_METHODS[method](self, values, periods=periods,
                                                          outputs_per_period=outputs_per_period, **options)
        seconds = {"build": self.build_seconds, **settings.pop("seconds", {}), "total": time.perf_counter() - start}
        return SteadyState(self.spec, self.source, values, self.model.name, self.model.size, method, settings,
                           frequency, periods, response, self.stage, seconds, model=self.model)

    def sensitivity(self, of: Sequence[str], wrt: Sequence[str], values: Mapping[str, float] | None = None,
                    check: bool = False, *, harmonics: int | None = None, relative_step: float = 1e-4
                    ) -> SensitivityResult:
        """Exact derivatives of steady-state metrics ``of`` with respect to parameters ``wrt`` at ``values``
        (:func:`components.planetary.sensitivity.steady_state_sensitivity`: AD through the harmonic balance;
        ``check``: each against Richardson central differences of the same method, step ``relative_step``·|z|)."""
        return steady_state_sensitivity(self, list(of), list(wrt), self.checked_values(values), check,
                                        harmonics=harmonics, relative_step=relative_step)

    def sweep(self, points: Sequence[Mapping[str, float]], executor: Any = None, *, progress: bool = True,
              **run: Any) -> list[dict[str, Any]]:
        """:meth:`simulate` ``(point, **run).metrics()`` at every point of parameter values, in point order.

        Every point is checked (names and bounds) before anything runs. ``executor``: None runs the points
        here, one after another, on this model; an executor of :mod:`studies.sweep` (or any object with
        ``map(function, items, description, progress=)``) runs them in its workers, each of which builds
        the model from this spec once.
        """
        checked = self.checked_points(points)
        if executor is None:
            return [self.simulate(point, **run).metrics() for point in checked]
        task = functools.partial(evaluate_point, SweepTask(self.spec, self.source, tuple(sorted(run.items()))))
        return executor.map(task, checked, f"sweep {self.model.name}", progress=progress)


# ------------------------------------------------------------------------------ steady-state methods
def time_domain(model: PlanetaryModel, values: Mapping[str, float], *, periods: int, outputs_per_period: int,
                scheme: str = "hht", steps_per_period: int | None = None, alpha: float = 0.0,
                threads: int | None = None) -> tuple[StageResponse, dict[str, Any]]:
    """The periodic solution of the time-domain dynamics (:func:`~components.planetary.response.stage_response`):
    HHT at ``steps_per_period`` (default :data:`DEFAULT_STEPS_PER_PERIOD`) or RK4 within its stability limit."""
    if steps_per_period is None and scheme != "rk4":
        steps_per_period = DEFAULT_STEPS_PER_PERIOD
    start = time.perf_counter()
    simulator = model.simulator(scheme)
    compiled = time.perf_counter() - start
    start = time.perf_counter()
    response = stage_response(model.stage, model.model, simulator, values=values, periods=periods,
                              steps_per_period=steps_per_period, outputs_per_period=outputs_per_period, alpha=alpha,
                              threads=threads)
    record = response.response
    return response, {"scheme": scheme, "step_s": record.step, "steps_per_period": record.info["steps_per_period"],
                      "seconds": {"compile": compiled, "run": time.perf_counter() - start}}


def describe_method(metrics: Mapping[str, Any]) -> str:
    """How a steady state was computed, in words, from its :meth:`SteadyState.metrics`."""
    if metrics["method"] == "time":
        return f"scheme {metrics['scheme']}, step {metrics['step_s']:.4g} s"
    return f"harmonic balance, H = {metrics['harmonics']} ({metrics['samples']} instants per period)"


def method_options(method: SteadyStateMethod) -> set[str]:
    """The names of a steady-state method's own options (its keyword-only parameters but periods, outputs_per_period)."""
    parameters = inspect.signature(method).parameters.values()
    return {p.name for p in parameters if p.kind == p.KEYWORD_ONLY} - {"periods", "outputs_per_period"}


#: name → steady-state method (module docstring).
STEADY_STATE_METHODS: dict[str, SteadyStateMethod] = {"harmonic": harmonic_method, "time": time_domain}


# ------------------------------------------------------------------------------ sweeps in workers
@dataclass(frozen=True)
class SweepTask:
    """What a sweep's worker needs besides a point's values: the spec, its source and the run's options."""

    spec: StageSpec
    source: str
    run: tuple[tuple[str, Any], ...]


#: Models built per worker process, least recently used dropped first (a flexible 5-MW model holds ~100 MB).
WORKER_MODELS = 4
_worker_models: OrderedDict[StageSpec, PlanetaryModel] = OrderedDict()
_worker_lock = threading.Lock()


def evaluate_point(task: SweepTask, values: Mapping[str, float]) -> dict[str, Any]:
    """The steady-state metrics of ``task`` at ``values`` (runs in a worker; the model is built once per process).

    BLAS runs on one thread throughout (:func:`gearsym.parallel.single_threaded_blas`), so that a point gives the
    same bits in any process and under any executor (:mod:`gearsym.parallel`).
    """
    with single_threaded_blas():
        with _worker_lock:
            if task.spec not in _worker_models:
                _worker_models[task.spec] = PlanetaryModel(task.spec, task.source)
                while len(_worker_models) > WORKER_MODELS:
                    _worker_models.popitem(last=False)
            _worker_models.move_to_end(task.spec)
            model = _worker_models[task.spec]
        return model.simulate(values, **dict(task.run)).metrics()
