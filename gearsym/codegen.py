"""Generate C for a CasADi Function, compile it with the system compiler, cache and load it back.

The shared library is cached on disk under a key (:func:`cache_key`) that hashes the CasADi version,
the compiler's identity and version (its ``--version`` output, read once per process and command), the
compiler command with its flags and the generated source, so a second run of the same model compiles
nothing and a changed model, flag set or compiler (an upgrade) compiles anew. The cache entry appears
atomically: the library is compiled into a temporary file in the cache folder and renamed into place, so
an interrupted compile leaves no broken entry; an exclusive file lock makes two processes compiling the same Function at
once compile it once, the second waiting and then loading the first one's result.

Flags are portable by default (``-O3 -fPIC``; -O3 code ran 1.08–1.15× faster than -O2 and 1.7–2.0× faster than
-O1 on the 5-MW step; never ``-march=native`` unless asked, since such a library belongs to one machine — docs/casadi-notes.md, §Code generation). The cache folder is
``$GEARSYM_CACHE`` or ``~/.cache/gearsym``.
"""

from __future__ import annotations

import fcntl
import hashlib
import os
import shlex
import subprocess
import tempfile
import time
from collections.abc import Sequence
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path

from gearsym.casadi_setup import ca
from gearsym.errors import GearsymError

DEFAULT_FLAGS = ("-O3", "-fPIC", "-shared")


class CompileError(GearsymError, RuntimeError):
    """The system C compiler failed on generated code."""


def cache_folder() -> Path:
    """The folder of compiled libraries: ``$GEARSYM_CACHE`` or ``~/.cache/gearsym``."""
    return Path(os.environ.get("GEARSYM_CACHE", Path.home() / ".cache" / "gearsym"))


def compiler() -> str:
    """The C compiler command: ``$CC`` or ``cc``."""
    return os.environ.get("CC", "cc")


@lru_cache(maxsize=None)
def compiler_version(command: str) -> str:
    """The identity and version of the C compiler ``command``: its ``--version`` output, read once per process.

    A compiler that runs but does not answer ``--version`` (exit status ≠ 0) is identified by that answer; a
    command that cannot be run raises :class:`CompileError` naming it.
    """
    try:
        done = subprocess.run([command, "--version"], capture_output=True, text=True, timeout=120)
    except (OSError, subprocess.TimeoutExpired) as error:
        raise CompileError(f"C compiler {command!r} ($CC, default cc) cannot be run: {error}") from None
    answer = (done.stdout.strip() or done.stderr.strip())[:2000]
    return answer if done.returncode == 0 else f"{command} --version: exit {done.returncode}: {answer}"


def cache_key(source: str, command: Sequence[str]) -> str:
    """The compile-cache key: a hash of the CasADi version, :func:`compiler_version` of ``command[0]``, the
    command with its flags and the C ``source`` (24 hex digits)."""
    parts = [ca.__version__, compiler_version(command[0]), " ".join(command), source]
    return hashlib.sha256("\0".join(parts).encode()).hexdigest()[:24]


@dataclass(frozen=True)
class CompiledFunction:
    """A Function loaded from a compiled library, with how it was obtained."""

    function: ca.Function
    library: Path
    compiled: bool
    generate_seconds: float
    compile_seconds: float
    source_bytes: int


def compile_source(
    name: str,
    source: str,
    *,
    flags: tuple[str, ...] = DEFAULT_FLAGS,
    folder: Path | None = None,
) -> tuple[Path, bool, float]:
    """Compile C ``source`` into the cached library ``<name>_<key>.so``; return (path, compiled now, seconds)."""
    command = [compiler(), *flags]
    key = cache_key(source, command)
    folder = Path(folder) if folder is not None else cache_folder()
    folder.mkdir(parents=True, exist_ok=True)
    library = folder / f"{name}_{key}.so"
    if library.exists():
        return library, False, 0.0
    with open(folder / f".{library.name}.lock", "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)
        try:
            if library.exists():
                return library, False, 0.0
            start = time.perf_counter()
            _compile(source, command, library)
            return library, True, time.perf_counter() - start
        finally:
            fcntl.flock(lock, fcntl.LOCK_UN)


def generate_source(*functions: ca.Function) -> str:
    """The C source CasADi generates for ``functions`` (one translation unit, no header)."""
    generator = ca.CodeGenerator("gearsym.c", {"with_header": False})
    for function in functions:
        generator.add(function)
    return generator.dump()


def compile_function(
    function: ca.Function,
    *,
    flags: tuple[str, ...] = DEFAULT_FLAGS,
    folder: Path | None = None,
) -> CompiledFunction:
    """Compile ``function`` to a cached shared library and load it with ``casadi.external``."""
    start = time.perf_counter()
    source = generate_source(function)
    generated = time.perf_counter() - start
    library, compiled, seconds = compile_source(function.name(), source, flags=flags, folder=folder)
    loaded = ca.external(function.name(), str(library))
    return CompiledFunction(loaded, library, compiled, generated, seconds, len(source))


def _compile(source: str, command: list[str], library: Path) -> None:
    """Compile into a temporary file next to ``library`` and rename it into place."""
    handle, source_path = tempfile.mkstemp(dir=library.parent, prefix=f".{library.stem}.", suffix=".c")
    with os.fdopen(handle, "w") as stream:
        stream.write(source)
    temporary = f"{source_path[:-2]}.so.tmp"
    try:
        done = subprocess.run([*command, source_path, "-o", temporary, "-lm"], capture_output=True, text=True)
        if done.returncode != 0:
            raise CompileError(
                f"C compiler failed ({shlex.join(command)}), exit {done.returncode}: {done.stderr.strip()[:2000]}"
            )
        os.replace(temporary, library)
    finally:
        Path(source_path).unlink(missing_ok=True)
        Path(temporary).unlink(missing_ok=True)
