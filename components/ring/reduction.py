"""The flexible ring reduced to a fixed basis, valid at one parameter point or over a design box.

Basis Φ (numeric, computed once; :mod:`components.ring.parametric_basis`): at every sample point, the
ring's modes below the cutoff and the static correction modes of the load sites (``loads``: a mesh's
contact line; for each site and load direction — ``load_directions``, e.g. the mesh's contact normal, or
the three global directions — the static response K⁻¹F to a unit force through it, "modal truncation
augmentation", Craig & Kurdila, *Fundamentals of Structural Dynamics*, 2006, §14.6), compressed per wave
block (modes) and per harmonic class of the loads (corrections).

* One point (no ``box``): the sample point is the nominal one (``overrides``, by default the parameters'
  own values), every independent vector is kept (``tolerance`` 0) and the basis is exact there: the
  kept modes are the full ring's and the static response to the loads is exact. A fixed basis is
  first-order only away from its point (the Ritz unknowns are amplitudes of functions of t = r̄/h, so
  a fixed Φ stretches radially with γ: at γ = 1.105 for a basis made at 1.1 some frequency is already
  0.2 % off), so every parameter that determines the basis — γ, B, E, ν, ρ, K_t, K_a — is pinned to
  the basis point: another value is refused (:meth:`gearsym.Parameter.restrict`).
* A design box (``box``: full parameter name → (lower, upper), e.g. ``{"ring.gamma": (1.06, 1.30)}``):
  the samples are the nominal point and the tensor grid of first-kind Chebyshev points
  (:meth:`components.ring.design_box.DesignBox.chebyshev_grid`, ``points_per_axis``, default
  :data:`DEFAULT_POINTS_PER_AXIS`) of the box enlarged by :data:`TRAINING_MARGIN` on each side, spaced
  evenly in log(γ − 1) — the thickness h — and in the log of the other scale quantities (ν evenly). The
  outermost nodes then lie just beyond the faces, so the box's corners are not samples but lie between
  them. Only modes below the cutoff at the samples enter: a mode below it somewhere in the box is below it
  at the samples on its lower-frequency side (modes above the cutoff taken with a margin of 10 % changed
  the 5-MW stage's frequencies by < 6e-4 in the study's setting). The basis is compressed to ``tolerance``
  (default :data:`DEFAULT_BOX_TOLERANCE`): every snapshot's relative residual in the energy norm is at most that. Each boxed parameter is restricted to
  its range; the others are pinned to the nominal point.
* ``samples``: further sample points (full names → values) joining the basis; they widen the basis, not
  the values it accepts (declare a box for that).

The Rayleigh damping parameters do not determine the basis and stay free.

Accuracy over the box is measured, not assumed (study ``box_convergence``: the 5-MW stage over the seed
paper's box against rings reduced at each test point). Frequencies and compliances converge like the
tolerance squared, a displacement or stress at a point like the tolerance itself, and slowly: the ring's
stresses at the tooth lines, a local field of the contact deformation, are within about 3 % over the 5-MW
box at the defaults; a smaller ``correction_tolerance`` (about twice as many corrections at 1e-3) brings them
down at the cost of coordinates.

With q = Φη the energies are ½ η̇ᵀ Φᵀ M(p) Φ η̇ and ½ ηᵀ Φᵀ K(p) Φ η; since M(p), K(p) are affine in
their atoms (:mod:`components.ring.energy`), ΦᵀK(p)Φ = Σ_atoms a(p) ΦᵀAΦ stays symbolic in γ, B, E,
ν, ρ and the support stiffnesses at the cost of a few sparse m×m matrices (docs/ring-notes.md). At the
nominal point the reduced M is the identity and K is diagonal within the mode coordinates of a block
and within the corrections of a class.

Coordinates ``<name>.eta<j>`` (kind "modal"; tags mode, wave, family, correction, frequency_hz — the
Ritz frequency at the nominal point; a correction's wave is its harmonic class, see
:class:`components.ring.parametric_basis.RingBasis`). The reduced ring has its own parameters, with the
full ring's names and the nominal values, and exposes the same ports, operators and recovery.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping, Sequence

import numpy as np
import scipy.linalg

from components.ring.design_box import DesignBox
from components.ring.elastic import ElasticRing
from components.ring.flexible import FlexibleRing
from components.ring.modes import lowest_frequencies, ring_modes
from components.ring.parameters import ring_symbols
from components.ring.parametric_basis import CORRECTION_TOLERANCE_FACTOR, parametric_basis
from components.ring.sites import RingSite
from gearsym import ModelError, Parameter, QuadraticForm, ca

#: Default relative residual (energy norm) of every snapshot in a box basis: from the study box_convergence (the
#: 5-MW stage over the seed paper's box within half of every target with the fewest coordinates).
DEFAULT_BOX_TOLERANCE = 3e-2
#: Default Chebyshev points per boxed axis (the study box_convergence's setting: 4³ + 1 sample points for its box).
DEFAULT_POINTS_PER_AXIS = 4
#: The sample grid covers the design box enlarged by this fraction of each axis on both sides (in the axis' spacing):
#: with 4 first-kind Chebyshev points per axis the outermost ones then lie just beyond the faces (at −0.4 %).
TRAINING_MARGIN = 0.045
#: Origin c of the log spacing log(value − c) of each ring parameter's axis (γ: the thickness h ∝ γ − 1; ν is
#: spaced evenly). A support stiffness boxed from 0 is spaced evenly.
LOG_ORIGINS = {"gamma": 1.0, "face_width": 0.0, "youngs_modulus": 0.0, "density": 0.0,
               "support_transverse": 0.0, "support_axial": 0.0}


class ReducedRing(ElasticRing):
    """``ring`` reduced to its modes below ``cutoff`` [Hz] plus static correction modes for ``loads``.

    ``load_directions``: one unit 3-vector per load site, the direction of the force through it (a mesh's contact
    normal; default: corrections for all three global directions);
    ``overrides``: the nominal parameter values (full names; default the ring's values); ``box``: full
    name → (lower, upper) of the parameters the reduced ring must be valid over (module docstring);
    ``tolerance``: the largest relative energy-norm residual of a snapshot (default
    :data:`DEFAULT_BOX_TOLERANCE` with a box, 0 — exact — without); ``correction_tolerance``: that of the static
    corrections (default a third of ``tolerance``: the ring's stresses depend on them); ``points_per_axis``: Chebyshev points
    per boxed axis (an int or name → int); ``samples``: further sample points; ``name``: default the ring's.
    """

    def __init__(
        self,
        ring: FlexibleRing,
        *,
        cutoff: float,
        loads: Sequence[RingSite] = (),
        load_directions: Sequence[Sequence[float]] | None = None,
        overrides: Mapping[str, float] | None = None,
        samples: Sequence[Mapping[str, float]] = (),
        box: Mapping[str, tuple[float, float]] | None = None,
        tolerance: float | None = None,
        correction_tolerance: float | None = None,
        points_per_axis: int | Mapping[str, int] = DEFAULT_POINTS_PER_AXIS,
        name: str | None = None,
        group: str | None = None,
    ) -> None:
        label = name or ring.name
        if not isinstance(cutoff, (int, float)) or not math.isfinite(cutoff) or cutoff <= 0:
            raise ModelError(f"reduced ring {label}: cutoff = {cutoff!r} Hz must be a finite number > 0")
        nominal = {p.name: value for p, value in zip(ring.ring_parameters.values(), ring.values(overrides).values())}
        self.box = _design_box(ring, box, nominal, label)
        points = [] if self.box is None else [
            {**nominal, **p} for p in _training_box(ring, self.box).chebyshev_grid(points_per_axis)]
        for values in samples:
            ring.values(values)
        points += [{**nominal, **dict(values)} for values in samples]
        self.tolerance = float(tolerance) if tolerance is not None else (DEFAULT_BOX_TOLERANCE if self.box else 0.0)
        self.correction_tolerance = (CORRECTION_TOLERANCE_FACTOR * self.tolerance if correction_tolerance is None
                                     else float(correction_tolerance))
        super().__init__(label, inner_radius=ring.inner_radius,
                         parameters={**_own_parameters(ring, nominal, label), **ring.damping_parameters},
                         front_face=ring.front_face, group=group or ring.group)
        self._restrict(nominal, list(ring.ring_parameters))
        self._init_fields(ring.layout, ring.axial_set, ring.radial_set)
        self.energy = ring.energy
        self.loads = tuple(loads)
        self.cutoff = float(cutoff)
        self.sample_points = points
        structure = parametric_basis(ring, cutoff=self.cutoff, loads=self.loads, nominal=nominal, points=points,
                                     tolerance=self.tolerance, directions=load_directions,
                                     correction_tolerance=self.correction_tolerance)
        self._check_cutoff(ring, structure.corrections, overrides)
        #: The basis and what each of its vectors is (:class:`components.ring.parametric_basis.RingBasis`).
        self.structure = structure
        #: The fixed numeric basis Φ (full coordinates × reduced coordinates).
        self.basis = structure.vectors
        #: Ritz frequencies [Hz] of the reduced coordinates at the nominal parameter values.
        self.frequencies_hz = np.sqrt(np.clip(structure.eigenvalues, 0.0, None)) / (2 * np.pi)
        #: Per wave number n, Σ_family Φ_bᵀ M_b Φ_b at the nominal parameters: the reduced mass carried by wave n.
        self.wave_mass = self._wave_mass(None)
        self._basis_by_radial = self.basis.reshape(ring.layout.outer_size, ring.layout.radial_size, -1)
        for j, f in enumerate(self.frequencies_hz):
            correction = structure.corrections[j]
            self.coordinate(
                f"eta{j}", "kg^0.5*m",
                f"amplitude of {'static correction mode' if correction else 'mode'} {j} of {self.name}"
                f" ({f:.6g} Hz at the nominal parameters)",
                kind="modal",
                tags={"mode": j, "wave": structure.waves[j], "family": structure.families[j], "correction": correction,
                      "frequency_hz": float(f)},
            )
        self._energies(ring)

    def basis_report(self) -> dict[str, object]:
        """What the basis is and where it is valid: cutoff [Hz], tolerances, design box (None: one point), sample
        points, basis size (modes and static corrections) and the valid range of every basis parameter."""
        return {
            "cutoff_hz": self.cutoff, "tolerance": self.tolerance, "correction_tolerance": self.correction_tolerance,
            "box": None if self.box is None else {name: list(bounds) for name, bounds in self.box.ranges.items()},
            "sample_points": 1 + len(self.sample_points),
            "basis_size": len(self.coordinates), "corrections": int(sum(self.structure.corrections)),
            "valid_ranges": {p.name: list(p.valid_range[:2]) for p in self.ring_parameters.values()
                             if p.valid_range is not None},
        }

    # ------------------------------------------------------------------ construction
    def _restrict(self, nominal: Mapping[str, float], roles: Sequence[str]) -> None:
        """Each boxed parameter to its range, every other basis parameter (``roles``) to its nominal value."""
        for parameter in (self.ring_parameters[role] for role in roles):
            if self.box is not None and parameter.name in self.box.ranges:
                lower, upper = self.box.ranges[parameter.name]
                parameter.restrict(lower, upper, f"the design box the reduced ring {self.name}'s basis was built for")
            else:
                value = nominal[parameter.name]
                parameter.restrict(value, value, f"the basis of the reduced ring {self.name} was computed at "
                                   f"{parameter.name} = {parameter.quantity(value)} only; declare a design box to vary it")

    def _check_cutoff(self, ring: FlexibleRing, corrections: Sequence[bool], overrides: Mapping[str, float] | None) -> None:
        """Refuse a basis without modes: no sample point has a mode below the cutoff."""
        if all(corrections):
            first = lowest_frequencies(ring_modes(ring, overrides), 1)[0]
            raise ModelError(
                f"reduced ring {self.name}: cutoff = {self.cutoff:g} Hz is below the first mode of the ring ({first:.6g} Hz"
                " at the nominal point) at every sample point; the rule is cutoff > the first natural frequency, so that"
                " at least one mode is kept"
            )

    def _energies(self, ring: FlexibleRing) -> None:
        """T, V (and D) as quadratic forms of η with the projected, parameter-affine parts ΦᵀAΦ."""
        symbols = ring_symbols(self.inner_radius, self.symbol)
        keys = {t.atom for t in self.energy.stiffness + self.energy.mass}
        atoms = self.energy.atoms(symbols, keys)
        stiffness = self.energy.project(self.energy.stiffness, self.basis)
        mass = self.energy.project(self.energy.mass, self.basis)
        self._projected = {"stiffness": stiffness, "mass": mass}
        q = [c.q for c in self.coordinates]
        v = [c.v for c in self.coordinates]
        self._potential = QuadraticForm(q, [(atoms[k], m) for k, m in stiffness.items()])
        self._kinetic = QuadraticForm(v, [(atoms[k], m) for k, m in mass.items()])
        self._dissipation = None
        if ring.damping_parameters:
            alpha, beta = (ring.damping_parameters[r].symbol for r in ("mass_damping", "stiffness_damping"))
            parts = [(alpha * atoms[k], m) for k, m in mass.items()] + [(beta * atoms[k], m) for k, m in stiffness.items()]
            self._dissipation = QuadraticForm(v, parts)

    # ------------------------------------------------------------------ modes at parameter values
    def reduced_matrices(self, values: Mapping[str, float] | None = None) -> tuple[np.ndarray, np.ndarray]:
        """(ΦᵀK(p)Φ, ΦᵀM(p)Φ) at the parameter values ``values`` (full names; None: nominal; names that are not this
        ring's are ignored; a basis parameter outside its valid range is refused), Σ_atoms a(p) ΦᵀAΦ."""
        own = {p.name for p in self.ring_parameters.values()}
        symbols = ring_symbols(self.inner_radius, self.values({k: v for k, v in (values or {}).items() if k in own}))
        out = []
        for kind in ("stiffness", "mass"):
            projected = self._projected[kind]
            atoms = self.energy.atoms(symbols, projected)
            out.append(sum(float(atoms[key]) * matrix for key, matrix in projected.items()))
        return out[0], out[1]

    def modes_at(self, values: Mapping[str, float] | None = None) -> tuple[np.ndarray, np.ndarray]:
        """(frequencies [Hz] ascending, dominant circumferential wave of each): the reduced ring's Ritz modes at
        ``values``.

        The eigenpairs of ΦᵀK(p)Φ x = ω² ΦᵀM(p)Φ x at the values (full names, as :meth:`reduced_matrices`): with a
        design box these are the ring's modes anywhere in the box without a new basis (the coordinates'
        ``frequency_hz`` tags hold the nominal point's only). Each Ritz frequency bounds a true one from above; it
        is converged (to the basis tolerance, squared) for a mode the basis spans — one below the cutoff at a sample
        point, which may lie above the cutoff here — and not for the highest, shaped by the static corrections.
        A mode's wave is the n whose mass Σ_family xᵀ Φ_bᵀ M_b Φ_b x carries the largest share of xᵀ ΦᵀMΦ x (the
        static corrections mix waves).
        """
        stiffness, mass = self.reduced_matrices(values)
        eigenvalues, vectors = scipy.linalg.eigh(stiffness, mass)
        own = {p.name for p in self.ring_parameters.values()}
        wave_mass = self._wave_mass({k: v for k, v in (values or {}).items() if k in own})
        waves = np.array(sorted(wave_mass))
        shares = np.array([np.sum(vectors * (wave_mass[n] @ vectors), axis=0) for n in waves])
        return np.sqrt(np.clip(eigenvalues, 0.0, None)) / (2 * np.pi), waves[np.argmax(shares, axis=0)]

    # ------------------------------------------------------------------ mass by wave
    def _wave_mass(self, values: Mapping[str, float] | None) -> dict[int, np.ndarray]:
        """Per wave n, Σ_family Φ_bᵀ M_b(p) Φ_b at the parameter values (full names; None: nominal)."""
        atoms = self.energy.atoms(ring_symbols(self.inner_radius, self.values(values)), {t.atom for t in self.energy.mass})
        masses = self.energy.block_matrices(self.energy.radial_sums(self.energy.mass, atoms))
        out: dict[int, np.ndarray] = {}
        for block, rows, mass in zip(self.layout.blocks, self.layout.block_slices(), masses):
            local = self.basis[rows]
            used = np.flatnonzero(np.any(local != 0.0, axis=0))
            part = np.zeros((self.basis.shape[1],) * 2)
            part[np.ix_(used, used)] = local[:, used].T @ mass @ local[:, used]
            out[block.wave] = out.get(block.wave, 0.0) + part
        return out

    def harmonic_mass_forms(self, planets: int, values: Mapping[str, float] | None = None) -> tuple[np.ndarray, np.ndarray]:
        """(W0, W1): the reduced mass carried by the waves n ≡ 0 and n ≡ ±1 (mod ``planets``).

        At the nominal parameters, or at ``values`` (full names; names that are not this ring's are ignored).
        A mode η of the stage has ring kinetic energy ηᵀ(Σ_n W_n)η; these split it by the circumferential harmonic
        classes of an equally spaced stage (:mod:`components.planetary.mode_types`).
        """
        own = {p.name for p in self.ring_parameters.values()}
        wave_mass = self.wave_mass if values is None else self._wave_mass({k: v for k, v in values.items() if k in own})
        size = self.basis.shape[1]
        zero, one = np.zeros((size, size)), np.zeros((size, size))
        for wave, mass in wave_mass.items():
            if wave % planets == 0:
                zero += mass
            elif wave % planets in (1, planets - 1):
                one += mass
        return zero, one

    # ------------------------------------------------------------------ fields
    def apply_symbolic(self, rows: np.ndarray, factor: ca.SX) -> ca.SX:
        nq, k = rows.shape[0], self.layout.radial_size
        per_radial = (rows @ self._basis_by_radial.reshape(rows.shape[1], -1)).reshape(nq * k, -1)
        eta = ca.vertcat(*[c.q for c in self.coordinates])
        return ca.mtimes(ca.reshape(ca.mtimes(ca.DM(per_radial), eta), k, nq).T, factor)

    def apply_numeric(self, rows: np.ndarray, factor: np.ndarray) -> np.ndarray:
        return rows @ np.einsum("obm,b->om", self._basis_by_radial, factor)

    def expand(self, eta: np.ndarray) -> np.ndarray:
        """Full Ritz coordinates q = Φη (η of shape (m,) or (m, times))."""
        return self.basis @ np.asarray(eta, dtype=float)


def _design_box(ring: FlexibleRing, box: Mapping[str, tuple[float, float]] | None, nominal: Mapping[str, float],
                label: str) -> DesignBox | None:
    """The checked :class:`DesignBox` over ring parameters containing the nominal point (None without a box)."""
    if box is None:
        return None
    roles = {p.name: role for role, p in ring.ring_parameters.items()}
    unknown = [name for name in box if name not in roles]
    if unknown:
        free = sorted(p.name for p in ring.damping_parameters.values())
        note = f"; {free} do not change the basis and need no box" if free else ""
        raise ModelError(f"reduced ring {label}: design box names {unknown} are not parameters that set the basis;"
                         f" they are {sorted(roles)}{note}")
    design = DesignBox(dict(box), {name: LOG_ORIGINS[roles[name]] for name in box
                                   if roles[name] in LOG_ORIGINS and box[name][0] > LOG_ORIGINS[roles[name]]})
    for name, (lower, upper) in design.ranges.items():
        parameter = ring.ring_parameters[roles[name]]
        for bound in (lower, upper):
            parameter.check(bound)
        if not lower <= nominal[name] <= upper:
            raise ModelError(f"reduced ring {label}: the nominal value {name} = {parameter.quantity(nominal[name])} lies "
                             f"outside its design box [{lower:g}, {upper:g}]; the rule is lower ≤ nominal ≤ upper")
    return design


def _training_box(ring: FlexibleRing, box: DesignBox) -> DesignBox:
    """``box`` enlarged by :data:`TRAINING_MARGIN` on each side, where the parameters' own rules allow.

    The first-kind Chebyshev nodes of the enlarged box bracket the design box's faces, so that every point of the
    design box lies between sample points (none of which is one of its corners): the basis interpolates there.
    """
    parameters = {p.name: p for p in ring.ring_parameters.values()}
    wide = box.enlarged(TRAINING_MARGIN)
    ranges = {}
    for name, (lower, upper) in wide.ranges.items():
        bounds = []
        for value, own in zip((lower, upper), box.ranges[name]):
            try:
                bounds.append(parameters[name].check(value))
            except ModelError:
                bounds.append(own)
        ranges[name] = tuple(bounds)
    return DesignBox(ranges, box.logarithmic)


def _own_parameters(ring: FlexibleRing, nominal: Mapping[str, float], label: str) -> dict[str, Parameter]:
    """role → the reduced ring's parameter: a copy (same name, nominal value) of each the full ring declared itself.

    A parameter the full ring shares (e.g. a material of the stage) stays shared; its value must be the nominal one.
    """
    out = {}
    for role, parameter in ring.ring_parameters.items():
        if parameter.name == f"{ring.name}.{role}":
            out[role] = dataclasses.replace(parameter, value=nominal[parameter.name])
        elif parameter.value != nominal[parameter.name]:
            raise ModelError(
                f"reduced ring {label}: the shared parameter {parameter.name} = {parameter.quantity(parameter.value)} cannot "
                f"take the basis value {nominal[parameter.name]:g}; set the shared parameter's value instead"
            )
        else:
            out[role] = parameter
    return out
