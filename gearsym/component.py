"""Elements of a mechanical system: components that own coordinates, connections that join ports.

An :class:`Element` declares energies as CasADi expressions of coordinates q, velocities q̇, time t and
parameters p:

* kinetic energy T(q, q̇; p), potential (strain) energy V(q, t; p), Rayleigh dissipation D(q̇; p),
* the work W(q, t; p) of external loads, whose gradient is the generalized force Q = ∂W/∂q.

Each energy is a scalar SX expression, a :class:`QuadraticForm` (½ xᵀ A(p) x with A affine in the
parameters — the form a large flexible body states its energies in), or a list of these, summed.

A :class:`Component` owns coordinates and exposes :class:`Port` objects; a :class:`Connection` owns no
coordinates and adds energy between ports (a spring, a bearing, a gear mesh) or between a port and
ground (:meth:`Port.ground`).
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field

import numpy as np
import scipy.sparse as sp

from gearsym.casadi_setup import ca
from gearsym.errors import ModelError
from gearsym.symbols import Coordinate, Parameter, check_name


@dataclass
class QuadraticForm:
    """An energy ½ xᵀ A(p) x with A(p) = Σ_j N_j ⊗ S_j(p): numeric sparse N_j, symbolic S_j(p).

    ``variables`` are coordinate symbols (``Coordinate.q``) for a potential energy or velocity
    symbols (``Coordinate.v``) for a kinetic energy or dissipation. A part is a pair
    (coefficient, matrix):

    * a scalar coefficient c_j(p) with a square numeric matrix A_j of the size of ``variables``:
      the part is c_j(p)·A_j (the Kronecker product with a 1×1 matrix);
    * a k×k SX matrix S_j(p) (or its column-major vec, k² × 1) with a numeric matrix N_j of size
      m×m, m·k = len(variables): the part is the Kronecker product N_j ⊗ S_j(p), i.e. variable
      i·k + b couples to variable j·k + b′ with N_j[i, j]·S_j[b, b′]. A large body whose energy
      factorises (a tensor-product Ritz basis: numeric axial integrals N, symbolic radial ones S)
      states it compactly this way.

    The energy only sees the symmetric part ½(A + Aᵀ). Scalar parts are stored symmetrised;
    Kronecker parts are stored as given (their coefficient as the k² × 1 vec) and symmetrised when
    the matrices are assembled (:func:`gearsym.lagrange.add_quadratic_form`).
    """

    variables: list[ca.SX]
    parts: list[tuple[ca.SX | float, sp.spmatrix]]

    def __post_init__(self) -> None:
        size = len(self.variables)
        checked = []
        for coefficient, matrix in self.parts:
            matrix = sp.csc_matrix(matrix, dtype=float)
            coefficient = ca.SX(coefficient)
            rows, cols = matrix.shape
            if rows != cols or rows == 0 or size % rows:
                raise ModelError(
                    f"quadratic form over {size} variables has a part of shape {matrix.shape}: a part's matrix"
                    f" must be square, m×m with m dividing {size}"
                )
            k = size // rows
            if coefficient.shape == (k, k) and k > 1:
                coefficient = ca.vec(coefficient)
            if coefficient.shape != (k * k, 1):
                raise ModelError(
                    f"quadratic form over {size} variables: a part with a {rows}×{rows} matrix needs a {k}×{k}"
                    f" coefficient (or its vec), got shape {coefficient.shape}"
                )
            checked.append((coefficient, (matrix + matrix.T) * 0.5 if k == 1 else matrix))
        self.parts = checked

    @staticmethod
    def block_size(coefficient: ca.SX) -> int:
        """k of a stored part: its coefficient is the vec of a k×k matrix (k = 1: a scalar part)."""
        return int(round(np.sqrt(coefficient.numel())))

    def expression(self) -> ca.SX:
        """The scalar ½ xᵀ A(p) x as one SX expression (cheap only for small forms)."""
        x = ca.vertcat(*self.variables)
        total = ca.SX(0)
        for coefficient, matrix in self.parts:
            k = self.block_size(coefficient)
            blocks = ca.reshape(x, k, x.numel() // k)  # column i holds the variables i·k … i·k + k − 1
            square = ca.reshape(coefficient, k, k)
            coo = matrix.tocoo()
            quadratic = sum(
                float(a) * ca.mtimes(blocks[:, i].T, ca.mtimes(square, blocks[:, j]))
                for i, j, a in zip(coo.row, coo.col, coo.data)
            )
            total += 0.5 * quadratic
        return total


Energy = ca.SX | QuadraticForm | float | Sequence["Energy"]


def energy_terms(energy: Energy) -> list[ca.SX | QuadraticForm]:
    """Flatten an energy into its scalar SX terms and quadratic forms, dropping exact zeros."""
    if isinstance(energy, QuadraticForm):
        return [energy]
    if isinstance(energy, (list, tuple)):
        return [term for item in energy for term in energy_terms(item)]
    expression = ca.SX(energy)
    if expression.shape != (1, 1):
        raise ModelError(f"an energy must be a scalar, got shape {expression.shape}")
    return [] if expression.is_zero() else [expression]


@dataclass(frozen=True)
class Port:
    """The small displacement u and small rotation θ (3-vectors, global frame) of a material point.

    ``position`` is the point's reference location in the global frame [m]; ``owner`` names the
    component whose ``coordinates`` u and θ depend on. Connections are built on ports only.
    """

    name: str
    owner: str
    u: ca.SX
    theta: ca.SX
    position: np.ndarray = field(default_factory=lambda: np.zeros(3))
    coordinates: tuple[Coordinate, ...] = ()

    def __post_init__(self) -> None:
        for label, value in (("u", self.u), ("theta", self.theta)):
            if ca.SX(value).shape != (3, 1):
                raise ModelError(f"port {self.name}: {label} must be a 3-vector, got {ca.SX(value).shape}")
        object.__setattr__(self, "u", ca.SX(self.u))
        object.__setattr__(self, "theta", ca.SX(self.theta))
        object.__setattr__(self, "position", np.asarray(self.position, dtype=float).reshape(3))
        object.__setattr__(self, "coordinates", tuple(self.coordinates))

    def velocity(self) -> tuple[ca.SX, ca.SX]:
        """(u̇, θ̇): the rates of the port's displacement and rotation."""
        return rate(self.u, self.coordinates), rate(self.theta, self.coordinates)

    @staticmethod
    def ground(position: Sequence[float] = (0.0, 0.0, 0.0), name: str = "ground") -> Port:
        """A port fixed in space: u = θ = 0."""
        return Port(name, "ground", ca.SX.zeros(3), ca.SX.zeros(3), np.asarray(position, dtype=float))


class Element:
    """Anything that adds energy to a system; it owns named parameters.

    Subclasses override :meth:`kinetic_energy`, :meth:`potential_energy`, :meth:`dissipation` and
    :meth:`work`; each returns an :data:`Energy` (zero by default). ``group`` labels the element for
    reporting (strain-energy shares are given per element and per group).

    The contract the assembly (:meth:`gearsym.system.System.assemble`) enforces, naming the element:

    * every energy is quadratic in the coordinates and velocities, or the caller states its
      linearisation about q = q̇ = 0 (``System.add(element, linearise=True)``);
    * time t (:data:`gearsym.elements.TIME`) may enter V and W only — the stiffness and the loads;
      M and C are constant;
    * an element whose V or W depends on time overrides :meth:`static_potential_energy` and
      :meth:`static_work` with their means (time-varying parts replaced by their averages over the
      excitation period), free of time; the static equilibrium, the modes and the split of
      K(t) = K̄ + ΔK(t) for time integration use them.
    """

    def __init__(self, name: str, group: str | None = None) -> None:
        if "." in name:
            raise ModelError(f"element name {name!r} is invalid: element names may not contain '.'")
        self.name = check_name(name, "element")
        self.group = group or type(self).__name__
        self._parameters: dict[str, Parameter] = {}

    def parameter(
        self,
        local_name: str,
        value: float,
        unit: str,
        description: str,
        *,
        lower: float = float("-inf"),
        upper: float = float("inf"),
        lower_inclusive: bool = True,
        source: str = "",
    ) -> ca.SX:
        """Declare a parameter ``<element>.<local_name>`` and return its symbol."""
        name = f"{self.name}.{local_name}"
        if name in self._parameters:
            raise ModelError(f"duplicate parameter name {name!r} in element {self.name}")
        parameter = Parameter(name, value, unit, description, lower, upper, lower_inclusive, source)
        self._parameters[name] = parameter
        return parameter.symbol

    def share(self, parameter: Parameter) -> ca.SX:
        """Use a parameter declared elsewhere (a shared material constant); return its symbol."""
        existing = self._parameters.get(parameter.name)
        if existing is not None and existing is not parameter:
            raise ModelError(f"duplicate parameter name {parameter.name!r} in element {self.name}")
        self._parameters[parameter.name] = parameter
        return parameter.symbol

    def get_parameter(self, name: str) -> Parameter:
        """The parameter of this element called ``name`` (local or full name)."""
        for key in (name, f"{self.name}.{name}"):
            if key in self._parameters:
                return self._parameters[key]
        raise ModelError(f"element {self.name} has no parameter {name!r}; it has {sorted(self._parameters)}")

    @property
    def parameters(self) -> tuple[Parameter, ...]:
        """The parameters this element declared or shares."""
        return tuple(self._parameters.values())

    @property
    def coordinates(self) -> tuple[Coordinate, ...]:
        """The coordinates this element owns (none for a connection)."""
        return ()

    def kinetic_energy(self) -> Energy:
        """T(q, q̇; p) [J]."""
        return 0.0

    def potential_energy(self) -> Energy:
        """V(q, t; p) [J]."""
        return 0.0

    def dissipation(self) -> Energy:
        """Rayleigh dissipation function D(q̇; p) [W]; the damping force is ∂D/∂q̇."""
        return 0.0

    def work(self) -> Energy:
        """W(q, t; p) [J], the work of external loads; the generalized force is Q = ∂W/∂q."""
        return 0.0

    def static_potential_energy(self) -> Energy:
        """V̄ for static analysis: time-varying parts replaced by their means (default: V itself, if free of time)."""
        return self.potential_energy()

    def static_work(self) -> Energy:
        """W̄ for static analysis: time-varying loads replaced by their means (default: W itself, if free of time)."""
        return self.work()

    def describe(self) -> str:
        """One line saying what the element is, for model summaries."""
        doc = (type(self).__doc__ or "").strip().splitlines()
        return doc[0] if doc else type(self).__name__


class Component(Element):
    """An element that owns generalized coordinates and exposes ports."""

    def __init__(self, name: str, group: str | None = None) -> None:
        super().__init__(name, group)
        self._coordinates: list[Coordinate] = []
        self._coordinate_names: dict[str, Coordinate] = {}

    def coordinate(
        self,
        local_name: str,
        unit: str,
        description: str,
        *,
        kind: str = "",
        axis: str | None = None,
        tags: dict[str, object] | None = None,
    ) -> Coordinate:
        """Declare a coordinate ``<component>.<local_name>`` and return it."""
        name = f"{self.name}.{local_name}"
        if name in self._coordinate_names:
            raise ModelError(f"duplicate coordinate name {name!r} in component {self.name}")
        coordinate = Coordinate(name, unit, description, self.name, kind, axis, dict(tags or {}))
        self._coordinates.append(coordinate)
        self._coordinate_names[name] = coordinate
        return coordinate

    @property
    def coordinates(self) -> tuple[Coordinate, ...]:
        return tuple(self._coordinates)

    def coordinate_named(self, local_name: str) -> Coordinate:
        """The coordinate ``<component>.<local_name>``."""
        name = f"{self.name}.{local_name}"
        if name in self._coordinate_names:
            return self._coordinate_names[name]
        raise ModelError(
            f"component {self.name} has no coordinate {local_name!r}; it has "
            f"{[c.name.split('.', 1)[1] for c in self._coordinates]}"
        )


class Connection(Element):
    """An element without coordinates that adds energy between ports (or a port and ground)."""


def rate(expression: ca.SX, coordinates: Iterable[Coordinate]) -> ca.SX:
    """The time derivative of an expression of coordinates: ∂e/∂q · q̇ (no explicit time dependence)."""
    coordinates = list(coordinates)
    if not coordinates:
        return ca.SX.zeros(ca.SX(expression).shape)
    q = ca.vertcat(*[c.q for c in coordinates])
    v = ca.vertcat(*[c.v for c in coordinates])
    return ca.jtimes(ca.SX(expression), q, v)


def coordinates_in(expression: ca.SX, candidates: Iterable[Coordinate]) -> list[Coordinate]:
    """The coordinates among ``candidates`` whose q symbol occurs in ``expression``."""
    present = {s.element_hash() for s in ca.symvar(ca.SX(expression))}
    return [c for c in candidates if c.q.element_hash() in present]
