"""One measurement of issue 14's A/B (bench/experiments/ab_issue14.py), in a fresh process.

    PYTHONPATH=<tree> python bench/experiments/ab_worker.py '<json job>'

The job names a ``kind`` (request, snapshot, decode, plural, files) and a ``driver``: ``blocking``
or ``asyncio`` (the tree's hses_tui, first on sys.path), ``yrcom`` (0.3.1, its success paths:
it reads the answer status at the wrong offset, PROTOCOL.md §1.2), ``loop`` (the plain socket
loops of this tree's bench: the floor) or ``asyncio-loop`` (bench 1's bare asyncio loop). It prints one JSON object: the figures, or ``{"missing":
...}`` when the tree has no such driver (8a0bc7d has no blocking driver).

The blocking driver is driven as the CLI and scripts drive it (``run(client.read_status())``: a
plain-function call since the requests are ``_Call``s, blocking.py); the asyncio client as the
app does (``await``). Every downloaded byte is compared with the file the simulator was seeded
with, uploads are read back and compared, a plural read must give its 100 values (the same
each time) and a decode the values encoded.
"""

from __future__ import annotations

import json
import statistics
import struct
import sys
import time
import timeit
from pathlib import Path

JOB = json.loads(sys.argv[1])
KIND, DRIVER, N = JOB["kind"], JOB["driver"], JOB.get("n", 0)
ROBOT, FILES = JOB["robot"], JOB["files"]
cpu = time.process_time
perf = time.perf_counter
out: dict = {}


def blocking():
    """The tree's blocking driver (client, run), or None where the tree has none."""
    try:
        from hses_tui.client.blocking import BlockingClient, run
    except ImportError:
        return None
    return BlockingClient, run


def config(**extra):
    from hses_tui.client import ClientConfig
    extra.setdefault("timeout", 1.0)
    return ClientConfig("127.0.0.1", robot_port=ROBOT, file_port=FILES, **extra)


def per_call(fn, n: int, warm: int = 50) -> float:
    """CPU microseconds per call of ``fn`` over ``n`` calls, after ``warm`` (first-use costs)."""
    for _ in range(warm):
        fn()
    t = cpu()
    for _ in range(n):
        fn()
    return (cpu() - t) / n * 1e6


def yrcom_client():
    import yrcom
    client = yrcom.HsesClient("127.0.0.1", port=ROBOT, timeout=1.0)
    client.open()
    return client


# -- client CPU per request and per dashboard snapshot, plural reads ---------------------------
def snapshot_ops():
    from hses_tui import protocol as P
    return [P.read_status(), P.read_job(), P.read_position("R1", False), P.read_position("R1", True),
            P.read_alarm(1), P.read_torque("R1")]


def yrcom_snapshot():
    from yrcom import hses_client as Y
    reqs = [(Y._CMD_STATUS, 1, 0, 1, b""), (Y._CMD_JOB, 1, 0, 1, b""), (Y._CMD_POSITION, 1, 0, 1, b""),
            (Y._CMD_POSITION, 101, 0, 1, b""), (Y._CMD_ALARM, 1, 0, 1, b""), (Y._CMD_TORQUE, 1, 0, 1, b"")]
    decoders = [Y._decode_status, Y._decode_job, Y._decode_position, Y._decode_position, Y._decode_alarm,
                lambda data: Y._decode_axis_int32(data, "torque")]
    client = yrcom_client()
    return lambda: [decode(r.data) for decode, r in zip(decoders, client._tx_multi(reqs))]


async def _async_figures(client) -> None:
    """The asyncio client's figures (the app's driver), awaited one after another."""
    if KIND == "request":
        for _ in range(50):
            await client.read_status()
        t = cpu()
        for _ in range(N):
            await client.read_status()
        out["us"] = (cpu() - t) / N * 1e6
    elif KIND == "snapshot":
        ops = snapshot_ops()
        for _ in range(20):
            await client.gather(ops)
        t = cpu()
        for _ in range(N):
            await client.gather(ops)
        out["us"] = (cpu() - t) / N * 1e6
    elif KIND == "plural":
        for var in ("B", "D"):
            want = await client.read_range(var, 0, 100)
            t = cpu()
            for _ in range(N):
                got = await client.read_range(var, 0, 100)
            out[f"{var}_us"] = (cpu() - t) / N * 1e6
            assert got == want and len(got) == 100


def client_figures() -> None:
    extra = {"id_reuse_age": 0.0}  # full speed, as yrcom and the loop (bench 1)
    if KIND == "snapshot":
        extra["max_in_flight"] = 8
    if DRIVER == "asyncio":
        import asyncio
        from hses_tui.client import HSESClient

        async def go():
            async with HSESClient(config(**extra)) as client:
                await _async_figures(client)
        asyncio.run(go())
        return
    if DRIVER == "blocking":
        found = blocking()
        if found is None:
            out["missing"] = "no blocking driver in this tree"
            return
        client_class, run = found
        with client_class(config(**extra)) as client:
            if KIND == "request":
                out["us"] = per_call(lambda: run(client.read_status()), N)
            elif KIND == "snapshot":
                ops = snapshot_ops()  # built once, as yrcom's request list is (bench 2)
                out["us"] = per_call(lambda: run(client.gather(ops)), N, 20)
            else:
                for var in ("B", "D"):
                    want = run(client.read_range(var, 0, 100))
                    out[f"{var}_us"] = per_call(lambda: run(client.read_range(var, 0, 100)), N, 1)
                    assert run(client.read_range(var, 0, 100)) == want and len(want) == 100
        return
    if DRIVER == "yrcom":
        if KIND == "request":
            client = yrcom_client()
            out["us"] = per_call(client.read_status, N)
        elif KIND == "snapshot":
            out["us"] = per_call(yrcom_snapshot(), N, 20)
        else:
            client = yrcom_client()
            for var, read in (("B", client.read_b_vars), ("D", client.read_d_vars)):
                out[f"{var}_us"] = per_call(lambda: read(0, 100), N, 1)
        return
    # the floor: this tree's plain socket loops (bench 1 and 2)
    sys.path.append(JOB["root"])
    if DRIVER == "asyncio-loop":  # bench 1's asyncio floor: a bare DatagramProtocol loop
        import asyncio
        from bench.b1_roundtrip import asyncio_loop
        asyncio.run(asyncio_loop(ROBOT, 50, 5.0))
        done, _, spent, _ = asyncio.run(asyncio_loop(ROBOT, N, 60.0))
        out["us"] = spent / done * 1e6
    elif KIND == "request":
        from bench.b1_roundtrip import blocking_loop
        blocking_loop(ROBOT, 50, 5.0)
        done, _, spent, _ = blocking_loop(ROBOT, N, 60.0)
        out["us"] = spent / done * 1e6
    elif KIND == "snapshot":
        from bench.b2_snapshot import blocking_loop_burst
        blocking_loop_burst(ROBOT, 20)
        spent, done = blocking_loop_burst(ROBOT, N)
        out["us"] = spent / done * 1e6
    else:
        out["missing"] = "no plural loop"


# -- plural decode: one answer of 100 B / D values to a list (pure CPU) ------------------------
def decode_figures() -> None:
    from hses_tui import protocol as P
    for var, code in (("B", "B"), ("D", "i")):
        values = [(i * 7) % 128 for i in range(100)]
        op = P.read_plural(P.VarType[var], 0, 100)
        answer = P.AnswerPacket(P.Division.ROBOT, 7, op.service | 0x80,
                                data=struct.pack(f"<I100{code}", 100, *values)).encode()
        if DRIVER == "yrcom":
            from yrcom.hses_client import HsesClient as Y

            def fn(answer=answer, code=code):  # its read_b_vars / read_d_vars past the socket
                data = Y._parse_resp(answer).data[4:]
                return list(data[:100]) if code == "B" else list(struct.unpack_from(f"<{len(data) // 4}i", data))
        else:
            def fn(op=op, answer=answer):
                return op.result(P.decode_answer(answer))
        assert fn() == values, f"{DRIVER} decoded {var} wrongly"
        out[f"{var}_us"] = min(timeit.repeat(fn, number=N, repeat=5, timer=cpu)) / N * 1e6


# -- file transfers: wall time of 1 big file and of many small ones, down and up ---------------
def file_figures() -> None:
    data = Path(JOB["data"])
    big_name, small = JOB["big"], [f"J{n:04d}.JBI" for n in range(JOB["small"])]
    big = (data / big_name).read_bytes()
    jobs = {name: (data / name).read_bytes() for name in small}
    tag = JOB["tag"]  # this contender's upload names: its own, each round the same
    up_big, up_small = f"{tag}BIG.BIN", {name: f"{tag}{name[1:]}" for name in small}
    # Every contender uploads what is on disk, read at the start of each upload (as the CLI's
    # uploads are, and as bench 4 has the loop and yrcom do).
    local = Path(JOB["scratch"])
    (local / up_big).write_bytes(big)
    for name in small:
        (local / up_small[name]).write_bytes(jobs[name])

    JOB["uploaded"] = {up_big: up_big, up_small[small[-1]]: up_small[small[-1]]}

    def disk(name: str) -> bytes:
        return (local / name).read_bytes()
    if DRIVER == "loop":
        sys.path.append(JOB["root"])
        from bench.b4_files import LockStep
        ls = LockStep(FILES)
        cases = {"down_big": lambda: ls.download(big_name) == big,
                 "down_small": lambda: all(ls.download(n) == jobs[n] for n in small),
                 "up_big": lambda: ls.upload(up_big, disk(up_big)) is None,
                 "up_small": lambda: all(ls.upload(up_small[n], disk(up_small[n])) is None for n in small)}
        _time_cases(cases, ls.download)
        return
    if DRIVER == "yrcom":
        import yrcom
        peer = yrcom.HsesFileClient("127.0.0.1", port=FILES, timeout=2.0)
        peer.open()
        cases = {"down_big": lambda: peer.read_file(big_name) == big,
                 "down_small": lambda: all(peer.read_file(n) == jobs[n] for n in small),
                 "up_big": lambda: peer.write_file(up_big, disk(up_big)) is None or True,
                 "up_small": lambda: all(peer.write_file(up_small[n], disk(up_small[n])) is None or True
                                         for n in small)}
        _time_cases(cases, peer.read_file)
        return
    from hses_tui.client import Permissions
    perms = Permissions(writes=True)
    if DRIVER == "blocking":
        found = blocking()
        if found is None:
            out["missing"] = "no blocking driver in this tree"
            return
        client_class, run = found
        with client_class(config(timeout=2.0), perms) as c:
            cases = {"down_big": lambda: run(c.read_file(big_name)) == big,
                     "down_small": lambda: all(run(c.read_file(n)) == jobs[n] for n in small),
                     "up_big": lambda: run(c.upload(local / up_big)) is not False,
                     "up_small": lambda: all(run(c.upload(local / up_small[n])) is not False
                                             for n in small)}
            _time_cases(cases, lambda name: run(c.read_file(name)))
        return
    import asyncio
    from hses_tui.client import HSESClient
    loop = asyncio.new_event_loop()
    c = HSESClient(config(timeout=2.0), perms)
    loop.run_until_complete(c.open())

    async def down_small():
        for n in small:
            if await c.read_file(n) != jobs[n]:
                return False
        return True

    async def up_small_all():
        for n in small:
            await c.upload(local / up_small[n])
        return True
    cases = {"down_big": lambda: loop.run_until_complete(c.read_file(big_name)) == big,
             "down_small": lambda: loop.run_until_complete(down_small()),
             "up_big": lambda: loop.run_until_complete(c.upload(local / up_big)) is not False,
             "up_small": lambda: loop.run_until_complete(up_small_all())}
    try:
        _time_cases(cases, lambda name: loop.run_until_complete(c.read_file(name)))
    finally:
        loop.run_until_complete(c.close())
        loop.close()


def _time_cases(cases, read) -> None:
    """Each case once untimed (first use: imports, the simulator's first file), then timed
    ``repeats`` times in turns; the process reports each case's median. ``read`` (the same
    driver's download) then checks that the uploads arrived whole."""
    for name, fn in cases.items():
        if not fn():
            raise AssertionError(f"{DRIVER} {name}: the bytes differ from the simulator's")
    walls: dict[str, list[float]] = {name: [] for name in cases}
    cpus: dict[str, list[float]] = {name: [] for name in cases}
    for _ in range(JOB.get("repeats", 1)):
        for name, fn in cases.items():
            t0, c0 = perf(), cpu()
            ok = fn()
            walls[name].append(perf() - t0)
            cpus[name].append(cpu() - c0)
            assert ok, f"{DRIVER} {name}: the bytes differ"
    for local_name, remote in JOB["uploaded"].items():
        assert read(remote) == (Path(JOB["scratch"]) / local_name).read_bytes(), f"{DRIVER}: {remote} differs"
    for name in cases:
        out[f"{name}_s"] = statistics.median(walls[name])
        out[f"{name}_cpu_s"] = statistics.median(cpus[name])


if KIND in ("request", "snapshot", "plural"):
    client_figures()
elif KIND == "decode":
    decode_figures()
elif KIND == "files":
    file_figures()
else:
    raise SystemExit(f"unknown kind {KIND!r}")
import hses_tui  # noqa: E402  (which tree was measured: the parent checks it)
out["tree"] = str(Path(hses_tui.__file__).resolve().parent.parent)
print(json.dumps(out))
