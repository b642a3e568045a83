"""Planet spacing, the assembly condition and the mesh phases of a planetary stage.

Axes and angles. z is the common gear axis; angles are measured counterclockwise about +z from the
global x axis. Planet n (n = 1 … N) sits at ψ_n = 2π(n−1)/N: the direction from the sun centre to
the planet centre.

Phase convention. Every mesh runs through the same periodic mesh cycle of period T_m = 1/f_m. Its
*cycle position* at time t is φ(t) = f_m t + γ (mod 1): the fraction of a mesh period completed since
a tooth pair last entered contact at the start of the active path of contact (so the
stiffness and transmission-error models of :mod:`components.gears.stiffness` read
k(t) = K(f_m t + γ), i.e. k_n(t) = k_ref(t + γ_n T_m): a mesh with phase γ runs γ T_m *ahead* of the
reference mesh). The reference is the sun–planet mesh of planet 1: γ_s1 = 0. Phases are reported
in [0, 1). For helical gears the cycle position is that of the mid-face transverse section (the
paper's contact point at x = B/2); the ring-to-sun phase does not depend on the section chosen, since
the planet's twist shifts both of its meshes alike.

Sense of rotation. σ = sgn(ω_s − ω_c), the sense of the sun's rotation relative to the carrier about
+z (:func:`sun_rotation_sense`); the ring turns the other way relative to the carrier, and the planet
too (ω_p − ω_c = −(z_s/z_p)(ω_s − ω_c)).

Planet-to-planet phases (derivation). In the carrier frame the sun's tooth pattern turns at
ω_s − ω_c. A mesh's cycle position depends only on the position of the central gear's teeth
relative to the planet's centre line, φ_sn = σ z_s (θ_s − ψ_n)/2π + const, θ_s the sun's angle
relative to the carrier. So mesh n is mesh 1 shifted by the time it takes the pattern to turn
through ψ_n:

    γ_sn = frac(−σ z_s ψ_n / 2π),        γ_rn = frac(γ_rs + σ z_r ψ_n / 2π)

With σ = −1 these are Parker & Lin's (2004) γ_sn = frac(z_s ψ_n/2π), γ_rn = −frac(z_r ψ_n/2π)
(docs/validation.md, §7): for this project's stage (z_s 29, z_r 91, N 5) both sequences are
0, 0.8, 0.6, 0.4, 0.2. With σ = +1 they read 0, 0.2, 0.4, 0.6, 0.8 — the same phasing seen from the
other side (mirror image). σ = −1 is what the Lin & Parker (1999) mesh orientation (drive side s = +1
of :mod:`components.gears.line_of_action`) implies for a ring-fixed stage driven at the carrier: the
carrier then turns clockwise and the sun, faster, clockwise too. When z_s + z_r is a multiple of N
(the assembly condition) γ_rn − γ_rs ≡ γ_sn (mod 1): the ring meshes are phased like the sun meshes.

Ring-to-sun phase γ_rs at one planet (derivation, drive side s = +1, planet turning relative to the
carrier with σ_p = −σ). On the planet's base circle (radius r_bp, base pitch p_b), a flank whose
involute starts at polar angle φ₀ meets a tangent line touching the base circle at τ at the distance
r_bp |φ₀ − τ| from the tangent point. In the planet's frame, with the sun on the −x side, the
sun–planet line of action touches the planet's base circle at τ_s = π − α_ws and the ring–planet line
at τ_r = α_wr (α_w the operating transverse pressure angles). On side s = +1 the sun loads the
planet flanks that face counterclockwise (involutes starting at c + θ_b/2 for a tooth centred at c),
the ring the flanks that face clockwise (starting at c − θ_b/2), θ_b = s_bp/r_bp the planet's base
tooth thickness angle. Measured from the planet's tangent point, the contact points are then at
ℓ_s = r_bp (c + θ_b/2 − τ_s) towards the sun and ℓ_r = r_bp (τ_r − c + θ_b/2) towards the ring's pitch
point (mod p_b); as the planet turns, both move at r_bp ω_p, ℓ_s with σ_p and ℓ_r against it. A pair
enters at the sun's tip (ℓ = a_ws sin α_ws − ρ_aS) and at the planet's tip on the ring side
(ℓ = ρ_aP) when σ_p = +1; at the planet's tip (ρ_aP) and at the ring's tip (ρ_aR − a_wr sin α_wr) when
σ_p = −1. The cycle positions φ_s = σ_p (ℓ_s − ℓ_s,entry)/p_b, φ_r = −σ_p (ℓ_r − ℓ_r,entry)/p_b give,
independent of c,

    σ_p = +1:  γ_rs = frac([r_bp (π − α_ws − α_wr) − s_bp + (a_ws sin α_ws − ρ_aS) + ρ_aP] / p_b)
    σ_p = −1:  γ_rs = frac([s_bp − r_bp (π − α_ws − α_wr) − ρ_aP − (ρ_aR − a_wr sin α_wr)] / p_b)

with ρ_a = √(r_a² − r_b²). Drive side s = −1 is the mirror image about the planet's centre line, which
also reverses the rotation: γ_rs(s, σ_p) = γ_rs(+1, s σ_p). This is the construction of Parker & Lin
(2004, eqs. 13–21; docs/derivations.md, §Mesh phases): the string r_bp tan α_ws + r_bp(π − α_ws − α_wr)
+ r_bp tan α_wr wrapped around the planet from pitch point to pitch point, less the base tooth
thickness t_b, compared with the base pitch. The tests check it against a flank-by-flank construction
(explicit involute curves intersected with the lines of action).

Mode excitation (Parker 2000, J. Sound Vib. 236:561; Ambarisha & Parker 2006; docs/validation.md, §7):
at mesh harmonic l, l z_s/N integer → only rotational modes are excited; (l z_s ± 1)/N integer → only
translational; otherwise (N ≥ 4) only planet modes (:func:`excited_mode_type`).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from components.gears.geometry import GearPair
from gearsym import ConfigError, ModelError

__all__ = [
    "MeshPhases",
    "check_assembly",
    "drive_side_for_carrier_torque",
    "excited_mode_type",
    "excited_mode_types_from_phases",
    "mesh_phases",
    "planet_angles",
    "ring_planet_phases",
    "ring_to_sun_phase",
    "sun_planet_phases",
    "sun_rotation_sense",
]

MODE_TYPES = ("rotational", "translational", "planet")


def _count(name: str, value: int, minimum: int, error: type[Exception] = ModelError) -> int:
    if isinstance(value, bool) or not float(value).is_integer():
        raise error(f"{name} = {value!r} breaks the rule: {name} is an integer")
    value = int(value)
    if value < minimum:
        raise error(f"{name} = {value} breaks the rule {name} ≥ {minimum}")
    return value


def _sense(name: str, value: int) -> int:
    if value not in (1, -1):
        raise ModelError(f"{name} = {value!r} breaks the rule {name} ∈ {{+1, −1}}")
    return int(value)


def _frac(values: np.ndarray) -> np.ndarray:
    """x − ⌊x⌋ in [0, 1), with values within 1e-10 of an integer snapped to 0."""
    values = np.asarray(values, dtype=float)
    result = values - np.floor(values)
    result[np.isclose(result, 0.0, atol=1e-10) | np.isclose(result, 1.0, rtol=0.0, atol=1e-10)] = 0.0
    return result


# --------------------------------------------------------------------------------- spacing, assembly
def planet_angles(n_planets: int) -> np.ndarray:
    """ψ_n = 2π(n−1)/N [rad], n = 1 … N: equally spaced planets, counterclockwise about +z."""
    n = _count("n_planets", n_planets, 1)
    return 2.0 * np.pi * np.arange(n) / n


def check_assembly(
    z_sun: int,
    z_ring: int,
    n_planets: int,
    z_planet: int | None = None,
    *,
    sun_planet: GearPair | None = None,
    ring_planet: GearPair | None = None,
    relative_tolerance: float = 1e-9,
) -> None:
    """Raise :class:`gearsym.ConfigError` unless N planets can be equally spaced in this stage.

    Rules, each named in the message with its values:

    * equal spacing: (z_s + z_r)/N is an integer (a planet moved by 2π/N about the sun meets the sun
      and the ring teeth in the same position only then);
    * coaxiality: with both pairs given, a_w(sun–planet) = a_w(ring–planet) (relative tolerance);
      otherwise (no profile shift assumed) z_r − z_s = 2 z_p;
    * neighbouring planets clear each other (pairs given): 2 a_w sin(π/N) > d_a(planet).

    Source: the standard assembly conditions of simple planetary gear sets (e.g. Müller, *Epicyclic
    Drive Trains*, 1982; Parker & Lin 2004 for the phasing they imply).
    """
    z_sun = _count("z_sun", z_sun, 1, ConfigError)
    z_ring = _count("z_ring", z_ring, 1, ConfigError)
    n = _count("n_planets", n_planets, 1, ConfigError)
    if (z_sun + z_ring) % n:
        raise ConfigError(
            f"tooth counts do not assemble with {n} equally spaced planets: the rule (z_sun + z_ring)/n_planets"
            f" integer is broken, ({z_sun} + {z_ring})/{n} = {(z_sun + z_ring) / n:g}"
        )
    if sun_planet is not None and ring_planet is not None:
        a_s, a_r = sun_planet.operating_centre_distance, ring_planet.operating_centre_distance
        if abs(a_s - a_r) > relative_tolerance * max(a_s, a_r):
            raise ConfigError(
                "the planets cannot be coaxial with sun and ring: the rule a_w(sun–planet) = a_w(ring–planet)"
                f" is broken, {a_s * 1e3:.6f} mm ≠ {a_r * 1e3:.6f} mm (check z_planet and the profile shifts)"
            )
        planet = sun_planet.second
        clearance = 2.0 * a_s * math.sin(math.pi / n) if n > 1 else math.inf
        if not clearance > 2.0 * planet.tip_radius:
            raise ConfigError(
                f"{n} planets do not fit: the rule 2 a_w sin(π/N) > d_a(planet) is broken,"
                f" {clearance * 1e3:.4f} mm ≤ {2e3 * planet.tip_radius:.4f} mm"
            )
    elif z_planet is not None:
        z_planet = _count("z_planet", z_planet, 1, ConfigError)
        if z_ring - z_sun != 2 * z_planet:
            raise ConfigError(
                "the planets cannot be coaxial with sun and ring (no profile shift): the rule"
                f" z_ring − z_sun = 2 z_planet is broken, {z_ring} − {z_sun} = {z_ring - z_sun} ≠ 2·{z_planet}"
            )


# ------------------------------------------------------------------------------- senses and sides
def sun_rotation_sense(z_sun: int, z_ring: int, carrier_speed: float, ring_speed: float = 0.0) -> int:
    """σ = sgn(ω_s − ω_c): the sense (about +z) of the sun's rotation relative to the carrier.

    Willis: ω_s − ω_c = −(z_r/z_s)(ω_r − ω_c); with the ring fixed, σ = sgn(ω_c). Speeds in rad/s
    (any consistent unit), signed about +z. ModelError if the sun does not turn relative to the carrier.
    """
    z_sun = _count("z_sun", z_sun, 1)
    z_ring = _count("z_ring", z_ring, 1)
    relative = -(z_ring / z_sun) * (float(ring_speed) - float(carrier_speed))
    if relative == 0.0:
        raise ModelError("sun_rotation_sense: ring_speed = carrier_speed: the gears do not turn relative to the carrier")
    return 1 if relative > 0 else -1


def drive_side_for_carrier_torque(carrier_torque: float) -> int:
    """The loaded drive side s for an external torque T_c [N·m] (about +z) on the carrier.

    s = −sgn(T_c). With the ring held (it reacts) and the sun loaded (output) — or any case where the
    carrier's external torque balances those on sun and ring — side s = +1 of
    :mod:`components.gears.line_of_action` (the Lin & Parker 1999 orientation) is compressed when the
    carrier's external torque is clockwise (T_c < 0): the planets then press on the sun's and the
    ring's flanks with forces along +d (counterclockwise on the planet), and the external torques on
    sun and ring are counterclockwise. (A stage driven at the carrier turns with its torque:
    T_c < 0 ⇒ ω_c < 0 ⇒ σ = −1 for a fixed ring.)
    """
    torque = float(carrier_torque)
    if torque == 0.0 or not math.isfinite(torque):
        raise ModelError(f"carrier_torque = {carrier_torque!r}: a finite non-zero torque selects the drive side")
    return -1 if torque > 0 else 1


# ----------------------------------------------------------------------------------------- phases
def sun_planet_phases(z_sun: int, angles: Sequence[float] | np.ndarray, sun_rotation: int) -> np.ndarray:
    """γ_sn = frac(−σ z_s ψ_n / 2π) ∈ [0, 1): sun–planet mesh phases relative to the planet at ψ = 0.

    ``angles`` are the planet angles ψ_n [rad]; ``sun_rotation`` is σ (module docstring). With
    σ = −1 this is Parker & Lin's (2004) γ_sn = frac(z_s ψ_n/2π).
    """
    z_sun = _count("z_sun", z_sun, 1)
    sigma = _sense("sun_rotation", sun_rotation)
    psi = np.asarray(angles, dtype=float)
    return _frac(np.round(-sigma * z_sun * psi / (2 * np.pi), 12))


def ring_planet_phases(
    z_ring: int, angles: Sequence[float] | np.ndarray, sun_rotation: int, ring_to_sun: float = 0.0
) -> np.ndarray:
    """γ_rn = frac(γ_rs + σ z_r ψ_n / 2π) ∈ [0, 1): ring–planet mesh phases.

    Relative to the sun–planet mesh of the planet at ψ = 0 when ``ring_to_sun`` = γ_rs
    (:func:`ring_to_sun_phase`); relative to the ring mesh of that planet when it is 0. With σ = −1
    and γ_rs = 0 this is Parker & Lin's (2004) γ_rn = −frac(z_r ψ_n/2π) (mod 1).
    """
    z_ring = _count("z_ring", z_ring, 1)
    sigma = _sense("sun_rotation", sun_rotation)
    psi = np.asarray(angles, dtype=float)
    return _frac(np.round(float(ring_to_sun) + sigma * z_ring * psi / (2 * np.pi), 12))


def ring_to_sun_phase(sun_planet: GearPair, ring_planet: GearPair, *, drive_side: int, sun_rotation: int) -> float:
    """γ_rs ∈ [0, 1): the ring–planet mesh phase of one planet relative to its sun–planet mesh.

    ``sun_planet`` = GearPair(sun, planet), ``ring_planet`` = GearPair(ring, planet) (the same planet
    gear), ``drive_side`` s = ±1, ``sun_rotation`` σ = ±1. Formula and derivation: module docstring.
    """
    s = _sense("drive_side", drive_side)
    sigma = _sense("sun_rotation", sun_rotation)
    if sun_planet.internal or not ring_planet.internal:
        raise ModelError("ring_to_sun_phase: pass GearPair(sun, planet) first and GearPair(ring, planet) second")
    planet = sun_planet.second
    if ring_planet.external_gear != planet:
        raise ModelError("ring_to_sun_phase: the two pairs must share the same planet gear")
    sun, ring = sun_planet.first, ring_planet.internal_gear
    alpha_s, alpha_r = sun_planet.operating_pressure_angle, ring_planet.operating_pressure_angle
    wrap = planet.base_radius * (math.pi - alpha_s - alpha_r) - planet.base_tooth_thickness
    q = s * (-sigma)  # s σ_p, with σ_p = −σ the planet's sense relative to the carrier
    if q > 0:
        entry_sun = sun_planet.line_of_action_length - sun.tip_roll_length
        entry_ring = planet.tip_roll_length
        turns = (wrap + entry_sun + entry_ring) / planet.base_pitch
    else:
        entry_sun = planet.tip_roll_length
        entry_ring = ring.tip_roll_length - ring_planet.line_of_action_length
        turns = (-wrap - entry_sun - entry_ring) / planet.base_pitch
    return float(_frac(np.array([round(turns, 12)]))[0])


@dataclass(frozen=True)
class MeshPhases:
    """Mesh phases of a stage, all relative to the sun–planet mesh of planet 1, in [0, 1).

    planet_angles ψ_n [rad]; sun γ_sn; ring γ_rn (including γ_rs); ring_to_sun γ_rs; the convention of
    the module docstring (k(t) = K(f_m t + γ)); drive_side s and sun_rotation σ used.
    """

    planet_angles: np.ndarray
    sun: np.ndarray
    ring: np.ndarray
    ring_to_sun: float
    drive_side: int
    sun_rotation: int

    @property
    def ring_relative(self) -> np.ndarray:
        """γ_rn − γ_r1 (mod 1): the ring–planet phases relative to the ring mesh of planet 1."""
        return _frac(np.round(self.ring - self.ring_to_sun, 12))


def mesh_phases(
    sun_planet: GearPair, ring_planet: GearPair, n_planets: int, *, drive_side: int, sun_rotation: int
) -> MeshPhases:
    """All mesh phases of a stage of N equally spaced planets (assembly checked: ConfigError)."""
    sun, ring = sun_planet.first, ring_planet.internal_gear
    check_assembly(sun.teeth, ring.teeth, n_planets, sun_planet=sun_planet, ring_planet=ring_planet)
    psi = planet_angles(n_planets)
    gamma_rs = ring_to_sun_phase(sun_planet, ring_planet, drive_side=drive_side, sun_rotation=sun_rotation)
    return MeshPhases(
        planet_angles=psi,
        sun=sun_planet_phases(sun.teeth, psi, sun_rotation),
        ring=ring_planet_phases(ring.teeth, psi, sun_rotation, gamma_rs),
        ring_to_sun=gamma_rs,
        drive_side=int(drive_side),
        sun_rotation=int(sun_rotation),
    )


# ------------------------------------------------------------------------------- mode excitation
def excited_mode_type(harmonic: int, z_sun: int, n_planets: int) -> str:
    """The one mode type that mesh harmonic l excites in a stage of N equally spaced planets.

    "rotational" if l z_s / N is an integer, "translational" if (l z_s ± 1)/N is, otherwise "planet"
    (possible for N ≥ 4 only). Source: Parker (2000), J. Sound Vib. 236(4):561–573; Ambarisha &
    Parker (2006); docs/validation.md, §7. For the project's stage (z_s 29, N 5): l = 1, 4
    translational; 2, 3 planet; 5 rotational.
    """
    l = _count("harmonic", harmonic, 1)
    z = _count("z_sun", z_sun, 1)
    n = _count("n_planets", n_planets, 1)
    remainder = (l * z) % n
    if remainder == 0:
        return "rotational"
    if remainder in (1, n - 1):
        return "translational"
    return "planet"


def excited_mode_types_from_phases(
    harmonic: int, phases: Sequence[float] | np.ndarray, angles: Sequence[float] | np.ndarray, tolerance: float = 1e-9
) -> set[str]:
    """Mode types that harmonic l of meshes with phases γ_n at angles ψ_n can excite (any spacing).

    The l-th harmonics of the N meshes, ∝ e^{2πi l γ_n}, load the central members with a net torque
    ∝ Σ_n e^{2πi l γ_n} (rotational modes) and a net force ∝ Σ_n e^{2πi l γ_n} e^{±iψ_n} (translational
    modes); what is left balances on the central members and excites planet modes only. This is
    the reasoning behind :func:`excited_mode_type` (Parker 2000), written for any phases. (The
    "planet" part, by Parseval over the planet index, assumes equally spaced planets.)
    """
    l = _count("harmonic", harmonic, 1)
    gamma = np.asarray(phases, dtype=float)
    psi = np.asarray(angles, dtype=float)
    if gamma.shape != psi.shape:
        raise ModelError("excited_mode_types_from_phases: phases and angles must have the same length")
    wave = np.exp(2j * np.pi * l * gamma)
    scale = max(1, len(gamma))
    kinds = set()
    if abs(wave.sum()) > tolerance * scale:
        kinds.add("rotational")
    if abs((wave * np.exp(1j * psi)).sum()) > tolerance * scale or abs((wave * np.exp(-1j * psi)).sum()) > tolerance * scale:
        kinds.add("translational")
    rest = np.abs(wave).sum() ** 2 - abs(wave.sum()) ** 2 - abs((wave * np.exp(1j * psi)).sum()) ** 2 - abs(
        (wave * np.exp(-1j * psi)).sum()
    ) ** 2
    if len(gamma) >= 4 and rest > tolerance * scale**2:
        kinds.add("planet")
    return kinds
