"""The ring gear: a flexible 3-D elastic thick cylinder (improved-Fourier Rayleigh–Ritz), its reduction, a rigid ring.

Modules, one job each:

    basis        orthonormalised improved-Fourier 1-D sets; Gauss–Legendre rules
    layout       wave blocks (n, family), fields, index order of the Ritz unknowns
    strains      3-D strain–displacement relations in cylindrical coordinates, per block
    energy       pre-integrated, parameter-affine parts of K(p), M(p) (strain, end springs, mass)
    end_springs  the two readings of the end springs' measure (seed eq. 4): area element, or dθ dr̄ as printed
    parameters   the ring parameters (γ, B, E, ν, ρ, K_t, K_a), shared by every ring model
    sites        points, contact lines and patches on the ring
    fields       rows of displacement, rotation and strain at points
    base         geometry, places and ports common to all rings
    elastic      symbolic ports and numeric operators of the elastic rings
    flexible     FlexibleRing, the component
    modes        block-wise numeric modes and static response
    reduction    ReducedRing: modes below a cutoff plus static correction modes, symbolic ΦᵀK(p)Φ
    rigid        RigidRing: six coordinates on the same end springs
    recovery     stress (3-D Hooke, von Mises) and deformation recovery operators
    loads        SurfaceTraction: a traction on a patch (e.g. pressure on the bore)
    spec         RingSpec: the typed, validated ring; build_ring
    config       ring_from_config: the TOML [ring] table read into a RingSpec
"""

from components.ring.config import ring_from_config
from components.ring.flexible import FlexibleRing
from components.ring.loads import SurfaceTraction
from components.ring.modes import BlockModes, lowest_frequencies, ring_modes, static_response
from components.ring.recovery import RingRecovery, across_face_width, toothing_radii
from components.ring.reduction import ReducedRing
from components.ring.rigid import RigidRing
from components.ring.sites import RingSite
from components.ring.spec import MeshLines, RingSpec, build_ring

__all__ = [
    "BlockModes",
    "FlexibleRing",
    "MeshLines",
    "ReducedRing",
    "RigidRing",
    "RingSpec",
    "RingRecovery",
    "RingSite",
    "SurfaceTraction",
    "across_face_width",
    "build_ring",
    "lowest_frequencies",
    "ring_from_config",
    "ring_modes",
    "static_response",
    "toothing_radii",
]
