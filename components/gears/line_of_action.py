"""Lines of action of the meshes of a planetary stage: contact normals and contact points.

Frame. Global axes, z the gear axis; the central member (sun or ring) is centred at the origin, the
planet at a_w (cos ψ, sin ψ, 0), ψ the planet angle (direction from the sun centre to the planet
centre, counterclockwise about +z). t(φ) = (−sin φ, cos φ, 0) is the counterclockwise tangent at φ.

Transverse direction (drive side s = ±1, α = α_wt the operating transverse pressure angle):

    sun–planet (external):   d = s · t(ψ − s α)
    ring–planet (internal):  d = s · t(ψ + s α)

For s = +1 these are Lin & Parker's (1999) directions, d_sp = (−sin(ψ−α), cos(ψ−α), 0) and
d_rp = (−sin(ψ+α), cos(ψ+α), 0) (appendix, δ_sn, δ_rn; docs/validation.md, §1); s = −1 is their
mirror image about the planet's centre line (the other flanks). d is tangent to both base circles; the
moment of a unit force along d about the central member's axis is ẑ·(r × d) = s r_b,central for both
meshes, about the planet's axis −s r_b,planet (sun mesh) and +s r_b,planet (ring mesh).

Deflection and force. δ = n · (u_central(P) − u_planet(P)) (+ transmission error): positive δ
compresses the mesh; the mesh force F = k δ acts on the planet along +n and on the central member
along −n. This is LP99's δ_sn and δ_rn. Pass the central member's port as ``a`` and the planet's as
``b`` to :class:`components.mesh.GearMesh`.

Helical tilt (derivation). An involute helicoid's normal lies in the plane of action (spanned by d
and ẑ) and is perpendicular to its contact lines. Rotating the planet's transverse profile by Δθ
moves its contact point along the transverse line by r_bp Δθ; a helix of hand h (+1 right-handed,
θ increasing with z) twists the profile by Δθ = h z tan β / r_p = h z tan β_b / r_bp. On side s = +1
the loaded planet flank at the sun mesh moves by Δℓ = +h z tan β_b along −d, at the ring mesh along
+d (the two meshes load opposite flanks of the planet); on side s = −1 both signs flip. The contact
line therefore has the direction ẑ ∓ χ tan β_b d, and the unit normal is

    n = cos β_b · d + χ sin β_b · ẑ,      χ = + s h_p  (sun–planet),   χ = − s h_p  (ring–planet)

with h_p the planet's hand (the ring has the planet's hand, the sun the opposite one). So the two
meshes push a planet axially in opposite senses — a single-helical planet carries no net thrust from
its meshes, only a tilting moment — as is well known. The components agree with seed eq. (8) at the
pitch point of unshifted gears: cos β_b sin α_t = sin α_n (radial), cos β_b cos α_t = cos α_n cos β
(tangential), sin β_b = cos α_n sin β (axial). The tests check n against the surface normal of an
explicitly built involute helicoid.

Contact points. The pitch point at axial position z: sun–planet r_ws (cos ψ, sin ψ, z) from the sun
centre, i.e. −r_wp (cos ψ, sin ψ) + z ẑ from the planet centre; ring–planet r_wr (cos ψ, sin ψ) + z ẑ
from the ring centre, +r_wp (cos ψ, sin ψ) + z ẑ from the planet centre (r_w = r_b / cos α_wt). For a
spur mesh any point of the line of action gives the same deflection for rigid bodies; for a helical
mesh the tilts make the position along d matter: ``offset`` moves the point along d (e.g. to the
middle of the active path, :func:`path_offsets`).

Which side carries the load (carrier input torque T_c about +z, ring fixed, sun output — or any
torques balancing on the carrier): s = −sgn(T_c) (:func:`components.gears.phasing.drive_side_for_carrier_torque`).
With s = +1 the carrier's external torque is clockwise, the sun's (load) and the ring's (reaction)
external torques counterclockwise; all meshes are then compressed (δ > 0) at the static equilibrium.
Choosing the wrong side gives tensile static mesh deflections — harmless for a bilateral linear
mesh, wrong with loss of contact.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from components.gears.geometry import Gear, GearPair
from gearsym import ModelError

__all__ = ["MeshGeometry", "mesh_geometry", "mesh_normal", "path_offsets", "transverse_direction"]

KINDS = ("external", "internal")


def _kind(kind: str) -> str:
    if kind not in KINDS:
        raise ModelError(f"mesh kind = {kind!r} breaks the rule kind ∈ {KINDS} (external: sun–planet, internal: ring–planet)")
    return kind


def _sign(name: str, value: int) -> int:
    if value not in (1, -1):
        raise ModelError(f"{name} = {value!r} breaks the rule {name} ∈ {{+1, −1}}")
    return int(value)


def _tangent(angle: float) -> np.ndarray:
    return np.array([-math.sin(angle), math.cos(angle), 0.0])


def transverse_direction(kind: str, planet_angle: float, pressure_angle: float, drive_side: int = 1) -> np.ndarray:
    """d [unit 3-vector]: the transverse line of action, s·t(ψ − sα) (external) or s·t(ψ + sα) (internal).

    ``pressure_angle`` is the operating transverse pressure angle α_wt [rad]. Source: Lin & Parker
    (1999) for s = +1; its mirror image for s = −1 (module docstring).
    """
    kind = _kind(kind)
    s = _sign("drive_side", drive_side)
    if not 0.0 < pressure_angle < math.pi / 2:
        raise ModelError(f"pressure_angle = {pressure_angle:g} rad breaks the rule 0 < α < π/2 (radians)")
    shift = -s * pressure_angle if kind == "external" else s * pressure_angle
    return s * _tangent(planet_angle + shift)


def mesh_normal(
    kind: str,
    planet_angle: float,
    pressure_angle: float,
    base_helix_angle: float = 0.0,
    *,
    drive_side: int = 1,
    planet_hand: int = 1,
) -> np.ndarray:
    """n = cos β_b d + χ sin β_b ẑ, χ = +s h_p (external) or −s h_p (internal): the unit contact normal.

    ``base_helix_angle`` β_b [rad] ≥ 0 (its magnitude); ``planet_hand`` h_p = +1 right-hand, −1 left-hand.
    Derivation: module docstring.
    """
    if not 0.0 <= base_helix_angle < math.pi / 2:
        raise ModelError(f"base_helix_angle = {base_helix_angle:g} rad breaks the rule 0 ≤ β_b < π/2 (radians)")
    s = _sign("drive_side", drive_side)
    hand = _sign("planet_hand", planet_hand)
    d = transverse_direction(kind, planet_angle, pressure_angle, s)
    chi = s * hand if kind == "external" else -s * hand
    return math.cos(base_helix_angle) * d + chi * math.sin(base_helix_angle) * np.array([0.0, 0.0, 1.0])


def path_offsets(pair: GearPair) -> tuple[float, float]:
    """The active path of contact as offsets [m] along d from the pitch point: (low, high), low < 0 < high.

    Sun–planet: d runs from the sun's base tangent point towards the planet's, so the offsets are
    [L − ρ_aP, ρ_aS] − r_ws sin α_wt; ring–planet: d runs from the pitch point towards the planet's
    tangent point, [r_wp sin α_wt − ρ_aP, r_wp sin α_wt − (ρ_aR − L)] (L = a_w sin α_wt). The same for
    both drive sides (mirror images). (low + high)/2 is the middle of the zone of contact.
    """
    start, end = pair.path_of_contact()
    sine = math.sin(pair.operating_pressure_angle)
    if pair.internal:
        pitch = pair.operating_pitch_radius(pair.external_gear) * sine
        return (pitch - end, pitch - start)
    pitch = pair.operating_pitch_radius(pair.first) * sine
    return (start - pitch, end - pitch)


@dataclass(frozen=True)
class MeshGeometry:
    """The line of action and contact point of one mesh of a planetary stage (module docstring).

    kind "external" (sun–planet) or "internal" (ring–planet); planet_angle ψ [rad]; drive_side s;
    planet_hand h_p; normal n and transverse_direction d (unit 3-vectors, global frame);
    contact_point P [m] (central member's centre at the origin, planet centre at a_w e_r(ψ), z = 0);
    central_arm = P − 0 and planet_arm = P − planet_centre [m]; planet_centre [m];
    central_base_radius, planet_base_radius [m]; pressure_angle α_wt, base_helix_angle β_b [rad].
    """

    kind: str
    planet_angle: float
    drive_side: int
    planet_hand: int
    normal: np.ndarray
    transverse_direction: np.ndarray
    contact_point: np.ndarray
    planet_centre: np.ndarray
    central_base_radius: float
    planet_base_radius: float
    pressure_angle: float
    base_helix_angle: float

    @property
    def central_arm(self) -> np.ndarray:
        """P relative to the central member's centre [m]."""
        return self.contact_point.copy()

    @property
    def planet_arm(self) -> np.ndarray:
        """P relative to the planet's centre [m]."""
        return self.contact_point - self.planet_centre


def mesh_geometry(
    pair: GearPair, planet_angle: float, *, drive_side: int = 1, axial_position: float = 0.0, offset: float = 0.0
) -> MeshGeometry:
    """The :class:`MeshGeometry` of ``pair`` = GearPair(central, planet) for the planet at ψ.

    ``axial_position`` z [m] of the contact point (e.g. the mid-face of the mesh relative to the
    members' centres); ``offset`` [m] moves it along d from the pitch point (0: the pitch point, the
    paper's choice; (sum of :func:`path_offsets`)/2: the middle of the zone of contact).
    """
    if pair.internal and pair.first is not pair.internal_gear:
        raise ModelError("mesh_geometry: pass GearPair(ring, planet) with the ring first")
    planet: Gear = pair.external_gear if pair.internal else pair.second
    central: Gear = pair.internal_gear if pair.internal else pair.first
    s = _sign("drive_side", drive_side)
    alpha = pair.operating_pressure_angle
    beta_b = pair.base_helix_angle
    d = transverse_direction(pair.kind, planet_angle, alpha, s)
    n = mesh_normal(pair.kind, planet_angle, alpha, beta_b, drive_side=s, planet_hand=planet.hand)
    radial = np.array([math.cos(planet_angle), math.sin(planet_angle), 0.0])
    r_w = pair.operating_pitch_radius(central)
    point = r_w * radial + np.array([0.0, 0.0, float(axial_position)]) + float(offset) * d
    return MeshGeometry(
        kind=pair.kind,
        planet_angle=float(planet_angle),
        drive_side=s,
        planet_hand=planet.hand,
        normal=n,
        transverse_direction=d,
        contact_point=point,
        planet_centre=pair.operating_centre_distance * radial,
        central_base_radius=central.base_radius,
        planet_base_radius=planet.base_radius,
        pressure_angle=alpha,
        base_helix_angle=beta_b,
    )
