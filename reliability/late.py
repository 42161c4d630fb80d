"""Late duplicate answers (issue 9 item 1): copies of answers delivered 0.1-10 s late.

A copy that arrives while a newer request holds the same (local port, request id) would be taken
for that request's answer by a client that matches on the id alone (PROTOCOL.md §10). The
workload reads every variable type, single and plural, from addresses that all hold different
values, so an answer taken for the wrong request shows as a wrong value. The truth is the
simulator's own state (the int and float tables directly; S, P, BP and EX as the client reads
them on a clean network first, then checked unchanged after the run).

The copies come from the simulator's ``Faults.late_duplicate`` or, independently of our own
fault code, from ``proxy.LateDuplicateProxy`` in front of it.
"""

from __future__ import annotations

import asyncio
import contextlib
import math
import random
import time
from collections import Counter
from typing import Any, AsyncIterator

from hses_tui.client import ClientConfig, HSESClient, Unreachable
from hses_tui.protocol import ControllerError, ProtocolError
from hses_tui.sim import Faults, RunningSimulator, SimConfig

from .common import LOOPBACK, Row, simulator
from .proxy import LateDuplicateProxy

# (type, addresses read): small enough that a copy often meets a request for another address.
TYPES = {"B": 100, "I": 100, "D": 100, "R": 100, "S": 40, "P": 40, "BP": 16, "EX": 16, "M": 100,
         "IO": 40}
IO_FIRST = 1  # general input bytes (§8) on every model
PLURAL_COUNT = 6


def seed_all(sim: RunningSimulator) -> None:
    """A different value at every address of every type read."""
    st = sim.state
    for i in range(100):
        st.set_variable("B", i, (i * 7 + 3) % 256)
        st.set_variable("I", i, i * 311 - 15000)
        st.set_variable("D", i, i * 1_000_003 - 50_000_000)
        st.set_variable("R", i, i * 1.25 - 40.5)
        st.set_variable("M", i, (i * 97 + 11) % 65536)
    for i in range(TYPES["S"]):
        st.set_variable("S", i, f"S{i:03d}-{i * 37 % 1000:03d}")
    for i in range(TYPES["P"]):
        st.set_variable("P", i, (0, 0, 0, 0, 0, *[i * 1000 + k for k in range(8)]))
    for i in range(TYPES["BP"]):
        st.set_variable("BP", i, (0, *[i * 100 + k + 7 for k in range(8)]))
        st.set_variable("EX", i, (0, *[i * 100 + k + 9 for k in range(8)]))
    for i in range(TYPES["IO"]):
        st.set_variable("IO", IO_FIRST + i, (i * 13 + 5) % 256)


def first(var: str) -> int:
    return IO_FIRST if var == "IO" else 0


def state_truth(sim: RunningSimulator, var: str, index: int) -> Any | None:
    """What the simulator holds, for the types whose value compares as is; None for the others."""
    if var in ("B", "I", "D", "R", "M", "IO"):
        return sim.state.get_variable(var, index)
    return None


async def baseline(sim: RunningSimulator, client: HSESClient) -> dict[tuple[str, int], Any]:
    """Every address read once, before any copy is sent, and checked against the state."""
    truth: dict[tuple[str, int], Any] = {}
    for var, count in TYPES.items():
        start = first(var)
        values = await client.read_range(var, start, count)
        for k, value in enumerate(values):
            want = state_truth(sim, var, start + k)
            if want is not None and value != want:
                raise AssertionError(f"{var}{start + k}: read {value!r} on a clean network, "
                                     f"the simulator holds {want!r}")
            truth[(var, start + k)] = value
    return truth


async def read_many(sim: RunningSimulator, client: HSESClient, truth: dict[tuple[str, int], Any],
                    reads: int, seed: int = 1, source: Any = None, drain_s: float = 15.0,
                    parallel: int = 1) -> Counter[str]:
    """``reads`` seeded reads (a third of them plural), each compared with the truth; then more
    until every late copy from ``source`` has arrived (at most ``drain_s`` seconds more).
    ``parallel`` readers at once (the client's ``max_in_flight`` should allow them)."""
    f: Counter[str] = Counter()
    await asyncio.gather(*(_reader(client, truth, reads // parallel, seed + k, source, drain_s, f)
                           for k in range(parallel)))
    for key, value in truth.items():  # the truth itself did not move during the run
        want = state_truth(sim, *key)
        if want is not None and want != value:
            f["state changed"] += 1
    return f


async def _reader(client: HSESClient, truth: dict[tuple[str, int], Any], reads: int, seed: int,
                  source: Any, drain_s: float, f: Counter[str]) -> None:
    rng = random.Random(seed)
    kinds = list(TYPES)
    drain_until = math.inf
    n = 0
    while True:
        n += 1
        if n > reads:
            if not copies_pending(source):
                break
            if drain_until == math.inf:
                stop_copying(source)
                drain_until = time.monotonic() + drain_s
            if time.monotonic() > drain_until:
                f["copies still pending"] = max(f["copies still pending"], copies_pending(source))
                break
        var = rng.choice(kinds)
        count = TYPES[var]
        plural = rng.random() < 0.33
        width = PLURAL_COUNT if plural else 1
        start = first(var) + rng.randrange(count - width + 1)
        f["reads"] += 1
        try:
            if plural:
                got = await client.read_range(var, start, width)
            else:
                got = [await client.read_variable(var, start)]
        except Unreachable:
            f["reads unreachable"] += 1
            continue
        except (ControllerError, ProtocolError):
            f["reads refused/garbled"] += 1  # shown as an error, never as a value
            continue
        f["reads completed"] += 1
        f["values read"] += width
        f["wrong values"] += sum(got[k] != truth[(var, start + k)] for k in range(width))


def stats_figures(client: HSESClient) -> dict[str, Any]:
    st = client.stats
    return {"discarded late": st.discarded_late, "discarded duplicate": st.discarded_duplicate,
            "discarded foreign": st.discarded_foreign, "discarded malformed": st.discarded_malformed,
            "retries": st.retries, "robot ports": len(getattr(client._robot, "ports", [0])),
            "file ports": len(getattr(client._file, "ports", [0]))}


@contextlib.asynccontextmanager
async def late_setup(probability: float, delay_ms: tuple[float, float], seed: int, proxy: bool,
                     service_ms: float = 0.0,
                     **client_kw: Any) -> AsyncIterator[tuple[RunningSimulator, HSESClient, Any]]:
    """The simulator with late copies (its own fault, or ``proxy``: an independent proxy on both
    ports) and a default client pointed at it; yields (sim, client, source of the copies).
    ``service_ms``: the controller's service time (a request waits for its answer that long,
    so a copy is more likely to meet a request waiting on its id, as with a real controller)."""
    faults = Faults(seed=seed, service_ms=service_ms)
    if not proxy:
        faults.late_duplicate, faults.late_duplicate_ms = probability, delay_ms
    async with simulator(SimConfig(motion=False), faults) as sim:
        seed_all(sim)
        async with contextlib.AsyncExitStack() as stack:
            robot, file = sim.robot_address, sim.file_address
            source: Any = faults
            if proxy:
                robot_proxy = await stack.enter_async_context(
                    LateDuplicateProxy(robot, probability, delay_ms, seed=seed))
                file_proxy = await stack.enter_async_context(
                    LateDuplicateProxy(file, probability, delay_ms, seed=seed + 1))
                robot, file = robot_proxy.address, file_proxy.address
                source = (robot_proxy, file_proxy)
            client = HSESClient(ClientConfig(LOOPBACK, robot_port=robot[1], file_port=file[1],
                                             timeout=1.0, **client_kw))
            async with client:
                yield sim, client, source


def copies_sent(source: Any) -> int:
    if isinstance(source, Faults):
        return source.stats["late_duplicates_due"]
    return sum(p.copies for p in source)


def stop_copying(source: Any) -> None:
    """No new copies from now on (those already scheduled still arrive)."""
    if isinstance(source, Faults):
        source.late_duplicate = 0.0
    elif source is not None:
        for proxy in source:
            proxy.late_duplicate = 0.0


def copies_pending(source: Any) -> int:
    """Copies scheduled and not sent yet: the workload goes on until they have all arrived."""
    if source is None:
        return 0
    if isinstance(source, Faults):
        return source.stats["late_duplicated"] - source.stats["late_duplicates_due"]
    return sum(p.pending for p in source)


def file_names(n: int) -> list[str]:
    return [f"LATE{k:03d}.JBI" for k in range(n)]


def put_files(sim: RunningSimulator, n: int) -> dict[str, bytes]:
    """``n`` small files, each different (most of one block, some of two or three), so a block
    of the wrong transfer shows in the bytes."""
    contents = {}
    for k, name in enumerate(file_names(n)):
        lines = 3 + k % 40 if k % 3 == 0 else 2 + k % 10  # two in three fit one block
        body = "".join(f"MOVJ C{k:03d}{j:04d} VJ={k % 100}.00\r\n" for j in range(lines))
        data = f"/JOB\r\n//NAME LATE{k:03d}\r\nNOP\r\n{body}END\r\n".encode("ascii")
        sim.state.files.put(name, data)
        contents[name] = data
    return contents


async def read_files(client: HSESClient, contents: dict[str, bytes], transfers: int,
                     seed: int = 1, source: Any = None, drain_s: float = 15.0) -> Counter[str]:
    """``transfers`` seeded file-port exchanges (downloads and lists), each checked byte for
    byte; then more until every late copy from ``source`` has arrived."""
    rng = random.Random(seed)
    f: Counter[str] = Counter()
    names = sorted(contents)
    drain_until = math.inf
    n = -1
    while True:
        n += 1
        if n >= transfers:
            if not copies_pending(source):
                break
            if drain_until == math.inf:
                stop_copying(source)
                drain_until = time.monotonic() + drain_s
            if time.monotonic() > drain_until:
                f["copies still pending"] = copies_pending(source)
                break
        f["transfers"] += 1
        try:
            if n % 10 == 9:
                listing = await client.list_files("*.JBI")
                f["lists"] += 1
                if sorted(entry for entry in listing if entry.startswith("LATE")) != names:
                    f["wrong lists"] += 1
                continue
            name = rng.choice(names)
            data = await client.read_file(name)
        except (Unreachable, ControllerError, ProtocolError) as exc:
            f[f"failed ({type(exc).__name__})"] += 1
            continue
        except Exception as exc:  # TransferError and the like: shown as an error, never as data
            f[f"failed ({type(exc).__name__})"] += 1
            continue
        f["downloads"] += 1
        if data != contents[name]:
            f["wrong files"] += 1
    return f


async def late_row(port: str, reads: int, seed: int = 7, proxy: bool = False,
                   delay_ms: tuple[float, float] = (100.0, 10_000.0), service_ms: float = 0.0) -> Row:
    """The matrix row: "robot" (``reads`` variable reads) or "file" (``reads`` transfers)."""
    done = (f"30 % of {port}-port answers repeated {delay_ms[0] / 1000:g}-{delay_ms[1] / 1000:g} s "
            f"late{' (independent proxy)' if proxy else ''}"
            f"{f', {service_ms:g} ms service' if service_ms else ''}")
    name = f"late duplicate answers ({port} port)"
    async with late_setup(0.30, delay_ms, seed, proxy, service_ms) as (sim, client, source):
        if port == "robot":
            truth = await baseline(sim, client)
            figures: dict[str, Any] = dict(await read_many(sim, client, truth, reads, seed, source))
            wrong = figures.get("wrong values", 0) + figures.get("state changed", 0)
            result = (f"reads {figures.get('reads completed', 0)}/{figures['reads']} completed, "
                      f"{figures.get('values read', 0)} values, wrong values {wrong}")
        else:
            contents = put_files(sim, 60)
            figures = dict(await read_files(client, contents, reads, seed, source))
            wrong = figures.get("wrong files", 0) + figures.get("wrong lists", 0)
            result = (f"transfers {figures.get('downloads', 0) + figures.get('lists', 0)}/"
                      f"{figures['transfers']} completed, wrong files/lists {wrong}")
        figures.update(stats_figures(client))
        figures["copies sent"] = copies_sent(source)
    result += (f"; copies sent {figures['copies sent']}, discarded duplicate "
               f"{figures['discarded duplicate']} / late {figures['discarded late']} / foreign "
               f"{figures['discarded foreign']}; ports used {figures['robot ports']}+"
               f"{figures['file ports']}")
    ok: bool | str = wrong == 0 and figures["copies sent"] > 0
    return Row(name, done, result, ok, figures)


LATE_ROWS = ("late duplicate answers (robot port)", "late duplicate answers (file port)")
