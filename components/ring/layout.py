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
torsion). Seed paper eq. (6) prints n = 1 of the cos family only.

Unknowns are ordered block by block, within a block field by field (u, v, w), then by the axial index
a, and fastest by the radial index b: unknown (o, b) with the "outer" index o = (block, field, a) has
position o·k + b, k the radial set size — the order of the Kronecker parts N ⊗ S of the energy.
"""

from __future__ import annotations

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
    """The blocks and index layout of a ring with axial set size ``axial_size``, radial ``radial_size``, n ≤ ``max_wave``."""

    def __init__(self, axial_size: int, radial_size: int, max_wave: int) -> None:
        if not isinstance(max_wave, (int, np.integer)) or isinstance(max_wave, bool) or max_wave < 0:
            raise ModelError(f"the highest circumferential wave number n_max must be an integer ≥ 0, got {max_wave!r}")
        self.axial_size = axial_size
        self.radial_size = radial_size
        self.max_wave = int(max_wave)
        blocks, start = [], 0
        for n in range(self.max_wave + 1):
            for family in FAMILIES:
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
