"""Target natural frequencies and their pairing with the modes of a model.

A :class:`FrequencyTarget` is a measured (or finite-element) natural frequency, optionally with a label (a mode
type that the caller's classifier gives the model's modes too), its order among the targets of that label, a
weight, or a mode-shape vector on named coordinates.

The model's elastic modes are grouped into **clusters** (:func:`mode_clusters`): the modes of one repeated
eigenvalue (ascending eigenvalues chained while each is within :data:`gearsym.sensitivity.REPEATED_RELATIVE_TOLERANCE`
of the previous one, relative to the larger), further split
by label when labels are given. A cluster's frequency is f̄ = √λ̄ / 2π with λ̄ the mean eigenvalue of its repeated
eigenvalue's modes, which stays smooth where the modes of a repeated eigenvalue do not (see
:mod:`gearsym.sensitivity`). Targets pair with clusters, one target per cluster (:func:`pair_targets`):

* **by label and order**: the k-th target of a label (by ascending frequency, or its stated ``order``) with the
  k-th cluster of that label by ascending frequency; an unlabelled target counts the distinct frequencies
  (repeated-eigenvalue clusters) of all labels;
* **by MAC** when every target has a shape: the assignment that maximises the sum of the modal assurance
  criteria (Allemang & Brown, "A correlation coefficient for modal vector analysis", Proc. 1st IMAC, 110–116,
  1982), MAC = (φ_aᵀφ_m)² / (φ_aᵀφ_a · φ_mᵀφ_m) on the target's coordinates, solved as a linear assignment
  (Hungarian method, :func:`scipy.optimize.linear_sum_assignment`) within each label. For a repeated eigenvalue
  the MAC is taken with its whole space, ‖Pφ_a‖² / ‖φ_a‖² with P the orthogonal projector on the span of the
  cluster's shapes on those coordinates: a basis-independent measure that reduces to Allemang & Brown's for one
  mode.

Pairing by type and order or by shape rather than by global order is what keeps a fit working through mode
crossings: the pairs are formed anew at every evaluation.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field

import numpy as np
import scipy.linalg as la
from scipy.optimize import linear_sum_assignment

from gearsym.errors import AnalysisError, ModelError
from gearsym.modal import ModalResult
from gearsym.model import Model
from gearsym.sensitivity import REPEATED_RELATIVE_TOLERANCE


@dataclass(frozen=True)
class FrequencyTarget:
    """A target natural frequency [Hz] with an optional label, order (1-based, within its label), weight and shape.

    Rules: frequency_hz > 0 and finite; weight > 0 (it multiplies the squared residual); order ≥ 1; a shape is a
    non-zero vector of finite numbers on named coordinates and excludes an order. ``name`` says where the target
    came from in messages (e.g. ``target[3]``).
    """

    frequency_hz: float
    label: str | None = None
    order: int | None = None
    weight: float = 1.0
    shape: Mapping[str, float] | None = field(default=None, hash=False)
    name: str = "target"

    def __post_init__(self) -> None:
        f = self.frequency_hz
        if isinstance(f, bool) or not isinstance(f, (int, float)) or not math.isfinite(f) or f <= 0:
            raise ModelError(f"{self.name}.frequency_hz = {f!r}: a target frequency must be a finite number > 0 Hz")
        w = self.weight
        if isinstance(w, bool) or not isinstance(w, (int, float)) or not math.isfinite(w) or w <= 0:
            raise ModelError(f"{self.name}.weight = {w!r}: a weight must be a finite number > 0")
        if self.order is not None and (isinstance(self.order, bool) or not isinstance(self.order, int) or self.order < 1):
            raise ModelError(f"{self.name}.order = {self.order!r}: an order is an integer ≥ 1")
        if self.shape is not None:
            if self.order is not None:
                raise ModelError(f"{self.name}: give an order or a shape, not both (a shape is paired by MAC)")
            values = list(self.shape.values())
            if not values or not all(isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v) for v in values):
                raise ModelError(f"{self.name}.shape: a shape is a table of finite numbers on named coordinates")
            if not any(values):
                raise ModelError(f"{self.name}.shape: the shape vector is zero")


@dataclass(frozen=True)
class ModeCluster:
    """Modes of a model that a target pairs with as one: ``modes`` (of ``label``) within ``repeated``, the modes
    of their repeated eigenvalue; ``frequency_hz`` = √(mean eigenvalue of ``repeated``) / 2π."""

    modes: tuple[int, ...]
    repeated: tuple[int, ...]
    label: str | None
    frequency_hz: float

    @property
    def multiplicity(self) -> int:
        """Number of modes of the cluster."""
        return len(self.modes)


@dataclass(frozen=True)
class Pair:
    """A target (index into the targets) and the cluster it pairs with; ``mac`` when paired by shape."""

    target: int
    cluster: ModeCluster
    mac: float | None = None


def check_targets(targets: Sequence[FrequencyTarget]) -> None:
    """Rules across targets: a shape on every target or on none; within a label, an order on every target or on
    none, and no order twice. Raises :class:`ModelError` naming the target."""
    with_shape = [t for t in targets if t.shape is not None]
    if with_shape and len(with_shape) != len(targets):
        missing = next(t for t in targets if t.shape is None)
        raise ModelError(f"{missing.name}: give a shape to every target (paired by MAC) or to none")
    groups: dict[str | None, list[FrequencyTarget]] = {}
    for target in targets:
        groups.setdefault(target.label, []).append(target)
    for label, members in groups.items():
        ordered = [t for t in members if t.order is not None]
        if ordered and len(ordered) != len(members):
            missing = next(t for t in members if t.order is None)
            what = "without a type" if label is None else f"of type {label!r}"
            raise ModelError(f"{missing.name}: give an order to every target {what} or to none")
        seen: dict[int, str] = {}
        for target in ordered:
            if target.order in seen:
                raise ModelError(f"{target.name}: order {target.order} is already {seen[target.order]}'s")
            seen[target.order] = target.name


def mode_clusters(modes: ModalResult, labels: Sequence[str] | None = None) -> list[ModeCluster]:
    """The clusters of the elastic (non-rigid) modes, in ascending frequency (module docstring)."""
    lam = modes.eigenvalues
    elastic = [k for k in range(len(modes)) if not modes.rigid[k]]
    repeated: list[list[int]] = []
    for k in elastic:
        if repeated and lam[k] - lam[repeated[-1][-1]] <= REPEATED_RELATIVE_TOLERANCE * abs(lam[k]):
            repeated[-1].append(k)
        else:
            repeated.append([k])
    out = []
    for group in repeated:
        frequency = math.sqrt(float(np.mean(lam[group]))) / (2 * math.pi)
        if labels is None:
            out.append(ModeCluster(tuple(group), tuple(group), None, frequency))
            continue
        for label in dict.fromkeys(labels[k] for k in group):
            members = tuple(k for k in group if labels[k] == label)
            out.append(ModeCluster(members, tuple(group), label, frequency))
    return out


def shape_vectors(model: Model, targets: Sequence[FrequencyTarget]) -> list[tuple[np.ndarray, np.ndarray]]:
    """(coordinate indices, values) of each target's shape; unknown coordinates are named."""
    out = []
    for target in targets:
        if target.shape is None:
            raise ModelError(f"{target.name}: give a shape to every target (paired by MAC) or to none")
        indices = []
        for coordinate in target.shape:
            try:
                indices.append(model.coordinate_index(coordinate))
            except ModelError as error:
                raise ModelError(f"{target.name}.shape: {error}") from None
        out.append((np.array(indices), np.array([float(v) for v in target.shape.values()])))
    return out


def modal_assurance(reference: np.ndarray, shapes: np.ndarray) -> float:
    """MAC of a vector with the span of the columns of ``shapes`` (module docstring; one column: Allemang & Brown)."""
    norm = float(reference @ reference)
    if shapes.ndim == 1:
        shapes = shapes[:, None]
    basis = la.orth(shapes)
    if basis.shape[1] == 0 or norm == 0.0:
        return 0.0
    return float(np.sum((basis.T @ reference) ** 2) / norm)


def pair_targets(
    targets: Sequence[FrequencyTarget],
    modes: ModalResult,
    labels: Sequence[str] | None = None,
    shapes: Sequence[tuple[np.ndarray, np.ndarray]] | None = None,
) -> list[Pair]:
    """Pair every target with one cluster of ``modes`` (module docstring); ``labels``: one per mode.

    ``shapes``: from :func:`shape_vectors` when the targets are paired by MAC. The targets must pass
    :func:`check_targets`. Raises :class:`AnalysisError` naming the target when a label has no mode, a label has
    fewer clusters than its targets need, or two targets would share modes.
    """
    if any(t.label is not None for t in targets) and labels is None:
        named = next(t for t in targets if t.label is not None)
        raise AnalysisError(f"{named.name} has type {named.label!r}, but no mode classifier labels the model's modes")
    clusters = mode_clusters(modes, labels)
    distinct = mode_clusters(modes)
    if labels is not None:  # an unlabelled target's cluster reports the labels of its modes
        distinct = [ModeCluster(c.modes, c.repeated, "+".join(dict.fromkeys(labels[k] for k in c.modes)), c.frequency_hz)
                    for c in distinct]
    known = sorted({c.label for c in clusters if c.label is not None})
    groups: dict[str | None, list[int]] = {}
    for i, target in enumerate(targets):
        groups.setdefault(target.label, []).append(i)
    pairs: list[Pair] = []
    for label, members in groups.items():
        candidates = distinct if label is None else [c for c in clusters if c.label == label]
        if not candidates:
            raise AnalysisError(f"{targets[members[0]].name}: no mode has type {label!r}; the model's types are {known}")
        if shapes is not None:
            pairs += _pair_by_shape(targets, members, candidates, modes, shapes)
        else:
            pairs += _pair_by_order(targets, members, candidates, label)
    _check_disjoint(pairs, targets)
    return sorted(pairs, key=lambda p: p.target)


def _pair_by_order(targets: Sequence[FrequencyTarget], members: list[int], candidates: list[ModeCluster],
                   label: str | None) -> list[Pair]:
    explicit = [i for i in members if targets[i].order is not None]
    ordered = members if explicit else sorted(members, key=lambda i: targets[i].frequency_hz)
    orders = {i: targets[i].order for i in members} if explicit else {i: k + 1 for k, i in enumerate(ordered)}
    what = "distinct natural frequencies" if label is None else f"clusters of type {label!r}"
    pairs = []
    for i in ordered:
        if orders[i] > len(candidates):
            raise AnalysisError(f"{targets[i].name}: order {orders[i]} but the model has only {len(candidates)} {what}")
        pairs.append(Pair(i, candidates[orders[i] - 1]))
    return pairs


def _pair_by_shape(targets: Sequence[FrequencyTarget], members: list[int], candidates: list[ModeCluster],
                   modes: ModalResult, shapes: Sequence[tuple[np.ndarray, np.ndarray]]) -> list[Pair]:
    if len(candidates) < len(members):
        raise AnalysisError(f"{targets[members[0]].name}: {len(members)} targets of type {targets[members[0]].label!r}"
                            f" but the model has only {len(candidates)} clusters of it")
    mac = np.zeros((len(members), len(candidates)))
    for row, i in enumerate(members):
        indices, vector = shapes[i]
        for column, cluster in enumerate(candidates):
            mac[row, column] = modal_assurance(vector, modes.shapes[np.ix_(indices, list(cluster.repeated))])
    rows, columns = linear_sum_assignment(-mac)
    return [Pair(members[r], candidates[c], float(mac[r, c])) for r, c in zip(rows, columns)]


def _check_disjoint(pairs: list[Pair], targets: Sequence[FrequencyTarget]) -> None:
    owner: dict[int, int] = {}
    for pair in pairs:
        for k in pair.cluster.modes:
            if k in owner:
                raise AnalysisError(f"{targets[owner[k]].name} and {targets[pair.target].name} pair with the same mode"
                                    f" ({pair.cluster.frequency_hz:.6g} Hz): one target per mode")
            owner[k] = pair.target
