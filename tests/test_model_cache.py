"""The on-disk cache of assembled models: a loaded model is the built one; entries are safe to share.

What is proved: a second call loads instead of building, and the loaded model is bit-for-bit the built
one (M, C, K̄, F̄, K(t), F(t), natural frequencies, a simulation, the C it generates) with its symbols
still shared (parameters, coordinates, the time symbol); a changed key or code version misses; an
interrupted write, a corrupt or truncated entry is never used; two processes build an entry once.
The cheap cases are the Lin & Parker (1999) stage and the rigid-ring 5-MW stage (time-varying meshes);
one slow test round-trips the whole flexible 5-MW stage.
"""

from __future__ import annotations

import hashlib
import signal
import subprocess
import sys
import textwrap
import time
from functools import cached_property
from pathlib import Path

import numpy as np
import pytest

from gearsym import TIME, ca, modal_analysis
from gearsym.dynamics import linear_dynamics
from gearsym.model_cache import (
    SWITCH,
    _code_version,
    ModelCacheError,
    code_version,
    default_code_packages,
    entry_key,
    load_or_build,
)
from gearsym.serialization import _FOOTER, _MAGIC, CorruptGraphFile, read_graph, write_graph  # footer: to forge a file
from gearsym.simulation import Simulator
from gearsym.symbols import coordinate_of_symbol
from components.planetary import build as build_planetary
from components.planetary import configuration_path
from components.planetary.api import read_spec
from components.planetary.config import load_stage
from studies.model_cache_bench import format_report, run_model_cache_bench

LIN_PARKER = configuration_path("lin_parker_1999")


class _Counted:
    """A build function that counts its calls."""

    def __init__(self, build) -> None:
        self.build, self.calls = build, 0

    def __call__(self):
        self.calls += 1
        return self.build()


def _entries(folder: Path) -> list[Path]:
    return sorted(folder.glob("*.gsm"))


def _assert_same_matrices(built, loaded, values=None) -> None:
    """M, C, K̄, F̄ and K(t), F(t) at three instants: same sparsity, same bits."""
    p = built.parameter_values(values)
    assert np.array_equal(p, loaded.parameter_values(values))
    pairs = [(f, (p,)) for f in ("M", "C", "K_static", "F_static")]
    pairs += [(f, (t, p)) for f in ("K", "F") for t in (0.0, 1.3e-3, 0.0371)]
    for name, arguments in pairs:
        a, b = getattr(built, name)(*arguments), getattr(loaded, name)(*arguments)
        assert a.sparsity() == b.sparsity(), name
        assert np.array_equal(np.asarray(a.nonzeros()), np.asarray(b.nonzeros())), name


def _assert_symbols_shared(stage, model) -> None:
    """The loaded graph's symbols are one set: p is the parameters' symbols, elements hold the model's
    parameters and coordinates, every coordinate is found from its symbols, time is this process's TIME."""
    assert [model.p[i].element_hash() for i in range(model.p.numel())] == [
        parameter.symbol.element_hash() for parameter in model.parameters
    ]
    declared = {p.name: p for element in stage.system.elements for p in element.parameters}
    assert all(declared[p.name] is p for p in model.parameters)
    owned = {id(c) for element in stage.system.elements for c in element.coordinates}
    assert all(id(c) in owned for c in model.coordinates)
    assert all(coordinate_of_symbol(c.q) is c and coordinate_of_symbol(c.v) is c for c in model.coordinates)
    symbols = {s.element_hash() for s in ca.symvar(ca.vertcat(*[s.stiffness for s in model.springs]))}
    assert symbols <= {p.symbol.element_hash() for p in model.parameters} | {TIME.element_hash()}


# ------------------------------------------------------------------------------------------- hit
def test_second_call_loads_the_lin_parker_model_bit_identical(tmp_path):
    """Lin & Parker (1999): the second call loads (no build) a model whose matrices at default and changed
    parameter values, natural frequencies and free vibration from an initial displacement are bit-identical,
    and whose step compiles to the same library (the compile cache is hit)."""
    build = _Counted(lambda: build_planetary(load_stage(LIN_PARKER)))
    first = load_or_build({"config": LIN_PARKER.read_text()}, build, folder=tmp_path)
    second = load_or_build({"config": LIN_PARKER.read_text()}, build, folder=tmp_path)
    assert (first.loaded, second.loaded, build.calls) == (False, True, 1)
    assert first.path == second.path and _entries(tmp_path) == [first.path]
    (stage, built), (loaded_stage, loaded) = first.value, second.value
    assert loaded is not built and loaded.coordinates[0] is not built.coordinates[0]
    _assert_symbols_shared(loaded_stage, loaded)
    _assert_same_matrices(built, loaded)
    _assert_same_matrices(built, loaded, {"sun_planet2.stiffness": 3.1e8, "planet1.mass": 0.7})
    assert np.array_equal(modal_analysis(built).frequencies_hz, modal_analysis(loaded).frequencies_hz)

    runs = []
    for model in (built, loaded):
        simulator = Simulator(model, "hht", cache=tmp_path / "compiled")
        x0 = np.zeros(model.size)
        x0[model.coordinate_index("planet1.x")] = 1e-6
        runs.append((simulator, simulator.run(2e-3, step=1e-5, initial_displacement=x0)))
    (first_run, a), (second_run, b) = runs
    assert second_run.compile_seconds == 0.0 and first_run.compiled.library == second_run.compiled.library
    assert np.abs(a.displacement).max() > 1e-7  # the planet vibrates: the comparison is not of zeros
    assert np.array_equal(a.displacement, b.displacement) and np.array_equal(a.spring_forces, b.spring_forces)


def test_loaded_time_varying_model_keeps_its_time_symbol(tmp_path):
    """The rigid-ring 5-MW stage (ten meshes with time-varying stiffness): after loading, the meshes still vary
    in time (their stiffness uses this process's TIME, to which the loaded copy was rewired), the excitation and
    K(t), F(t) are bit-identical, and the loaded stage's system re-assembles into the same model."""
    build = _Counted(lambda: build_planetary(read_spec("five_mw", ring="rigid")[0]))
    load_or_build({"stage": "five_mw", "ring": "rigid"}, build, folder=tmp_path)
    result = load_or_build({"stage": "five_mw", "ring": "rigid"}, build, folder=tmp_path)
    assert result.loaded and build.calls == 1
    stage, loaded = result.value
    built_stage, built = build.build()
    varying = [s.time_varying for s in loaded.springs]
    assert varying == [s.time_varying for s in built.springs] and sum(varying) == 10
    _assert_symbols_shared(stage, loaded)
    _assert_same_matrices(built, loaded)
    a, b = linear_dynamics(built), linear_dynamics(loaded)
    for t in (0.0, 0.25 / built_stage.mesh_frequency()):
        assert all(np.array_equal(x, y) for x, y in zip(a.excitation(t), b.excitation(t)))
    _assert_same_matrices(built, stage.system.assemble())


# ------------------------------------------------------------------------------------------ miss
def test_changed_key_misses(tmp_path):
    """Another configuration (four planets instead of three) is another entry, built anew."""
    build = _Counted(lambda: build_planetary(load_stage(LIN_PARKER, {"stage.planets": 4})))
    load_or_build({"config": "lin_parker_1999", "planets": 3}, lambda: build_planetary(load_stage(LIN_PARKER)), folder=tmp_path)
    other = load_or_build({"config": "lin_parker_1999", "planets": 4}, build, folder=tmp_path)
    assert not other.loaded and build.calls == 1 and len(_entries(tmp_path)) == 2
    assert other.value[1].size == 3 * (4 + 3)
    # key order does not matter, values do
    assert entry_key({"a": 1, "b": [1.0, 2]}) == entry_key({"b": (1.0, 2), "a": 1}) != entry_key({"a": 1, "b": [1.0, 3]})


def test_changed_code_version_misses(tmp_path, monkeypatch):
    """Editing a source file of the packages that build the object changes the entry: a process started after
    the edit (here: the per-process code version forgotten) builds it anew; the running process keeps its own."""
    package = tmp_path / "src" / "gearsym_cache_probe"
    package.mkdir(parents=True)
    (package / "__init__.py").write_text("SCALE = 2.0\n")
    monkeypatch.syspath_prepend(str(tmp_path / "src"))
    build = _Counted(lambda: {"x": ca.SX.sym("x")})
    code = ("gearsym", "gearsym_cache_probe")
    before = code_version(code)
    assert load_or_build({"k": 1}, build, folder=tmp_path, code=code).loaded is False
    assert load_or_build({"k": 1}, build, folder=tmp_path, code=code).loaded is True
    (package / "__init__.py").write_text("SCALE = 3.0\n")
    assert code_version(code) == before  # this process runs the code it imported
    _code_version.cache_clear()  # as a new process
    assert code_version(code) != before
    assert load_or_build({"k": 1}, build, folder=tmp_path, code=code).loaded is False
    assert build.calls == 2 and len(_entries(tmp_path)) == 2
    assert {"gearsym", "components"} <= set(default_code_packages())


# --------------------------------------------------------------------------------- broken entries
def _forge_garbage(entry: Path) -> None:
    """Replace the entry by a graph file whose footer and checksum are valid but whose CasADi stream is garbage."""
    stream, pickled, indices = b"not a casadi stream", b"", b""
    digest = hashlib.sha256(stream + pickled + indices).digest()
    entry.write_bytes(stream + pickled + indices + _FOOTER.pack(len(stream), len(pickled), 1, 0, digest) + _MAGIC)


@pytest.mark.parametrize(("damage", "reason"), [
    ("truncated", "no graph-file footer"), ("flipped", "checksum mismatch"), ("empty", "too short"),
    ("forged garbage", "unreadable CasADi stream"),
])
def test_corrupt_entry_is_rebuilt_not_used(tmp_path, damage, reason):
    """A truncated entry, one with a flipped byte, an empty file, or garbage under a valid checksum: each is
    reported, rebuilt and replaced, and the next call loads the new entry."""
    build = _Counted(lambda: build_planetary(load_stage(LIN_PARKER)))
    entry = load_or_build({"config": "lin_parker_1999"}, build, folder=tmp_path).path
    data = entry.read_bytes()
    if damage == "truncated":
        entry.write_bytes(data[: len(data) // 2])
    elif damage == "flipped":
        middle = len(data) // 2
        entry.write_bytes(data[:middle] + bytes([data[middle] ^ 0x20]) + data[middle + 1:])
    elif damage == "empty":
        entry.write_bytes(b"")
    else:
        _forge_garbage(entry)
    with pytest.warns(RuntimeWarning, match=f"corrupt .*{reason}"):
        again = load_or_build({"config": "lin_parker_1999"}, build, folder=tmp_path)
    assert not again.loaded and build.calls == 2 and entry.read_bytes() == data
    assert load_or_build({"config": "lin_parker_1999"}, build, folder=tmp_path).loaded


_SCRIPT = """
import sys, time
from pathlib import Path
from gearsym import model_cache
from components.planetary import build as build_planetary
from components.planetary.config import load_stage
folder = Path(sys.argv[1])
{setup}
def build():
    {build_body}
    return build_planetary(load_stage(Path({config!r})))
result = model_cache.load_or_build({{"config": "lin_parker_1999", "test": "processes"}}, build, folder=folder)
stage, model = result.value
print(int(result.loaded), repr(float(model.M(model.parameter_values()).full().sum())), flush=True)
"""


def _script(setup: str = "", build_body: str = "pass") -> str:
    return textwrap.dedent(_SCRIPT).format(setup=setup, build_body=build_body, config=str(LIN_PARKER))


def test_interrupted_write_leaves_no_entry(tmp_path):
    """A writer killed after writing its temporary file but before renaming it leaves no entry; the next call
    builds, writes a good entry and removes the orphaned temporary file."""
    stall = "import os\nos.fsync = lambda descriptor: time.sleep(60)"
    process = subprocess.Popen([sys.executable, "-c", _script(setup=stall), str(tmp_path)])
    try:
        deadline = time.time() + 60
        while time.time() < deadline and not list(tmp_path.glob(".*.tmp")):
            time.sleep(0.05)
        assert list(tmp_path.glob(".*.tmp")), "the writer never started writing"
        time.sleep(0.2)
    finally:
        process.send_signal(signal.SIGKILL)
        process.wait()
    assert _entries(tmp_path) == []
    build = _Counted(lambda: build_planetary(load_stage(LIN_PARKER)))
    result = load_or_build({"config": "lin_parker_1999", "test": "processes"}, build, folder=tmp_path)
    assert not result.loaded and build.calls == 1 and _entries(tmp_path) == [result.path]
    assert not list(tmp_path.glob(".*.tmp"))


def test_two_processes_build_once(tmp_path):
    """Two processes asking for the same entry at once: one builds (slowly), the other waits and loads it;
    both get the same model."""
    command = [sys.executable, "-c", _script(build_body="time.sleep(1.5)"), str(tmp_path)]
    processes = [subprocess.Popen(command, stdout=subprocess.PIPE, text=True) for _ in range(2)]
    outputs = [p.communicate(timeout=180)[0].split() for p in processes]
    assert all(p.returncode == 0 for p in processes)
    assert sorted(int(o[0]) for o in outputs) == [0, 1]
    assert outputs[0][1] == outputs[1][1]
    assert len(_entries(tmp_path)) == 1


# ------------------------------------------------------------------------------------- switches, errors
def test_switch_off_builds_every_time(tmp_path, monkeypatch):
    """GEARSYM_MODEL_CACHE=off: every call builds, nothing is written; an unknown value is refused by name."""
    monkeypatch.setenv(SWITCH, "off")
    build = _Counted(lambda: {"x": 1})
    assert not load_or_build({"k": 1}, build, folder=tmp_path).loaded
    assert not load_or_build({"k": 1}, build, folder=tmp_path).loaded
    assert build.calls == 2 and not list(tmp_path.iterdir())
    monkeypatch.setenv(SWITCH, "maybe")
    with pytest.raises(ModelCacheError, match=f"{SWITCH}='maybe'"):
        load_or_build({"k": 1}, build, folder=tmp_path)


@pytest.mark.parametrize(
    ("key", "message"),
    [
        ({"config": Path("stage.toml")}, r"key\['config'\] is a PosixPath.*content, not a path"),
        ({"values": {"ring.gamma": float("nan")}}, r"key\['values'\]\['ring.gamma'\] = nan: .*finite"),
        ({"values": {1: 2.0}}, r"key\['values'\]: key 1 is a int"),
        ({"values": {"k": np.int64(3), "bad": np.array([1.0])}}, r"key\[.values.\]\[.bad.\] is a ndarray"),
        ([("a", 1)], "expected a mapping"),
    ],
)
def test_bad_key_is_refused(tmp_path, key, message):
    """A key that is not plain JSON data is refused, naming the offending entry and the rule."""
    with pytest.raises(ModelCacheError, match=message):
        load_or_build(key, lambda: 1, folder=tmp_path)


def test_uncacheable_object_is_refused_and_nothing_written(tmp_path):
    """An object graph holding what cannot be saved (a CasADi Opti stack, a lambda) is refused by type."""
    with pytest.raises(ModelCacheError, match="casadi Opti"):
        load_or_build({"k": 1}, lambda: {"solver": ca.Opti()}, folder=tmp_path)
    with pytest.raises(ModelCacheError, match="cannot be saved"):
        load_or_build({"k": 2}, lambda: {"f": lambda x: x}, folder=tmp_path)
    assert _entries(tmp_path) == [] and not list(tmp_path.glob(".*.tmp"))


# ------------------------------------------------------------------------------------ serialization
class _Derived:
    """An object with a cached_property, to show that its value is left out and recomputed."""

    def __init__(self, x: ca.SX) -> None:
        self.x = x
        self.evaluations = 0

    @cached_property
    def square(self) -> ca.SX:
        self.evaluations += 1
        return self.x**2


def test_serialization_keeps_shared_nodes_and_drops_cached_values(tmp_path):
    """Objects sharing a symbol share it after loading (one serializer for the graph); the same Python object
    is one object; DM, Sparsity and Function round-trip; cached_property values are recomputed; a file that is
    not a graph file is refused."""
    x, y = ca.SX.sym("x"), ca.SX.sym("y")
    derived = _Derived(x)
    derived.square  # computed once before saving
    graph = {
        "x": x, "again": x, "e": ca.sin(x) * y, "d": derived, "time": TIME * y,
        "dm": ca.DM([[1.0, 2.0]]), "pattern": ca.Sparsity.lower(3),
        "f": ca.Function("f", [x, y], [x * y]), "mx": ca.MX.sym("m", 2),
    }
    write_graph(graph, tmp_path / "graph")
    loaded = read_graph(tmp_path / "graph")
    assert loaded["again"] is loaded["x"] and loaded["d"].x.element_hash() == loaded["x"].element_hash()
    assert ca.depends_on(loaded["e"], loaded["x"]) and loaded["x"].element_hash() != x.element_hash()
    assert ca.depends_on(loaded["time"], TIME)  # rewired to this process's time symbol
    assert "square" not in vars(loaded["d"]) and loaded["d"].evaluations == 1
    assert ca.depends_on(loaded["d"].square, loaded["x"]) and loaded["d"].evaluations == 2
    assert np.array_equal(loaded["dm"].full(), [[1.0, 2.0]]) and loaded["pattern"] == ca.Sparsity.lower(3)
    assert float(loaded["f"](3.0, 4.0)) == 12.0 and loaded["mx"].shape == (2, 1)
    (tmp_path / "other").write_bytes(b"x" * 200)
    with pytest.raises(CorruptGraphFile, match="no graph-file footer"):
        read_graph(tmp_path / "other")


def test_serialization_stores_a_shared_subexpression_once(tmp_path):
    """SX objects that share a large subexpression (as a model's matrices, energies and ports share a flexible
    ring's field) are stored with it once, and still share it after loading: the graph of both takes the space of
    the larger one alone, not the sum (CasADi writes each SX object on its own with all its nodes)."""
    x, p = ca.SX.sym("x", 20), ca.SX.sym("p")
    shared = x
    for _ in range(100):
        shared = ca.sin(shared) * p + shared
    energy = 0.5 * ca.dot(shared, x) ** 2
    sizes = {}
    for label, graph in (("energy", {"energy": energy, "x": x, "p": p}),
                         ("both", {"field": shared, "energy": energy, "x": x, "p": p})):
        write_graph(graph, tmp_path / label)
        sizes[label] = (tmp_path / label).stat().st_size
    assert sizes["both"] < 1.05 * sizes["energy"]
    loaded = read_graph(tmp_path / "both")
    inputs = [loaded["x"], loaded["p"]]
    both = ca.Function("both", inputs, [loaded["field"], loaded["energy"]])
    assert both.n_instructions() < 1.05 * ca.Function("one", [x, p], [energy]).n_instructions()
    point = (np.linspace(0.1, 0.4, 20), 0.3)
    expected = ca.Function("expected", [x, p], [shared, energy])(*point)
    for got, want in zip(both(*point), expected):
        assert np.array_equal(got.full(), want.full())


def test_serialization_saves_a_reshaped_view_as_a_view(tmp_path):
    """An array and a reshaped view of it (a reduced ring's basis and its per-radial layout) take the space of the
    array once, and the loaded view shares the loaded array's memory."""
    basis = np.random.default_rng(3).standard_normal((60, 40))
    write_graph({"basis": basis}, tmp_path / "alone")
    write_graph({"basis": basis, "by_row": basis.reshape(20, 3, 40), "strided": basis[:, ::2]}, tmp_path / "views")
    assert (tmp_path / "views").stat().st_size < (tmp_path / "alone").stat().st_size + basis.nbytes // 2 + 4096
    loaded = read_graph(tmp_path / "views")
    assert np.array_equal(loaded["by_row"], basis.reshape(20, 3, 40)) and np.array_equal(loaded["strided"], basis[:, ::2])
    assert np.shares_memory(loaded["by_row"], loaded["basis"]) and not np.shares_memory(loaded["strided"], loaded["basis"])


def test_benchmark_times_build_against_load():
    """The benchmark (studies.model_cache_bench) reports paired build and load times and the entry it loaded."""
    data = run_model_cache_bench("lin_parker_1999", ring=None, repeats=1)
    assert data["coordinates"] == 18 and data["entry_bytes"] > 0
    assert len(data["build_and_assembly_s"]["runs"]) == len(data["cache_load_s"]["runs"]) == 1
    assert data["speedup_paired_median"] == data["build_and_assembly_s"]["median"] / data["cache_load_s"]["median"]
    assert "load from cache" in format_report(data)


# ------------------------------------------------------------------------------------ the 5-MW stage
@pytest.mark.slow
def test_flexible_five_mw_stage_round_trips(tmp_path):
    """The whole flexible 5-MW stage (reduced ring, shaft, ten line-contact meshes) round-trips through the cache:
    same matrices bit for bit, same first 30 natural frequencies, symbols shared, meshes still time-varying."""
    build = _Counted(lambda: build_planetary(load_stage(configuration_path("five_mw"))))
    first = load_or_build({"stage": "five_mw"}, build, folder=tmp_path)
    second = load_or_build({"stage": "five_mw"}, build, folder=tmp_path)
    assert (first.loaded, second.loaded, build.calls) == (False, True, 1)
    (built_stage, built), (stage, loaded) = first.value, second.value
    assert stage.flexible_ring and loaded.size == built.size
    _assert_symbols_shared(stage, loaded)
    assert [s.time_varying for s in loaded.springs] == [s.time_varying for s in built.springs]
    _assert_same_matrices(built, loaded)
    assert np.array_equal(modal_analysis(built, count=30).frequencies_hz,
                          modal_analysis(loaded, count=30).frequencies_hz)
