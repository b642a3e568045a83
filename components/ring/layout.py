"""The ring's Ritz unknowns: circumferential wave blocks (n, family), fields u, v, w, tensor indices (a, b).

Displacements (x axial, θ circumferential, r radial; u, v, w along x, θ, r) in block (n, family):

    cos family:  u = U(ζ, t) cos nθ,     v = V(ζ, t) sin nθ,    w = W(ζ, t) cos nθ
    sin family:  u = −U(ζ, t) sin nθ,    v = V(ζ, t) cos nθ,    w = −W(ζ, t) sin nθ

with U = Σ_ab U_ab φ_a(ζ) ψ_b(t) (ζ = x/B, t = r̄/h; φ, ψ the orthonormal axial and radial sets) and
likewise V, W. The sin family is the cos family turned by π/2n about the axis, so for n ≥ 1 both have
identical matrices (degenerate pairs; docs/derivations.md, §Circumferential waves) and u, w always
share the "normal" angular function N(θ) and v the "shear" one S(θ), with ∂N/∂θ = −n S and
∂S/∂θ = n N in both families. At n = 0 the unknowns that multiply sin 0 carry neither mass nor
stiffness and are left out: V in the cos family, U and W in the sin family (which is then pure
torsion).

Which waves and families are kept is a choice of the layout: by default n = 0 … n_max in both
families; seed paper eq. (6) prints n = 1 of the cos family only (``waves=(1,)``, ``families=("cos",)``).
A subset is exact for what it keeps: the energies decouple in (n, family), so the blocks kept have the
same matrices as in the full layout, and a field outside them (e.g. the ring's rigid translation along y,
in the sin family of n = 1, or its rotation about the axis, n = 0) is simply not representable — the
ring is then held in those directions as if infinitely stiff.

Unknowns are ordered block by block, within a block field by field (u, v, w), then by the axial index
a, and fastest by the radial index b: unknown (o, b) with the "outer" index o = (block, field, a) has
position o·k + b, k the radial set size — the order of the Kronecker parts N ⊗ S of the energy.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from gearsym import ModelError

FIELDS = ("u", "v", "w")
#: The angular function a field uses: "normal" N(θ) for u and w, "shear" S(θ) for v.
ANGULAR = {"u": "normal", "v": "shear", "w": "normal"}
FAMILIES = ("cos", "sin")


@dataclass(frozen=True)
class WaveBlock:
    """One circumferential wave block: wave number n, family, the fields it carries, its first outer index."""

    wave: int
    family: str
    fields: tuple[str, ...]
    start: int

    def angular(self, kind: str, theta: np.ndarray, derivative: int = 0) -> np.ndarray:
        """N(θ) or S(θ) (``kind`` "normal"/"shear") of this block, or its θ-derivative, at angles ``theta``."""
        n = self.wave
        theta = np.asarray(theta, dtype=float)
        if derivative:
            other = "shear" if kind == "normal" else "normal"
            return (-n if kind == "normal" else n) * self.angular(other, theta)
        if self.family == "cos":
            return np.cos(n * theta) if kind == "normal" else np.sin(n * theta)
        return -np.sin(n * theta) if kind == "normal" else np.cos(n * theta)

    def angular_integral(self, kind: str) -> float:
        """∫₀^2π N² dθ or ∫₀^2π S² dθ: π for n ≥ 1; 2π or 0 at n = 0."""
        if self.wave > 0:
            return np.pi
        carries_cos = (self.family == "cos") == (kind == "normal")
        return 2 * np.pi if carries_cos else 0.0


class RingLayout:
    """The blocks and index layout of a ring with axial set size ``axial_size`` and radial ``radial_size``.

    The circumferential waves are n = 0 … ``max_wave`` or the given ``waves`` (distinct integers ≥ 0, in
    ascending order; give one of the two), each in the ``families`` kept ("cos", "sin" or both, in that
    order). ``max_wave`` is afterwards the highest wave kept (it sets the resolution of averages along a
    site, :mod:`components.ring.sites`).
    """

    def __init__(
        self,
        axial_size: int,
        radial_size: int,
        max_wave: int | None = None,
        *,
        waves: Sequence[int] | None = None,
        families: Sequence[str] = FAMILIES,
    ) -> None:
        waves = checked_waves(max_wave, waves)
        families = checked_families(families)
        self.axial_size = axial_size
        self.radial_size = radial_size
        #: The circumferential wave numbers kept, ascending.
        self.waves: tuple[int, ...] = waves
        #: The families kept, in the order of :data:`FAMILIES`.
        self.families: tuple[str, ...] = families
        self.max_wave = waves[-1]
        blocks, start = [], 0
        for n in waves:
            for family in families:
                if n == 0:
                    fields = ("u", "w") if family == "cos" else ("v",)
                else:
                    fields = FIELDS
                blocks.append(WaveBlock(n, family, fields, start))
                start += len(fields) * axial_size
        self.blocks: tuple[WaveBlock, ...] = tuple(blocks)
        #: Number of outer indices o = (block, field, a).
        self.outer_size = start
        #: Number of unknowns, outer_size × radial_size.
        self.size = start * radial_size

    def outer_indices(self, block: WaveBlock, field: str) -> np.ndarray:
        """Outer indices o of (block, field, a) for a = 0 … axial_size − 1 (empty if the block lacks the field)."""
        if field not in block.fields:
            return np.zeros(0, dtype=int)
        first = block.start + block.fields.index(field) * self.axial_size
        return np.arange(first, first + self.axial_size)

    def block_slices(self) -> list[slice]:
        """For each block, the slice of its unknowns (contiguous)."""
        k = self.radial_size
        return [slice(b.start * k, (b.start + len(b.fields) * self.axial_size) * k) for b in self.blocks]

    def labels(self) -> list[tuple[WaveBlock, str, int, int]]:
        """(block, field, a, b) of every unknown, in order."""
        return [
            (block, field, a, b)
            for block in self.blocks
            for field in block.fields
            for a in range(self.axial_size)
            for b in range(self.radial_size)
        ]


def _is_integer(value: object) -> bool:
    return isinstance(value, (int, np.integer)) and not isinstance(value, bool)


def checked_waves(max_wave: int | None, waves: Sequence[int] | None) -> tuple[int, ...]:
    """The wave numbers of a layout from exactly one of ``max_wave`` (n = 0 … n_max) or ``waves``."""
    if max_wave is not None and waves is not None:
        raise ModelError(f"give the circumferential waves as max_wave or as waves, not both (got max_wave = {max_wave!r}, "
                         f"waves = {waves!r})")
    if waves is None:
        if not _is_integer(max_wave) or max_wave < 0:
            raise ModelError(f"the highest circumferential wave number n_max must be an integer ≥ 0, got {max_wave!r}")
        return tuple(range(int(max_wave) + 1))
    waves = tuple(waves) if isinstance(waves, (list, tuple)) else waves
    if not isinstance(waves, tuple) or not waves or not all(_is_integer(n) and n >= 0 for n in waves):
        raise ModelError(f"waves must be a non-empty list of integers ≥ 0 (circumferential wave numbers), got {waves!r}")
    if any(b <= a for a, b in zip(waves, waves[1:])):
        raise ModelError(f"waves must be distinct and in ascending order, got {list(waves)}")
    return tuple(int(n) for n in waves)


def checked_families(families: Sequence[str]) -> tuple[str, ...]:
    """The families of a layout: a non-empty selection of :data:`FAMILIES`, in that order."""
    families = tuple(families) if isinstance(families, (list, tuple)) else families
    if not isinstance(families, tuple) or not families or any(f not in FAMILIES for f in families) \
            or len(set(families)) != len(families):
        raise ModelError(f"families must be a non-empty selection of {list(FAMILIES)} without repeats, got {families!r}")
    return tuple(f for f in FAMILIES if f in families)
