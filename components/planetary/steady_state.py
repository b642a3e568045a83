"""The periodic steady state of a planetary stage by harmonic balance: mesh forces, dynamic factors, load sharing.

All meshes run at the mesh frequency f_m = Z_r |Ω_c| / 2π (ring fixed), so the stage's response is periodic
with T_m = 1/f_m. :class:`StageSteadyState` builds the harmonic-balance steady state of the stage's model
(:class:`gearsym.periodic_steady_state.PeriodicSteadyState`) with T_m written in the carrier-speed parameter
``operating.carrier_speed`` — so that the speed is a design parameter like any other, with exact derivatives —
and reads the numbers of :mod:`components.planetary.response` from it: the mesh forces of every mesh, the
dynamic factor and the load-sharing coefficient of each mesh type (:mod:`components.planetary.metrics`, on the
N instants of the period; the same definitions as the time-domain :func:`components.planetary.response.stage_response`).
"""

from __future__ import annotations

import time
from collections.abc import Mapping
from typing import Any

import numpy as np

from components.planetary.metrics import dynamic_factor, load_sharing_coefficient
from components.planetary.response import MESH_TYPES, StageResponse, mesh_names
from components.planetary.stage import PlanetaryStage
from gearsym import Model, ca
from gearsym.harmonic_balance import SOLVER_TOLERANCE, default_samples
from gearsym.harmonic_callbacks import BufferedFunction
from gearsym.periodic_steady_state import DEFAULT_HARMONICS, HarmonicSteadyState, PeriodicSteadyState, response_at

SPEED = "operating.carrier_speed"


def mesh_period(stage: PlanetaryStage, model: Model) -> ca.SX | float:
    """T_m = 1/f_m [s] in the model's carrier-speed symbol (a number if the speed is not a parameter).

    f_m is the stage's own expression (:meth:`PlanetaryStage.mesh_frequency`), the one its meshes are excited at.
    """
    names = {p.name for p in model.parameters}
    if stage.mesh_frequency_function is None or SPEED not in names:
        return 1.0 / stage.mesh_frequency()
    return 1.0 / stage.mesh_frequency_function(model.parameter(SPEED).symbol)


class StageSteadyState:
    """The harmonic-balance steady state of ``stage`` (its assembled ``model``) in ``harmonics`` harmonics.

    ``options``: those of :class:`PeriodicSteadyState` (samples, check_stability, floquet_steps, tolerance); the
    default samples N are a multiple of the planet count (:func:`gearsym.harmonic_balance.default_samples`): the
    meshes are phased by multiples of T_m/planets, so every planet's excitation is sampled at the same phases.
    """

    def __init__(self, stage: PlanetaryStage, model: Model, harmonics: int = DEFAULT_HARMONICS, **options) -> None:
        self.stage = stage
        self.model = model
        if options.get("samples") is None and isinstance(harmonics, int) and harmonics >= 1:
            options["samples"] = default_samples(harmonics, stage.spec.planets)
        self.steady = PeriodicSteadyState(model, mesh_period(stage, model), harmonics, **options)
        names = list(self.steady.springs.names)
        #: rows of the excited springs (steady.springs order) of each mesh type, in planet order
        self.rows = {kind: [names.index(n) for n in meshes] for kind, meshes in mesh_names(stage).items()}
        errors = set(stage.error_parameters)
        #: 0 for the error parameters (pin offsets, transmission errors), 1 for the others
        self.error_mask = np.array([0.0 if p.name in errors else 1.0 for p in model.parameters])
        p = ca.MX.sym("p", model.p.shape[0])
        self._static_numeric = BufferedFunction(ca.Function("error_free_static_forces", [p],
                                                            [ca.vertcat(*self.static_forces(p).values())]))

    def static_forces(self, p: ca.MX) -> dict[str, ca.MX]:
        """F̄ per mesh type as MX of p: the mean static mesh force with every error parameter zero.

        The symbolic counterpart of :func:`components.planetary.response.error_free_static_forces`.
        """
        model = self.model
        clean = p * ca.DM(self.error_mask)
        static = ca.solve(model.K_static(clean), ca.densify(model.F_static(clean)), "qr")
        forces = model.static_spring_forces(static, clean)
        springs, excited = model.spring_names, self.steady.springs.names
        return {kind: ca.sum1(forces[[springs.index(excited[i]) for i in rows]]) / len(rows)
                for kind, rows in self.rows.items()}

    def solve(self, values: Mapping[str, float] | None = None) -> tuple[StageResponse, HarmonicSteadyState]:
        """The stage response (metrics on the N instants of the period) and the steady state it was read from."""
        steady = self.steady.solve(values)
        forces = {kind: steady.response.spring_forces[:, rows] for kind, rows in self.rows.items()}
        static = dict(zip(self.rows, map(float, self._static_numeric(steady.parameter_values)[0].ravel())))
        response = StageResponse(
            times=steady.response.times,
            forces=forces,
            static_force=static,
            dynamic_factor={kind: dynamic_factor(forces[kind], static[kind]) for kind in MESH_TYPES},
            load_sharing={kind: load_sharing_coefficient(forces[kind]) for kind in MESH_TYPES},
            response=steady.response,
        )
        return response, steady

    def recorded(self, response: StageResponse, steady: HarmonicSteadyState, periods: int,
                 outputs_per_period: int) -> StageResponse:
        """``response`` with its record resampled: ``periods`` periods at ``outputs_per_period`` instants each,
        from the harmonic series (exact for the truncated series); the metrics stay those of the N instants."""
        if outputs_per_period < 1 or periods < 1:
            raise ValueError(f"periods = {periods}, outputs_per_period = {outputs_per_period}: both must be ≥ 1")
        times = steady.period * np.arange(periods * outputs_per_period) / outputs_per_period
        record = response_at(self.steady, steady, times)
        forces = {kind: record.spring_forces[:, rows] for kind, rows in self.rows.items()}
        return StageResponse(times, forces, dict(response.static_force), dict(response.dynamic_factor),
                             dict(response.load_sharing), record)


def harmonic_stage_response(stage: PlanetaryStage, model: Model, values: Mapping[str, float] | None = None,
                            harmonics: int = DEFAULT_HARMONICS, **options) -> StageResponse:
    """The periodic steady state of the stage by harmonic balance and its gear metrics (module docstring).

    The counterpart of :func:`components.planetary.response.stage_response` without a time integration; to
    evaluate many parameter sets or differentiate, build a :class:`StageSteadyState` once.
    """
    return StageSteadyState(stage, model, harmonics, **options).solve(values)[0]


def harmonic_method(model: Any, values: Mapping[str, float], *, periods: int, outputs_per_period: int,
                    harmonics: int = DEFAULT_HARMONICS, check_stability: bool = True,
                    tolerance: float = SOLVER_TOLERANCE) -> tuple[StageResponse, dict[str, Any]]:
    """The steady-state method ``"harmonic"`` of :class:`components.planetary.api.PlanetaryModel` (module docstring).

    ``model``: the planetary model (its :meth:`~components.planetary.api.PlanetaryModel.harmonic_steady_state` is
    built once per H and options); ``harmonics``: H (default :data:`gearsym.periodic_steady_state.DEFAULT_HARMONICS`,
    the mesh forces within 0.1 % of their dynamic part); ``check_stability``: the Floquet check (an unstable design
    is refused); ``tolerance``: of the reduced linear solves. The dynamic factor and load sharing are read on the
    N = 8H instants of the period; the record holds ``periods`` periods at ``outputs_per_period`` instants.
    """
    start = time.perf_counter()
    steady = model.harmonic_steady_state(harmonics, check_stability=check_stability, tolerance=tolerance)
    built = time.perf_counter() - start
    start = time.perf_counter()
    response, state = steady.solve(values)
    record = steady.recorded(response, state, periods, outputs_per_period)
    settings = {"harmonics": state.grid.harmonics, "samples": state.grid.samples,
                "gmres_iterations": list(state.iterations),
                "seconds": {"setup": built, "run": time.perf_counter() - start}}
    return record, settings


__all__ = ["SPEED", "StageSteadyState", "harmonic_method", "harmonic_stage_response", "mesh_period"]
