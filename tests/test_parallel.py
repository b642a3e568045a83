"""The thread-pool policy (gearsym.parallel): the budget, no nesting beyond it, one thread in sweep workers."""

from __future__ import annotations

import functools
import multiprocessing
import threading
from concurrent.futures import ProcessPoolExecutor

import numpy as np
import pytest

from gearsym import ConfigError, ScalarSpring, System, TIME, ca
from gearsym import parallel
from gearsym.parallel import THREADS_VARIABLE, cpu_count, map_threads, reserved_threads, thread_budget
from gearsym.simulation import Simulator
from studies.sweep import ProcessExecutor


def worker_budget(_: object) -> tuple[int, bool, str | None, list[int]]:
    """What a process reports about its policy (run in a sweep worker): budget, marked, environment, BLAS threads."""
    import os

    from threadpoolctl import threadpool_info

    blas = [pool["num_threads"] for pool in threadpool_info() if pool["user_api"] == "blas"]
    return thread_budget(), parallel.is_worker_process(), os.environ.get(THREADS_VARIABLE), blas


def test_budget_from_the_environment_or_the_cpus(monkeypatch):
    monkeypatch.delenv(THREADS_VARIABLE, raising=False)
    assert thread_budget() == cpu_count() >= 1
    monkeypatch.setenv(THREADS_VARIABLE, "3")
    assert thread_budget() == 3
    for bad in ("zero", "0", "-2", "1.5"):
        monkeypatch.setenv(THREADS_VARIABLE, bad)
        with pytest.raises(ConfigError, match=f"{THREADS_VARIABLE}='{bad}'"):
            thread_budget()


def test_nested_pools_never_exceed_the_budget(monkeypatch):
    """An outer pool takes the budget; a pool inside its threads gets what is left (here: its own thread)."""
    monkeypatch.setenv(THREADS_VARIABLE, "4")
    with reserved_threads() as outer:
        assert outer == 4
        with reserved_threads(8) as inner:
            assert inner == 1
    with reserved_threads(3) as first:
        assert first == 3
        with reserved_threads() as second:
            assert second == 2  # 4 − 3 busy + its own thread
    with reserved_threads() as again:
        assert again == 4  # everything released
    with pytest.raises(ConfigError, match="threads=0"):
        with reserved_threads(0):
            pass


def test_map_threads_keeps_item_order_and_respects_the_budget(monkeypatch):
    monkeypatch.setenv(THREADS_VARIABLE, "2")
    seen: set[int] = set()
    nested: list[int] = []

    def work(i: int) -> int:
        seen.add(threading.get_ident())
        nested.append(map_threads(lambda j: j, [1, 2, 3])[1])
        return i * i

    results, used = map_threads(work, list(range(10)))
    assert results == [i * i for i in range(10)] and used == 2
    assert len(seen) <= 2 and set(nested) == {1}
    monkeypatch.setattr(parallel, "_worker", True)
    assert map_threads(work, list(range(4))) == ([0, 1, 4, 9], 1)


def test_sweep_worker_processes_run_on_one_thread(monkeypatch):
    """ProcessExecutor marks its workers at start: budget 1, inherited by their children via the environment, and
    BLAS on one thread for the worker's life (the same bits in any process: gearsym.parallel)."""
    monkeypatch.setenv(THREADS_VARIABLE, "2")
    with ProcessExecutor(workers=1) as executor:
        [(budget, marked, variable, blas)] = executor.map(worker_budget, [0], progress=False)
    assert (budget, marked, variable) == (1, True, "1")
    assert blas and set(blas) == {1}


def test_run_as_worker_marks_a_process_without_an_initializer(monkeypatch):
    """run_as_worker (what the Dask executor submits) makes its process a worker before it runs the task."""
    monkeypatch.setenv(THREADS_VARIABLE, "2")
    with ProcessPoolExecutor(max_workers=1, mp_context=multiprocessing.get_context("spawn")) as plain:
        assert plain.submit(worker_budget, 0).result()[:3] == (2, False, "2")  # a plain process is no worker
        report = plain.submit(functools.partial(parallel.run_as_worker, worker_budget), 0).result()
    assert report[:3] == (1, True, "1") and set(report[3]) == {1}


def test_periodic_uses_the_granted_threads_and_gives_the_same_bits(monkeypatch, tmp_path):
    """Simulator.periodic: one thread under GEARSYM_THREADS=1, two when granted, identical results."""
    from components.bearing import Bearing
    from components.rigid_body import RigidBody

    body = RigidBody("body", 1.0, 1.0, planar=True)
    x = body.coordinate_named("x")
    system = System("oscillator")
    system.add(body, Bearing("hold", body.port(), stiffness={"y": 1e4, "rz": 1e3}, damping={"y": 1.0, "rz": 0.1}),
               ScalarSpring("spring", x.q, [x], 1e4 * (1 + 0.3 * ca.sin(100 * TIME)), mean_stiffness=1e4,
                            offset=1e-3 * ca.cos(100 * TIME), mean_offset=0.0, damping=2.0))
    simulator = Simulator(system.assemble(), "hht", cache=tmp_path)
    period = 2 * np.pi / 100
    monkeypatch.setenv(THREADS_VARIABLE, "1")
    serial = simulator.periodic(period, steps_per_period=256)
    monkeypatch.setenv(THREADS_VARIABLE, "2")
    threaded = simulator.periodic(period, steps_per_period=256)
    assert serial.info["threads"] == 1 and threaded.info["threads"] == 2
    assert np.array_equal(serial.displacement, threaded.displacement)
    assert np.array_equal(serial.spring_forces, threaded.spring_forces)
