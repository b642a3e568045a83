"""The thread-pool policy of a gearsym process: how many threads may work at once, and who gets them.

The **budget** B of a process is

* ``GEARSYM_THREADS`` (a positive integer) when set in the environment;
* else the number of CPUs the process may run on (``os.sched_getaffinity``, else ``os.cpu_count()``);
* 1 in a worker process of a parallel sweep (:func:`mark_worker_process`, called at worker start),
  because the sweep already runs one process per core.

Every pool of threads gearsym starts (the one-period runs of
:meth:`gearsym.simulation.Simulator.periodic`, anything else that runs compiled code in threads) takes
its threads from :func:`reserved_threads`. The caller's own thread counts as one of those it is granted
(a pool of g threads, while the caller waits for it, keeps g − 1 more threads busy), so a pool started
from inside another pool's threads gets only what is left of the budget and runs serially in its
calling thread when nothing is: threads never nest beyond the budget.

BLAS/LAPACK has its own threads, outside this budget. Small dense algebra runs faster on one BLAS thread on a
loaded machine, and a factorisation's last bits depend on OpenBLAS's thread count, so whatever must give the same
bits in every process (a sweep's points, a reduced basis) runs inside :func:`single_threaded_blas`; a sweep worker
(:func:`mark_worker_process`) keeps BLAS on one thread for its whole life.
"""

from __future__ import annotations

import os
import threading
from collections.abc import Callable, Iterator, Sequence
from concurrent.futures import ThreadPoolExecutor
from contextlib import contextmanager
from typing import Any, TypeVar

from threadpoolctl import ThreadpoolController

from gearsym.errors import ConfigError

#: The environment variable that sets the thread budget of a process.
THREADS_VARIABLE = "GEARSYM_THREADS"

Item = TypeVar("Item")
Result = TypeVar("Result")

_lock = threading.Lock()
_busy = 1  # threads of this process at work under the policy: the calling (main) thread
_worker = False
_worker_blas: Any = None  # the worker's BLAS limit, held for the process's life


def cpu_count() -> int:
    """The number of CPUs this process may run on."""
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # pragma: no cover - platforms without affinity masks
        return os.cpu_count() or 1


def thread_budget() -> int:
    """B: the number of threads gearsym may keep busy in this process (module docstring)."""
    if _worker:
        return 1
    text = os.environ.get(THREADS_VARIABLE)
    if text is None or text.strip() == "":
        return cpu_count()
    try:
        value = int(text)
    except ValueError:
        raise ConfigError(f"{THREADS_VARIABLE}={text!r}: the thread budget must be a positive integer") from None
    if value < 1:
        raise ConfigError(f"{THREADS_VARIABLE}={text!r}: the thread budget must be ≥ 1")
    return value


def mark_worker_process() -> None:
    """Make this process a sweep worker: its budget is 1 thread (and its children's, by the environment).

    Meant as the ``initializer`` of a process pool whose processes already use every core.
    """
    global _worker, _worker_blas
    _worker = True
    os.environ[THREADS_VARIABLE] = "1"
    _worker_blas = ThreadpoolController().limit(limits=1, user_api="blas")


def run_as_worker(function: Callable[[Item], Result], item: Item) -> Result:
    """``function(item)`` in a process made a sweep worker first (for executors without a process initializer,
    such as Dask's: :func:`mark_worker_process` is idempotent)."""
    if not _worker:
        mark_worker_process()
    return function(item)


_blas_lock = threading.Lock()
_blas_users = 0
_blas_limiter: Any = None


@contextmanager
def single_threaded_blas() -> Iterator[None]:
    """BLAS/LAPACK on one thread while the block runs (module docstring: speed, and the same bits in every process).

    The setting belongs to the whole process, so the threads of one process share it by a count:
    the first to enter limits BLAS to one thread, the last to leave restores the original setting.
    """
    global _blas_users, _blas_limiter
    with _blas_lock:
        if _blas_users == 0:
            _blas_limiter = ThreadpoolController().limit(limits=1, user_api="blas")
        _blas_users += 1
    try:
        yield
    finally:
        with _blas_lock:
            _blas_users -= 1
            if _blas_users == 0:
                _blas_limiter.restore_original_limits()
                _blas_limiter = None


def is_worker_process() -> bool:
    """True once :func:`mark_worker_process` ran in this process."""
    return _worker


@contextmanager
def reserved_threads(requested: int | None = None) -> Iterator[int]:
    """Reserve threads for a pool from the budget; yields the number granted, g ≥ 1.

    g = min(requested, B − busy + 1): the caller's thread is one of the g (``requested`` None: the
    whole budget). While the block runs, g − 1 further threads count as busy for every other caller.
    """
    global _busy
    if requested is not None and (not isinstance(requested, int) or requested < 1):
        raise ConfigError(f"threads={requested!r}: a thread count must be an integer ≥ 1")
    budget = thread_budget()
    with _lock:
        granted = max(1, min(requested or budget, budget - _busy + 1))
        _busy += granted - 1
    try:
        yield granted
    finally:
        with _lock:
            _busy -= granted - 1


def map_threads(function: Callable[[Item], Result], items: Sequence[Item], threads: int | None = None) -> tuple[list[Result], int]:
    """([function(item) for item in items], threads used), over a pool of :func:`reserved_threads`.

    Results come back in item order whatever the number of threads; with one thread granted the
    items run serially in the calling thread (no pool is started).
    """
    if threads is not None and (not isinstance(threads, int) or threads < 1):
        raise ConfigError(f"threads={threads!r}: a thread count must be an integer ≥ 1")
    with reserved_threads(max(1, min(threads or thread_budget(), len(items)))) as granted:
        if granted == 1:
            return [function(item) for item in items], 1
        with ThreadPoolExecutor(max_workers=granted) as pool:
            return list(pool.map(function, items)), granted


__all__ = [
    "THREADS_VARIABLE",
    "cpu_count",
    "is_worker_process",
    "map_threads",
    "mark_worker_process",
    "run_as_worker",
    "single_threaded_blas",
    "reserved_threads",
    "thread_budget",
]
