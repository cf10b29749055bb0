"""slung: a multirotor with tilting rotors carrying a cable-slung payload, integrated with
fixed-step RK4 in Rust, and the robust and adaptive finite-time multi-surface sliding mode
controllers (FT-MSSC) of the paper.

Three lines run the paper's step scenario::

    import slung
    result = slung.simulate(control=slung.Controller(), reference=slung.Waypoints.hold((3, 2, 1)),
                            initial=slung.paper_initial())
"""

from ._core import __version__
from .animate import animate
from .batch import simulate_batch
from .control import Adaptive, Controller, OpenLoop, paper_controller
from .errors import (
    DivergenceError,
    Interrupted,
    ParameterError,
    SimulationError,
    SimulationInterrupted,
    SlackCableError,
    SlackCableWarning,
    SlungError,
    SwingSingularityError,
    TheoryWarning,
)
from .linearize import Linearization, linearize
from .params import Initial, Limits, Payload, Plant, Settings, Vehicle, paper_initial
from .result import Result, Status
from .schedules import Disturbance, Schedule, Waypoints
from .schema import json_schema as schema
from .sim import simulate

__all__ = [
    "Adaptive",
    "Controller",
    "Disturbance",
    "DivergenceError",
    "Interrupted",
    "Initial",
    "Linearization",
    "Limits",
    "OpenLoop",
    "ParameterError",
    "Payload",
    "Plant",
    "Result",
    "Schedule",
    "Settings",
    "SimulationError",
    "SimulationInterrupted",
    "SlackCableError",
    "SlackCableWarning",
    "SlungError",
    "Status",
    "SwingSingularityError",
    "TheoryWarning",
    "Vehicle",
    "Waypoints",
    "__version__",
    "animate",
    "linearize",
    "paper_controller",
    "paper_initial",
    "simulate",
    "schema",
    "simulate_batch",
]
