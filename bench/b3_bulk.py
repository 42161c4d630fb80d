"""Benchmark 3, bulk variables: B000-B999, D000-D999 and P000-P127 written and read back, with
plural commands (``write_range`` / ``read_range``) and one by one, against a simulator with 1000
B and D variables (the variable-extension option). Counts datagrams sent and time taken; the goal
is the fewest datagrams the protocol allows (PROTOCOL.md §6: 474 B, 118 D, 9 P per datagram).
Every value read back is checked against what was written.
"""

from __future__ import annotations

import asyncio
import math
import time

from hses_tui.client import ClientConfig, HSESClient, Permissions
from hses_tui.protocol import Frame, Position, VarType

from .common import LOOPBACK, Row, SimProcess

NAME = "3 bulk variables"
COUNTS = {VarType.B: 1000, VarType.D: 1000, VarType.P: 128}
SERVICE_MS = 15.0  # to translate datagrams into time on a real controller


def values_for(var: VarType, count: int, salt: int) -> list:
    if var is VarType.B:
        return [(i * 7 + salt) % 256 for i in range(count)]
    if var is VarType.D:
        return [(i * 100_003 + salt) * (-1) ** i for i in range(count)]
    return [Position(Frame.PULSE, tuple(i * 10 + a + salt for a in range(6))) for i in range(count)]


def fewest_datagrams(var: VarType, count: int) -> int:
    step = var.max_plural()
    if var.even_counts:
        step -= step % 2
    return math.ceil(count / step)


async def one_var(client: HSESClient, var: VarType, count: int, plural: bool, salt: int) -> dict:
    values = values_for(var, count, salt)
    sent0 = client.stats.sent
    t0 = time.perf_counter()
    if plural:
        await client.write_range(var, 0, values)
    else:
        for i, value in enumerate(values):
            await client.write_variable(var, i, value)
    t1 = time.perf_counter()
    sent1 = client.stats.sent
    if plural:
        got = await client.read_range(var, 0, count)
    else:
        got = [await client.read_variable(var, i) for i in range(count)]
    t2 = time.perf_counter()
    if got != values:
        raise AssertionError(f"{var.name}: values read back differ from those written")
    return {"write_s": t1 - t0, "write_datagrams": sent1 - sent0, "read_s": t2 - t1,
            "read_datagrams": client.stats.sent - sent1}


async def measure(port: int, file_port: int) -> dict:
    counts = {var.name: n for var, n in COUNTS.items()}
    client = HSESClient(ClientConfig(LOOPBACK, robot_port=port, file_port=file_port, timeout=2.0,
                                     variable_counts=counts), Permissions(writes=True))
    out = {}
    async with client:
        for var, count in COUNTS.items():
            out[var.name] = {"plural": await one_var(client, var, count, True, 1),
                             "single": await one_var(client, var, count, False, 2)}
    return out


def run(quick: bool = False, smoke: bool = False) -> list[Row]:
    with SimProcess(config={"motion": False, "b_count": 1000, "d_count": 1000}) as sim:
        port, file_port = sim.addresses[0]
        results = asyncio.run(measure(port, file_port))
    rows = []
    for var, count in COUNTS.items():
        r = results[var.name]
        span = f"{var.name}000-{var.name}{count - 1:03d}"
        fewest = fewest_datagrams(var, count)
        for op in ("write", "read"):
            plural, single = r["plural"], r["single"]
            dg = plural[f"{op}_datagrams"]
            rows.append(Row(NAME, f"{op} {span}: datagrams", dg, "datagrams", single[f"{op}_datagrams"],
                            "one by one", f"= {fewest} (fewest)", dg == fewest,
                            {"at_15ms_service_s": dg * SERVICE_MS / 1000,
                             "one_by_one_at_15ms_service_s": single[f"{op}_datagrams"] * SERVICE_MS / 1000}))
            rows.append(Row(NAME, f"{op} {span}: time", plural[f"{op}_s"] * 1000, "ms",
                            single[f"{op}_s"] * 1000, "one by one"))
    return rows
