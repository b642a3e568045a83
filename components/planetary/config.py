"""The TOML configuration of a planetary stage, read into a :class:`~components.planetary.spec.StageSpec`.

Layout (SI units; angles in degrees where the key ends in ``_deg``, speeds in rpm where it ends in
``_rpm``, converted here at the edge):

    [stage]         name, model = "planar" | "spatial", planets N
    [gears]         optional involute geometry: normal_module, normal_pressure_angle_deg, helix_angle_deg,
                    planet_hand ("right" | "left"), sun/planet/ring_teeth, sun/planet/ring_face_width
                    (without [gears]: sun/ring/planet base_radius, carrier radius and the meshes'
                    pressure_angle_deg give a lumped geometry, as Lin & Parker 1999 do)
    [operating]     optional: carrier_speed_rpm, carrier_torque [N·m] (signed about +z, input on the carrier)
    [material]      youngs_modulus, poisson_ratio, density (shared by the shaft and the ring)
    [sun] [carrier] mass, polar_inertia, transverse_inertia — or blank geometry (sun: bore_diameter;
                    carrier: outer_diameter, inner_diameter, width); [*.support]: lateral, axial, tilt,
                    torsional and their damping (the sun's only when it has no shaft)
    [planet]        mass, polar_inertia, transverse_inertia or bore_diameter; [planet.bearing]: radial,
                    tangential, axial, tilt, torsional (+ *_damping)
    [ring]          lumped: mass, polar_inertia, base_radius, [ring.support]; with [gears]: the ring
                    component's table (components.ring.config: model = "rigid" | "flexible", gamma, …,
                    without the mesh keys: the stage puts the contact lines where its planets mesh)
    [shaft]         optional sun shaft (components.shaft.config); [[shaft_supports]]: node, lateral, axial, tilt
    [sun_planet] [ring_planet]  stiffness (mean), stiffness_model, fourier_harmonics, damping or
                    damping_ratio, transmission_error (amplitude), transmission_error_mean,
                    loss_of_contact, contact ("line" | "point", flexible ring), pressure_angle_deg (lumped)
    [damping]       optional: structural = β [s], stiffness-proportional damping c = βk added to every
                    support and bearing direction, and the default Rayleigh β of the shaft and the ring
    [[errors.pin]]  planet, radial, tangential, axial: planet pin position errors [m]
    [[errors.transmission]]  mesh ("sun_planet" | "ring_planet"), planet, amplitude [m], mean [m]

The tables are those of :class:`components.planetary.spec.StageSpec` (one specification per table), whose
rules the reader shares: every rule broken (a missing key, a wrong type or sign, an unknown key, tooth counts
that do not assemble) raises :class:`gearsym.ConfigError` naming the full key, before anything is built.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import Any

from components.planetary.spec import StageSpec
from gearsym.config import apply_overrides, load_toml


def stage_from_mapping(data: Mapping[str, Any], source: str = "") -> StageSpec:
    """The :class:`StageSpec` of a parsed configuration (``source``: the file, for messages)."""
    return StageSpec.from_mapping(data, "", source)


def load_stage(path: str | Path, overrides: Mapping[str, Any] | None = None) -> StageSpec:
    """Read and validate a stage configuration file, with optional dotted-key overrides."""
    data = apply_overrides(load_toml(path), overrides or {})
    return stage_from_mapping(data, str(path))
