"""Sweeps (studies.sweep): the same results serially, over processes and on a Dask LocalCluster; compile once.

The sweep is small (rigid-ring 5-MW stage, three tangential pin errors of planet 1, one period of
128 steps) so that the three executors run in seconds. Every test of this module uses a fresh
compiled-library cache (``$GEARSYM_CACHE``, inherited by the worker processes), so the
compile-once check sees every library any process compiled.
"""

from __future__ import annotations

import json
import sys
from collections.abc import Iterator
from pathlib import Path

import numpy as np
import pytest
from dask.distributed import LocalCluster
from threadpoolctl import threadpool_info

from components.planetary import load
from components.planetary.response import stage_response
from gearsym import ConfigError, GearsymError, ModelError
from gearsym.simulation import Simulator
from studies.sweep import (
    DaskExecutor,
    Executor,
    ProcessExecutor,
    SerialExecutor,
    StageCase,
    grid_points,
    make_executor,
    prepared_model,
    single_threaded_blas,
    sweep,
)

CASE = StageCase("five_mw", ring="rigid", periods=1, steps_per_period=128)
POINTS = grid_points("planet1_bearing.e_y", [0.0, 2e-5, 5e-5])


@pytest.fixture(scope="module", autouse=True)
def cache(tmp_path_factory: pytest.TempPathFactory) -> Iterator[Path]:
    """A fresh library cache for this module's processes and every worker they start."""
    folder = tmp_path_factory.mktemp("gearsym_cache")
    with pytest.MonkeyPatch.context() as patch:
        patch.setenv("GEARSYM_CACHE", str(folder))
        yield folder


def libraries(folder: Path) -> dict[str, tuple[int, int]]:
    """The compiled libraries in ``folder``: name → (inode, modification time); a new compile replaces the file."""
    return {p.name: (p.stat().st_ino, p.stat().st_mtime_ns) for p in folder.glob("*.so")}


def test_serial_sweep_equals_direct_stage_response_calls() -> None:
    results = sweep(CASE, POINTS, SerialExecutor(), progress=False)
    planetary = load("five_mw", ring="rigid")
    stage, model = planetary.stage, planetary.model
    simulator = Simulator(model)
    for point, result in zip(POINTS, results):
        with single_threaded_blas():
            direct = stage_response(stage, model, simulator, values=point, periods=1, steps_per_period=128)
        assert {key: result[key] for key in direct.summary()} == direct.summary()
        assert result["floquet_multiplier_max"] == direct.response.info["floquet_multiplier_max"]
    sharing = [r["load_sharing"]["ring_planet"] for r in results]
    assert sharing == sorted(sharing) and sharing[0] < sharing[-1]  # the pin error moves the result
    assert json.loads(json.dumps(results)) == results


def test_serial_process_and_dask_sweeps_are_identical_and_compile_once(cache: Path) -> None:
    prepared_model(CASE)  # what sweep() does first: build and compile in the calling process
    compiled = libraries(cache)
    assert len(compiled) == 1
    serial = sweep(CASE, POINTS, SerialExecutor(), progress=False)
    with ProcessExecutor(workers=2) as executor:
        processes = sweep(CASE, POINTS, executor, progress=False)
    # process workers (not processes=False): they start in a few seconds, and run like remote ones
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster:
        with DaskExecutor(cluster.scheduler_address) as executor:
            dask = sweep(CASE, POINTS, executor, progress=False)
    assert processes == serial
    assert dask == serial
    assert libraries(cache) == compiled  # no worker compiled: each loaded the caller's library


def test_unknown_parameter_is_refused_before_anything_runs() -> None:
    class Refusing(Executor):
        def map(self, function, items, description="", *, progress=True):  # noqa: ANN001, ANN202
            raise AssertionError("a sweep with an unknown parameter was dispatched")

    points = [{"planet1_bearing.e_y": 0.0}, {"planet1_bearing.e_w": 1e-5}]
    with pytest.raises(ModelError, match=r"sweep point 1 .*'planet1_bearing\.e_w'"):
        sweep(CASE, points, Refusing(), progress=False)


def test_progress_bar_on_stderr_unless_disabled(capsys: pytest.CaptureFixture[str]) -> None:
    assert SerialExecutor().map(abs, [-1, -2, 3], "demo") == [1, 2, 3]
    captured = capsys.readouterr()
    assert "demo" in captured.err and "3/3" in captured.err and captured.out == ""
    SerialExecutor().map(abs, [-1], "demo", progress=False)
    assert capsys.readouterr().err == ""


def test_grid_points() -> None:
    assert grid_points("a", [1, 2]) == [{"a": 1.0}, {"a": 2.0}]
    assert grid_points({"a": [1, 2], "b": [3, 4]}) == [{"a": 1.0, "b": 3.0}, {"a": 1.0, "b": 4.0},
                                                      {"a": 2.0, "b": 3.0}, {"a": 2.0, "b": 4.0}]
    with pytest.raises(ConfigError, match="values"):
        grid_points("a")
    with pytest.raises(ConfigError, match="'b' has no values"):
        grid_points({"a": [1], "b": []})


def test_make_executor_rules(monkeypatch: pytest.MonkeyPatch) -> None:
    assert isinstance(make_executor("serial"), SerialExecutor)
    with make_executor() as executor:
        assert isinstance(executor, ProcessExecutor)
    with pytest.raises(ConfigError, match="unknown executor"):
        make_executor("threads")
    with pytest.raises(ConfigError, match="needs a scheduler"):
        make_executor("dask")
    with pytest.raises(ConfigError, match="takes no scheduler"):
        make_executor("process", scheduler="tcp://localhost:8786")
    with pytest.raises(ConfigError, match="worker count"):
        make_executor("serial", workers=2)
    monkeypatch.setitem(sys.modules, "dask.distributed", None)  # as if the dask extra were not installed
    with pytest.raises(GearsymError, match=r"'dask' extra"):
        make_executor(scheduler="tcp://localhost:8786")


def test_single_threaded_blas_sets_and_restores() -> None:
    before = [info["num_threads"] for info in threadpool_info() if info["user_api"] == "blas"]
    with single_threaded_blas(), single_threaded_blas():
        assert all(info["num_threads"] == 1 for info in threadpool_info() if info["user_api"] == "blas")
    assert [info["num_threads"] for info in threadpool_info() if info["user_api"] == "blas"] == before


def test_periodic_state_does_not_depend_on_the_thread_count() -> None:
    """Simulator.periodic integrates the columns of Φ in threads; their number must not change a bit."""
    prepared = prepared_model(CASE)
    period = 1.0 / prepared.mesh_frequency()
    runs = [prepared.simulator().periodic(period, values=POINTS[1], steps_per_period=128, threads=threads)
            for threads in (1, 2)]
    assert np.array_equal(runs[0].displacement, runs[1].displacement)
    assert np.array_equal(runs[0].spring_forces, runs[1].spring_forces)
