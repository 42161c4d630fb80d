"""Issue 14's client CPU with the socket stubbed: an in-process answerer (the simulator's answers,
cached by request) in place of the UDP socket, so only the client's Python is measured; ours (the
blocking driver) or yrcom 0.3.1's. The stub's own cost (~0.55 us a request) is on both sides.

    PYTHONPATH=<tree> python bench/experiments/stub_issue14.py status|snapshot|plural|pluralD [n] [--prof]
    python bench/experiments/stub_issue14.py yrcom-status|yrcom-snapshot|yrcom-plural [n]

Prints the best of 5 timeit repeats (process time) per call; --prof prints a cProfile instead.
Run the trees and yrcom in turns (a loaded machine moves every figure).
"""
import collections, sys, time, timeit, cProfile, pstats
from hses_tui.sim.simulator import Simulator
from hses_tui.sim.config import SimConfig
from hses_tui import protocol as P

SIM = Simulator(SimConfig(motion=False) if 'motion' in SimConfig.__dataclass_fields__ else SimConfig())
_cache = {}
def answer_for(dg):
    key = bytes(dg[:11]) + b"\0" + bytes(dg[12:])
    t = _cache.get(key)
    if t is None:
        a = SIM.handle_robot(bytes(dg))[0]
        t = _cache[key] = bytearray(a)
    t = bytearray(t); t[11] = dg[11]
    return bytes(t)

class FakeSock:
    def __init__(self, remote):
        self.q = collections.deque(); self.remote = remote
    def sendto(self, dg, addr): self.q.append(answer_for(dg))
    def recvfrom(self, n, flags=0):
        if self.q: return self.q.popleft(), self.remote
        raise BlockingIOError()
    def recv(self, n, flags=0):
        if self.q: return self.q.popleft()
        raise TimeoutError()
    def setsockopt(self, *a): pass
    def settimeout(self, t): pass
    def close(self): pass
    def getsockname(self): return ("127.0.0.1", 5555)
    def fileno(self): return 99
    def bind(self, a): pass

def ours():
    from hses_tui.client.blocking import BlockingClient, run, _BlockingChannel
    from hses_tui.client import ClientConfig
    _BlockingChannel._socket = lambda self: FakeSock(self.remote)
    import socket
    c = BlockingClient(ClientConfig("127.0.0.1", id_reuse_age=0.0, max_in_flight=8))
    c.__enter__()
    return c, run

def main():
    what = sys.argv[1]
    n = int(sys.argv[2]) if len(sys.argv) > 2 else 20000
    if what.startswith("yrcom"):
        import yrcom
        c = yrcom.HsesClient("127.0.0.1", port=10040, timeout=1.0)
        c._sock = FakeSock(("127.0.0.1", 10040))
        from yrcom import hses_client as Y
        reqs = [(Y._CMD_STATUS, 1, 0, 1, b""), (Y._CMD_JOB, 1, 0, 1, b""), (Y._CMD_POSITION, 1, 0, 1, b""),
                (Y._CMD_POSITION, 101, 0, 1, b""), (Y._CMD_ALARM, 1, 0, 1, b""), (Y._CMD_TORQUE, 1, 0, 1, b"")]
        dec = [Y._decode_status, Y._decode_job, Y._decode_position, Y._decode_position, Y._decode_alarm,
               lambda d: Y._decode_axis_int32(d, "torque")]
        fns = {"yrcom-status": c.read_status,
               "yrcom-snapshot": lambda: [f(r.data) for f, r in zip(dec, c._tx_multi(reqs))],
               "yrcom-plural": lambda: c.read_b_vars(0, 100),
               "yrcom-pluralD": lambda: c.read_d_vars(0, 100)}
    else:
        c, run = ours()
        ops = [P.read_status(), P.read_job(), P.read_position("R1", False), P.read_position("R1", True),
               P.read_alarm(1), P.read_torque("R1")]
        fns = {"status": lambda: run(c.read_status()),
               "snapshot": lambda: run(c.gather(ops)),
               "plural": lambda: run(c.read_range("B", 0, 100)),
               "pluralD": lambda: run(c.read_range("D", 0, 100))}
    names = [what] if what in fns else [k for k in fns if k.startswith(what.rstrip("*"))] if what.endswith("*") else [what]
    prof = "--prof" in sys.argv
    for name in names:
        fn = fns[name]
        for _ in range(200): fn()
        if prof:
            pr = cProfile.Profile(); pr.enable()
            for _ in range(n): fn()
            pr.disable(); pstats.Stats(pr).sort_stats("tottime").print_stats(25)
        else:
            best = min(timeit.repeat(fn, number=n, repeat=5, timer=time.process_time)) / n * 1e6
            print(f"{name:16s} {best:7.2f} us")

main()
