"""slung: a multirotor (tilting or fixed rotors) carrying a cable-slung payload, integrated
with fixed-step RK4 in Rust, the robust and adaptive finite-time multi-surface sliding mode
controllers (FT-MSSC) of the paper, and two baselines (geometric, PID).

Three lines run the paper's step scenario::

    import slung
    result = slung.simulate(control=slung.Controller(), reference=slung.Waypoints.hold((3, 2, 1)),
                            initial=slung.paper_initial())

Long runs stream to a file (``simulate(..., output="run.h5")``, read back by
:func:`load`), results export to pandas (``result.to_dataframe()``), and
:func:`sweep` runs a scenario over a grid of parameters, locally or on a cluster
(docs/io.md).
"""

from ._core import __version__
from .animate import animate
from .batch import simulate_batch
from .control import Adaptive, Controller, Geometric, OpenLoop, Pid, paper_controller
from .errors import (
    DivergenceError,
    Interrupted,
    LostReferenceError,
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
from .result import CableEvent, Result, Status
from .schedules import Disturbance, Schedule, Waypoints
from .schema import json_schema as schema
from .shaping import Mode, Shaper
from .sim import simulate
from .store import load
from .sweeps import sweep
from .trajectory import Trajectory
from .wind import Wind

__all__ = [
    "Adaptive",
    "CableEvent",
    "Controller",
    "Disturbance",
    "DivergenceError",
    "Geometric",
    "Interrupted",
    "Initial",
    "Linearization",
    "Limits",
    "LostReferenceError",
    "Mode",
    "OpenLoop",
    "ParameterError",
    "Payload",
    "Pid",
    "Plant",
    "Result",
    "Schedule",
    "Settings",
    "Shaper",
    "SimulationError",
    "SimulationInterrupted",
    "SlackCableError",
    "SlackCableWarning",
    "SlungError",
    "Status",
    "SwingSingularityError",
    "TheoryWarning",
    "Trajectory",
    "Vehicle",
    "Waypoints",
    "Wind",
    "__version__",
    "animate",
    "linearize",
    "load",
    "paper_controller",
    "paper_initial",
    "simulate",
    "schema",
    "simulate_batch",
    "sweep",
]
