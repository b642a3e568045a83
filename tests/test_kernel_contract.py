"""The kernel's contract at assembly: quadratic energies or a stated linearisation, time only in K and F,
static energies that are means, CasADi errors attributed to the element, and the two-port base.

Sources: Lagrange's equations linearised about q = q̇ = 0 (e.g. Meirovitch, "Fundamentals of
Vibrations", 2001, §6.6); the pendulum V = m g l (1 − cos θ) linearises to ω² = g/l.
"""

from __future__ import annotations

import numpy as np
import pytest

from components.bearing import Bearing
from components.mesh import GearMesh
from components.rigid_body import RigidBody
from gearsym import (
    TIME,
    Component,
    Connection,
    Energy,
    ModelError,
    Port,
    PortLoad,
    QuadraticForm,
    ScalarSpring,
    ScalarSpringLaw,
    System,
    TwoPort,
    TwoPortSpring,
    ca,
    modal_analysis,
)
from gearsym.summary import summarize

GRAVITY = 9.81  # m/s²


class Pendulum(Component):
    """A point mass m on a massless rod of length l: T = ½ m l² θ̇², V = m g l (1 − cos θ)."""

    def __init__(self, name: str, mass: float = 2.0, length: float = 0.5) -> None:
        super().__init__(name)
        self.theta = self.coordinate("theta", "rad", "swing angle", kind="rotation", axis="z")
        self.mass = self.parameter("mass", mass, "kg", "bob mass", lower=0.0, lower_inclusive=False)
        self.length = self.parameter("length", length, "m", "rod length", lower=0.0, lower_inclusive=False)

    def kinetic_energy(self) -> Energy:
        return 0.5 * self.mass * self.length**2 * self.theta.v**2

    def potential_energy(self) -> Energy:
        return self.mass * GRAVITY * self.length * (1 - ca.cos(self.theta.q))


class Slider(Component):
    """One coordinate x [m]; T = ½ m ẋ² and whatever energies the test gives it."""

    def __init__(self, name: str, **energies) -> None:
        super().__init__(name)
        self.x = self.coordinate("x", "m", "position")
        self._energies = energies

    def kinetic_energy(self) -> Energy:
        return self._energies.get("T", lambda x: 0.5 * x.v**2)(self.x)

    def potential_energy(self) -> Energy:
        return self._energies.get("V", lambda x: 0.5 * 100.0 * x.q**2)(self.x)

    def static_potential_energy(self) -> Energy:
        return self._energies.get("V_mean", lambda x: self.potential_energy())(self.x)

    def dissipation(self) -> Energy:
        return self._energies.get("D", lambda x: 0.0)(self.x)


def _assemble(*elements, linearise: bool = False):
    system = System("s")
    system.add(*elements, linearise=linearise)
    return system.assemble()


def test_non_quadratic_energy_is_refused_naming_element_and_term():
    with pytest.raises(ModelError, match=r"element pendulum: potential energy V, potential_energy\(\) term 1 is not"
                                         r" quadratic in the coordinates and velocities \(.*cos.*\).*linearise=True"):
        _assemble(Pendulum("pendulum"))
    with pytest.raises(ModelError, match=r"element slider: kinetic energy T, kinetic_energy\(\) term 1 is not quadratic"):
        _assemble(Slider("slider", T=lambda x: 0.5 * (1 + x.q**2) * x.v**2))


def test_stated_linearisation_gives_the_small_oscillation_frequency():
    """System.add(..., linearise=True): the pendulum's ω² = g/l about θ = 0; the summary says so."""
    model = _assemble(Pendulum("pendulum", length=0.5), linearise=True)
    assert model.linearised_elements == ("pendulum",)
    modes = modal_analysis(model)
    assert modes.frequencies_hz[0] == pytest.approx(np.sqrt(GRAVITY / 0.5) / (2 * np.pi), rel=1e-12)
    summary = summarize(model)
    assert summary.linearised == ["pendulum"]
    assert "Linearised about q = q̇ = 0" in summary.to_text() and "pendulum" in summary.to_text()
    quadratic = _assemble(Slider("slider"), linearise=True)
    assert quadratic.linearised_elements == ()


def test_quadratic_form_whose_matrix_depends_on_a_coordinate_is_not_quadratic():
    slider = Slider("slider")
    other = Slider("other")

    class Coupled(Connection):
        def potential_energy(self) -> Energy:
            return QuadraticForm([slider.x.q], [(50.0 * (1 + other.x.q), np.eye(1))])

    with pytest.raises(ModelError, match=r"element coupled: potential energy V, potential_energy\(\) term 1 is not"
                                         r" quadratic .*a quadratic form whose matrix depends on the coordinates"):
        _assemble(slider, other, Coupled("coupled"))
    model = _assemble(slider, other)
    system = System("s")
    system.add(slider, other)
    system.add(Coupled("coupled"), linearise=True)
    linearised = system.assemble()
    assert linearised.linearised_elements == ("coupled",)
    K = linearised.static_matrices().K.toarray() - model.static_matrices().K.toarray()
    assert np.allclose(K, [[50.0, 0.0], [0.0, 0.0]])


@pytest.mark.parametrize(
    "energies, message",
    [
        ({"T": lambda x: 0.5 * (1 + 0.1 * ca.sin(TIME)) * x.v**2},
         r"element slider: kinetic energy T, kinetic_energy\(\) term 1 depends on time; only the stiffness and the loads"),
        ({"D": lambda x: 0.5 * (1 + ca.sin(TIME)) * x.v**2},
         r"element slider: dissipation D, dissipation\(\) term 1 depends on time"),
        ({"V": lambda x: 0.5 * 100.0 * (1 + 0.2 * ca.sin(TIME)) * x.q**2},
         r"element slider: potential energy V, static_potential_energy\(\) term 1 depends on time; static_potential"
         r"_energy\(\) must state the mean"),
        ({"V": lambda x: 0.5 * 100.0 * x.q * x.v},
         r"element slider: potential energy V \(potential_energy\(\)\): the potential energy V depends on the velocities"),
    ],
)
def test_time_in_mass_damping_or_static_energy_is_refused(energies, message):
    with pytest.raises(ModelError, match=message):
        _assemble(Slider("slider", **energies))


def test_static_potential_energy_must_be_the_mean_of_the_potential_energy():
    """V̄ may replace only the time-varying parts of V by their means; a different constant part is refused."""
    a, b = Slider("a"), Slider("b")

    class Link(Connection):
        def potential_energy(self) -> Energy:
            return 0.5 * 10.0 * (1 + 0.3 * ca.sin(TIME)) * a.x.q**2 + 0.5 * 7.0 * b.x.q**2

        def static_potential_energy(self) -> Energy:
            return 0.5 * 10.0 * a.x.q**2 + 0.5 * 9.0 * b.x.q**2

    with pytest.raises(ModelError, match=r"element link: its static potential energy differs from its potential"
                                         r" energy in stiffness entries that do not vary in time"):
        _assemble(a, b, Link("link"))


def test_time_varying_element_is_recorded_with_its_coordinates():
    a, b = Slider("a"), Slider("b")

    class Link(Connection):
        def potential_energy(self) -> Energy:
            return 0.5 * 10.0 * (1 + 0.3 * ca.sin(TIME)) * a.x.q**2 + 0.5 * 7.0 * b.x.q**2

        def static_potential_energy(self) -> Energy:
            return 0.5 * 10.0 * a.x.q**2 + 0.5 * 7.0 * b.x.q**2

    model = _assemble(a, b, Link("link"))
    assert [(v.element, v.coordinates) for v in model.time_varying_stiffness] == [("link", (0,))]


def test_casadi_error_in_an_energy_names_the_element_and_the_energy():
    class Broken(Connection):
        def potential_energy(self) -> Energy:
            return ca.mtimes(ca.SX.zeros(2, 3), ca.SX.zeros(2, 1))

    with pytest.raises(ModelError, match=r"element broken: potential energy V \(potential_energy\(\)\): CasADi failed"):
        _assemble(Slider("slider"), Broken("broken"))

    slider = Slider("slider")

    class Wrong(Connection):
        def work(self) -> Energy:
            return QuadraticForm([slider.x.q], [(1.0, np.eye(1))])

    with pytest.raises(ModelError, match=r"element wrong: work of loads W \(work\(\)\): the work of loads W cannot be a"
                                         r" quadratic form"):
        _assemble(slider, Wrong("wrong"))


def test_time_dependent_spring_or_load_needs_its_mean():
    slider = Slider("slider")
    port = Port("slider.p", "slider", ca.vertcat(slider.x.q, 0, 0), ca.SX.zeros(3), coordinates=(slider.x,))
    with pytest.raises(ModelError, match=r"spring s: the stiffness depends on time, so its mean_stiffness is needed"):
        ScalarSpring("s", slider.x.q, [slider.x], 10.0 * (1 + ca.sin(TIME)))
    with pytest.raises(ModelError, match=r"spring s: the offset depends on time, so its mean_offset is needed"):
        ScalarSpring("s", slider.x.q, [slider.x], 10.0, offset=1e-3 * ca.sin(TIME))
    with pytest.raises(ModelError, match=r"load f: the force depends on time, so its mean_force is needed"):
        PortLoad("f", port, force=(ca.sin(TIME), 0.0, 0.0))
    load = PortLoad("f", port, force=(2.0 + ca.sin(TIME), 0.0, 0.0), mean_force=(2.0, 0.0, 0.0))
    model = _assemble(slider, load)
    assert model.matrices(t=np.pi / 2).F[0] == pytest.approx(3.0) and model.static_matrices().F[0] == pytest.approx(2.0)
    with pytest.raises(ModelError, match=r"spring s: the damping must not depend on time"):
        ScalarSpring("s", slider.x.q, [slider.x], 10.0, damping=ca.sin(TIME))


# ------------------------------------------------------------------------------------------ two-port base
def _bodies():
    return RigidBody("a", 2.0, 1.0, position=(0.0, 0.0, 0.0)), RigidBody("b", 3.0, 1.5, position=(1.0, 0.0, 0.0))


def test_two_port_relative_motion():
    """Δu = u_a − u_b and Δθ = θ_a − θ_b of the ports, their rates; b defaults to ground at a's position."""
    a, b = _bodies()
    link = TwoPort("link", a.port((0.5, 0.0, 0.0)), b.port((0.5, 0.0, 0.0)))
    q = ca.vertcat(*[c.q for c in a.coordinates + b.coordinates])
    v = ca.vertcat(*[c.v for c in a.coordinates + b.coordinates])
    expected = a.port((0.5, 0.0, 0.0)).u - b.port((0.5, 0.0, 0.0)).u
    values = np.arange(1.0, 13.0) * 1e-3
    evaluate = ca.Function("f", [q, v], [link.relative_displacement - expected, link.relative_rotation,
                                         link.relative_velocity() - ca.substitute(expected, q, v)])
    difference, rotation, rate = (np.asarray(x).ravel() for x in evaluate(values, values))
    assert np.allclose(difference, 0.0) and np.allclose(rate, 0.0)
    assert np.allclose(rotation, values[3:6] - values[9:12])
    grounded = TwoPort("ground_link", a.port())
    assert grounded.b.owner == "ground" and np.allclose(grounded.b.position, a.port().position)
    assert len(TwoPort("self", a.port(), a.port((0.0, 1.0, 0.0))).port_coordinates) == 6


def test_two_port_spring_matches_the_scalar_spring_it_states():
    """nᵀΔu + mᵀΔθ between ports: the same K as a ScalarSpring on that deflection; both are spring laws."""
    a, b = _bodies()
    n, m = np.array([0.6, 0.8, 0.0]), np.array([0.0, 0.0, 0.2])
    two_port = TwoPortSpring("spring", a.port(), b.port(), n, 1e6, rotation_direction=m, damping=5.0)
    deflection = ca.dot(ca.DM(n), a.port().u - b.port().u) + ca.dot(ca.DM(m), a.port().theta - b.port().theta)
    scalar = ScalarSpring("spring", deflection, a.coordinates + b.coordinates, 1e6, damping=5.0)
    matrices = []
    for spring in (two_port, scalar):
        assert isinstance(spring, ScalarSpringLaw)
        system = System()
        system.add(a, b, spring)
        model = system.assemble()
        assert model.spring_names == ["spring"]
        matrices.append(model.static_matrices())
    assert np.allclose(matrices[0].K.toarray(), matrices[1].K.toarray(), rtol=1e-14)
    assert np.allclose(matrices[0].C.toarray(), matrices[1].C.toarray(), rtol=1e-14)


def test_gear_mesh_and_bearing_build_on_the_two_port_base():
    """GearMesh states only its law on TwoPort (its parameters after the base); Bearing likewise."""
    a, b = _bodies()
    mesh = GearMesh("mesh", a.port(), b.port(), (0.0, 1.0, 0.0), stiffness=1e8, damping=10.0,
                    transmission_error_amplitude=1e-5, frequency=20.0)
    assert isinstance(mesh, TwoPort) and isinstance(mesh, ScalarSpringLaw)
    assert [p.name for p in mesh.parameters] == ["mesh.stiffness", "mesh.damping", "mesh.te_amplitude", "mesh.te_mean"]
    bearing = Bearing("hold", a.port(), stiffness={"x": 1e7, "rz": 1e5}, damping={"x": 3.0})
    assert isinstance(bearing, TwoPort) and bearing.b.owner == "ground"
    system = System()
    system.add(a, b, mesh, bearing)
    model = system.assemble()
    K = model.static_matrices().K.toarray()
    index = model.coordinate_index
    assert K[index("a.y"), index("a.y")] == pytest.approx(1e8)
    assert K[index("a.x"), index("a.x")] == pytest.approx(1e7)
    assert K[index("a.theta_z"), index("a.theta_z")] == pytest.approx(1e5)
