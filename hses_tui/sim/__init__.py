"""A fake Yaskawa controller speaking HSES on UDP, for tests, benchmarks and ``hses-tui --demo``.

``Simulator(SimConfig(...))`` is the controller's state plus sans-IO datagram handlers;
``await serve(simulator, ...)`` binds it to two UDP ports with optional ``Faults``::

    sim = Simulator(SimConfig(model="dx100", motion=False))     # every [?] fact is a SimConfig option
    sim.handle_robot(datagram, addr) -> list[bytes]              # answers to send (0 or 1)
    sim.handle_file(datagram, addr) -> list[bytes]
    sim.tick(0.1); sim.after(2.0, lambda st: st.raise_alarm(4107, "OUT OF RANGE"))
    sim.state.set_mode("PLAY", remote=True); sim.state.servo = True; sim.state.set_variable("B", 5, 3)
    sim.state.files.put("NEW.JBI", data); sim.state.pendant_message; sim.state.group("R1").pulse
    sim.counters.writes == [("B005", 3)]; sim.counters.executed[(0x7A, 0x10)]; sim.counters.controls

    running = await serve(sim, "127.0.0.1", 0, 0, Faults(loss=0.2, seed=1))
    running.robot_address, running.file_address, running.faults.service_ms = 15
    running.silent = True; await running.restart(silent_for=2.0); await running.close()

Modules: ``config`` (SimConfig), ``models`` (MODELS), ``state`` (ControllerState), ``seed``
(initial data), ``simulator`` (frame checks, dispatch, counters), ``readers`` / ``variables`` /
``control`` (robot commands), ``motion`` (time), ``files`` (file control), ``server`` (UDP, faults),
``cli`` (``hses-tui sim``).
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
