"""Build once, reuse: an on-disk cache of assembled models (any object graph holding CasADi objects).

:func:`cached` returns the object ``build()`` makes, loading it from the cache when an entry for the
same key exists, so that a second process (or a sweep worker) loads a model instead of building and
assembling it again. The entry is found by a SHA-256 hash of

* the caller's key: the configuration data that determine the object, as canonical JSON (mappings
  with str keys, sequences, str, finite numbers, bool, None; mappings sorted by key);
* the code version: a hash of every source file of the packages that build the object (by default
  every package of the distribution gearsym ships in), so that any change of the code invalidates
  (taken once per process, see :func:`code_version`);
* the versions of Python, CasADi, NumPy and SciPy, the processor architecture and the graph-file format.

Storage: a graph file of :mod:`gearsym.serialization` (one CasADi serializer per entry, so shared
symbols stay shared; sizes and a SHA-256 checksum checked before anything is read).

Safety, as the compiled-code cache (:mod:`gearsym.codegen`): an entry appears atomically (written to a
temporary file in the cache folder, flushed to disk, renamed into place), so an interrupted write leaves
no entry; an exclusive file lock makes two processes that need the same entry build it once, the second
waiting and then loading the first one's; a corrupt or truncated entry (bad footer, sizes, checksum or
content) is never used: it is reported as a warning, rebuilt and replaced. The folder is
``$GEARSYM_CACHE/models`` (under :func:`gearsym.codegen.cache_folder`); ``GEARSYM_MODEL_CACHE=off``
disables the cache (every call builds).
"""

from __future__ import annotations

import fcntl
import functools
import hashlib
import importlib.metadata
import importlib.util
import json
import math
import os
import platform
import re
import tempfile
import time
import warnings
from collections.abc import Callable, Iterator, Mapping, Sequence
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import Generic, TypeVar

import numpy as np
import scipy

from gearsym.casadi_setup import ca
from gearsym.codegen import cache_folder
from gearsym.errors import GearsymError
from gearsym.serialization import GRAPH_FORMAT, CorruptGraphFile, SerializationError, read_graph, write_graph

T = TypeVar("T")

#: Environment variable that switches the cache off ("0", "off", "false", "no") or on (unset, "1", "on", ...).
SWITCH = "GEARSYM_MODEL_CACHE"
_OFF, _ON = ("0", "off", "false", "no"), ("", "1", "on", "true", "yes")

_NAME = re.compile(r"^[A-Za-z0-9_.-]+$")


class ModelCacheError(GearsymError, ValueError):
    """A cache key, argument or switch is invalid, or an object cannot be cached; the message says which."""


@dataclass(frozen=True)
class CachedObject(Generic[T]):
    """What :func:`load_or_build` returned: the object, whether it was loaded, its entry and the time taken."""

    value: T
    loaded: bool
    path: Path | None
    seconds: float


def model_cache_folder() -> Path:
    """The folder of cached models: ``models`` under the compiled-code cache folder."""
    return cache_folder() / "models"


def cache_enabled() -> bool:
    """False if ``$GEARSYM_MODEL_CACHE`` switches the cache off; an unknown value is refused."""
    value = os.environ.get(SWITCH, "").strip().lower()
    if value in _OFF:
        return False
    if value in _ON:
        return True
    raise ModelCacheError(f"${SWITCH}={os.environ[SWITCH]!r}: use one of {list(_OFF)} (off) or {list(_ON[1:])} (on)")


def cached(
    key: Mapping[str, object],
    build: Callable[[], T],
    *,
    name: str = "model",
    folder: Path | None = None,
    code: Sequence[str] | None = None,
) -> T:
    """``build()``, or the object an earlier ``build()`` with the same key and code saved (see the module)."""
    return load_or_build(key, build, name=name, folder=folder, code=code).value


def load_or_build(
    key: Mapping[str, object],
    build: Callable[[], T],
    *,
    name: str = "model",
    folder: Path | None = None,
    code: Sequence[str] | None = None,
) -> CachedObject[T]:
    """Load the entry of ``key`` or build, save and return the object; say which was done.

    ``name`` prefixes the entry's file name (letters, digits, ``_.-``); ``folder`` defaults to
    :func:`model_cache_folder`; ``code`` names the packages whose source builds the object (default:
    :func:`default_code_packages`).
    """
    if not isinstance(name, str) or not _NAME.match(name):
        raise ModelCacheError(f"name {name!r} is invalid: use letters, digits, '_', '.' and '-'")
    start = time.perf_counter()
    digest = entry_key(key, code)
    if not cache_enabled():
        return CachedObject(build(), False, None, time.perf_counter() - start)
    folder = Path(folder) if folder is not None else model_cache_folder()
    folder.mkdir(parents=True, exist_ok=True)
    path = folder / f"{name}_{digest[:32]}.gsm"
    value = _read_if_intact(path, report=False)
    if value is _MISSING:
        with _exclusive_lock(path):
            value = _read_if_intact(path, report=True)  # another process may have written it meanwhile
            if value is _MISSING:
                _remove_orphans(path)
                built = build()
                _write_atomically(path, built)
                return CachedObject(built, False, path, time.perf_counter() - start)
    return CachedObject(value, True, path, time.perf_counter() - start)


# ------------------------------------------------------------------------------------------------ key
def entry_key(key: Mapping[str, object], code: Sequence[str] | None = None) -> str:
    """The SHA-256 (hex) of the canonical key, the code version and the library versions."""
    if not isinstance(key, Mapping):
        raise ModelCacheError(f"key: expected a mapping of configuration data, got {type(key).__name__}")
    packages = tuple(code) if code is not None else default_code_packages()
    document = {
        "key": _canonical(key, "key"),
        "code": code_version(packages),
        "versions": {
            "format": GRAPH_FORMAT,
            "python": platform.python_version(),
            "machine": platform.machine(),
            "casadi": ca.__version__,
            "numpy": np.__version__,
            "scipy": scipy.__version__,
        },
    }
    text = json.dumps(document, sort_keys=True, separators=(",", ":"), ensure_ascii=False, allow_nan=False)
    return hashlib.sha256(text.encode()).hexdigest()


def _canonical(value: object, where: str) -> object:
    """``value`` as plain JSON data (tuples as lists, NumPy scalars as numbers), or an error naming the key path."""
    if isinstance(value, np.generic):
        value = value.item()
    if value is None or isinstance(value, (bool, str, int)):
        return value
    if isinstance(value, float):
        if not math.isfinite(value):
            raise ModelCacheError(f"{where} = {value}: a cache key holds finite numbers only")
        return value
    if isinstance(value, Mapping):
        for item in value:
            if not isinstance(item, str):
                raise ModelCacheError(f"{where}: key {item!r} is a {type(item).__name__}; cache key mappings have str keys")
        return {item: _canonical(value[item], f"{where}[{item!r}]") for item in sorted(value)}
    if isinstance(value, (list, tuple)):
        return [_canonical(item, f"{where}[{i}]") for i, item in enumerate(value)]
    raise ModelCacheError(
        f"{where} is a {type(value).__name__}: a cache key holds JSON data only (mappings with str keys, lists,"
        " str, finite numbers, bool, None) — pass a configuration's content, not a path or an object"
    )


def default_code_packages() -> tuple[str, ...]:
    """The top-level packages of the installed gearsym distribution (its ``top_level.txt``), gearsym included."""
    try:
        listed = importlib.metadata.distribution("gearsym").read_text("top_level.txt") or ""
    except importlib.metadata.PackageNotFoundError:
        listed = ""
    return tuple(sorted(set(listed.split()) | {"gearsym"}))


def code_version(packages: Sequence[str]) -> str:
    """SHA-256 (hex) of every file of the given packages (path and content; bytecode caches excluded).

    Taken once per process and set of packages, at the first call: the key then describes the code
    this process runs even if a source file is edited while it runs (a new process sees the edit).
    """
    return _code_version(tuple(sorted(set(packages))))


@functools.cache
def _code_version(packages: tuple[str, ...]) -> str:
    digest = hashlib.sha256()
    for package in packages:
        for relative, path in _source_files(package):
            digest.update(f"{package}/{relative}\0".encode())
            digest.update(path.read_bytes())
            digest.update(b"\0")
    return digest.hexdigest()


def _source_files(package: str) -> list[tuple[str, Path]]:
    try:
        spec = importlib.util.find_spec(package)
    except (ImportError, ValueError):
        spec = None
    if spec is None:
        raise ModelCacheError(f"code: no importable package or module {package!r} to take the code version of")
    if spec.submodule_search_locations is None:
        origin = Path(spec.origin)
        return [(origin.name, origin)]
    files = []
    for root in spec.submodule_search_locations:
        root = Path(root)
        for path in root.rglob("*"):
            if path.is_file() and "__pycache__" not in path.parts and path.suffix not in (".pyc", ".pyo"):
                files.append((path.relative_to(root).as_posix(), path))
    return sorted(files)


# ---------------------------------------------------------------------------------------------- entry
_MISSING = object()


def _read_if_intact(path: Path, *, report: bool) -> object:
    """The object saved at ``path``, or ``_MISSING`` if there is none or it is corrupt (warned if ``report``)."""
    try:
        return read_graph(path)
    except FileNotFoundError:
        return _MISSING
    except CorruptGraphFile as error:
        if report:
            warnings.warn(f"model cache entry is corrupt ({error}); rebuilding it", RuntimeWarning, stacklevel=2)
        return _MISSING


def _write_atomically(path: Path, value: object) -> None:
    """Save ``value`` to a temporary file next to ``path`` (flushed to disk) and rename it into place."""
    handle, temporary = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    os.close(handle)
    try:
        write_graph(value, temporary)
        os.replace(temporary, path)
    except SerializationError as error:
        raise ModelCacheError(f"cannot cache the object built for {path.name}: {error}") from error
    finally:
        Path(temporary).unlink(missing_ok=True)
    directory = os.open(path.parent, os.O_RDONLY)
    try:
        os.fsync(directory)
    finally:
        os.close(directory)


def _remove_orphans(path: Path) -> None:
    """Delete temporary files of ``path`` left by interrupted writers (call with the entry's lock held)."""
    for orphan in path.parent.glob(f".{path.name}.*.tmp"):
        orphan.unlink(missing_ok=True)


@contextmanager
def _exclusive_lock(path: Path) -> Iterator[None]:
    """Hold the exclusive lock of the entry ``path`` (a lock file next to it) for the duration."""
    with open(path.parent / f".{path.name}.lock", "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)
        try:
            yield
        finally:
            fcntl.flock(lock, fcntl.LOCK_UN)
