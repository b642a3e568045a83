"""A system: elements, rigid joins and grounded coordinates, assembled into a :class:`Model`.

Assembly collects the coordinates q and parameters p of all elements, applies the joins (a
coordinate identified with another: a gear sitting on a shaft node moves with it) and the grounds
(a coordinate held at zero), substitutes the numbers of the parameters that are not to stay
symbolic, and derives M(p), C(p), K(t, p), F(t, p) by Lagrange's equations (:mod:`gearsym.lagrange`).
"""

from __future__ import annotations

from collections.abc import Iterable, Iterator, Sequence
from contextlib import contextmanager
from dataclasses import dataclass

import numpy as np

from gearsym.casadi_setup import ca, to_scipy
from gearsym.component import Element, QuadraticForm, energy_terms
from gearsym.elements import TIME, ScalarSpringLaw
from gearsym.errors import GearsymError, ModelError
from gearsym.lagrange import (
    DISSIPATION,
    KIND_NAMES,
    KINETIC,
    POTENTIAL,
    WORK,
    LinearSystemParts,
    SparseSum,
    add_quadratic_form,
    add_scalar_spring,
    add_scalar_term,
)
from gearsym.model import ElementParts, Model, SpringInfo, StatedTerm, TimeVaryingStiffness, _matrix_function
from gearsym.symbols import Coordinate, Parameter, coordinate_of_symbol

#: The errors CasADi raises from its C++ core or its SWIG argument checks.
CASADI_ERRORS = (RuntimeError, TypeError, NotImplementedError)

#: Relative size of K_e(t) − K̄_e outside an element's time-varying entries above which its static
#: potential energy is refused as no mean of its potential energy.
MEAN_MISMATCH_TOLERANCE = 1e-9

#: The energies in the order they are differentiated: (kind, method, the method stating its static mean).
#: T and D have none: M and C are constant, one derivative serves the dynamic and the static model.
_ENERGIES = (
    (KINETIC, "kinetic_energy", None),
    (DISSIPATION, "dissipation", None),
    (POTENTIAL, "potential_energy", "static_potential_energy"),
    (WORK, "work", "static_work"),
)

#: The energies of :class:`ScalarSpringLaw` that its rank-one assembly stands for.
_SPRING_ENERGIES = ("potential_energy", "static_potential_energy", "dissipation")


@dataclass(frozen=True)
class _Join:
    removed: Coordinate
    kept: Coordinate


class System:
    """A set of elements, joins and grounds that assembles into a :class:`Model`."""

    def __init__(self, name: str = "system") -> None:
        self.name = name
        self._elements: dict[str, Element] = {}
        self._linearise: set[str] = set()
        self._joins: list[_Join] = []
        self._grounded: list[Coordinate] = []

    def add(self, *elements: Element, linearise: bool = False) -> None:
        """Add elements; element names must be unique in the system.

        The linear model needs energies quadratic in the coordinates and velocities; assembly refuses
        a term that is not. ``linearise=True`` states that these elements' energies are to be replaced
        by their second-order Taylor expansion about q = q̇ = 0 (the model lists the elements that
        were: :attr:`gearsym.model.Model.linearised_elements`).
        """
        for element in elements:
            if not isinstance(element, Element):
                raise ModelError(f"System.add takes elements, got {type(element).__name__}")
            if element.name in self._elements:
                raise ModelError(f"duplicate element name {element.name!r}: element names must be unique")
            self._elements[element.name] = element
            if linearise:
                self._linearise.add(element.name)

    def element(self, name: str) -> Element:
        """The element called ``name``."""
        try:
            return self._elements[name]
        except KeyError:
            raise ModelError(f"system {self.name} has no element {name!r}") from None

    @property
    def elements(self) -> tuple[Element, ...]:
        """The elements in the order they were added."""
        return tuple(self._elements.values())

    def join(self, removed: Sequence[Coordinate], kept: Sequence[Coordinate]) -> None:
        """Identify each coordinate of ``removed`` with the matching one of ``kept`` (a rigid join).

        The removed coordinates disappear from the model; every energy that used them now uses the
        kept ones (e.g. the six coordinates of a gear with those of the shaft node it sits on).
        """
        removed, kept = list(removed), list(kept)
        if len(removed) != len(kept):
            raise ModelError(f"join: {len(removed)} coordinates cannot be joined to {len(kept)}")
        for a, b in zip(removed, kept):
            if a is b:
                raise ModelError(f"join: coordinate {a.name} cannot be joined to itself")
            self._joins.append(_Join(a, b))

    def ground(self, *coordinates: Coordinate) -> None:
        """Hold coordinates at zero: they are removed from the model."""
        self._grounded.extend(coordinates)

    # ------------------------------------------------------------------ assembly
    def _all_coordinates(self) -> list[Coordinate]:
        coordinates: list[Coordinate] = []
        names: dict[str, str] = {}
        for element in self._elements.values():
            for coordinate in element.coordinates:
                if coordinate.name in names:
                    raise ModelError(f"duplicate coordinate name {coordinate.name!r}")
                names[coordinate.name] = element.name
                coordinates.append(coordinate)
        return coordinates

    def _all_parameters(self) -> list[Parameter]:
        parameters: dict[str, Parameter] = {}
        for element in self._elements.values():
            for parameter in element.parameters:
                existing = parameters.get(parameter.name)
                if existing is not None and existing is not parameter:
                    raise ModelError(
                        f"duplicate parameter name {parameter.name!r}: two different parameters share it"
                    )
                parameters[parameter.name] = parameter
        return list(parameters.values())

    def _resolve(self, coordinates: list[Coordinate]) -> dict[int, Coordinate | None]:
        """Map each removed coordinate (by id) to the coordinate it became, or None if grounded."""
        known = {id(c) for c in coordinates}
        for join in self._joins:
            for c in (join.removed, join.kept):
                if id(c) not in known:
                    raise ModelError(
                        f"join: coordinate {c.name} belongs to a component that is not in system {self.name}"
                    )
        for c in self._grounded:
            if id(c) not in known:
                raise ModelError(f"ground: coordinate {c.name} belongs to a component that is not in system {self.name}")
        target: dict[int, Coordinate | None] = {}
        for join in self._joins:
            if id(join.removed) in target:
                raise ModelError(f"join: coordinate {join.removed.name} is joined twice")
            target[id(join.removed)] = join.kept
        for c in self._grounded:
            target[id(c)] = None

        def final(c: Coordinate, seen: tuple[int, ...] = ()) -> Coordinate | None:
            if id(c) not in target:
                return c
            if id(c) in seen:
                raise ModelError(f"join: coordinate {c.name} is joined in a cycle")
            nxt = target[id(c)]
            return None if nxt is None else final(nxt, seen + (id(c),))

        return {id(c): final(c) for c in coordinates if id(c) in target}

    def assemble(self, symbolic: Iterable[str] | None = None) -> Model:
        """Derive the model's equations.

        ``symbolic``: names of the parameters that stay symbolic (inputs of the model's Functions);
        the others are replaced by their values before differentiation. ``None`` keeps every
        parameter symbolic, so that any value can be changed without rebuilding.
        """
        coordinates = self._all_coordinates()
        parameters = self._all_parameters()
        resolved = self._resolve(coordinates)
        free = [c for c in coordinates if id(c) not in resolved]
        if not free:
            raise ModelError(f"system {self.name} has no coordinates: add a component with coordinates")

        by_name = {p.name: p for p in parameters}
        if symbolic is None:
            kept_parameters = parameters
        else:
            symbolic = list(symbolic)
            unknown = [n for n in symbolic if n not in by_name]
            if unknown:
                raise ModelError(f"assemble: unknown parameter(s) {unknown}; the system has {sorted(by_name)}")
            kept_parameters = [p for p in parameters if p.name in symbolic]
        fixed = [p for p in parameters if p not in kept_parameters]

        old = [c.q for c in resolved_keys(coordinates, resolved)] + [c.v for c in resolved_keys(coordinates, resolved)]
        new = [_image(resolved[id(c)], "q") for c in resolved_keys(coordinates, resolved)] + [
            _image(resolved[id(c)], "v") for c in resolved_keys(coordinates, resolved)
        ]
        old += [p.symbol for p in fixed]
        new += [ca.SX(p.value) for p in fixed]
        substitute = _Substitution(old, new)

        q_index = {c.q.element_hash(): i for i, c in enumerate(free)}
        v_index = {c.v.element_hash(): i for i, c in enumerate(free)}
        allowed = set(q_index) | set(v_index) | {p.symbol.element_hash() for p in kept_parameters}
        allowed.add(TIME.element_hash())
        context = _Assembly(free, coordinates, resolved, substitute, q_index, v_index, allowed,
                            _symbol_owners(self._elements.values(), parameters))
        p = ca.vertcat(*[parameter.symbol for parameter in kept_parameters]) if kept_parameters else ca.SX(0, 1)
        p_values = np.array([parameter.value for parameter in kept_parameters], dtype=float)

        element_parts: list[ElementParts] = []
        stated: list[StatedTerm] = []
        springs: list[SpringInfo] = []
        varying: list[TimeVaryingStiffness] = []
        linearised: list[str] = []
        for element in self._elements.values():
            spring = _spring_info(element, context) if isinstance(element, ScalarSpringLaw) else None
            parts, terms, nonquadratic = context.differentiate(element, element.name in self._linearise, spring)
            element_parts.append(parts)
            stated.extend(terms)
            if nonquadratic:
                linearised.append(element.name)
            if spring is not None:
                springs.append(spring)
            else:
                variation = _time_varying_stiffness(parts, p, p_values)
                if variation is not None:
                    varying.append(variation)

        return Model(
            name=self.name,
            coordinates=tuple(free),
            parameters=tuple(kept_parameters),
            fixed_parameters=tuple(fixed),
            element_parts=tuple(element_parts),
            stated_terms=tuple(stated),
            springs=tuple(springs),
            time_varying_stiffness=tuple(varying),
            linearised_elements=tuple(linearised),
        )


@dataclass
class _Assembly:
    """What differentiating one element's energies needs: the free coordinates, substitutions and symbol rules."""

    free: list[Coordinate]
    coordinates: list[Coordinate]
    resolved: dict[int, Coordinate | None]
    substitute: _Substitution
    q_index: dict[int, int]
    v_index: dict[int, int]
    allowed: set[int]
    owners: dict[int, str]

    def __post_init__(self) -> None:
        self.q = ca.vertcat(*[c.q for c in self.free])
        self.v = ca.vertcat(*[c.v for c in self.free])
        self.motion = ca.vertcat(self.q, self.v)

    def differentiate(self, element: Element, linearise: bool,
                      spring: SpringInfo | None = None) -> tuple[ElementParts, list[StatedTerm], bool]:
        """The element's dynamic and static parts, its stated terms, and whether a term was linearised.

        Every energy is checked: symbols of this system only; static energies free of time; T and D
        without time in M and C; each term quadratic in (q, q̇) unless ``linearise``. A failure names
        the element, the energy and the term; a CasADi error is wrapped likewise.

        What the dynamic and the static model have in common is derived once and shared (the same
        block objects in both): T and D always; V and W when the element keeps the default static
        energy (V̄ = V, W̄ = W). A scalar spring whose gradient a(p) depends on parameters (``spring``: its
        law's data, free of q and q̇, energies not overridden) gets its V, V̄ and D in rank-one form
        (:func:`gearsym.lagrange.add_scalar_spring`); with a numeric a its Hessians are k and c times
        constants, as cheap to differentiate as to state.
        """
        n = len(self.free)
        dynamic, static = LinearSystemParts(n), LinearSystemParts(n)
        stated: list[StatedTerm] = []
        nonquadratic = False
        rank_one = spring is not None and _states_spring_law(element) and not spring.direction.is_constant() and not (
            ca.depends_on(ca.vertcat(spring.direction.T, spring.stiffness, spring.mean_stiffness, spring.offset,
                                     spring.mean_offset, spring.damping), self.motion))
        for kind, method, static_method in _ENERGIES:
            if rank_one and kind in (POTENTIAL, DISSIPATION):
                self._spring_contributions(element, kind, spring, dynamic, static)
                stated.append(StatedTerm(element.name, kind, self._spring_energy(kind, spring), None))
                continue
            if static_method is None or not _overrides(element, static_method):
                passes = [(method, True, True)]  # one derivative serves both models
            else:
                passes = [(method, True, False), (static_method, False, True)]
            for source, to_dynamic, to_static in passes:
                targets = [parts for parts, wanted in ((dynamic, to_dynamic), (static, to_static)) if wanted]
                with _attributed(element, kind, source):
                    terms = energy_terms(getattr(element, source)())
                for number, term in enumerate(terms, 1):
                    contribution, expression, index, linearised = self._term(
                        element, kind, source, number, term, linearise, static_method if to_static else None)
                    nonquadratic = nonquadratic or linearised
                    for target in targets:
                        target.add(contribution)
                    if to_dynamic:
                        stated.append(StatedTerm(element.name, kind, expression, index))
        return ElementParts(element.name, element.group, element.describe(), dynamic, static), stated, nonquadratic

    def _term(self, element: Element, kind: str, method: str, number: int, term: ca.SX | QuadraticForm,
              linearise: bool, static_method: str | None
              ) -> tuple[LinearSystemParts, ca.SX | QuadraticForm, list[int | None] | None, bool]:
        """Term ``number`` of ``method``: its contributions to M, C, K, F, the term as stated (substituted), its
        form index, and whether it was linearised. ``static_method`` names the static energy the term also stands
        for (then it must be free of time)."""
        contribution = LinearSystemParts(len(self.free))
        where = _where(kind, method, number)
        if isinstance(term, QuadraticForm):
            with _attributed(element, kind, method):
                form = self.substitute.form(term)
            index = [_form_index(s, self.q_index, self.v_index, self.resolved, self.coordinates, element)
                     for s in term.variables]
            coefficients = ca.vertcat(*[c for c, _ in form.parts])
            _check_symbols(coefficients, self.allowed, self.owners, element)
            self._check_time(element, kind, method, number, coefficients, static_method)
            linearised = False
            if ca.depends_on(coefficients, self.motion):
                self._refuse_unless(linearise, element, where, "a quadratic form whose matrix depends on the"
                                    " coordinates or velocities")
                linearised = True
                zero = ca.SX.zeros(self.motion.shape)
                form = QuadraticForm(list(form.variables),
                                     [(ca.substitute(c, self.motion, zero), m) for c, m in form.parts])
            with _attributed(element, kind, method):
                add_quadratic_form(contribution, kind, form, index)
            return contribution, form, index, linearised
        with _attributed(element, kind, method):
            expression = self.substitute(term)
        _check_symbols(expression, self.allowed, self.owners, element)
        self._check_time(element, kind, method, number, expression, static_method)
        with _attributed(element, kind, method):
            quadratic = add_scalar_term(contribution, kind, expression, self.q_index, self.v_index)
        if not quadratic:
            self._refuse_unless(linearise, element, where, _short(expression))
        return contribution, expression, None, not quadratic

    def _spring_energy(self, kind: str, spring: SpringInfo) -> ca.SX:
        """The law's V = ½ k (aᵀq + e)² or D = ½ c (aᵀq̇)², written in its gradient a (whose nodes it shares)."""
        if kind == DISSIPATION:
            return 0.5 * spring.damping * ca.mtimes(spring.direction, self.v) ** 2
        return 0.5 * spring.stiffness * (ca.mtimes(spring.direction, self.q) + spring.offset) ** 2

    @staticmethod
    def _spring_contributions(element: Element, kind: str, spring: SpringInfo, dynamic: LinearSystemParts,
                              static: LinearSystemParts) -> None:
        """V (k, e), V̄ (k̄, ē) or D (c, to both models) of a scalar spring, in rank-one form."""
        with _attributed(element, kind, "dissipation" if kind == DISSIPATION else "potential_energy"):
            if kind == DISSIPATION:
                shared = LinearSystemParts(dynamic.size)
                add_scalar_spring(shared, kind, spring.direction, spring.damping)
                dynamic.add(shared)
                static.add(shared)
            else:
                add_scalar_spring(dynamic, kind, spring.direction, spring.stiffness, spring.offset)
                add_scalar_spring(static, kind, spring.direction, spring.mean_stiffness, spring.mean_offset)

    @staticmethod
    def _check_time(element: Element, kind: str, method: str, number: int, expression: ca.SX,
                    static_method: str | None) -> None:
        """M and C are constant (T and D free of time); a term that also stands for a static energy (the term
        ``number`` of ``static_method``) is a mean, free of time."""
        if not ca.depends_on(expression, TIME):
            return
        if kind in (KINETIC, DISSIPATION):
            raise ModelError(f"element {element.name}: {_where(kind, method, number)} depends on time; only the"
                             " stiffness and the loads may vary in time (M and C are constant)")
        if static_method is not None:
            raise ModelError(
                f"element {element.name}: {_where(kind, static_method, number)} depends on time; {static_method}() must"
                " state the mean (its time-varying parts replaced by their means over the excitation period) for the"
                " static equilibrium and the modes"
            )

    @staticmethod
    def _refuse_unless(linearise: bool, element: Element, where: str, what: str) -> None:
        if not linearise:
            raise ModelError(
                f"element {element.name}: {where} is not quadratic in the coordinates and velocities ({what}); the"
                " linear model needs quadratic energies — state its linearisation about q = q̇ = 0 with"
                f" System.add({element.name}, linearise=True)"
            )


@contextmanager
def _attributed(element: Element, kind: str, method: str) -> Iterator[None]:
    """Re-raise an error met while building or differentiating an energy, naming the element and the energy."""
    where = f"element {element.name}: {KIND_NAMES[kind]} ({method}())"
    try:
        yield
    except GearsymError as error:
        raise ModelError(f"{where}: {error}") from error
    except CASADI_ERRORS as error:
        raise ModelError(f"{where}: CasADi failed: {error}") from error


def _where(kind: str, method: str, number: int) -> str:
    """How an error names a term: "potential energy V, potential_energy() term 2"."""
    return f"{KIND_NAMES[kind]}, {method}() term {number}"


def _overrides(element: Element, method: str) -> bool:
    """True if the element's class states ``method`` itself rather than inheriting :class:`Element`'s default."""
    return getattr(type(element), method) is not getattr(Element, method)


def _states_spring_law(element: Element) -> bool:
    """True if the element's V, V̄ and D are those of :class:`ScalarSpringLaw` (none overridden)."""
    return all(getattr(type(element), name) is getattr(ScalarSpringLaw, name) for name in _SPRING_ENERGIES)


def _short(expression: ca.SX, limit: int = 120) -> str:
    text = str(expression)
    return text if len(text) <= limit else f"{text[:limit]}…"


def _time_varying_stiffness(parts: ElementParts, p: ca.SX, p_values: np.ndarray) -> TimeVaryingStiffness | None:
    """The coordinates touched by the time-varying entries of an element's stiffness K_e(t), or None.

    The time-varying part of K_e(t) must live on those entries: K_e(t) − K̄_e (K̄_e from the static
    potential energy, the stated mean) is refused if it is not zero elsewhere at the default values.
    """
    stiffness = parts.dynamic.stiffness
    touched: set[int] = set()
    for block in stiffness.blocks:
        if not ca.depends_on(block, TIME):
            continue
        rows, cols = block.sparsity().get_triplet()
        varying = ca.jacobian(block.nz[:], TIME).sparsity().row()  # the nonzeros that depend on t
        touched.update(rows[i] for i in varying)
        touched.update(cols[i] for i in varying)
    for coefficient, matrix in stiffness.affine:
        if ca.depends_on(coefficient, TIME):
            coo = matrix.tocoo()
            touched.update(coo.row.tolist())
            touched.update(coo.col.tolist())
    for part in stiffness.kronecker:
        if ca.depends_on(part.coefficient, TIME):
            touched.update(int(i) for i in part.index if i >= 0)
    if not touched:
        return None
    index = tuple(sorted(touched))
    difference = SparseSum.difference(stiffness, parts.static.stiffness)
    variation = to_scipy(_matrix_function("variation", [TIME, p], ["t", "p"], difference)(0.0, p_values)).tocoo()
    mean = to_scipy(_matrix_function("mean", [p], ["p"], parts.static.stiffness)(p_values))
    scale = max(abs(variation.data).max(initial=0.0), abs(mean.data).max(initial=0.0), 1e-300)
    outside = ~(np.isin(variation.row, index) & np.isin(variation.col, index))
    if abs(variation.data[outside]).max(initial=0.0) > MEAN_MISMATCH_TOLERANCE * scale:
        raise ModelError(
            f"element {parts.name}: its static potential energy differs from its potential energy in stiffness"
            " entries that do not vary in time; static_potential_energy() must replace only the time-varying parts"
            " by their means"
        )
    return TimeVaryingStiffness(parts.name, parts.group, index)


def resolved_keys(coordinates: list[Coordinate], resolved: dict[int, Coordinate | None]) -> list[Coordinate]:
    """The coordinates removed by joins or grounds, in declaration order."""
    return [c for c in coordinates if id(c) in resolved]


def _image(coordinate: Coordinate | None, which: str) -> ca.SX:
    if coordinate is None:
        return ca.SX(0)
    return coordinate.q if which == "q" else coordinate.v


class _Substitution:
    """Replaces removed coordinates, their velocities and fixed parameters in expressions.

    An expression free of them is returned as it is, not rebuilt: the model then shares its nodes
    with the elements that stated it (a saved model stores them once), and no time is spent copying.
    """

    def __init__(self, old: list[ca.SX], new: list[ca.SX]) -> None:
        self.old = ca.vertcat(*old) if old else None
        self.new = ca.vertcat(*new) if new else None

    def __call__(self, expression: ca.SX) -> ca.SX:
        expression = ca.SX(expression)
        if self.old is None or not ca.depends_on(expression, self.old):
            return expression
        return ca.substitute(expression, self.old, self.new)

    def form(self, form: QuadraticForm) -> QuadraticForm:
        if self.old is None or not ca.depends_on(ca.vertcat(*[c for c, _ in form.parts]), self.old):
            return form
        return QuadraticForm(list(form.variables), [(self(c), m) for c, m in form.parts])


def _form_index(
    symbol: ca.SX,
    q_index: dict[int, int],
    v_index: dict[int, int],
    resolved: dict[int, Coordinate | None],
    coordinates: list[Coordinate],
    element: Element,
) -> int | None:
    h = symbol.element_hash()
    if h in q_index:
        return q_index[h]
    if h in v_index:
        return v_index[h]
    for c in coordinates:
        if h in (c.q.element_hash(), c.v.element_hash()) and id(c) in resolved:
            image = resolved[id(c)]
            if image is None:
                return None
            return q_index[image.q.element_hash()]
    raise ModelError(
        f"element {element.name}: a quadratic form uses {symbol.name()}, which is no coordinate of this system"
    )


def _symbol_owners(elements: Iterable[Element], parameters: list[Parameter]) -> dict[int, str]:
    owners: dict[int, str] = {}
    for element in elements:
        for c in element.coordinates:
            owners[c.q.element_hash()] = f"coordinate {c.name}"
            owners[c.v.element_hash()] = f"velocity of coordinate {c.name}"
    for p in parameters:
        owners[p.symbol.element_hash()] = f"parameter {p.name}"
    return owners


def _check_symbols(expression: ca.SX, allowed: set[int], owners: dict[int, str], element: Element) -> None:
    for symbol in ca.symvar(ca.SX(expression)):
        if symbol.element_hash() not in allowed:
            what = owners.get(symbol.element_hash())
            stray = coordinate_of_symbol(symbol)
            if what is None and stray is not None:
                raise ModelError(
                    f"element {element.name} uses coordinate {stray.name} of component {stray.owner}, which is not"
                    " part of this system (add the component, or connect to one that is)"
                )
            if what is None:
                raise ModelError(
                    f"element {element.name} uses symbol {symbol.name()!r}, which belongs to no element of this"
                    f" system (a port or parameter of a component that was not added?)"
                )
            raise ModelError(f"element {element.name} uses {what}, which is not part of this system")


def _spring_info(spring: ScalarSpringLaw, context: _Assembly) -> SpringInfo:
    deflection = context.substitute(spring.deflection)
    _check_symbols(deflection, context.allowed, context.owners, spring)
    q = context.q
    direction = ca.sparsify(ca.jacobian(deflection, q))  # structural zeros dropped: a's pattern is what δ depends on
    values = [context.substitute(x) for x in (spring.stiffness, spring.mean_stiffness, spring.offset,
                                              spring.mean_offset, spring.damping)]
    for value in values:
        _check_symbols(value, context.allowed, context.owners, spring)
    constant = ca.substitute(deflection, q, ca.SX.zeros(q.shape))
    return SpringInfo(
        name=spring.name,
        group=spring.group,
        direction=direction,
        stiffness=values[0],
        mean_stiffness=values[1],
        offset=values[2] + constant,
        mean_offset=values[3] + constant,
        damping=values[4],
        unilateral=spring.unilateral,
    )
