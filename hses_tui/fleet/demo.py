"""``hses-tui --demo N``: N simulated controllers in this process, of different models and in
different states, so that a new user sees the fleet view without hardware.

The second is in alarm, the third is offline (its simulator answers nothing), the fourth is in
TEACH with the servo off; the others play their demo cell. Models take turns.
"""

from __future__ import annotations

from typing import Any

from .fleet import Fleet

__all__ = ["MAX_DEMO", "demo_fleet"]

MAX_DEMO = 256
MODELS = ("yrc1000", "yrc1000micro", "dx200", "fs100", "dx100")


async def demo_fleet(count: int, settings: Any, clock: Any = None, motion: bool = True) -> Fleet:
    """``count`` simulators on free loopback ports and a Fleet of settings aimed at them
    (``settings``: the command line's, for the interval, timeouts, folders; ``motion``: False
    freezes the cells, for pictures that repeat)."""
    from hses_tui.sim import SimConfig, Simulator, serve

    if not 1 <= count <= MAX_DEMO:
        raise ValueError(f"--demo takes 1 to {MAX_DEMO} controllers, not {count}")
    members_settings, servers = [], []
    try:
        for n in range(count):
            model = MODELS[n % len(MODELS)]
            sim = Simulator(SimConfig.demo_preset(model=model, seed=n, motion=motion))
            state = sim.state
            if n == 1:
                state.raise_alarm(4107, "OUT OF RANGE (ABSO DATA)", data=2)
            elif n == 3:
                state.set_mode("TEACH", remote=False)
                state.servo = False
            server = await serve(sim, host="127.0.0.1", robot_port=0, file_port=0)
            if n == 2:
                server.silent = True  # the offline one: nothing answers
            servers.append((sim, server))
            members_settings.append(settings.replace(
                name=f"demo-{n + 1:02d} {model.upper()}", host="127.0.0.1",
                robot_port=server.robot_address[1], file_port=server.file_address[1], demo=False))
    except BaseException:
        for _, server in servers:
            await server.close()
        raise
    fleet = Fleet.of(members_settings, clock)
    for member, (sim, server) in zip(fleet.members, servers):
        member.sim, member.server = sim, server
    return fleet

