"""Classification of the modes of an equally spaced planetary stage (Lin & Parker 1999).

With N equally spaced, identical planets every mode is of one of three types:

* rotational (3-D: rotational-axial) — multiplicity 1: the central members rotate about (and move
  along) the axis only; all planets move identically in their own frames;
* translational (3-D: translational-tilting) — multiplicity 2: the central members translate
  laterally (and tilt) only; the planets' motions follow the first circumferential harmonic;
* planet — multiplicity N − 3: the central members do not move; the planets' motions sum to zero in
  the harmonics 0 and ±1.

The test is on the kinetic energy of a mode split by circumferential harmonic: the planets' motions
p_n (in their own frames, planet n at ψ_n) are decomposed as P̂_k = (1/N) Σ_n p_n e^{−jkψ_n}, and by
Parseval their kinetic energy is Σ_k N P̂_kᴴ M_p P̂_k; the central members' axial coordinates (rotation
about z, translation along z) belong to harmonic 0, their lateral ones (x, y translations and tilts)
to harmonic ±1; an elastic central member's coordinates tagged with their circumferential wave number n
(the flexible ring) belong to harmonic 0 if n ≡ 0 (mod N), to ±1 if n ≡ ±1 (Wu & Parker's candidate modes of
an elastic ring in a planetary stage), else to the planet class — a reduced ring, whose static correction modes mix
the waves, splits its mass by wave itself (:class:`HarmonicMassForms`). A mode is rotational if the harmonic-0 class holds all its energy, translational if
harmonic ±1 does, planet if neither holds any (below ``tolerance``). Inside a cluster of repeated
frequencies the shapes are first symmetry-adapted (the harmonic-0 and ±1 energy forms, which commute
with the system's symmetry, are diagonalised within the cluster), since any basis of a repeated
eigenvalue's space is a valid set of shapes; :func:`classify` returns that basis with the types, so that a
drawing or an energy share of a repeated mode is of the shape its type was decided on. A decoupled planet
motion (one no mesh sees) gives N equal frequencies: one rotational, two translational and N − 3 planet
modes, as the theory says.
Sources: Lin & Parker, J. Vib. Acoust. 121:316–321 (1999); Eritenel & Parker, J. Sound Vib.
325:397–420 (2009) for the 3-D names.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Protocol

import numpy as np
import scipy.linalg as la

from components.planetary.stage import PlanetaryStage
from gearsym import ModalResult, Model
from gearsym.modal import with_shapes

ROTATIONAL, TRANSLATIONAL, PLANET, MIXED, RIGID = "rotational", "translational", "planet", "mixed", "rigid-body"
SPATIAL_NAMES = {ROTATIONAL: "rotational-axial", TRANSLATIONAL: "translational-tilting"}


@dataclass(frozen=True)
class ModeType:
    """The type of one mode, its multiplicity and the kinetic-energy shares of the harmonic classes."""

    index: int
    frequency_hz: float
    type: str
    multiplicity: int
    harmonic0_share: float
    harmonic1_share: float


class HarmonicMassForms(Protocol):
    """An elastic central member that splits its mass by circumferential harmonic class (e.g. the reduced ring)."""

    name: str

    def harmonic_mass_forms(self, planets: int) -> tuple[np.ndarray, np.ndarray]:
        """(W0, W1) over the member's own coordinates, in their order."""


def _class_forms(model: Model, M: np.ndarray, central: set[str], planets: Sequence[str],
                 elastic: Sequence[HarmonicMassForms] = ()) -> tuple[np.ndarray, np.ndarray]:
    """Quadratic forms W0, W1 with φᵀW_kφ the kinetic energy of harmonic class k (module docstring)."""
    n = model.size
    W0, W1 = np.zeros((n, n)), np.zeros((n, n))
    coordinates = model.coordinates
    axial = [i for i, c in enumerate(coordinates) if c.owner in central and c.kind in ("translation", "rotation") and c.axis == "z"]
    lateral = [i for i, c in enumerate(coordinates) if c.owner in central and c.kind in ("translation", "rotation") and c.axis in ("x", "y")]
    count = len(planets)
    split = {m.name for m in elastic}
    waves = [(i, c.tags.get("wave")) for i, c in enumerate(coordinates)
             if c.owner in central and c.owner not in split and c.tags.get("wave") is not None]
    if count:
        axial += [i for i, n in waves if n % count == 0]
        lateral += [i for i, n in waves if n % count in (1, count - 1)]
    for selection, W in ((axial, W0), (lateral, W1)):
        if selection:
            W[np.ix_(selection, selection)] = M[np.ix_(selection, selection)]
    for member in elastic:
        rows = [i for i, c in enumerate(coordinates) if c.owner == member.name]
        zero, one = member.harmonic_mass_forms(count)
        W0[np.ix_(rows, rows)] += zero
        W1[np.ix_(rows, rows)] += one
    groups = [[i for i, c in enumerate(coordinates) if c.owner == p] for p in planets]
    if count and all(len(g) == len(groups[0]) for g in groups) and groups[0]:
        Mp = M[np.ix_(groups[0], groups[0])]
        for harmonic, W, scale in ((0, W0, 1.0), (1, W1, 2.0)):
            for a, ga in enumerate(groups):
                for b, gb in enumerate(groups):
                    weight = scale * np.cos(2 * np.pi * harmonic * (a - b) / count) / count
                    W[np.ix_(ga, gb)] += weight * Mp
    return W0, W1


def _clusters(eigenvalues: np.ndarray, tolerance: float) -> list[list[int]]:
    clusters: list[list[int]] = []
    for k, lam in enumerate(eigenvalues):
        if clusters and abs(lam - eigenvalues[clusters[-1][0]]) <= tolerance * max(abs(lam), 1e-300):
            clusters[-1].append(k)
        else:
            clusters.append([k])
    return clusters


def _symmetry_adapted(shapes: np.ndarray, W0: np.ndarray, W1: np.ndarray) -> np.ndarray:
    """A basis of span(shapes) (mass-orthonormal) that diagonalises the harmonic-0, then the harmonic-1 form."""
    _, rotation = la.eigh(shapes.T @ W0 @ shapes)
    adapted = shapes @ rotation
    share0 = np.einsum("ij,ij->j", adapted, W0 @ adapted)
    rest = share0 < 0.5
    if rest.sum() > 1:
        sub = adapted[:, rest]
        _, rotation1 = la.eigh(sub.T @ W1 @ sub)
        adapted[:, rest] = sub @ rotation1
    return adapted


@dataclass(frozen=True)
class Classification:
    """The modes' types and the shapes they belong to: ``shapes`` (coordinates × modes) are the modal analysis's,
    except inside a cluster of repeated frequencies, where they are the symmetry-adapted basis (module docstring)."""

    types: list[ModeType]
    shapes: np.ndarray


def classify(
    model: Model,
    modes: ModalResult,
    central: Sequence[str],
    planets: Sequence[str] = (),
    *,
    elastic: Sequence[HarmonicMassForms] = (),
    spatial: bool = False,
    tolerance: float = 1e-6,
    repeated_tolerance: float = 1e-6,
) -> Classification:
    """Classify every mode; ``central`` names the central members' components, ``planets`` the planets' in ψ order.

    ``elastic``: elastic central members that split their own mass by harmonic class (a reduced ring). Without
    ``planets`` only the central members' motion decides (harmonic classes from their coordinates).
    """
    M = modes.mass_matrix.toarray()
    W0, W1 = _class_forms(model, M, set(central), list(planets), elastic)
    out: list[ModeType | None] = [None] * len(modes)
    adapted_shapes = modes.shapes.copy()
    for cluster in _clusters(modes.eigenvalues, repeated_tolerance):
        shapes = modes.shapes[:, cluster]
        if len(cluster) > 1 and not modes.rigid[cluster[0]]:
            shapes = _symmetry_adapted(shapes, W0, W1)
            adapted_shapes[:, cluster] = shapes
        total = np.einsum("ij,ij->j", shapes, M @ shapes)
        share0 = np.einsum("ij,ij->j", shapes, W0 @ shapes) / total
        share1 = np.einsum("ij,ij->j", shapes, W1 @ shapes) / total
        kinds = []
        for j, k in enumerate(cluster):
            if modes.rigid[k]:
                kinds.append(RIGID)
            elif share1[j] < tolerance and share0[j] > 1 - tolerance and planets:
                kinds.append(ROTATIONAL)
            elif share0[j] < tolerance and share1[j] > 1 - tolerance and planets:
                kinds.append(TRANSLATIONAL)
            elif share0[j] < tolerance and share1[j] < tolerance:
                kinds.append(PLANET)
            elif not planets and share1[j] < tolerance:
                kinds.append(ROTATIONAL)
            elif not planets and share0[j] < tolerance:
                kinds.append(TRANSLATIONAL)
            else:
                kinds.append(MIXED)
        for j, k in enumerate(cluster):
            kind = SPATIAL_NAMES.get(kinds[j], kinds[j]) if spatial else kinds[j]
            multiplicity = kinds.count(kinds[j])
            out[k] = ModeType(k, float(modes.frequencies_hz[k]), kind, multiplicity, float(share0[j]), float(share1[j]))
    return Classification(out, adapted_shapes)  # type: ignore[arg-type]


def classify_modes(model: Model, modes: ModalResult, central: Sequence[str], planets: Sequence[str] = (),
                   **options) -> list[ModeType]:
    """The types of :func:`classify` (``options``: its keyword arguments)."""
    return classify(model, modes, central, planets, **options).types


def classify_stage_modes(stage: PlanetaryStage, model: Model, modes: ModalResult) -> Classification:
    """:func:`classify` of a built stage's modes: its central members, its planets in ψ order, its ring passed as an
    elastic member when it splits its mass by wave (the reduced ring), 3-D names for a spatial stage."""
    elastic = [stage.ring] if hasattr(stage.ring, "harmonic_mass_forms") else []
    return classify(model, modes, stage.central_members, stage.planet_members, elastic=elastic,
                    spatial=stage.spec.spatial)


def classified_stage_modes(stage: PlanetaryStage, model: Model, modes: ModalResult) -> tuple[ModalResult, list[ModeType]]:
    """The stage's modes in the basis their types belong to — repeated clusters symmetry-adapted, their energy
    shares recomputed (:func:`gearsym.modal.with_shapes`) — and the types (:func:`classify_stage_modes`)."""
    classification = classify_stage_modes(stage, model, modes)
    return with_shapes(model, modes, classification.shapes), classification.types
