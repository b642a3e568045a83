"""Masses and moments of inertia of gear blanks, modelled as homogeneous annular cylinders.

For a hollow cylinder of density ρ, outer radius R_o, inner radius R_i (the bore) and length b (the
face width), about its centroid:

    mass                          m   = ρ π (R_o² − R_i²) b
    polar (about the gear axis)   J   = m (R_o² + R_i²) / 2
    transverse (diametral axis)   I_d = m [3 (R_o² + R_i²) + b²] / 12

Source: the standard moments of inertia of a thick-walled cylindrical tube (e.g. Gere & Goodno,
*Mechanics of Materials*, App. E; any table of mass moments of inertia).

The toothed annulus is replaced by a plain one whose radius is stated, not hidden:

* external gears (sun, planet): from the bore to the *pitch* circle by default (``outer="pitch"``):
  the teeth above the pitch circle roughly fill the spaces below it; ``"root"`` (the solid core
  only, a lower bound) and ``"tip"`` (an upper bound) are the alternatives, or a radius in metres;
* the ring: from its *tip* (inner) circle to a stated outer radius by default (``inner="tip"``), the
  same volume as the seed paper's flexible ring (a 3-D cylinder from the addendum radius R₀ to R₁),
  so that the rigid and the flexible ring carry the same mass; ``"pitch"`` and ``"root"`` are the
  alternatives.

Steel: ρ = 7850 kg/m³ (with E = 206 GPa, ν = 0.3 for the elastic parts elsewhere; docs/paper-gaps.md, §3).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from components.gears.geometry import Gear
from gearsym import ModelError

__all__ = ["STEEL_DENSITY", "BlankInertia", "annular_cylinder", "external_gear_blank", "ring_gear_blank"]

#: Density of steel [kg/m³] (docs/paper-gaps.md, §3).
STEEL_DENSITY = 7850.0


@dataclass(frozen=True)
class BlankInertia:
    """Mass [kg], polar and transverse moments of inertia [kg·m²] of an annular cylinder, and its size.

    polar_inertia is about the cylinder's axis; transverse_inertia about a diametral axis through
    the centroid (the tilting inertia I_xx = I_yy of a gear body).
    """

    mass: float
    polar_inertia: float
    transverse_inertia: float
    outer_radius: float
    inner_radius: float
    length: float
    density: float

    @property
    def principal_inertias(self) -> tuple[float, float, float]:
        """(I_xx, I_yy, I_zz) = (I_d, I_d, J) about body axes with z the gear axis."""
        return (self.transverse_inertia, self.transverse_inertia, self.polar_inertia)


def _length(name: str, value: float, *, allow_zero: bool = False) -> float:
    try:
        value = float(value)
    except (TypeError, ValueError):
        raise ModelError(f"{name} = {value!r} is not a number") from None
    ok = value >= 0.0 if allow_zero else value > 0.0
    if not (ok and math.isfinite(value)):
        relation = "≥" if allow_zero else ">"
        raise ModelError(f"{name} = {value!r} m breaks the rule {name} {relation} 0")
    return value


def annular_cylinder(
    outer_radius: float, inner_radius: float, length: float, density: float = STEEL_DENSITY
) -> BlankInertia:
    """m = ρπ(R_o² − R_i²)b, J = m(R_o² + R_i²)/2, I_d = m[3(R_o² + R_i²) + b²]/12 (module docstring).

    Rules (ModelError): R_o > R_i ≥ 0, b > 0, ρ > 0.
    """
    r_o = _length("outer_radius", outer_radius)
    r_i = _length("inner_radius", inner_radius, allow_zero=True)
    b = _length("length", length)
    rho = _length("density", density)
    if not r_o > r_i:
        raise ModelError(f"outer_radius = {r_o:g} m, inner_radius = {r_i:g} m break the rule outer_radius > inner_radius")
    mass = rho * math.pi * (r_o**2 - r_i**2) * b
    polar = mass * (r_o**2 + r_i**2) / 2.0
    transverse = mass * (3.0 * (r_o**2 + r_i**2) + b**2) / 12.0
    return BlankInertia(mass, polar, transverse, r_o, r_i, b, rho)


def _named_radius(gear: Gear, which: str | float, role: str) -> float:
    if isinstance(which, str):
        radii = {"pitch": gear.pitch_radius, "root": gear.root_radius, "tip": gear.tip_radius}
        if which not in radii:
            raise ModelError(f"{gear.name}: {role} = {which!r} breaks the rule {role} ∈ {tuple(radii)} or a radius in metres")
        return radii[which]
    return _length(f"{gear.name}: {role}", which)


def external_gear_blank(
    gear: Gear,
    *,
    bore_diameter: float = 0.0,
    outer: str | float = "pitch",
    face_width: float | None = None,
    density: float = STEEL_DENSITY,
) -> BlankInertia:
    """The blank of an external gear: an annular cylinder from the bore to ``outer``.

    ``bore_diameter`` [m] (0: solid); ``outer`` "pitch" (default), "root", "tip" or a radius [m];
    ``face_width`` [m] (default the gear's).
    """
    if gear.internal:
        raise ModelError(f"{gear.name}: external_gear_blank needs an external gear (use ring_gear_blank)")
    bore = _length(f"{gear.name}: bore_diameter", bore_diameter, allow_zero=True)
    return annular_cylinder(_named_radius(gear, outer, "outer"), bore / 2.0, _width(gear, face_width), density)


def ring_gear_blank(
    gear: Gear,
    *,
    outer_diameter: float,
    inner: str | float = "tip",
    face_width: float | None = None,
    density: float = STEEL_DENSITY,
) -> BlankInertia:
    """The blank of a ring gear: an annular cylinder from ``inner`` to ``outer_diameter``/2.

    ``inner`` "tip" (default: the paper's R₀), "pitch", "root" or a radius [m]; ``outer_diameter`` [m]
    (the paper's 2R₁); ``face_width`` [m] (default the gear's).
    """
    if not gear.internal:
        raise ModelError(f"{gear.name}: ring_gear_blank needs an internal gear (use external_gear_blank)")
    outer = _length(f"{gear.name}: outer_diameter", outer_diameter) / 2.0
    return annular_cylinder(outer, _named_radius(gear, inner, "inner"), _width(gear, face_width), density)


def _width(gear: Gear, face_width: float | None) -> float:
    width = gear.face_width if face_width is None else face_width
    if width is None:
        raise ModelError(f"{gear.name}: no face width: give the gear a face_width or pass face_width=")
    return _length(f"{gear.name}: face_width", width)
