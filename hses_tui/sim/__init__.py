"""A fake Yaskawa controller speaking HSES on UDP, for tests, benchmarks and ``hses-tui --demo``.

``Simulator(SimConfig(...))`` is the controller's state plus sans-IO datagram handlers;
``await serve(simulator, ...)`` binds it to two UDP ports with optional ``Faults``.
"""

from .config import SimConfig
from .models import MODELS, IOArea, ModelProfile
from .server import Faults, RunningSimulator, serve
from .simulator import Counters, Simulator
from .state import AlarmRecord, ControllerState, Group, Task

__all__ = [
    "MODELS", "AlarmRecord", "ControllerState", "Counters", "Faults", "Group", "IOArea", "ModelProfile",
    "RunningSimulator", "SimConfig", "Simulator", "Task", "demo", "serve",
]


def demo(**overrides: object) -> Simulator:
    """A simulator of the lively demo cell (``SimConfig.demo_preset``)."""
    return Simulator(SimConfig.demo_preset(**overrides))
