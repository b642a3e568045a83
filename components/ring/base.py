"""What every ring component shares: bore radius, parameters, places on the ring and ports there.

Frame: the ring axis is the global z axis; the paper's axial x runs from the front face z = z0 to
z0 + B (``front_face`` z0); θ is measured from the global x axis about z; r̄ = r − R0 is the distance
from the bore (the addendum circle R0), 0 ≤ r̄ ≤ h = R0(γ − 1). The ring material modelled is the
annulus R0 ≤ r ≤ R1: the teeth are not modelled, and the pitch and root radii of the toothing lie inside it.

Positions given in metres are taken at the parameters' values when a port is made; a port then stays at
the same fraction ζ = x/B of the face width and at the same radius R0 + r̄ when B or γ change (the
toothing does not move when the rim grows outwards). A place outside 0 ≤ x ≤ B, 0 ≤ r̄ ≤ h raises
:class:`gearsym.ModelError`.
"""

from __future__ import annotations

import math
from collections.abc import Mapping

import numpy as np

from components.ring.end_springs import DEFAULT_MEASURE
from components.ring.parameters import declare_ring_parameters, numeric_values
from components.ring.sites import RingSite
from gearsym import Component, ModelError, Parameter, Port, ca

#: Relative tolerance on the ring's bounds when checking a place (rounding of given positions).
BOUNDS_TOLERANCE = 1e-9


class RingBase(Component):
    """A ring gear body (annulus R0 ≤ r ≤ R0γ, 0 ≤ x ≤ B) on distributed end supports, with ports anywhere on it.

    Subclasses give the displacement and rotation of a place as expressions of their coordinates.
    ``support_measure``: the reading of the end springs' measure that gives the support parameters their meaning
    (:mod:`components.ring.end_springs`).
    """

    def __init__(
        self,
        name: str,
        *,
        inner_radius: float,
        parameters: Mapping[str, float | Parameter],
        front_face: float = 0.0,
        group: str | None = None,
        source: str = "",
        support_measure: str = DEFAULT_MEASURE,
    ) -> None:
        super().__init__(name, group or "ring")
        if not isinstance(inner_radius, (int, float)) or not math.isfinite(inner_radius) or inner_radius <= 0:
            raise ModelError(f"ring {name}: the bore radius R0 = {inner_radius!r} m must be a finite number > 0")
        self.inner_radius = float(inner_radius)
        self.front_face = float(front_face)
        self.ring_parameters = declare_ring_parameters(self, parameters, source, support_measure)
        self.symbol = {role: p.symbol for role, p in self.ring_parameters.items()}

    # ------------------------------------------------------------------ geometry
    def values(self, overrides: Mapping[str, float] | None = None) -> dict[str, float]:
        """role → value of the ring's parameters, with ``overrides`` by full parameter name."""
        return numeric_values(self.ring_parameters, overrides)

    def thickness(self, overrides: Mapping[str, float] | None = None) -> float:
        """h = R0(γ − 1) [m] at the parameter values."""
        return self.inner_radius * (self.values(overrides)["gamma"] - 1.0)

    def face_width(self, overrides: Mapping[str, float] | None = None) -> float:
        """B [m] at the parameter values."""
        return self.values(overrides)["face_width"]

    # ------------------------------------------------------------------ the annulus as a rigid body
    def _radii_squared(self) -> ca.SX:
        """R0² + R1² (R1 = γR0)."""
        return self.inner_radius**2 * (1 + self.symbol["gamma"] ** 2)

    def mass(self) -> ca.SX:
        """m = ρπR0²(γ² − 1)B [kg] of the annulus."""
        s = self.symbol
        return s["density"] * math.pi * self.inner_radius**2 * (s["gamma"] ** 2 - 1) * s["face_width"]

    def inertia(self) -> tuple[ca.SX, ca.SX, ca.SX]:
        """(I_xx, I_yy, I_zz) of the annulus as a rigid body about its centre [kg·m²]."""
        m, width = self.mass(), self.symbol["face_width"]
        tilt = m * (self._radii_squared() / 4 + width**2 / 12)
        return tilt, tilt, m * self._radii_squared() / 2

    # ------------------------------------------------------------------ places
    def rbar_of(self, rbar: float | None, radius: float | None) -> float:
        """r̄ from exactly one of ``rbar`` (distance from the bore) or ``radius`` (r = R0 + r̄) [m]."""
        if (rbar is None) == (radius is None):
            raise ModelError(f"ring {self.name}: give exactly one of rbar (from the bore) or radius [m]")
        return float(rbar) if radius is None else float(radius) - self.inner_radius

    def point(self, x: float, theta: float, *, rbar: float | None = None, radius: float | None = None) -> RingSite:
        """The point (x [m], θ [rad], r̄ or radius [m])."""
        return RingSite((float(x), float(theta)), self.rbar_of(rbar, radius))

    def contact_line(
        self,
        theta: float,
        *,
        rbar: float | None = None,
        radius: float | None = None,
        helix_angle: float = 0.0,
        arc: float = 0.0,
    ) -> RingSite:
        """The mesh contact line across the face width at θ (its midpoint), at a fixed radius.

        A helical mesh (``helix_angle`` β [rad]) inclines it on that cylinder: θ runs from θ − Δθ/2 at
        x = 0 to θ + Δθ/2 at x = B, Δθ = B tan β / r (positive β: θ grows with x). ``arc`` [rad] > 0
        widens the line to a patch.
        """
        r_bar = self.rbar_of(rbar, radius)
        width = self.face_width()
        half = 0.5 * width * math.tan(helix_angle) / (self.inner_radius + r_bar)
        return RingSite((0.0, theta - half), r_bar, (width, theta + half), arc)

    def check_site(self, site: RingSite, overrides: Mapping[str, float] | None = None) -> None:
        """Raise :class:`ModelError` if ``site`` leaves the ring (0 ≤ x ≤ B, 0 ≤ r̄ ≤ h) at the parameter values."""
        width, h = self.face_width(overrides), self.thickness(overrides)
        xs = [site.start[0]] + ([site.end[0]] if site.end else [])
        tol_x, tol_r = BOUNDS_TOLERANCE * width, BOUNDS_TOLERANCE * h
        if any(x < -tol_x or x > width + tol_x for x in xs) or not -tol_r <= site.rbar <= h + tol_r:
            raise ModelError(
                f"ring {self.name}: place x = {[round(x, 9) for x in xs]} m, r̄ = {site.rbar:g} m (r = "
                f"{self.inner_radius + site.rbar:g} m) is outside the ring: the rule is 0 ≤ x ≤ B = {width:g} m and "
                f"0 ≤ r̄ ≤ h = {h:g} m (R0 = {self.inner_radius:g} m ≤ r ≤ R1 = {self.inner_radius + h:g} m)"
            )

    def site_samples(self, site: RingSite) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(x, θ, weights) of the averaging rule of ``site`` (see :meth:`RingSite.samples`)."""
        return site.samples(*self.resolution)

    @property
    def resolution(self) -> tuple[int, int]:
        """(G, n_max) that set the averaging rules; a rigid ring has (0, 1)."""
        return 0, 1

    def site_position(self, site: RingSite) -> np.ndarray:
        """The mean reference position of ``site`` in the global frame [m]."""
        x, theta, w = self.site_samples(site)
        r = self.inner_radius + site.rbar
        return np.array([w @ (r * np.cos(theta)), w @ (r * np.sin(theta)), self.front_face + w @ x])

    # ------------------------------------------------------------------ ports
    def port(
        self, x: float, theta: float, *, rbar: float | None = None, radius: float | None = None, name: str = ""
    ) -> Port:
        """The port (displacement u, rotation ½∇×u; global frame) of the material point (x, θ, r̄)."""
        return self.site_port(self.point(x, theta, rbar=rbar, radius=radius), name)

    def site_port(self, site: RingSite, name: str = "") -> Port:
        """The port of ``site``: u and ½∇×u of a point, or their averages over a segment or patch."""
        self.check_site(site)
        u, theta = self.site_vectors(site)
        label = name or f"{self.name}@x{site.start[0]:.4g},th{site.start[1]:.4g},rb{site.rbar:.4g}"
        return Port(label, self.name, u, theta, self.site_position(site), self.coordinates)

    def site_vectors(self, site: RingSite) -> tuple[ca.SX, ca.SX]:
        """(u, θ) of ``site`` in the global frame as SX 3-vectors of the coordinates (and parameters)."""
        raise NotImplementedError
