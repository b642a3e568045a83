"""The compiled-code cache: compile once, load after; atomic entries; safe under concurrent compiles."""

from __future__ import annotations

import os
import subprocess
import sys
import textwrap
import time

import numpy as np
import pytest

from gearsym import ca
from gearsym import codegen
from gearsym.codegen import CompileError, cache_key, compile_function, compiler_version


def _function(scale: float = 2.0) -> ca.Function:
    x = ca.MX.sym("x", 3)
    return ca.Function("gearsym_test_twice", [x], [scale * x + ca.sin(x)])


def test_second_compile_loads_from_the_cache(tmp_path):
    first = compile_function(_function(), folder=tmp_path)
    second = compile_function(_function(), folder=tmp_path)
    assert first.compiled and not second.compiled
    assert first.library == second.library and second.compile_seconds == 0.0
    np.testing.assert_allclose(second.function(np.arange(3.0)).full().ravel(), 2 * np.arange(3.0) + np.sin(np.arange(3.0)))
    other = compile_function(_function(3.0), folder=tmp_path)
    assert other.compiled and other.library != first.library  # a changed model compiles anew


def _fake_compiler(tmp_path, body: str, version: str = "fake-cc 1.0") -> str:
    """A shell script standing in for the C compiler: answers ``--version`` with ``version``, else runs ``body``."""
    script = tmp_path / "fake-cc"
    script.write_text(f'#!/bin/sh\nif [ "$1" = --version ]; then echo "{version}"; exit 0; fi\n' + body)
    script.chmod(0o755)
    return str(script)


def test_failed_compile_leaves_no_entry(tmp_path, monkeypatch):
    """A compiler that writes half a library and fails leaves nothing in the cache; the real one then works."""
    cache = tmp_path / "cache"
    fake = _fake_compiler(tmp_path, 'while [ "$1" != "-o" ]; do shift; done; echo broken > "$2"; exit 1\n')
    monkeypatch.setenv("CC", fake)
    with pytest.raises(CompileError, match="C compiler failed"):
        compile_function(_function(), folder=cache)
    assert not [p for p in cache.iterdir() if p.suffix == ".so" or p.name.endswith(".tmp")]
    monkeypatch.delenv("CC")
    assert compile_function(_function(), folder=cache).compiled


def test_interrupted_compile_leaves_no_entry(tmp_path):
    """A compile killed while the compiler is writing leaves no library behind (the entry appears by rename only)."""
    cache = tmp_path / "cache"
    slow = _fake_compiler(tmp_path, 'while [ "$1" != "-o" ]; do shift; done; echo partial > "$2"; sleep 30\n')
    code = textwrap.dedent(f"""
        import casadi as ca
        from gearsym.codegen import compile_function
        x = ca.MX.sym("x", 3)
        compile_function(ca.Function("gearsym_test_twice", [x], [2.0 * x + ca.sin(x)]), folder={str(cache)!r})
    """)
    process = subprocess.Popen([sys.executable, "-c", code], env={**os.environ, "CC": slow})
    deadline = time.time() + 20
    while time.time() < deadline and not (cache.exists() and any(p.name.endswith(".so.tmp") for p in cache.iterdir())):
        time.sleep(0.05)
    process.kill()
    process.wait()
    assert not [p for p in cache.iterdir() if p.suffix == ".so"]
    assert compile_function(_function(), folder=cache).compiled


def test_concurrent_compiles_compile_once(tmp_path):
    """Two processes compiling the same Function at once: one compiles, the other waits and loads it."""
    cache = tmp_path / "cache"
    code = textwrap.dedent(f"""
        import casadi as ca
        from gearsym.codegen import compile_function
        x = ca.MX.sym("x", 3)
        result = compile_function(ca.Function("gearsym_test_twice", [x], [2.0 * x + ca.sin(x)]), folder={str(cache)!r})
        print(int(result.compiled), float(result.function([1, 2, 3])[0]))
    """)
    processes = [subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE, text=True) for _ in range(2)]
    outputs = [p.communicate(timeout=120)[0].split() for p in processes]
    assert sorted(int(o[0]) for o in outputs) == [0, 1]
    assert all(float(o[1]) == pytest.approx(2.0 + np.sin(1.0)) for o in outputs)


def test_cache_key_contains_the_compiler_version(tmp_path, monkeypatch):
    """Two compiler version strings give two keys (a compiler upgrade recompiles); the key of one source, command and
    compiler is stable: the same in this process and in another one."""
    command = ["cc", "-O3", "-fPIC", "-shared"]
    key = cache_key("int f(void) { return 1; }", command)
    assert key == cache_key("int f(void) { return 1; }", command) and len(key) == 24
    code = "from gearsym.codegen import cache_key; print(cache_key('int f(void) { return 1; }', ['cc', '-O3', '-fPIC', '-shared']))"
    other_process = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout.strip()
    assert other_process == key
    versions = {"cc": "cc (GCC) 12.2.0"}
    monkeypatch.setattr(codegen, "compiler_version", lambda command: versions[command])
    before = cache_key("int f(void) { return 1; }", command)
    versions["cc"] = "cc (GCC) 13.1.0"
    assert cache_key("int f(void) { return 1; }", command) != before


def test_compiler_upgrade_recompiles(tmp_path, monkeypatch):
    """The same model compiled by a compiler that reports another version gets its own cache entry; the version is
    read once per process and compiler command."""
    cache = tmp_path / "cache"
    old = compile_function(_function(), folder=cache)
    forward = tmp_path / "upgraded-cc"
    forward.write_text('#!/bin/sh\nif [ "$1" = --version ]; then echo "upgraded-cc 99.0"; exit 0; fi\nexec cc "$@"\n')
    forward.chmod(0o755)
    monkeypatch.setenv("CC", str(forward))
    calls = []
    real_run = subprocess.run
    monkeypatch.setattr(codegen.subprocess, "run", lambda *a, **k: calls.append(a[0]) or real_run(*a, **k))
    new = compile_function(_function(), folder=cache)
    assert new.compiled and new.library != old.library
    assert not compile_function(_function(), folder=cache).compiled
    assert sum(1 for c in calls if c[1:] == ["--version"]) == 1
    assert compiler_version(str(forward)) == "upgraded-cc 99.0"


def test_missing_compiler_is_named(monkeypatch, tmp_path):
    """A C compiler that cannot be run is named in the error."""
    monkeypatch.setenv("CC", str(tmp_path / "no-such-cc"))
    with pytest.raises(CompileError, match="no-such-cc"):
        compile_function(_function(), folder=tmp_path / "cache")
