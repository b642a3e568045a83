"""Mechanical connection elements of the kernel: the two-port base, scalar spring-dampers, a port load.

They know mechanics only: a gear mesh, a bearing or a support spring are built from them in
``components``. All state their energies; the kernel derives the equations from those.

* :class:`TwoPort` — the base of a connection between port ``a`` and port ``b`` (or ground): it holds
  the ports and their relative displacement Δu = u_a − u_b and rotation Δθ = θ_a − θ_b (and rates),
  so a concrete connection states only its law (the pattern of Modelica's and ModelingToolkit's
  ``PartialCompliant``).
* :class:`ScalarSpringLaw` — the law of a spring-damper along one scalar deflection, which the
  kernel integrates by its fast rank-one path; :class:`ScalarSpring` (a deflection expression) and
  :class:`TwoPortSpring` (a deflection between two ports) state it.
* :class:`PortLoad` — an external force and moment at a port.
"""

from __future__ import annotations

from collections.abc import Sequence

from gearsym.casadi_setup import ca
from gearsym.component import Connection, Energy, Port, rate
from gearsym.errors import ModelError
from gearsym.symbols import Coordinate

#: The time symbol t [s] that time-dependent stiffnesses, offsets and loads are written in.
TIME = ca.SX.sym("t")


def _vector3(value: Sequence[float | ca.SX] | ca.SX, what: str) -> ca.SX:
    """A 3-vector from an SX/DM column or a sequence of numbers or scalar expressions."""
    if isinstance(value, (ca.SX, ca.DM)):
        vector = ca.SX(value)
    else:
        entries = [ca.SX(x) for x in value]
        if any(x.shape != (1, 1) for x in entries):
            raise ModelError(f"{what} must be a 3-vector of scalars")
        vector = ca.vertcat(*entries)
    if vector.shape != (3, 1):
        raise ModelError(f"{what} must be a 3-vector, got shape {vector.shape}")
    return vector


def _time_dependent(expression: ca.SX | float) -> bool:
    return bool(ca.depends_on(ca.SX(expression), TIME))


class TwoPort(Connection):
    """A connection between ports ``a`` and ``b`` (``b`` None: ground at ``a``'s position).

    Relative displacement  Δu = u_a − u_b,   relative rotation  Δθ = θ_a − θ_b   (global frame),
    and their rates Δu̇, Δθ̇. ``port_coordinates`` are the coordinates either port depends on. A
    subclass states its law (energies) in these quantities only. Source: the two-flange partial
    model of the Modelica Standard Library (``PartialCompliant``), in 3-D small-motion form.
    """

    def __init__(self, name: str, a: Port, b: Port | None = None, *, group: str | None = None) -> None:
        super().__init__(name, group)
        if not isinstance(a, Port) or not (b is None or isinstance(b, Port)):
            raise ModelError(f"connection {name}: ports a and b must be Port objects (b may be None for ground)")
        self.a = a
        self.b = b if b is not None else Port.ground(a.position)
        unique: dict[int, Coordinate] = {}
        for coordinate in a.coordinates + self.b.coordinates:
            unique.setdefault(id(coordinate), coordinate)
        self.port_coordinates: tuple[Coordinate, ...] = tuple(unique.values())

    @property
    def relative_displacement(self) -> ca.SX:
        """Δu = u_a − u_b [m]."""
        return self.a.u - self.b.u

    @property
    def relative_rotation(self) -> ca.SX:
        """Δθ = θ_a − θ_b [rad]."""
        return self.a.theta - self.b.theta

    def relative_velocity(self) -> ca.SX:
        """Δu̇ = u̇_a − u̇_b [m/s]."""
        return rate(self.relative_displacement, self.port_coordinates)

    def relative_angular_velocity(self) -> ca.SX:
        """Δθ̇ = θ̇_a − θ̇_b [rad/s]."""
        return rate(self.relative_rotation, self.port_coordinates)

    def projected_deflection(self, direction: Sequence[float] | ca.SX,
                             rotation_direction: Sequence[float] | ca.SX | None = None) -> ca.SX:
        """nᵀΔu + mᵀΔθ: the relative motion of the ports along ``direction`` n (and ``rotation_direction`` m)."""
        deflection = ca.dot(_vector3(direction, f"connection {self.name}: direction"), self.relative_displacement)
        if rotation_direction is not None:
            m = _vector3(rotation_direction, f"connection {self.name}: rotation direction")
            deflection = deflection + ca.dot(m, self.relative_rotation)
        return deflection


class ScalarSpringLaw:
    """The law of a spring-damper along one deflection δ = aᵀq + e(t), a linear function of the coordinates.

    Potential energy  V = ½ k(t) δ²        (``unilateral``: V = ½ k(t) max(δ, 0)², no tension)
    Dissipation       D = ½ c (aᵀq̇)²
    Force             F = k(t) δ + c δ̇     (positive when δ > 0; zero out of contact if unilateral)

    The linear model uses the bilateral form (full contact); the unilateral flag is honoured by the
    nonlinear force evaluation. For static analysis the spring uses its mean stiffness k̄ and mean
    offset ē (time averages over the excitation period, stated by the caller: a time-dependent k or
    e without its mean is refused). The kernel reads the law's data (:meth:`define_spring`) for its
    rank-one fast path (:mod:`gearsym.dynamics`), so a class stating this law must not override the
    energies below.

    A mixin for an :class:`~gearsym.component.Element`: the element initialises its base first, may
    declare parameters, then calls :meth:`define_spring`. Source: the standard linear spring-damper;
    the time-varying stiffness k(t) is the form of parametrically excited gear meshes (e.g. Lin &
    Parker 1999, eq. 1).
    """

    name: str

    def define_spring(
        self,
        deflection: ca.SX,
        coordinates: Sequence[Coordinate],
        stiffness: ca.SX | float,
        *,
        damping: ca.SX | float = 0.0,
        offset: ca.SX | float = 0.0,
        mean_stiffness: ca.SX | float | None = None,
        mean_offset: ca.SX | float | None = None,
        unilateral: bool = False,
    ) -> None:
        """State the law: δ (linear in ``coordinates``) without its offset, k(t), c, e(t), k̄, ē."""
        self.deflection = ca.SX(deflection)
        if self.deflection.shape != (1, 1):
            raise ModelError(f"spring {self.name}: the deflection must be a scalar expression")
        self.spring_coordinates = tuple(coordinates)
        q = ca.vertcat(*[c.q for c in self.spring_coordinates]) if self.spring_coordinates else ca.SX(0, 1)
        if self.spring_coordinates and not ca.is_linear(self.deflection, q):
            raise ModelError(f"spring {self.name}: the deflection must be linear in the coordinates")
        self.stiffness = ca.SX(stiffness)
        self.damping = ca.SX(damping)
        self.offset = ca.SX(offset)
        for label, value, mean in (("stiffness", self.stiffness, mean_stiffness), ("offset", self.offset, mean_offset)):
            if mean is None and _time_dependent(value):
                raise ModelError(
                    f"spring {self.name}: the {label} depends on time, so its mean_{label} is needed (the static"
                    " equilibrium and the modes use the mean)"
                )
            if mean is not None and _time_dependent(mean):
                raise ModelError(f"spring {self.name}: mean_{label} must not depend on time")
        if _time_dependent(self.damping):
            raise ModelError(f"spring {self.name}: the damping must not depend on time (the damping matrix is constant)")
        self.mean_stiffness = self.stiffness if mean_stiffness is None else ca.SX(mean_stiffness)
        self.mean_offset = self.offset if mean_offset is None else ca.SX(mean_offset)
        self.unilateral = bool(unilateral)

    def deflection_rate(self) -> ca.SX:
        """δ̇ = aᵀq̇ (the offset's rate is not damped: it is a prescribed geometric error)."""
        return rate(self.deflection, self.spring_coordinates)

    def potential_energy(self) -> Energy:
        return 0.5 * self.stiffness * (self.deflection + self.offset) ** 2

    def static_potential_energy(self) -> Energy:
        return 0.5 * self.mean_stiffness * (self.deflection + self.mean_offset) ** 2

    def dissipation(self) -> Energy:
        return 0.5 * self.damping * self.deflection_rate() ** 2

    def force(self) -> ca.SX:
        """F = k(t) δ + c δ̇, set to zero out of contact when the spring is unilateral."""
        delta = self.deflection + self.offset
        force = self.stiffness * delta + self.damping * self.deflection_rate()
        if self.unilateral:
            force = ca.if_else(delta > 0, ca.fmax(force, 0.0), 0.0)
        return force


class ScalarSpring(ScalarSpringLaw, Connection):
    """A spring-damper along a deflection expression δ = aᵀq + e(t) (:class:`ScalarSpringLaw`).

    ``deflection`` is linear in ``coordinates``; parameters are symbols declared by the caller
    (typically the element that builds the spring).
    """

    def __init__(
        self,
        name: str,
        deflection: ca.SX,
        coordinates: Sequence[Coordinate],
        stiffness: ca.SX | float,
        *,
        damping: ca.SX | float = 0.0,
        offset: ca.SX | float = 0.0,
        mean_stiffness: ca.SX | float | None = None,
        mean_offset: ca.SX | float | None = None,
        unilateral: bool = False,
        group: str | None = None,
    ) -> None:
        super().__init__(name, group)
        self.define_spring(deflection, coordinates, stiffness, damping=damping, offset=offset,
                           mean_stiffness=mean_stiffness, mean_offset=mean_offset, unilateral=unilateral)


class TwoPortSpring(ScalarSpringLaw, TwoPort):
    """A spring-damper between two ports along δ = nᵀΔu + mᵀΔθ + e(t) (:class:`ScalarSpringLaw`).

    ``direction`` n (3-vector, used as given) weighs the relative displacement Δu = u_a − u_b,
    ``rotation_direction`` m (default 0) the relative rotation Δθ; stiffness k(t) [N/m], damping c
    [N·s/m] and offset e(t) [m] as for :class:`ScalarSpringLaw`. An element whose law needs its own
    parameters derives from :class:`ScalarSpringLaw` and :class:`TwoPort` instead: it initialises the
    ports, declares its parameters, then calls :meth:`~ScalarSpringLaw.define_spring` with
    :meth:`~TwoPort.projected_deflection`.
    """

    def __init__(
        self,
        name: str,
        a: Port,
        b: Port | None,
        direction: Sequence[float] | ca.SX,
        stiffness: ca.SX | float,
        *,
        rotation_direction: Sequence[float] | ca.SX | None = None,
        damping: ca.SX | float = 0.0,
        offset: ca.SX | float = 0.0,
        mean_stiffness: ca.SX | float | None = None,
        mean_offset: ca.SX | float | None = None,
        unilateral: bool = False,
        group: str | None = None,
    ) -> None:
        super().__init__(name, a, b, group=group)
        self.define_spring(self.projected_deflection(direction, rotation_direction), self.port_coordinates, stiffness,
                           damping=damping, offset=offset, mean_stiffness=mean_stiffness, mean_offset=mean_offset,
                           unilateral=unilateral)


class PortLoad(Connection):
    """An external force f(t) and moment m(t) acting at a port (global frame).

    Work  W = f·u + m·θ,  so the generalized force is Q = ∂W/∂q.
    For static analysis the mean load (``mean_force``, ``mean_moment``) is used; a load that depends
    on time must state its mean (default: the load itself, which must then be constant).
    """

    def __init__(
        self,
        name: str,
        port: Port,
        force: Sequence[float] | ca.SX = (0.0, 0.0, 0.0),
        moment: Sequence[float] | ca.SX = (0.0, 0.0, 0.0),
        *,
        mean_force: Sequence[float] | ca.SX | None = None,
        mean_moment: Sequence[float] | ca.SX | None = None,
        group: str | None = None,
    ) -> None:
        super().__init__(name, group)
        self.port = port
        self.force_vector = _vector3(force, f"load {name}: force")
        self.moment_vector = _vector3(moment, f"load {name}: moment")
        means = []
        for label, value, mean in (("force", self.force_vector, mean_force), ("moment", self.moment_vector, mean_moment)):
            if mean is None and _time_dependent(value):
                raise ModelError(f"load {name}: the {label} depends on time, so its mean_{label} is needed (the static"
                                 " equilibrium uses the mean load)")
            mean = value if mean is None else _vector3(mean, f"load {name}: mean {label}")
            if _time_dependent(mean):
                raise ModelError(f"load {name}: mean_{label} must not depend on time")
            means.append(mean)
        self.mean_force, self.mean_moment = means

    def work(self) -> Energy:
        return ca.dot(self.force_vector, self.port.u) + ca.dot(self.moment_vector, self.port.theta)

    def static_work(self) -> Energy:
        return ca.dot(self.mean_force, self.port.u) + ca.dot(self.mean_moment, self.port.theta)
