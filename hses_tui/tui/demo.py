"""``--demo``: the simulator inside this process, on free loopback ports."""

from __future__ import annotations

from typing import Any


async def start_demo(config: Any = None) -> tuple[Any, Any, int, int]:
    """Start a simulator on 127.0.0.1 (free ports). Returns (simulator, server, robot_port, file_port)."""
    from hses_tui.sim import SimConfig, Simulator, serve

    simulator = Simulator(config if config is not None else SimConfig.demo_preset())
    server = await serve(simulator, host="127.0.0.1", robot_port=0, file_port=0)
    return simulator, server, server.robot_address[1], server.file_address[1]


async def stop_demo(server: Any) -> None:
    """Stop the in-process simulator."""
    await server.close()
