"""Involute cylindrical gear geometry: single gears and meshing pairs, external and internal.

Everything here is SI (metres) with angles in radians; convert degrees and millimetres at the edge.
Definitions and formulas follow ISO 21771:2007 / DIN 3960 (the forms used and their provenance:
docs/validation.md, §6):

    transverse module           m_t  = m_n / cos β
    transverse pressure angle   α_t  = atan(tan α_n / cos β)
    base helix angle            β_b  = asin(sin β · cos α_n)          (≡ atan(tan β · cos α_t))
    reference (pitch) radius    r    = z m_t / 2
    base radius                 r_b  = r cos α_t
    transverse base pitch       p_bt = π m_t cos α_t = 2π r_b / z
    tip radius, external        r_a  = r + m_n (h_a + x)
    tip radius, internal        r_a  = r − m_n (h_a + x)             (the tip circle lies inside)
    root radius, external       r_f  = r − m_n (h_f − x)
    root radius, internal       r_f  = r + m_n (h_f − x)

Profile shift sign (DIN 3960 / ISO 21771, with the internal gear's negative tooth count folded in):
a positive x moves the basic rack away from the gear's material, so it *thickens* the teeth at the
reference circle for external and internal gears alike, s_t = m_t (π/2 + 2 x tan α_n); on an internal
gear it moves tip and root circles towards the axis. Some programs (and older texts) use the
opposite sign for internal gears: negate x_ring when taking data from them.

Internal tip rule: the ring's tip diameter is d_a = d − 2 m_n (h_a + x), i.e. d − 2 m_n for the
default h_a = 1, x = 0 (the rule of docs/validation.md, §6). Real rings are often topped slightly larger
to avoid tip interference; pass ``tip_diameter`` to a :class:`Gear` to state the actual value.
No tip shortening (k m_n) is applied to shifted external gears either; pass ``tip_diameter``.

Pairs (:class:`GearPair`): the operating (working) transverse pressure angle α_wt for zero backlash,

    external:  inv α_wt = inv α_t + 2 tan α_n (x₁ + x₂) / (z₁ + z₂)
    internal:  inv α_wt = inv α_t − 2 tan α_n (x_e + x_i) / (z_i − z_e)    (e external, i internal)

the operating centre distance a_w = a cos α_t / cos α_wt (a the reference centre distance r₁ + r₂,
or r_i − r_e), or, for a given a_w, cos α_wt = a cos α_t / a_w. The transverse contact ratio is the
length g_α of the path of contact over the transverse base pitch, with ρ_a = √(r_a² − r_b²):

    external:  ε_α = (ρ_a1 + ρ_a2 − a_w sin α_wt) / p_bt
    internal:  ε_α = (ρ_ae − ρ_ai + a_w sin α_wt) / p_bt
    overlap    ε_β = b sin β / (π m_n)                 (b the common face width)
    total      ε_γ = ε_α + ε_β

Source: ISO 21771:2007 (the external-pair form as transcribed from a Niemann-based public script,
docs/validation.md, §6; the internal form follows from the same path-of-contact construction with the
internal tip circle, see :meth:`GearPair.path_of_contact`). The tests reproduce the stage's numbers of
docs/validation.md, §6 and check ε_α against an explicit tip-circle/line-of-action intersection.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from functools import cached_property

from scipy.optimize import brentq

from gearsym import ModelError

__all__ = [
    "Gear",
    "GearPair",
    "base_helix_angle",
    "involute",
    "inverse_involute",
    "overlap_ratio",
    "transverse_module",
    "transverse_pressure_angle",
]


# ---------------------------------------------------------------------------------------------- checks
def _positive(name: str, value: float, unit: str) -> float:
    value = _finite(name, value)
    if not value > 0.0:
        raise ModelError(f"{name} = {value:g} {unit} breaks the rule {name} > 0")
    return value


def _nonnegative(name: str, value: float, unit: str) -> float:
    value = _finite(name, value)
    if value < 0.0:
        raise ModelError(f"{name} = {value:g} {unit} breaks the rule {name} ≥ 0")
    return value


def _finite(name: str, value: float) -> float:
    try:
        value = float(value)
    except (TypeError, ValueError):
        raise ModelError(f"{name} = {value!r} is not a number") from None
    if not math.isfinite(value):
        raise ModelError(f"{name} = {value} must be finite")
    return value


def _angle(name: str, value: float, *, lower_open: bool) -> float:
    value = _finite(name, value)
    low_ok = value > 0.0 if lower_open else value >= 0.0
    if not (low_ok and value < math.pi / 2):
        relation = "0 <" if lower_open else "0 ≤"
        raise ModelError(
            f"{name} = {value:g} rad ({math.degrees(value):g}°) breaks the rule {relation} {name} < π/2"
            " (angles are in radians)"
        )
    return value


# ------------------------------------------------------------------------------------- pure formulas
def involute(angle: float) -> float:
    """inv α = tan α − α [rad] (the involute function)."""
    return math.tan(angle) - angle


def inverse_involute(value: float) -> float:
    """The angle α ∈ [0, π/2) with inv α = ``value`` (≥ 0), by bracketed root finding."""
    value = _nonnegative("involute value", value, "rad")
    if value == 0.0:
        return 0.0
    upper = math.pi / 2 - 1e-12
    angle = brentq(lambda a: involute(a) - value, 0.0, upper, xtol=1e-15, maxiter=200)
    return angle - (involute(angle) - value) / math.tan(angle) ** 2  # one Newton step: d inv/dα = tan²α


def transverse_module(normal_module: float, helix_angle: float) -> float:
    """m_t = m_n / cos β [m] (ISO 21771)."""
    return normal_module / math.cos(helix_angle)


def transverse_pressure_angle(normal_pressure_angle: float, helix_angle: float) -> float:
    """α_t = atan(tan α_n / cos β) [rad] (ISO 21771)."""
    return math.atan(math.tan(normal_pressure_angle) / math.cos(helix_angle))


def base_helix_angle(helix_angle: float, normal_pressure_angle: float) -> float:
    """β_b = asin(sin β cos α_n) [rad], equivalently atan(tan β cos α_t) (ISO 21771)."""
    return math.asin(math.sin(helix_angle) * math.cos(normal_pressure_angle))


def overlap_ratio(face_width: float, helix_angle: float, normal_module: float) -> float:
    """ε_β = b sin β / (π m_n) (ISO 21771): the face advance b tan β_b over the transverse base pitch."""
    return face_width * math.sin(helix_angle) / (math.pi * normal_module)


# -------------------------------------------------------------------------------------------- a gear
@dataclass(frozen=True)
class Gear:
    """One involute cylindrical gear, external or internal (a ring gear).

    Arguments (SI, radians):
        teeth                   z ≥ 1 (an integer)
        normal_module           m_n [m] > 0
        normal_pressure_angle   α_n [rad], 0 < α_n < π/2 (the basic rack's; 20°–25° is usual)
        helix_angle             β [rad], 0 ≤ β < π/2 (its magnitude; the sense is ``hand``)
        face_width              b [m] > 0, or None (unknown: then the overlap ratio of a helical
                                pair and a blank's inertia need it given elsewhere)
        profile_shift           x (coefficient, DIN 3960/ISO 21771 sign: positive thickens the teeth)
        addendum_coefficient    h_a (default 1), dedendum_coefficient h_f (default 1.25)
        internal                True for a ring gear (teeth pointing to the axis)
        hand                    +1 right-hand, −1 left-hand helix (right-handed screw sense about
                                the gear axis); irrelevant for spur gears. External mates have
                                opposite hands, internal mates the same hand.
        tip_diameter            the actual tip diameter [m], overriding the rule of the module
                                docstring (e.g. a topped ring); None to use the rule.
        name                    a label used in error messages.

    Derived (properties): transverse module and pressure angle, base helix angle, reference, base,
    tip and root radii, transverse base pitch, tooth thickness at the reference and base circles.
    """

    teeth: int
    normal_module: float
    normal_pressure_angle: float
    helix_angle: float = 0.0
    face_width: float | None = None
    profile_shift: float = 0.0
    addendum_coefficient: float = 1.0
    dedendum_coefficient: float = 1.25
    internal: bool = False
    hand: int = 1
    tip_diameter: float | None = None
    name: str = "gear"

    def __post_init__(self) -> None:
        what = self.name
        if isinstance(self.teeth, bool) or int(self.teeth) != self.teeth:
            raise ModelError(f"{what}: teeth = {self.teeth!r} breaks the rule: the tooth count is an integer")
        object.__setattr__(self, "teeth", int(self.teeth))
        if self.teeth < 1:
            raise ModelError(f"{what}: teeth = {self.teeth} breaks the rule teeth ≥ 1")
        _positive(f"{what}: normal_module", self.normal_module, "m")
        _angle(f"{what}: normal_pressure_angle", self.normal_pressure_angle, lower_open=True)
        _angle(f"{what}: helix_angle", self.helix_angle, lower_open=False)
        if self.face_width is not None:
            _positive(f"{what}: face_width", self.face_width, "m")
        _finite(f"{what}: profile_shift", self.profile_shift)
        _nonnegative(f"{what}: addendum_coefficient", self.addendum_coefficient, "")
        _nonnegative(f"{what}: dedendum_coefficient", self.dedendum_coefficient, "")
        if self.hand not in (1, -1):
            raise ModelError(f"{what}: hand = {self.hand!r} breaks the rule hand ∈ {{+1 (right), −1 (left)}}")
        if self.tip_diameter is not None:
            _positive(f"{what}: tip_diameter", self.tip_diameter, "m")
        if self.tip_radius <= self.base_radius:
            raise ModelError(
                f"{what}: tip radius {self.tip_radius:.6g} m ≤ base radius {self.base_radius:.6g} m breaks the rule"
                " r_a > r_b (the involute flank starts at the base circle; for an internal gear raise the tip"
                " diameter or lower the addendum)"
            )
        if self.root_radius <= 0.0:
            raise ModelError(f"{what}: root radius {self.root_radius:.6g} m breaks the rule r_f > 0")

    # ------------------------------------------------------------------ transverse section
    @property
    def transverse_module(self) -> float:
        """m_t = m_n / cos β [m]."""
        return transverse_module(self.normal_module, self.helix_angle)

    @property
    def transverse_pressure_angle(self) -> float:
        """α_t = atan(tan α_n / cos β) [rad]."""
        return transverse_pressure_angle(self.normal_pressure_angle, self.helix_angle)

    @property
    def base_helix_angle(self) -> float:
        """β_b = asin(sin β cos α_n) [rad]."""
        return base_helix_angle(self.helix_angle, self.normal_pressure_angle)

    @property
    def pitch_radius(self) -> float:
        """Reference (pitch) radius r = z m_t / 2 [m]."""
        return self.teeth * self.transverse_module / 2.0

    @property
    def base_radius(self) -> float:
        """r_b = r cos α_t [m]."""
        return self.pitch_radius * math.cos(self.transverse_pressure_angle)

    @property
    def tip_radius(self) -> float:
        """r_a = r ± m_n (h_a + x) [m] (+ external, − internal), or ``tip_diameter``/2."""
        if self.tip_diameter is not None:
            return self.tip_diameter / 2.0
        sign = -1.0 if self.internal else 1.0
        return self.pitch_radius + sign * self.normal_module * (self.addendum_coefficient + self.profile_shift)

    @property
    def root_radius(self) -> float:
        """r_f = r ∓ m_n (h_f − x) [m] (− external, + internal)."""
        sign = 1.0 if self.internal else -1.0
        return self.pitch_radius + sign * self.normal_module * (self.dedendum_coefficient - self.profile_shift)

    @property
    def base_pitch(self) -> float:
        """Transverse base pitch p_bt = π m_t cos α_t = 2π r_b / z [m] (equal on mating gears)."""
        return 2.0 * math.pi * self.base_radius / self.teeth

    @property
    def tooth_thickness(self) -> float:
        """Transverse tooth thickness on the reference circle, s_t = m_t (π/2 + 2 x tan α_n) [m] (no backlash)."""
        return self.transverse_module * (math.pi / 2 + 2.0 * self.profile_shift * math.tan(self.normal_pressure_angle))

    @property
    def base_tooth_thickness(self) -> float:
        """Arc tooth thickness on the base circle [m] of an external gear, s_b = r_b (s_t / r + 2 inv α_t).

        (For an internal gear this is the virtual value r_b (s_t / r − 2 inv α_t) — its teeth end at the
        tip circle, outside the base circle — and may be negative; use :attr:`base_space_width`.)
        """
        sign = -1.0 if self.internal else 1.0
        alpha = self.transverse_pressure_angle
        return self.base_radius * (self.tooth_thickness / self.pitch_radius + sign * 2.0 * involute(alpha))

    @property
    def base_space_width(self) -> float:
        """Arc space width on the base circle, e_b = 2π r_b / z − s_b [m].

        For an internal gear the space is bounded by two involutes of its base circle, like the tooth
        of an external gear: e_b = r_b (e_t / r + 2 inv α_t), e_t = π m_t − s_t.
        """
        return self.base_pitch - self.base_tooth_thickness

    @property
    def tip_roll_length(self) -> float:
        """ρ_a = √(r_a² − r_b²) [m]: distance from the base tangent point to the tip circle along a tangent."""
        return math.sqrt(self.tip_radius**2 - self.base_radius**2)


# -------------------------------------------------------------------------------------------- a pair
@dataclass(frozen=True)
class GearPair:
    """Two meshing gears: an external pair (sun–planet) or an internal pair (ring–planet).

    ``first`` and ``second`` are the two gears; for a planetary stage pass the central member first
    (sun or ring) and the planet second — :mod:`components.gears.line_of_action` and
    :mod:`components.gears.phasing` rely on that order. At most one gear may be internal.

    ``centre_distance`` [m]: the operating centre distance a_w; None (default) takes the zero-backlash
    value from the profile shifts (module docstring). ``face_width`` [m]: the common (contact) face
    width; None takes the smaller of the two gears' face widths.

    Rules (ModelError, naming the rule): equal normal module, normal pressure angle and helix angle;
    helix hands opposite (external) or equal (internal) for helical gears; an internal gear has
    more teeth than its mate; positive path of contact; no involute interference (each path end lies
    on the involutes, between the base tangent points T₁T₂ of an external pair, beyond T_e for an
    internal pair).
    """

    first: Gear
    second: Gear
    centre_distance: float | None = None
    face_width: float | None = None
    name: str = field(default="", compare=False)

    def __post_init__(self) -> None:
        a, b = self.first, self.second
        what = self.name or f"{a.name}–{b.name}"
        if a.internal and b.internal:
            raise ModelError(f"pair {what}: two internal gears cannot mesh (at most one gear may be internal)")
        for attr, unit in (("normal_module", "m"), ("normal_pressure_angle", "rad"), ("helix_angle", "rad")):
            va, vb = getattr(a, attr), getattr(b, attr)
            if not math.isclose(va, vb, rel_tol=1e-12, abs_tol=1e-15):
                raise ModelError(f"pair {what}: {attr} differs ({va:g} vs {vb:g} {unit}); meshing gears need equal {attr}")
        if a.helix_angle > 0.0:
            if self.internal and a.hand != b.hand:
                raise ModelError(f"pair {what}: an internal helical pair needs equal hands (got {a.hand:+d}, {b.hand:+d})")
            if not self.internal and a.hand == b.hand:
                raise ModelError(f"pair {what}: an external helical pair needs opposite hands (got {a.hand:+d}, {b.hand:+d})")
        if self.internal and self.internal_gear.teeth <= self.external_gear.teeth:
            raise ModelError(
                f"pair {what}: internal gear with {self.internal_gear.teeth} teeth meshing with {self.external_gear.teeth}"
                " breaks the rule z_internal > z_external"
            )
        if self.centre_distance is not None:
            _positive(f"pair {what}: centre_distance", self.centre_distance, "m")
            ratio = self.reference_centre_distance * math.cos(self.transverse_pressure_angle) / self.centre_distance
            if not ratio < 1.0:
                raise ModelError(
                    f"pair {what}: centre_distance = {self.centre_distance:g} m is too small: the rule"
                    " a_w > a cos α_t (a real operating pressure angle) is broken"
                )
        if self.face_width is not None:
            _positive(f"pair {what}: face_width", self.face_width, "m")
        self._check_path(what)

    # ------------------------------------------------------------------ members
    @property
    def internal(self) -> bool:
        """True for an internal pair (one gear is a ring)."""
        return self.first.internal or self.second.internal

    @property
    def kind(self) -> str:
        """"internal" or "external"."""
        return "internal" if self.internal else "external"

    @property
    def internal_gear(self) -> Gear:
        """The ring gear of an internal pair (ModelError for an external pair)."""
        if not self.internal:
            raise ModelError(f"pair {self.name or 'external'}: an external pair has no internal gear")
        return self.first if self.first.internal else self.second

    @property
    def external_gear(self) -> Gear:
        """The external gear of an internal pair (its pinion)."""
        return self.second if self.first.internal else self.first

    # ------------------------------------------------------------------ transverse data
    @property
    def transverse_module(self) -> float:
        """m_t [m] (common to both gears)."""
        return self.first.transverse_module

    @property
    def transverse_pressure_angle(self) -> float:
        """α_t [rad] (common)."""
        return self.first.transverse_pressure_angle

    @property
    def base_helix_angle(self) -> float:
        """β_b [rad] (common)."""
        return self.first.base_helix_angle

    @property
    def base_pitch(self) -> float:
        """Transverse base pitch p_bt [m] (common)."""
        return self.first.base_pitch

    @property
    def reference_centre_distance(self) -> float:
        """a = r₁ + r₂ (external) or r_i − r_e (internal) [m]."""
        if self.internal:
            return self.internal_gear.pitch_radius - self.external_gear.pitch_radius
        return self.first.pitch_radius + self.second.pitch_radius

    @cached_property
    def operating_pressure_angle(self) -> float:
        """Transverse operating pressure angle α_wt [rad].

        Given a_w: cos α_wt = a cos α_t / a_w. Otherwise zero backlash:
        external inv α_wt = inv α_t + 2 tan α_n (x₁ + x₂)/(z₁ + z₂);
        internal inv α_wt = inv α_t − 2 tan α_n (x_e + x_i)/(z_i − z_e).
        """
        alpha_t = self.transverse_pressure_angle
        if self.centre_distance is not None:
            return math.acos(self.reference_centre_distance * math.cos(alpha_t) / self.centre_distance)
        if self.first.profile_shift + self.second.profile_shift == 0.0:
            return alpha_t  # V-zero (or unshifted) pair: operates at the reference centre distance
        tan_n = math.tan(self.first.normal_pressure_angle)
        if self.internal:
            e, i = self.external_gear, self.internal_gear
            value = involute(alpha_t) - 2.0 * tan_n * (e.profile_shift + i.profile_shift) / (i.teeth - e.teeth)
        else:
            a, b = self.first, self.second
            value = involute(alpha_t) + 2.0 * tan_n * (a.profile_shift + b.profile_shift) / (a.teeth + b.teeth)
        if value < 0.0:
            raise ModelError(
                f"pair {self.name or self.kind}: the profile shifts give inv α_wt = {value:.4g} < 0: no operating"
                " pressure angle exists (reduce the negative shift)"
            )
        return inverse_involute(value)

    @property
    def operating_centre_distance(self) -> float:
        """a_w = a cos α_t / cos α_wt [m] (the given ``centre_distance`` if one was given)."""
        if self.centre_distance is not None:
            return self.centre_distance
        return self.reference_centre_distance * math.cos(self.transverse_pressure_angle) / math.cos(self.operating_pressure_angle)

    def operating_pitch_radius(self, gear: Gear) -> float:
        """r_w = r_b / cos α_wt [m]: the radius of ``gear``'s operating pitch circle (through the pitch point)."""
        if gear is not self.first and gear is not self.second:
            raise ModelError("operating_pitch_radius: the gear is not a member of this pair")
        return gear.base_radius / math.cos(self.operating_pressure_angle)

    @property
    def contact_face_width(self) -> float:
        """b [m]: ``face_width`` if given, else min(b₁, b₂) (the width over which both flanks exist)."""
        if self.face_width is not None:
            return self.face_width
        widths = [g.face_width for g in (self.first, self.second) if g.face_width is not None]
        if len(widths) < 2:
            raise ModelError(
                f"pair {self.name or self.kind}: no face width: give both gears a face_width or the pair one"
            )
        return min(widths)

    # ------------------------------------------------------------------ path of contact
    @property
    def line_of_action_length(self) -> float:
        """|T₁T₂| = a_w sin α_wt [m]: distance between the two base-circle tangent points."""
        return self.operating_centre_distance * math.sin(self.operating_pressure_angle)

    def path_of_contact(self) -> tuple[float, float]:
        """The active path of contact as distances [m] along the transverse line of action.

        The line of action is tangent to both base circles (at T₁, T₂); a flank contact exists where
        it lies inside both tip circles. Distances are measured

            external: from T₁ (first gear) towards T₂:   [a_w sin α_wt − ρ_a2,  ρ_a1]
            internal: from T_e (external gear) towards the pitch point C, with the internal gear's
                      tangent point T_i behind T_e (|T_eT_i| = a_w sin α_wt): [ρ_ai − a_w sin α_wt,  ρ_ae]

        with ρ_a = √(r_a² − r_b²) measured from each gear's own tangent point. Returns (start, end),
        start < end; end − start = g_α. These are the tip-circle intersections written out; which end
        a tooth pair enters at depends on the sense of rotation (:mod:`components.gears.phasing`).
        """
        length = self.line_of_action_length
        if self.internal:
            return (self.internal_gear.tip_roll_length - length, self.external_gear.tip_roll_length)
        return (length - self.second.tip_roll_length, self.first.tip_roll_length)

    @property
    def path_of_contact_length(self) -> float:
        """g_α [m]: external ρ_a1 + ρ_a2 − a_w sin α_wt, internal ρ_ae − ρ_ai + a_w sin α_wt."""
        start, end = self.path_of_contact()
        return end - start

    @property
    def transverse_contact_ratio(self) -> float:
        """ε_α = g_α / p_bt (ISO 21771)."""
        return self.path_of_contact_length / self.base_pitch

    @property
    def overlap_ratio(self) -> float:
        """ε_β = b sin β / (π m_n), b the common face width (ISO 21771); 0 for spur gears."""
        if self.first.helix_angle == 0.0:
            return 0.0
        return overlap_ratio(self.contact_face_width, self.first.helix_angle, self.first.normal_module)

    @property
    def total_contact_ratio(self) -> float:
        """ε_γ = ε_α + ε_β (ISO 21771)."""
        return self.transverse_contact_ratio + self.overlap_ratio

    def _check_path(self, what: str) -> None:
        start, end = self.path_of_contact()
        if not end > start:
            raise ModelError(
                f"pair {what}: the tip circles do not overlap on the line of action (path of contact"
                f" {1e3 * (end - start):.4g} mm): the rule g_α > 0 is broken"
            )
        length = self.line_of_action_length
        if self.internal:
            if start < -1e-12 * length:
                raise ModelError(
                    f"pair {what}: involute interference: the internal gear's tip circle cuts the line of"
                    " action beyond the external gear's base tangent point (rule ρ_ai ≥ a_w sin α_wt)"
                )
        else:
            for gear, roll in ((self.first, end), (self.second, length - start)):
                if roll > length * (1 + 1e-12):
                    raise ModelError(
                        f"pair {what}: involute interference: the tip circle of {gear.name} cuts the line of"
                        " action beyond the mate's base tangent point (rule ρ_a ≤ a_w sin α_wt)"
                    )
