"""The stage drawn in its plane: where its members and meshes are for a vector of the model's coordinates.

Reference geometry (metres, the plane of the members' centres): the sun, the ring and each planet as circles
at their operating pitch radii — base radii for the lumped geometry of Lin & Parker (1999), which has no
pitch circles — and the carrier as the circle through the planet centres; each mesh as its line of action
between the tangent points of the two base circles, i.e. the feet of the perpendiculars from the two centres
on the line through the mesh's contact point along the in-plane part of its contact normal. (In the lumped
geometry each gear's port sits on its own pitch point r_b/cos α, so the two feet lie on two parallel lines and
the drawn segment is not exactly along the normal; involute pairs give one line.)

Motion for a coordinate vector q (a mode shape, or a state q̄ + x of a time response):

* a rigid member (a rigid body, the sun read at the shaft node it sits on, the rigid ring) moves as
  u(P) = u_c + θ × (P − c) with the translation u_c and rotation θ of its centre port;
* an elastic ring moves by its Ritz field u(x, θ, r̄) (:meth:`components.ring.elastic.ElasticRing.operator`;
  the reduced ring expands its coordinates through its basis) at points of its drawn circle at mid-face, x = B/2;
* each end of a mesh moves as the port the mesh acts through, carried rigidly from the contact point P to the
  tangent point T with the port's rotation, u + θ × (T − P) (on an elastic ring the port's u and θ are means
  over the contact line); the mesh deflection is δ = n·(u_a − u_b) at the ports (transmission error left out).

A port's coordinates that are not the model's are held at zero (grounded), except the sun's on a shaft: the
stage builder joins them to the sun node's six coordinates in the same order.

Out of the plane, per member: the axial displacement — the mean of u_z over its drawn circle — and the tilt —
the amplitude of the first circumferential harmonic of u_z on it (r|θ_⊥| for a rigid member) — both in metres.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

from components.planetary.stage import PlanetaryStage
from components.ring.base import RingBase
from components.ring.elastic import ElasticRing
from components.ring.rigid import RigidRing
from gearsym import AnalysisError, Component, Model, Port, ca
from gearsym.simulation import TimeResponse

#: Points on the drawn circle of an elastic ring (resolves circumferential waves up to n = 119).
RING_RIM_POINTS = 240
#: Points on the drawn circle of a rigid member (its axial displacement and tilt).
RIGID_RIM_POINTS = 36


@dataclass(frozen=True)
class MemberDrawing:
    """One member drawn for a coordinate vector: its reference circle and the motion of its centre and rim.

    ``translation`` [m] and ``rotation`` [rad] (global x, y, z) of the centre are None for an elastic member;
    ``rim_angles`` [rad] are the angles of the rim points about the centre, ``rim_displacement`` [m] their
    global displacements (points × 3).
    """

    name: str
    kind: str
    centre: np.ndarray
    radius: float
    translation: np.ndarray | None
    rotation: np.ndarray | None
    rim_angles: np.ndarray
    rim_displacement: np.ndarray
    marker_angle: float

    @property
    def elastic(self) -> bool:
        """True for a member drawn by its field (no rigid centre)."""
        return self.translation is None

    @property
    def rim_points(self) -> np.ndarray:
        """Reference points of the drawn circle (points × 2) [m]."""
        return self.centre + self.radius * np.column_stack([np.cos(self.rim_angles), np.sin(self.rim_angles)])

    def drawn_rim(self, scale: float) -> np.ndarray:
        """The rim displaced ``scale`` times (points × 2) [m]."""
        return self.rim_points + scale * self.rim_displacement[:, :2]

    def drawn_centre(self, scale: float) -> np.ndarray:
        """The centre displaced ``scale`` times (an elastic member: the mean of its rim's displacement)."""
        shift = self.rim_displacement[:, :2].mean(axis=0) if self.elastic else self.translation[:2]
        return self.centre + scale * shift

    def marker(self, scale: float) -> np.ndarray:
        """The rotation marker: a radius from the displaced centre, turned by ``scale`` θ_z (2 × 2) [m]."""
        angle = self.marker_angle + (0.0 if self.elastic else scale * float(self.rotation[2]))
        start = self.drawn_centre(scale)
        return np.vstack([start, start + self.radius * np.array([np.cos(angle), np.sin(angle)])])

    @property
    def radial_displacement(self) -> np.ndarray:
        """u_r = u·e_r at the rim points [m]."""
        return self.rim_displacement[:, 0] * np.cos(self.rim_angles) + self.rim_displacement[:, 1] * np.sin(self.rim_angles)

    @property
    def tangential_displacement(self) -> np.ndarray:
        """u_θ = u·e_θ at the rim points [m]."""
        return -self.rim_displacement[:, 0] * np.sin(self.rim_angles) + self.rim_displacement[:, 1] * np.cos(self.rim_angles)

    @property
    def axial(self) -> float:
        """Mean axial displacement u_z of the drawn circle [m]."""
        return float(self.rim_displacement[:, 2].mean())

    @property
    def tilt(self) -> float:
        """Amplitude of the first circumferential harmonic of u_z on the drawn circle [m]."""
        return float(2 * abs(np.mean(self.rim_displacement[:, 2] * np.exp(-1j * self.rim_angles))))

    @property
    def largest_displacement(self) -> float:
        """The largest displacement of the member [m]: of a rim point, and of the centre for a rigid member."""
        rim = float(np.linalg.norm(self.rim_displacement, axis=1).max())
        return rim if self.elastic else max(rim, float(np.linalg.norm(self.translation)))


@dataclass(frozen=True)
class MeshDrawing:
    """One mesh: its line of action (central tangent point, planet tangent point; 2 × 2 [m]), the ends'
    displacements (2 × 3 [m]) and the mesh deflection δ [m]."""

    name: str
    kind: str
    planet: int
    ends: np.ndarray
    end_displacement: np.ndarray
    deflection: float

    def drawn_ends(self, scale: float) -> np.ndarray:
        """The ends displaced ``scale`` times (2 × 2) [m]."""
        return self.ends + scale * self.end_displacement[:, :2]


@dataclass(frozen=True)
class StageDrawing:
    """The members (sun, ring, carrier, planets in order) and meshes of a stage for one coordinate vector."""

    members: list[MemberDrawing]
    meshes: list[MeshDrawing]
    spatial: bool

    def member(self, name: str) -> MemberDrawing:
        """The member drawing of the component ``name``."""
        for m in self.members:
            if m.name == name:
                return m
        raise AnalysisError(f"no member {name!r} in the drawing; members: {[m.name for m in self.members]}")

    @property
    def largest_displacement(self) -> float:
        """The largest displacement of any member [m]."""
        return max(m.largest_displacement for m in self.members)

    @property
    def extent(self) -> float:
        """The largest reference radius reached by a member's circle [m]."""
        return max(float(np.linalg.norm(m.centre)) + m.radius for m in self.members)

    def scaled(self, factor: float) -> StageDrawing:
        """The same drawing with every displacement multiplied by ``factor``."""
        members = [MemberDrawing(m.name, m.kind, m.centre, m.radius,
                                 None if m.elastic else factor * m.translation, None if m.elastic else factor * m.rotation,
                                 m.rim_angles, factor * m.rim_displacement, m.marker_angle) for m in self.members]
        meshes = [MeshDrawing(m.name, m.kind, m.planet, m.ends, factor * m.end_displacement, factor * m.deflection)
                  for m in self.meshes]
        return StageDrawing(members, meshes, self.spatial)


@dataclass(frozen=True)
class _MemberMap:
    """Linear maps from the model's coordinates: ``centre`` (6 × n: u_c, θ) of a rigid member, ``rim`` (3·points × n)."""

    name: str
    kind: str
    centre_point: np.ndarray
    radius: float
    angles: np.ndarray
    centre: np.ndarray | None
    rim: np.ndarray
    marker_angle: float


@dataclass(frozen=True)
class _MeshMap:
    name: str
    kind: str
    planet: int
    ends: np.ndarray
    ports: tuple[np.ndarray, np.ndarray]
    arms: tuple[np.ndarray, np.ndarray]
    normal: np.ndarray


def _skew(a: np.ndarray) -> np.ndarray:
    """[a]_× with [a]_× b = a × b."""
    return np.array([[0.0, -a[2], a[1]], [a[2], 0.0, -a[0]], [-a[1], a[0], 0.0]])


def _foot(centre: np.ndarray, point: np.ndarray, direction: np.ndarray) -> np.ndarray:
    """The foot of the perpendicular from ``centre`` on the line through ``point`` along unit ``direction``."""
    return point + ((centre - point) @ direction) * direction


def elastic_rim_map(ring: ElasticRing, radius: float, angles: np.ndarray,
                    overrides: Mapping[str, float] | None = None) -> np.ndarray:
    """(3·points × ring coordinates): the global displacement (u_X, u_Y, u_Z) [m] at mid-face, x = B/2, radius
    ``radius`` [m], angles θ_i [rad], from the ring's own coordinates; u_X = u_r cos θ − u_θ sin θ,
    u_Y = u_r sin θ + u_θ cos θ, u_Z = u_x (the ring's axial x runs along +z)."""
    angles = np.asarray(angles, dtype=float)
    operators = ring.operator(["u_r", "u_theta", "u_x"], 0.5 * ring.face_width(overrides), angles,
                              radius - ring.inner_radius, overrides)
    c, s = np.cos(angles)[:, None], np.sin(angles)[:, None]
    return np.stack([c * operators["u_r"] - s * operators["u_theta"], s * operators["u_r"] + c * operators["u_theta"],
                     operators["u_x"]], axis=1).reshape(3 * angles.size, -1)


class StageKinematics:
    """The linear maps from a stage model's coordinates to its drawing (module docstring), built once.

    ``values``: the parameter values (full names) of the state to draw — they set the elastic ring's field and
    any parameter a port depends on; ``rim_points``: points on an elastic ring's drawn circle.
    """

    def __init__(self, stage: PlanetaryStage, model: Model, values: Mapping[str, float] | None = None,
                 rim_points: int = RING_RIM_POINTS) -> None:
        self.stage = stage
        self.model = model
        self.values = dict(values or {})
        self._p = model.parameter_values(self.values)
        self._index = {name: i for i, name in enumerate(model.coordinate_names)}
        self._aliases: dict[str, str] = {}
        if stage.shaft is not None:
            node = stage.shaft.node_coordinates(stage.shaft.labelled_node("sun"))
            self._aliases = {a.name: b.name for a, b in zip(stage.sun.coordinates, node)}
        radii = self._radii()
        self.members = [self._member(stage.sun, "sun", radii["sun"], self._sun_port(), 0.0),
                        self._ring(radii["ring"], rim_points),
                        self._member(stage.carrier, "carrier", radii["carrier"], stage.carrier.port(), 0.0)]
        self.members += [self._member(p, "planet", radii["planet"], p.port(), float(psi))
                         for p, psi in zip(stage.planets, stage.planet_angles)]
        self.meshes = [self._mesh(mesh, kind, n) for kind, meshes in (("sun_planet", stage.sun_meshes),
                                                                     ("ring_planet", stage.ring_meshes))
                       for n, mesh in enumerate(meshes)]

    # ------------------------------------------------------------------ geometry
    def _radii(self) -> dict[str, float]:
        spec = self.stage.spec
        carrier = float(np.linalg.norm(self.stage.planets[0].centre[:2])) if self.stage.planets else 0.0
        if spec.gears is None:
            return {"sun": spec.sun.base_radius, "ring": spec.ring.base_radius, "planet": spec.planet.base_radius,
                    "carrier": carrier}
        gears = spec.gears
        return {"sun": gears.sun_planet.operating_pitch_radius(gears.sun),
                "ring": gears.ring_planet.operating_pitch_radius(gears.ring),
                "planet": gears.sun_planet.operating_pitch_radius(gears.planet), "carrier": carrier}

    def _sun_port(self) -> Port:
        shaft = self.stage.shaft
        return self.stage.sun.port() if shaft is None else shaft.node_port(shaft.labelled_node("sun"))

    # ------------------------------------------------------------------ maps
    def port_matrix(self, port: Port) -> np.ndarray:
        """The 6 × n matrix giving the port's (u, θ) [m, rad] from the model's coordinates (module docstring)."""
        symbols = ca.vertcat(*[c.q for c in port.coordinates]) if port.coordinates else ca.SX(0, 1)
        jacobian = ca.jacobian(ca.vertcat(port.u, port.theta), symbols)
        try:
            local = ca.Function("port_jacobian", [self.model.p], [jacobian])(self._p).full()
        except RuntimeError as error:
            raise AnalysisError(f"port {port.name}: its displacement depends on symbols that are not the model's"
                                f" parameters ({error})") from None
        out = np.zeros((6, self.model.size))
        for j, coordinate in enumerate(port.coordinates):
            column = self._index.get(self._aliases.get(coordinate.name, coordinate.name))
            if column is not None:
                out[:, column] += local[:, j]
        return out

    def _rigid_rim(self, centre: np.ndarray, radius: float, angles: np.ndarray) -> np.ndarray:
        """(3·points × n): u(P_i) = u_c + θ × (P_i − c) = J_u − [P_i − c]_× J_θ, points on the circle about c."""
        arms = radius * np.column_stack([np.cos(angles), np.sin(angles), np.zeros_like(angles)])
        return np.vstack([centre[:3] - _skew(a) @ centre[3:] for a in arms])

    def _member(self, body: Component, kind: str, radius: float, port: Port, marker_angle: float) -> _MemberMap:
        centre = self.port_matrix(port)
        angles = 2 * np.pi * np.arange(RIGID_RIM_POINTS) / RIGID_RIM_POINTS
        return _MemberMap(body.name, kind, np.asarray(port.position[:2], dtype=float), radius, angles, centre,
                          self._rigid_rim(centre, radius, angles), marker_angle)

    def _ring(self, radius: float, rim_points: int) -> _MemberMap:
        ring = self.stage.ring
        if not isinstance(ring, ElasticRing):
            if isinstance(ring, RigidRing):
                position = np.array([0.0, 0.0, ring.front_face + 0.5 * ring.face_width()])
                port = Port(f"{ring.name}.centre", ring.name, ca.vertcat(*[c.q for c in ring.translations]),
                            ca.vertcat(*[c.q for c in ring.rotations]), position, tuple(ring.coordinates))
            else:
                port = ring.port()
            return self._member(ring, "ring", radius, port, 0.0)
        angles = 2 * np.pi * np.arange(rim_points) / rim_points
        local = elastic_rim_map(ring, radius, angles, self.ring_overrides(ring))
        rim = np.zeros((3 * rim_points, self.model.size))
        for j, coordinate in enumerate(ring.coordinates):
            column = self._index.get(coordinate.name)
            if column is not None:
                rim[:, column] = local[:, j]
        return _MemberMap(ring.name, "ring", np.zeros(2), radius, angles, None, rim, 0.0)

    def ring_overrides(self, ring: RingBase) -> dict[str, float]:
        """The values given for the ring's own parameters (full names)."""
        names = {p.name for p in ring.parameters}
        return {k: v for k, v in self.values.items() if k in names}

    def _mesh(self, mesh, kind: str, planet: int) -> _MeshMap:
        normal = np.asarray(mesh.normal, dtype=float)
        direction = np.array([normal[0], normal[1], 0.0])
        if not np.linalg.norm(direction) > 0:
            raise AnalysisError(f"mesh {mesh.name}: its contact normal has no in-plane part to draw a line of action")
        direction /= np.linalg.norm(direction)
        centre = self.stage.planets[planet].centre
        points = (mesh.a.position, mesh.b.position)
        ends = np.vstack([_foot(np.array([0.0, 0.0, points[0][2]]), points[0], direction),
                          _foot(np.array([centre[0], centre[1], points[1][2]]), points[1], direction)])
        arms = (ends[0] - points[0], ends[1] - points[1])
        return _MeshMap(mesh.name, kind, planet, ends[:, :2], (self.port_matrix(mesh.a), self.port_matrix(mesh.b)), arms,
                        normal)

    # ------------------------------------------------------------------ drawing
    def drawing(self, q: np.ndarray) -> StageDrawing:
        """The stage drawn for the coordinate vector ``q`` (model order) [m, rad]."""
        q = np.asarray(q, dtype=float).reshape(-1)
        if q.size != self.model.size:
            raise AnalysisError(f"a coordinate vector of {q.size} values does not match the model's {self.model.size}")
        members = []
        for m in self.members:
            centre = None if m.centre is None else m.centre @ q
            members.append(MemberDrawing(m.name, m.kind, m.centre_point, m.radius,
                                         None if centre is None else centre[:3], None if centre is None else centre[3:],
                                         m.angles, (m.rim @ q).reshape(-1, 3), m.marker_angle))
        meshes = []
        for m in self.meshes:
            a, b = (port @ q for port in m.ports)
            ends = np.vstack([a[:3] + np.cross(a[3:], m.arms[0]), b[:3] + np.cross(b[3:], m.arms[1])])
            meshes.append(MeshDrawing(m.name, m.kind, m.planet, m.ends, ends, float(m.normal @ (a[:3] - b[:3]))))
        return StageDrawing(members, meshes, self.stage.spec.spatial)

    def response_drawing(self, response: TimeResponse, instant: int, absolute: bool = True) -> StageDrawing:
        """The stage at output ``instant`` of a time response: q̄ + x(t) (``absolute``) or x(t) [m]."""
        if not -len(response.times) <= instant < len(response.times):
            raise AnalysisError(f"instant {instant} is outside the response's {len(response.times)} outputs")
        if response.coordinate_names != self.model.coordinate_names:
            raise AnalysisError("the response's coordinates are not this model's")
        return self.drawing(response.displacement[instant] + (response.static_displacement if absolute else 0.0))
