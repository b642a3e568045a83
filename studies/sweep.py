"""Parameter sweeps of a configured stage: one compiled model, many parameter values, any executor.

A sweep is a :class:`StageCase` (which stage, which ring, how long and how finely to run) and a list
of points, each a dict {parameter name: value} of the model's parameters (``model.parameters``, e.g.
``"planet1_bearing.e_y"``, ``"ring.gamma"``). Every point is :func:`evaluate`\\ d independently and the
results come back in point order, whichever :class:`Executor` runs them:

* :class:`SerialExecutor` — one after another in the calling process;
* :class:`ProcessExecutor` — over local worker processes (the default of :func:`sweep`);
* :class:`DaskExecutor` — on a Dask distributed cluster, given its scheduler address.

Each shows a progress bar over completed points on stderr.

Compile once, change only values: the stage is built, assembled and its step compiled once per
distinct model and process (:func:`prepared_model`, a module-level cache), and the compiled library
is cached on disk by a hash of its generated source (:mod:`gearsym.codegen`). :func:`sweep` prepares
the case in the calling process before dispatching, so worker processes on this machine load that
library instead of compiling it, and the model itself from the model cache
(:func:`components.planetary.load`) instead of building it; each worker then only runs it for its
points' parameter values. (Workers on other machines build and compile once per machine cache.)

Same results whichever runs them: an evaluation is the same code on the same inputs, so it is
bit-identical in any process, provided the floating-point reductions do not depend on the
process's thread settings. The one that does is BLAS/LAPACK: OpenBLAS splits a factorisation
(the periodic state solves (I − Φ) y = y_f) differently for different thread counts, which changes
the last bits, and Dask workers run BLAS on one thread while a plain process uses every core. Every
evaluation therefore runs with BLAS on one thread (:func:`single_threaded_blas`). The threads of
:meth:`gearsym.simulation.Simulator.periodic` each integrate their own columns of Φ, which are
assembled in order, so their number does not change the result (a worker process runs them on its one
thread: :mod:`gearsym.parallel`). Bit-identity holds between
processes of one machine type and one set of installed libraries (OpenBLAS picks its kernels by CPU).

:class:`ProcessExecutor` starts its workers with the ``spawn`` method (forking a process that runs
CasADi or BLAS threads can deadlock), so a script that runs a sweep at import level needs the usual
``if __name__ == "__main__":`` guard.
"""

from __future__ import annotations

from collections import OrderedDict

import functools
import itertools
import json
import multiprocessing
import sys
import threading
from abc import ABC, abstractmethod
from collections.abc import Callable, Iterator, Mapping, Sequence
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import dataclass, field
from typing import Any, TypeVar

from tqdm import tqdm

from components.planetary import DEFAULT_STEPS_PER_PERIOD, PlanetaryModel, load
from gearsym import ConfigError, GearsymError
from gearsym.parallel import mark_worker_process, run_as_worker, single_threaded_blas

Item = TypeVar("Item")
Result = TypeVar("Result")

EXECUTORS = ("process", "serial", "dask")


# ------------------------------------------------------------------------------------------ executors
class Executor(ABC):
    """Runs a function over items and returns the results in item order; a context manager."""

    @abstractmethod
    def map(self, function: Callable[[Item], Result], items: Sequence[Item], description: str = "", *,
            progress: bool = True) -> list[Result]:
        """``[function(item) for item in items]``, with a progress bar over completed items (stderr)."""

    def close(self) -> None:
        """Release the workers (nothing to release by default)."""

    def __enter__(self) -> Executor:
        return self

    def __exit__(self, *exc_info: object) -> None:
        self.close()


def _progress_bar(total: int, description: str, progress: bool) -> tqdm:
    return tqdm(total=total, desc=description or None, unit="item", file=sys.stderr, disable=not progress)


def _gather(futures: Sequence[Any], completed: Iterator[Any], description: str, progress: bool,
            cancel: Callable[[], object]) -> list[Any]:
    """The results of ``futures`` (in item order) collected as they complete (``completed``); on an error cancel the rest."""
    index = {id(future): i for i, future in enumerate(futures)}
    results: list[Any] = [None] * len(futures)
    try:
        with _progress_bar(len(futures), description, progress) as bar:
            for future in completed:
                results[index[id(future)]] = future.result()
                bar.update()
    except BaseException:
        cancel()
        raise
    return results


class SerialExecutor(Executor):
    """One item after another in the calling process."""

    def map(self, function: Callable[[Item], Result], items: Sequence[Item], description: str = "", *,
            progress: bool = True) -> list[Result]:
        results = []
        with _progress_bar(len(items), description, progress) as bar:
            for item in items:
                results.append(function(item))
                bar.update()
        return results


class ProcessExecutor(Executor):
    """Items over a pool of local worker processes (started with ``spawn``; see the module docstring).

    ``workers``: the number of processes (default: one per CPU). The pool lives until :meth:`close`,
    so the worker-side caches (built models, loaded libraries) serve every ``map`` call. Each worker
    runs on one thread (:func:`gearsym.parallel.mark_worker_process`): the processes use the cores.
    """

    def __init__(self, workers: int | None = None) -> None:
        if workers is not None and workers < 1:
            raise ConfigError(f"--workers must be ≥ 1, got {workers}")
        self._pool = ProcessPoolExecutor(max_workers=workers, mp_context=multiprocessing.get_context("spawn"),
                                         initializer=mark_worker_process)

    def map(self, function: Callable[[Item], Result], items: Sequence[Item], description: str = "", *,
            progress: bool = True) -> list[Result]:
        futures = [self._pool.submit(function, item) for item in items]

        def cancel() -> None:
            for future in futures:
                future.cancel()

        return _gather(futures, as_completed(futures), description, progress, cancel)

    def close(self) -> None:
        self._pool.shutdown(cancel_futures=True)


class DaskExecutor(Executor):
    """Items as tasks on the Dask distributed cluster whose scheduler is at ``scheduler_address``.

    The workers need gearsym installed (and the configuration: a built-in name, or a path they can read). Each
    task makes its worker process a sweep worker first (:func:`gearsym.parallel.run_as_worker`: one thread, BLAS
    on one thread), as :class:`ProcessExecutor`'s initializer does.
    """

    def __init__(self, scheduler_address: str) -> None:
        try:
            from dask.distributed import Client
        except ImportError as error:
            raise GearsymError(
                "the Dask executor needs dask.distributed: install gearsym's 'dask' extra (pip install 'gearsym[dask]')"
            ) from error
        self._client = Client(scheduler_address)

    def map(self, function: Callable[[Item], Result], items: Sequence[Item], description: str = "", *,
            progress: bool = True) -> list[Result]:
        from dask.distributed import as_completed as dask_as_completed

        futures = self._client.map(functools.partial(run_as_worker, function), list(items), pure=False)
        return _gather(futures, dask_as_completed(futures), description, progress, lambda: self._client.cancel(futures))

    def close(self) -> None:
        self._client.close()


def make_executor(kind: str | None = None, *, scheduler: str | None = None, workers: int | None = None) -> Executor:
    """The executor of ``kind`` ("process", "serial" or "dask").

    Without a kind, a scheduler address selects "dask" and otherwise "process". ``scheduler`` belongs
    to "dask" (which needs it) and ``workers`` to "process"; any other combination is refused.
    """
    kind = kind or ("dask" if scheduler is not None else "process")
    if kind not in EXECUTORS:
        raise ConfigError(f"--executor {kind!r}: unknown executor; use one of {list(EXECUTORS)}")
    if kind == "dask" and scheduler is None:
        raise ConfigError("--scheduler: the 'dask' executor needs a scheduler address")
    if kind != "dask" and scheduler is not None:
        raise ConfigError(f"--scheduler: the {kind!r} executor takes no scheduler address")
    if workers is not None and kind != "process":
        raise ConfigError(f"--workers: only the 'process' executor takes a worker count, not {kind!r}")
    if kind == "serial":
        return SerialExecutor()
    if kind == "process":
        return ProcessExecutor(workers)
    return DaskExecutor(scheduler)


# ------------------------------------------------------------------------------------------ the task
@dataclass(frozen=True)
class StageCase:
    """What a sweep runs: a configuration (built-in name or file path), its overrides and ring, and the run.

    ``ring``: "rigid", "flexible" or None (the configuration's own); ``periods`` mesh periods are
    recorded with ``steps_per_period`` HHT steps each (:meth:`components.planetary.PlanetaryModel.simulate`).
    A case is small and picklable: it is what a worker receives, with each point's values.
    """

    config: str
    overrides: Mapping[str, Any] = field(default_factory=dict)
    ring: str | None = None
    periods: int = 2
    steps_per_period: int = DEFAULT_STEPS_PER_PERIOD

    def model_key(self) -> str:
        """Identifies the model: cases with equal keys share one built and compiled model."""
        return json.dumps([self.config, dict(self.overrides), self.ring], sort_keys=True, default=str)


#: Built models kept per process (least recently used dropped first): a flexible 5-MW model holds ~100 MB.
PREPARED_CACHE_SIZE = 8

_prepared: OrderedDict[str, PlanetaryModel] = OrderedDict()
_prepare_lock = threading.Lock()


def prepared_model(case: StageCase) -> PlanetaryModel:
    """The model of ``case`` with its HHT run compiled, built once per distinct model in this process.

    The compiled library comes from the on-disk cache when any process of this machine compiled it before.
    """
    key = case.model_key()
    with _prepare_lock:
        if key not in _prepared:
            with single_threaded_blas():  # faster on a shared machine, and the same reduced basis in every process
                model = load(case.config, case.overrides, ring=case.ring)
                model.simulator()
                _prepared[key] = model
            while len(_prepared) > PREPARED_CACHE_SIZE:
                _prepared.popitem(last=False)
        _prepared.move_to_end(key)
        return _prepared[key]


def evaluate(case: StageCase, values: Mapping[str, float]) -> dict[str, Any]:
    """The steady-state metrics of ``case`` at parameter ``values`` (:meth:`components.planetary.SteadyState.metrics`:
    dynamic factors, load sharing, static and maximum mesh forces, the largest Floquet multiplier and, for a flexible
    ring, the ring field maxima), computed with BLAS on one thread so that any process gives the same bits."""
    model = prepared_model(case)
    with single_threaded_blas():
        return model.simulate(values, periods=case.periods, steps_per_period=case.steps_per_period).metrics()


# ------------------------------------------------------------------------------------------ sweeps
def grid_points(grid: Mapping[str, Sequence[float]] | str, values: Sequence[float] | None = None) -> list[dict[str, float]]:
    """The points of a grid: every combination of ``{name: values}``, the last name varying fastest.

    ``grid_points("ring.gamma", [0.5, 1.0])`` is the one-parameter form of ``grid_points({"ring.gamma": [0.5, 1.0]})``.
    """
    if isinstance(grid, str):
        if values is None:
            raise ConfigError(f"grid_points({grid!r}): give the values of the parameter")
        grid = {grid: values}
    elif values is not None:
        raise ConfigError("grid_points: values go with one parameter name, not with a grid")
    if not grid:
        raise ConfigError("grid_points: the grid names no parameter")
    for name, axis in grid.items():
        if len(axis) == 0:
            raise ConfigError(f"grid_points: parameter {name!r} has no values")
    names = list(grid)
    return [dict(zip(names, map(float, combination))) for combination in itertools.product(*grid.values())]


def sweep(case: StageCase, points: Sequence[Mapping[str, float]], executor: Executor | None = None,
          progress: bool = True) -> list[dict[str, Any]]:
    """:func:`evaluate` ``case`` at every point; the results in point order.

    The case is built and compiled here first (so workers only load the library) and every point
    is checked against the model (names and bounds) before anything runs: a :class:`ModelError`
    names the first bad point. ``executor`` defaults to a :class:`ProcessExecutor` over all CPUs,
    closed when the sweep ends.
    """
    model = prepared_model(case)
    items = model.checked_points(points)
    task = functools.partial(evaluate, case)
    description = f"sweep {model.model.name}"
    if executor is not None:
        return executor.map(task, items, description, progress=progress)
    with ProcessExecutor() as default:
        return default.map(task, items, description, progress=progress)
