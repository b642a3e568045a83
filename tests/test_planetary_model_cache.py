"""``components.planetary.load()`` through the on-disk model cache: build once, load everywhere after.

What is proved, on the Lin & Parker (1999) stage (cheap to build): a second load of the same configuration —
in this process or in another one — loads instead of building (counted builds and the model's provenance,
not timing) and gives the built model's matrices and natural frequencies bit for bit; the key is the typed
spec, so the same configuration read from another file or restated by an override is the same entry and a
changed one is another; ``cache=False`` and ``GEARSYM_MODEL_CACHE=off`` build and write nothing; a writer
killed in the middle of writing leaves no entry that loads; two processes loading at once give one valid
entry, built once.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import numpy as np
import pytest

import components.planetary as planetary
from components.planetary import api, configuration_path
from gearsym import modal_analysis
from gearsym.model_cache import SWITCH

CONFIG = "lin_parker_1999"


@pytest.fixture
def cache(tmp_path, monkeypatch) -> Path:
    """A fresh cache folder (``$GEARSYM_CACHE``) with the cache switched on; its models' folder is returned."""
    monkeypatch.setenv("GEARSYM_CACHE", str(tmp_path))
    monkeypatch.delenv(SWITCH, raising=False)
    return tmp_path / "models"


@pytest.fixture
def builds(monkeypatch) -> list[str]:
    """The names of the stages built (not loaded) in this process while the test runs."""
    built: list[str] = []
    original = api.build

    def counted(spec):
        built.append(spec.stage.name)
        return original(spec)

    monkeypatch.setattr(api, "build", counted)
    return built


def _entries(folder: Path) -> list[Path]:
    return sorted(folder.glob("*.gsm"))


def _assert_same_model(a: planetary.PlanetaryModel, b: planetary.PlanetaryModel) -> None:
    """M, C, K̄ and K(t) at two instants and the natural frequencies: same sparsity, same bits."""
    p = a.model.parameter_values()
    assert np.array_equal(p, b.model.parameter_values())
    for name, arguments in [("M", (p,)), ("C", (p,)), ("K_static", (p,)), ("K", (0.0, p)), ("K", (1.7e-3, p))]:
        x, y = getattr(a.model, name)(*arguments), getattr(b.model, name)(*arguments)
        assert x.sparsity() == y.sparsity() and np.array_equal(np.asarray(x.nonzeros()), np.asarray(y.nonzeros())), name
    assert np.array_equal(modal_analysis(a.model).frequencies_hz, modal_analysis(b.model).frequencies_hz)


def test_second_load_loads_and_gives_the_built_model(cache, builds):
    """The second load of a configuration loads its entry (one build counted; provenance says loaded) and the loaded
    model is the built one bit for bit; another file with the same configuration and an override restating a
    configured value are the same entry (the key is the typed spec); a changed configuration is a new entry."""
    first = planetary.load(CONFIG)
    second = planetary.load(CONFIG)
    assert len(builds) == 1
    assert first.provenance["loaded_from_cache"] is False and second.provenance["loaded_from_cache"] is True
    assert first.provenance["cache_entry"] == second.provenance["cache_entry"] and _entries(cache) == [
        Path(first.provenance["cache_entry"])]
    assert second.model is not first.model
    _assert_same_model(first, second)

    copy = cache.parent / "copied_stage.toml"
    copy.write_text(configuration_path(CONFIG).read_text())
    assert planetary.load(copy).provenance["loaded_from_cache"]
    assert planetary.load(CONFIG, {"stage.planets": first.spec.stage.planets}).provenance["loaded_from_cache"]
    assert len(builds) == 1

    four = planetary.load(CONFIG, {"stage.planets": 4})
    assert not four.provenance["loaded_from_cache"] and len(builds) == 2 and len(_entries(cache)) == 2
    assert four.model.size == 3 * (4 + 3)


def test_cache_off_builds_every_time_and_writes_nothing(cache, builds, monkeypatch):
    """``cache=False`` builds, and so does every load under ``GEARSYM_MODEL_CACHE=off``; no entry is written."""
    model = planetary.load(CONFIG, cache=False)
    assert model.provenance == {"loaded_from_cache": False, "cache_entry": None, "seconds": model.build_seconds}
    monkeypatch.setenv(SWITCH, "off")
    planetary.load(CONFIG)
    planetary.load(CONFIG)
    assert len(builds) == 3 and not cache.exists()


_SCRIPT = """
import os, sys, time
from components.planetary import api
import components.planetary as planetary
{setup}
original = api.build
def slow_build(spec):
    time.sleep({delay})
    return original(spec)
api.build = slow_build
model = planetary.load({config!r})
print(int(model.provenance["loaded_from_cache"]), repr(float(model.model.M(model.model.parameter_values()).full().sum())),
      flush=True)
"""


def _process(cache_root: Path, *, setup: str = "", delay: float = 0.0, stdout=subprocess.PIPE) -> subprocess.Popen:
    """A Python process that loads the configuration with ``$GEARSYM_CACHE`` = ``cache_root``."""
    script = textwrap.dedent(_SCRIPT).format(setup=setup, delay=delay, config=CONFIG)
    environment = {**os.environ, "GEARSYM_CACHE": str(cache_root)}
    environment.pop(SWITCH, None)
    return subprocess.Popen([sys.executable, "-c", script], stdout=stdout, text=True, env=environment)


def test_another_process_loads_what_this_one_built(cache, builds):
    """A second process (a sweep worker, say) loads the entry this process wrote, and its model is the same."""
    built = planetary.load(CONFIG)
    process = _process(cache.parent)
    loaded, mass_sum = process.communicate(timeout=120)[0].split()
    assert process.returncode == 0 and loaded == "1" and len(builds) == 1
    assert float(mass_sum) == float(built.model.M(built.model.parameter_values()).full().sum())


def test_interrupted_write_leaves_no_entry_that_loads(cache, builds):
    """A process killed after it began writing its entry (its temporary file exists, the rename has not happened)
    leaves no entry; the next load builds, writes a valid entry and removes the orphaned temporary file; the load
    after that loads it."""
    stall = "os.fsync = lambda descriptor: time.sleep(60)"  # the writer stops inside the atomic write
    process = _process(cache.parent, setup=stall, stdout=subprocess.DEVNULL)
    try:
        deadline = time.time() + 60
        while time.time() < deadline and not list(cache.glob(".*.tmp")):
            time.sleep(0.05)
        assert list(cache.glob(".*.tmp")), "the writer never started writing"
        time.sleep(0.2)
    finally:
        process.send_signal(signal.SIGKILL)
        process.wait()
    assert _entries(cache) == []
    rebuilt = planetary.load(CONFIG)
    assert not rebuilt.provenance["loaded_from_cache"] and len(builds) == 1
    assert _entries(cache) == [Path(rebuilt.provenance["cache_entry"])] and not list(cache.glob(".*.tmp"))
    assert planetary.load(CONFIG).provenance["loaded_from_cache"] and len(builds) == 1


def test_two_processes_loading_at_once_build_once(cache):
    """Two processes load the same configuration at once (the build made slow so that they overlap): one builds,
    the other waits for its entry and loads it; both have the same model and one entry exists."""
    processes = [_process(cache.parent, delay=1.5) for _ in range(2)]
    outputs = [p.communicate(timeout=180)[0].split() for p in processes]
    assert all(p.returncode == 0 for p in processes)
    assert sorted(int(o[0]) for o in outputs) == [0, 1]
    assert outputs[0][1] == outputs[1][1]
    assert len(_entries(cache)) == 1
    assert planetary.load(CONFIG).provenance["loaded_from_cache"]
