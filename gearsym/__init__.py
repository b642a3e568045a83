"""gearsym — symbolic, compiled vibration models of gear transmissions, built on CasADi.

The kernel knows mechanics, not gears: named symbolic parameters and coordinates, components that
state their energies, ports, connections, systems, Lagrange's equations by CasADi differentiation,
and the analyses built on the resulting model. Gear components live in the ``components`` package.
"""

from gearsym.casadi_setup import ca
from gearsym.component import Component, Connection, Element, Energy, Port, QuadraticForm, coordinates_in, rate
from gearsym.elements import TIME, PortLoad, ScalarSpring, ScalarSpringLaw, TwoPort, TwoPortSpring
from gearsym.errors import AnalysisError, ConfigError, GearsymError, ModelError
from gearsym.modal import ModalResult, modal_analysis
from gearsym.model import LinearMatrices, Model
from gearsym.symbols import Coordinate, Parameter
from gearsym.system import System

__version__ = "0.1.0"

__all__ = [
    "TIME",
    "AnalysisError",
    "Component",
    "ConfigError",
    "Connection",
    "Coordinate",
    "Element",
    "Energy",
    "GearsymError",
    "LinearMatrices",
    "ModalResult",
    "Model",
    "ModelError",
    "Parameter",
    "Port",
    "PortLoad",
    "QuadraticForm",
    "ScalarSpring",
    "ScalarSpringLaw",
    "System",
    "TwoPort",
    "TwoPortSpring",
    "ca",
    "coordinates_in",
    "modal_analysis",
    "rate",
]
