"""Benchmark 3, bulk variables: B000-B999, D000-D999 and P000-P127 written and read back, with
plural commands (``write_range`` / ``read_range``) and one by one, against a simulator with 1000
B and D variables (the variable-extension option). Counts datagrams sent and time taken; the goal
is the fewest datagrams the protocol allows (PROTOCOL.md §6: 474 B, 118 D, 9 P per datagram).
Every value read back is checked against what was written.

Issue 14 adds the CPU of one plural read (B000-B099 and D000-D099, 100 values in one datagram):
the decode alone (pure CPU, bench/codec.py), and the whole read at full speed over loopback,
our blocking driver's ``read_range`` beside yrcom 0.3.1's ``read_b_vars`` / ``read_d_vars``
(its success path), taking turns. Goal: <= 1.2x yrcom's CPU.
"""

from __future__ import annotations

import asyncio
import math
import statistics
import time

from hses_tui.client import ClientConfig, HSESClient, Permissions
from hses_tui.protocol import Frame, Position, VarType

from . import goals
from .codec import plural_decode_costs
from .common import LOOPBACK, Row, SimProcess, cpu_now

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


def plural_read_cpu(port: int, file_port: int, reads: int, rounds: int) -> dict[str, list[float]]:
    """CPU microseconds per plural read of 100 values, ours (blocking driver) and yrcom's, in turns."""
    from hses_tui.client.blocking import BlockingClient
    from hses_tui.client.blocking import run as run_blocking

    out: dict[str, list[float]] = {"ours B": [], "ours D": [], "yrcom B": [], "yrcom D": []}
    try:
        import yrcom
    except ImportError:
        yrcom = None
    ours = BlockingClient(ClientConfig(LOOPBACK, robot_port=port, file_port=file_port, timeout=1.0,
                                       id_reuse_age=0.0))
    peer = yrcom.HsesClient(LOOPBACK, port=port, timeout=1.0) if yrcom else None
    with ours:
        if peer:
            peer.open()
        try:
            want = {"B": run_blocking(ours.read_range("B", 0, 100)),
                    "D": run_blocking(ours.read_range("D", 0, 100))}
            for _ in range(rounds):
                for var in ("B", "D"):
                    t = cpu_now()
                    for _ in range(reads):
                        got = run_blocking(ours.read_range(var, 0, 100))
                    out[f"ours {var}"].append((cpu_now() - t) / reads * 1e6)
                    assert got == want[var]
                    if peer:
                        read = peer.read_b_vars if var == "B" else peer.read_d_vars
                        t = cpu_now()
                        for _ in range(reads):
                            got = read(0, 100)
                        out[f"yrcom {var}"].append((cpu_now() - t) / reads * 1e6)
                        assert got == want[var]
        finally:
            if peer:
                peer.close()
    return out


def run(quick: bool = False, smoke: bool = False) -> list[Row]:
    with SimProcess(config={"motion": False, "b_count": 1000, "d_count": 1000}) as sim:
        port, file_port = sim.addresses[0]
        results = asyncio.run(measure(port, file_port))
        plural = plural_read_cpu(port, file_port, 50 if smoke else 300 if quick else 2000,
                                 1 if smoke else 3 if quick else 7)
    decode = plural_decode_costs(2_000 if quick or smoke else 20_000)
    rows = []
    for var in ("B", "D"):
        ours, peer = decode[f"ours {var}"], decode[f"yrcom {var}"]
        rows.append(Row(NAME, f"plural decode {var}000-{var}099 (100 values): CPU", ours, "us",
                        peer or None, "yrcom 0.3.1's decode", goals.PLURAL.text,
                        None if not peer else goals.PLURAL.met(ours / peer),
                        {"what": "datagram to list of values, no socket"}))
    for var in ("B", "D"):
        ours = plural[f"ours {var}"]
        peer = plural[f"yrcom {var}"]
        o = statistics.median(ours)
        p = statistics.median(peer) if peer else None
        rows.append(Row(NAME, f"plural read {var}000-{var}099, full speed: CPU per read", o, "us", p,
                        "yrcom 0.3.1", goals.PLURAL.text, None if not p else goals.PLURAL.met(o / p),
                        {"range_us": f"{min(ours):.1f}-{max(ours):.1f}",
                         "yrcom_range_us": f"{min(peer):.1f}-{max(peer):.1f}" if peer else "-",
                         "driver": "blocking (id_reuse_age=0)"}))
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
