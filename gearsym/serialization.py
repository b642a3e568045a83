"""Save an object graph that holds CasADi objects to a file, keeping shared symbols and subexpressions shared.

CasADi SX symbols are told apart by the identity of their nodes: after loading, a parameter's symbol,
the model's parameter vector p and every expression that uses the parameter must reference one and the
same node, or the loaded expressions would not depend on the loaded parameters. Serialising each
CasADi object on its own (what CasADi's own ``__getstate__`` does) gives every object its own copy of
the nodes it references. Here every CasADi object of the graph (SX, MX, DM, Sparsity, Function) is
taken out of the pickle by pickle's ``persistent_id`` hook and packed into ONE ``casadi.FileSerializer``;
loading unpacks them with one ``casadi.FileDeserializer`` and hands them back through
``persistent_load``. The loaded graph holds the same Python object wherever the saved one did, and the
same node wherever it shared one.

The SX objects are packed together, as the one output of one SX Function: the stacked nonzeros of all
of them, and their sparsities. CasADi writes an SX Function's expression graph once, each node once;
it writes each SX object on its own with all the nodes it depends on (measured with CasADi 3.8: two
expressions sharing a subexpression take twice its size) — for a model whose matrices, energies and
ports all build on one large subexpression (a flexible ring's Ritz field along a contact line) that is
the difference between storing it once and storing it with every object that uses it. Loading
evaluates the Function once, symbolically, and cuts its output back into the objects.

Three things a plain pickle would get wrong are put right:

* a process-wide symbol (:data:`gearsym.elements.TIME`, created once per process at import) is loaded
  as a new node; it is the input of the SX Function, which is evaluated at this process's symbol, so
  loaded expressions and those built afterwards in this process share one symbol;
* values of ``functools.cached_property`` are left out (they are derived data, recomputed on first use,
  and may hold what does not pickle, such as a compiled library);
* a NumPy array that is a reshaped view of another array of the graph (``a.reshape(...)`` of a
  contiguous ``a``) is saved as that reshape, not as a copy of the data: the loaded one is a view again;
* an object that registers itself at construction (:class:`gearsym.symbols.Coordinate`, in a weak
  registry) registers again in its ``__setstate__``.

The file: the CasADi stream from its start (where the deserializer reads it: the SX Function, the SX
sparsities, the other CasADi objects in order), the pickle, the positions of the SX objects among the
CasADi objects, and a footer with the sizes of these parts, the object counts, the SHA-256 of everything
before the footer and a magic line. :func:`read_graph` checks the footer and the checksum before CasADi
reads a byte, so a truncated or damaged file is refused (:class:`CorruptGraphFile`), never half-loaded.

CasADi objects of other kinds (an Opti stack, an Importer) are refused with an error naming the type.
Creating SX objects is not thread-safe in CasADi, so neither is loading: call it from one thread.
"""

from __future__ import annotations

import functools
import hashlib
import io
import os
import pickle
import struct
from pathlib import Path
from typing import Any, BinaryIO

import numpy as np

from gearsym.casadi_setup import ca
from gearsym.elements import TIME
from gearsym.errors import GearsymError

#: Symbols created once per process; a loaded graph is rewired to this process's ones.
PROCESS_SYMBOLS: tuple[ca.SX, ...] = (TIME,)

#: The CasADi types a graph may hold (those ``casadi.FileSerializer.pack`` takes).
CASADI_TYPES = (ca.SX, ca.MX, ca.DM, ca.Sparsity, ca.Function)

#: The version of the file layout below; part of the model cache's key.
GRAPH_FORMAT = 2
_MAGIC = f"gearsym object graph {GRAPH_FORMAT}\n".encode()
# sizes of the CasADi stream and of the pickle, number of CasADi objects, of them SX objects, SHA-256
_FOOTER = struct.Struct("<QQQQ32s")
_CHUNK = 1 << 24


class SerializationError(GearsymError, TypeError):
    """An object graph holds something that cannot be saved."""


class CorruptGraphFile(GearsymError, ValueError):
    """A graph file is truncated, damaged or not a graph file; the message says which check failed."""


def write_graph(graph: object, path: Path | str) -> None:
    """Save ``graph`` to the file ``path`` (created or overwritten) and flush it to disk."""
    objects: list[Any] = []
    buffer = io.BytesIO()
    _GraphPickler(buffer, objects).dump(graph)
    pickled = buffer.getvalue()
    positions = [i for i, item in enumerate(objects) if isinstance(item, ca.SX)]
    expressions = [objects[i] for i in positions]
    serializer = ca.FileSerializer(str(path))
    serializer.pack(_expression_function(expressions))
    serializer.pack([expression.sparsity() for expression in expressions])
    for item in objects:
        if not isinstance(item, ca.SX):
            serializer.pack(item)
    del serializer  # closes the stream
    with open(path, "r+b") as stream:
        digest = _hash_into(stream, hashlib.sha256(), os.fstat(stream.fileno()).st_size)
        casadi_size = stream.tell()
        tail = pickled + struct.pack(f"<{len(positions)}Q", *positions)
        digest.update(tail)
        stream.write(tail)
        stream.write(_FOOTER.pack(casadi_size, len(pickled), len(objects), len(positions), digest.digest()))
        stream.write(_MAGIC)
        stream.flush()
        os.fsync(stream.fileno())


def read_graph(path: Path | str) -> Any:
    """The graph saved in ``path`` by :func:`write_graph`, its expressions in this process's process-wide symbols.

    Raises :class:`CorruptGraphFile` if the file fails a check (footer, sizes, checksum, content).
    """
    with open(path, "rb") as stream:
        size = os.fstat(stream.fileno()).st_size
        end = _FOOTER.size + len(_MAGIC)
        if size < end:
            raise CorruptGraphFile(f"{path}: {size} bytes, too short for a graph file")
        stream.seek(size - end)
        footer = stream.read(end)
        if not footer.endswith(_MAGIC):
            raise CorruptGraphFile(f"{path}: no graph-file footer")
        casadi_size, pickle_size, count, sx_count, checksum = _FOOTER.unpack_from(footer)
        if casadi_size + pickle_size + 8 * sx_count + end != size or sx_count > count:
            raise CorruptGraphFile(f"{path}: {size} bytes, the footer announces {casadi_size + pickle_size + 8 * sx_count + end}"
                                   f" and {sx_count} SX objects of {count}")
        stream.seek(0)
        digest = _hash_into(stream, hashlib.sha256(), casadi_size)
        tail = stream.read(pickle_size + 8 * sx_count)
        digest.update(tail)
        if digest.digest() != checksum:
            raise CorruptGraphFile(f"{path}: checksum mismatch")
        # read the file this stream holds open, so that a file renamed onto ``path`` meanwhile cannot interfere
        opened = Path(f"/proc/self/fd/{stream.fileno()}")
        try:
            deserializer = ca.FileDeserializer(str(opened if opened.exists() else path))
            function = deserializer.unpack()
            sparsities = deserializer.unpack()
            others = [deserializer.unpack() for _ in range(count - sx_count)]
        except RuntimeError as error:
            raise CorruptGraphFile(f"{path}: unreadable CasADi stream: {error}") from error
    positions = list(struct.unpack_from(f"<{sx_count}Q", tail, pickle_size))
    expressions = _expressions(function, sparsities, path)
    if len(expressions) != sx_count or sorted(set(positions)) != positions or (positions and positions[-1] >= count):
        raise CorruptGraphFile(f"{path}: the positions of the SX objects do not match the saved objects")
    objects: list[Any] = [None] * count
    for position, expression in zip(positions, expressions):
        objects[position] = expression
    rest = iter(others)
    for position in sorted(set(range(count)) - set(positions)):
        objects[position] = next(rest)
    try:
        return _GraphUnpickler(io.BytesIO(memoryview(tail)[:pickle_size]), objects).load()
    except MemoryError:
        raise
    except Exception as error:  # a pickle that this code cannot load is as unusable as a damaged one
        raise CorruptGraphFile(f"{path}: unreadable pickle: {type(error).__name__}: {error}") from error


def _expression_function(expressions: list[ca.SX]) -> ca.Function:
    """The SX Function of :data:`PROCESS_SYMBOLS` whose output stacks the nonzeros of all ``expressions``.

    Every other symbol is a free variable of it (kept, with its identity, by CasADi's serializer).
    """
    nonzeros = ca.vertcat(*[ca.vec(expression.nz[:]) for expression in expressions]) if expressions else ca.SX(0, 1)
    return ca.Function("graph", list(PROCESS_SYMBOLS), [nonzeros], {"allow_free": True})


def _expressions(function: Any, sparsities: Any, path: Path | str) -> list[ca.SX]:
    """The SX objects saved by :func:`_expression_function`: evaluated at this process's symbols, cut by sparsity."""
    if (not isinstance(function, ca.Function) or function.n_in() != len(PROCESS_SYMBOLS) or function.n_out() != 1
            or not isinstance(sparsities, (list, tuple)) or not all(isinstance(s, ca.Sparsity) for s in sparsities)):
        raise CorruptGraphFile(f"{path}: the CasADi stream does not start with the graph's expressions")
    counts = [s.nnz() for s in sparsities]
    if sum(counts) != function.nnz_out(0):
        raise CorruptGraphFile(f"{path}: the expressions hold {function.nnz_out(0)} nonzeros, their sparsities {sum(counts)}")
    nonzeros = function.call(list(PROCESS_SYMBOLS))[0]
    expressions, start = [], 0
    for sparsity, number in zip(sparsities, counts):
        expressions.append(ca.SX(sparsity, nonzeros[start : start + number]))
        start += number
    return expressions


def _hash_into(stream: BinaryIO, digest: Any, count: int) -> Any:
    """Feed the next ``count`` bytes of ``stream`` to ``digest`` (in chunks) and return it."""
    while count > 0:
        chunk = stream.read(min(count, _CHUNK))
        if not chunk:
            raise CorruptGraphFile(f"{stream.name}: ends early")
        digest.update(chunk)
        count -= len(chunk)
    return digest


class _GraphPickler(pickle.Pickler):
    """A pickler that routes CasADi objects to ``objects`` and leaves out cached_property values."""

    def __init__(self, stream: io.BytesIO, objects: list[Any]) -> None:
        super().__init__(stream, protocol=pickle.HIGHEST_PROTOCOL)
        self._objects = objects
        self._index: dict[int, int] = {}

    def persistent_id(self, obj: Any) -> int | None:
        if not type(obj).__module__.startswith("casadi"):
            return None
        if not isinstance(obj, CASADI_TYPES):
            raise SerializationError(
                f"cannot save a casadi {type(obj).__name__}: a saved graph may hold only"
                f" {', '.join(t.__name__ for t in CASADI_TYPES)}"
            )
        index = self._index.get(id(obj))
        if index is None:
            index = self._index[id(obj)] = len(self._objects)
            self._objects.append(obj)  # keeps obj alive, so its id stays unique during the dump
        return index

    def reducer_override(self, obj: Any) -> Any:
        if isinstance(obj, np.ndarray) and _is_reshaped_view(obj):
            return _reshaped, (obj.base, obj.shape)
        names = _cached_property_names(type(obj))
        state = getattr(obj, "__dict__", None)
        if not names or not isinstance(state, dict) or names.isdisjoint(state):
            return NotImplemented
        reduced = obj.__reduce_ex__(pickle.HIGHEST_PROTOCOL)
        if not isinstance(reduced, tuple) or len(reduced) < 3 or reduced[2] is not state:
            return NotImplemented  # a class with its own reduction decides itself
        kept = {key: value for key, value in state.items() if key not in names}
        return (*reduced[:2], kept, *reduced[3:])

    def dump(self, obj: Any) -> None:
        try:
            super().dump(obj)
        except (pickle.PicklingError, TypeError, AttributeError) as error:
            if isinstance(error, SerializationError):
                raise
            raise SerializationError(f"the object graph cannot be saved: {error}") from error


def _is_reshaped_view(array: np.ndarray) -> bool:
    """True if ``array`` is ``base.reshape(shape)`` of its base array: all of its data, in its order."""
    base = array.base
    return (
        type(array) is np.ndarray and type(base) is np.ndarray and base.dtype == array.dtype and base.size == array.size
        and base.flags.c_contiguous and array.flags.c_contiguous
        and base.__array_interface__["data"][0] == array.__array_interface__["data"][0]
    )


def _reshaped(base: np.ndarray, shape: tuple[int, ...]) -> np.ndarray:
    """``base.reshape(shape)``, a view of ``base`` (what a saved reshaped view is loaded as)."""
    return base.reshape(shape)


class _GraphUnpickler(pickle.Unpickler):
    """An unpickler that takes the CasADi objects from the list loaded before it."""

    def __init__(self, stream: io.BytesIO, objects: list[Any]) -> None:
        super().__init__(stream)
        self._objects = objects

    def persistent_load(self, pid: Any) -> Any:
        if not isinstance(pid, int) or not 0 <= pid < len(self._objects):
            raise pickle.UnpicklingError(f"saved graph refers to CasADi object {pid!r}, which it does not hold")
        return self._objects[pid]


@functools.cache
def _cached_property_names(cls: type) -> frozenset[str]:
    """Instance-dictionary keys under which ``functools.cached_property`` stores values for ``cls``."""
    return frozenset(
        attribute.attrname
        for klass in cls.__mro__
        for attribute in vars(klass).values()
        if isinstance(attribute, functools.cached_property) and attribute.attrname
    )
