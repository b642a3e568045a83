"""Gear metrics of the harmonic-balance steady state as CasADi Functions of the design, with exact gradients.

Metrics, by name (the definitions of :mod:`components.planetary.metrics`, on the N instants t_j of the mesh period):

    dynamic_factor.<type>            K_v = max_{i,j} F_i(t_j) / F̄,  F̄ the static mesh force of the type with
                                     mean stiffness and every error zero (computed symbolically, like
                                     :func:`components.planetary.response.error_free_static_forces`)
    load_sharing.<type>              max_{i,j} N F_i(t_j) / Σ_k F_k(t_j)
    ring_von_mises                   max von Mises stress at the tooth lines [Pa] (flexible ring)
    ring_deformation                 max deformation |u| there [m] (flexible ring)
    mesh_force_amplitude.<mesh>.<h>  2|F̂_h| [N], the amplitude of harmonic h (1 ≤ h ≤ H) of a mesh force

with <type> sun_planet or ring_planet. The maxima are exact maxima over the instants, differentiated by the
envelope theorem (:func:`gearsym.aggregates.sample_maximum`); appending ``:ks`` to a maximum's name gives the
smooth Kreisselmeier–Steinhauser aggregate of the same samples instead (:func:`gearsym.aggregates.ks_maximum`,
sharpness ``sharpness``), for optimisers. With N ≥ 4H instants the sample maximum of the 5-MW stage's
mesh forces lies within 1e-5 of F̄ of the continuous maximum of the truncated series (measured).

:class:`SteadyMetrics` builds ``Function(z) → metrics`` for any subset z of the model's parameters (the others
at given values) and its Jacobian, by CasADi's AD through the harmonic-balance solve (exact derivatives:
:mod:`gearsym.harmonic_callbacks`).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np

from components.planetary.response import MESH_TYPES
from components.planetary.steady_ring_fields import RingLineOperators
from components.planetary.steady_state import StageSteadyState
from gearsym import AnalysisError, ca
from gearsym.aggregates import KS_SHARPNESS, ks_maximum, sample_maximum
from gearsym.periodic_steady_state import SteadyStateExpressions

RING_METRICS = ("ring_von_mises", "ring_deformation")
SMOOTH = ":ks"


class SteadyMetrics:
    """The metrics of ``steady`` (module docstring) as CasADi expressions and Functions."""

    def __init__(self, steady: StageSteadyState, sharpness: float = KS_SHARPNESS, ring_points: int = 21) -> None:
        self.steady = steady
        self.sharpness = sharpness
        self.ring_points = ring_points
        self._ring: RingLineOperators | None = None
        self._known = {p.name for p in steady.model.parameters}

    @property
    def ring(self) -> RingLineOperators:
        """The ring's symbolic line operators (built on first use)."""
        if self._ring is None:
            self._ring = RingLineOperators(self.steady.stage, self.steady.model, self.ring_points)
        return self._ring

    def names(self) -> list[str]:
        """The metric names available for this stage (exact maxima; add ':ks' for the smooth ones)."""
        out = [f"{m}.{kind}" for m in ("dynamic_factor", "load_sharing") for kind in MESH_TYPES]
        return out + (list(RING_METRICS) if self.steady.stage.flexible_ring else [])

    # ------------------------------------------------------------------ expressions
    def expressions(self, p: ca.MX, names: Sequence[str]) -> dict[str, ca.MX]:
        """name → MX for the metrics ``names`` at the parameter vector ``p``."""
        state = self.steady.steady.expressions(p)
        static = None
        fields = None
        out = {}
        for name in names:
            base, smooth = (name[: -len(SMOOTH)], True) if name.endswith(SMOOTH) else (name, False)
            aggregate = (lambda v: ks_maximum(v, self.sharpness)) if smooth else sample_maximum
            kind = base.split(".", 1)[1] if "." in base else None
            if base.startswith("dynamic_factor.") and kind in MESH_TYPES:
                static = static or self.steady.static_forces(p)
                out[name] = aggregate(self._forces(state, kind)) / static[kind]
            elif base.startswith("load_sharing.") and kind in MESH_TYPES:
                forces = self._forces(state, kind)
                share = len(self.steady.rows[kind]) * forces / ca.repmat(ca.sum1(forces), forces.shape[0], 1)
                out[name] = aggregate(share)
            elif base in RING_METRICS:
                fields = fields or self.ring.fields(p, state.X, state.static_displacement, self.steady.steady.synthesize)
                out[name] = aggregate(fields.von_mises if base == "ring_von_mises" else fields.deformation)
            elif base.startswith("mesh_force_amplitude.") and not smooth:
                out[name] = self._amplitude(state, base)
            else:
                raise AnalysisError(
                    f"unknown steady-state metric {name!r}; use one of {self.names()} (':ks' for the smooth maxima)"
                    " or mesh_force_amplitude.<mesh>.<h>"
                )
        return out

    def _forces(self, state: SteadyStateExpressions, kind: str) -> ca.MX:
        return state.spring_forces[self.steady.rows[kind], :]

    def _amplitude(self, state: SteadyStateExpressions, name: str) -> ca.MX:
        """2|F̂_h| of mesh ``<mesh>`` from the samples: F̂_h = (1/N) Σ_j F(t_j) e^{−ihωt_j}."""
        _, mesh, order = name.split(".")
        springs = list(self.steady.steady.springs.names)
        grid = self.steady.steady.grid
        if mesh not in springs:
            raise AnalysisError(f"metric {name}: no time-varying mesh {mesh!r}; meshes: {springs}")
        if not order.isdigit() or not 1 <= int(order) <= grid.harmonics:
            raise AnalysisError(f"metric {name}: harmonic {order!r} breaks the rule 1 ≤ h ≤ H = {grid.harmonics}")
        h = int(order)
        phase = h * grid.phases()
        basis = ca.DM(np.column_stack([np.cos(phase), -np.sin(phase)]) / grid.samples)
        coefficient = ca.mtimes(state.spring_forces[springs.index(mesh), :], basis)
        return 2 * ca.norm_2(coefficient.T)

    # ------------------------------------------------------------------ functions
    def function(self, names: Sequence[str], wrt: Sequence[str], values: Mapping[str, float] | None = None,
                 jacobian: bool = False) -> ca.Function:
        """Function z → metrics ``names`` (a column), z the parameters ``wrt`` (others at ``values``).

        With ``jacobian`` it returns (metrics, ∂metrics/∂z) — CasADi's AD through the harmonic-balance solve
        (:func:`jacobian_function`).
        """
        unknown = [n for n in wrt if n not in self._known]
        if unknown:
            raise AnalysisError(f"unknown parameters {unknown} of model {self.steady.model.name}")
        z, p = self.steady.steady.parameter_vector(list(wrt), values)
        value = ca.Function("steady_metrics", [z], [ca.vertcat(*self.expressions(p, names).values())], ["z"], ["metrics"])
        return jacobian_function(value) if jacobian else value

    def parameter_function(self, names: Sequence[str]) -> ca.Function:
        """Function p → metrics ``names`` of the whole parameter vector p (the model's parameter order)."""
        p = ca.MX.sym("p", self.steady.model.p.shape[0])
        return ca.Function("steady_metrics", [p], [ca.vertcat(*self.expressions(p, names).values())], ["p"], ["metrics"])

    def evaluate(self, names: Sequence[str], wrt: Sequence[str] = (), values: Mapping[str, float] | None = None
                 ) -> tuple[dict[str, float], dict[str, dict[str, float]]]:
        """(metric → value, metric → {parameter → derivative}) at ``values``."""
        model = self.steady.model
        base = model.parameter_values(values)
        z0 = np.array([base[model.parameters.index(model.parameter(n))] for n in wrt])
        outputs = [np.array(a) for a in self.function(names, wrt, values, jacobian=bool(wrt)).call([z0])]
        metrics = dict(zip(names, map(float, outputs[0].ravel())))
        if not wrt:
            return metrics, {}
        return metrics, {n: dict(zip(wrt, map(float, outputs[1][i]))) for i, n in enumerate(names)}


def jacobian_function(value: ca.Function) -> ca.Function:
    """z → (value(z), ∂value/∂z) from one reverse sweep per output (or one forward sweep per input if fewer).

    Built from ``value.reverse``/``value.forward`` rather than ``casadi.jacobian``: the latter first forms the Jacobian's
    sparsity through every node, and a Callback (the harmonic-balance solve) declares a dense dependence of its
    ≈10⁴ outputs on its ≈10⁴ inputs — a pattern that took CasADi seconds to minutes to build (measured).
    """
    outputs, inputs = value.numel_out(0), value.numel_in(0)
    z = ca.MX.sym("z", value.sparsity_in(0))
    metrics = value(z)
    if outputs <= inputs:
        jacobian = value.reverse(outputs)(z, metrics, ca.DM.eye(outputs)).T
    else:
        jacobian = value.forward(inputs)(z, metrics, ca.DM.eye(inputs))
    return ca.Function(f"{value.name()}_jacobian", [z], [metrics, jacobian], ["z"], ["metrics", "jacobian"])


__all__ = ["RING_METRICS", "SMOOTH", "SteadyMetrics", "jacobian_function"]
