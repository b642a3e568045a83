"""The dynamic response of a planetary stage: mesh forces, dynamic factors, load sharing.

:func:`stage_response` runs the periodic steady state of the stage (:meth:`gearsym.simulation.Simulator.periodic`:
no start-up transient, all meshes at the mesh frequency f_m) and :func:`stage_metrics` reads off any periodic
record of the stage, the numbers defined in docs/validation.md, §11:

* the dynamic mesh force of every mesh, F(t) = k(t) δ + c δ̇;
* the dynamic factor of each mesh type, max_t F(t) / F_static, F_static the mesh force of the same stage
  with mean stiffness and no errors, statically (:func:`error_free_static_forces`);
* the load-sharing coefficient of each mesh type, max over planets and time of N F_i / Σ F_j.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field

import numpy as np

from components.planetary.metrics import dynamic_factor, load_sharing, load_sharing_coefficient
from components.planetary.spec import MESH_TYPES
from components.planetary.stage import PlanetaryStage
from gearsym import Model
from gearsym.simulation import Simulator, TimeResponse
from gearsym.static import static_equilibrium


@dataclass
class StageResponse:
    """Mesh forces [N] (times × planets) per mesh type, their static reference and the metrics."""

    times: np.ndarray
    forces: dict[str, np.ndarray]
    static_force: dict[str, float]
    dynamic_factor: dict[str, float]
    load_sharing: dict[str, float]
    response: TimeResponse = field(repr=False)

    def load_sharing_history(self, mesh_type: str) -> np.ndarray:
        """L_i(t) = N F_i(t) / Σ_j F_j(t) (times × planets)."""
        return load_sharing(self.forces[mesh_type])

    def summary(self) -> dict[str, dict[str, float]]:
        """The metrics as plain data."""
        return {
            "dynamic_factor": dict(self.dynamic_factor),
            "load_sharing": dict(self.load_sharing),
            "static_mesh_force_N": dict(self.static_force),
            "max_mesh_force_N": {k: float(v.max()) for k, v in self.forces.items()},
        }


def mesh_names(stage: PlanetaryStage) -> dict[str, list[str]]:
    """Mesh element names per mesh type, in planet order."""
    return {"sun_planet": [m.name for m in stage.sun_meshes], "ring_planet": [m.name for m in stage.ring_meshes]}


def error_free_static_forces(stage: PlanetaryStage, model: Model, values: Mapping[str, float] | None = None) -> dict[str, float]:
    """Static mesh force of each type with mean stiffness and all errors (pin offsets, transmission errors) zero.

    With equally spaced identical planets every mesh of a type carries the same force; the mean is returned.
    """
    cleared = dict(values or {})
    cleared.update({name: 0.0 for name in stage.error_parameters if name in {p.name for p in model.parameters}})
    static = static_equilibrium(model, cleared)
    return {kind: float(np.mean([static.force(name) for name in names])) for kind, names in mesh_names(stage).items()}


def stage_metrics(stage: PlanetaryStage, model: Model, response: TimeResponse,
                  values: Mapping[str, float] | None = None) -> StageResponse:
    """The mesh forces and gear metrics of a periodic record ``response`` of the stage at ``values``."""
    columns = {kind: [response.spring_names.index(n) for n in names] for kind, names in mesh_names(stage).items()}
    forces = {kind: response.spring_forces[:, idx] for kind, idx in columns.items()}
    static = error_free_static_forces(stage, model, values)
    return StageResponse(
        times=response.times,
        forces=forces,
        static_force=static,
        dynamic_factor={kind: dynamic_factor(forces[kind], static[kind]) for kind in MESH_TYPES},
        load_sharing={kind: load_sharing_coefficient(forces[kind]) for kind in MESH_TYPES},
        response=response,
    )


def stage_response(
    stage: PlanetaryStage,
    model: Model,
    simulator: Simulator,
    *,
    values: Mapping[str, float] | None = None,
    periods: int = 2,
    steps_per_period: int | None = 1024,
    outputs_per_period: int = 128,
    alpha: float = 0.0,
    threads: int | None = None,
) -> StageResponse:
    """The periodic steady state of the stage (:meth:`Simulator.periodic`) and its gear metrics (module docstring)."""
    period = 1.0 / stage.mesh_frequency(values)
    response = simulator.periodic(period, values=values, steps_per_period=steps_per_period, periods=periods,
                                  outputs_per_period=outputs_per_period, alpha=alpha, threads=threads)
    return stage_metrics(stage, model, response, values)
