"""The README's Performance table from one run's rows: ``python -m bench --markdown`` (a run) or
``python -m bench --show bench/results.json --markdown`` (a saved one).

Each line of the table is made from the rows of benchmarks 1-7 and 12 (bench/common.Row); its
"met" is computed here from bench/goals.py, not copied from the rows. A line whose rows the run
does not have (``--only``, yrcom not installed) is left out. The test suite's time is not
measured by the bench: the lead passes it in (``--suite-seconds 173``, measured on the same
machine just before, with ``--suite-tests`` for the count).
"""

from __future__ import annotations

from typing import Callable

from . import goals
from .common import Row


def _num(value: float) -> str:
    if value >= 100:
        return f"{value:,.0f}"
    if value >= 10:
        return f"{value:.1f}"
    return f"{value:.2f}"


def _x(value: float) -> str:
    return f"{value:.2f}x"


def _met(*results: bool | None) -> str:
    if any(r is None for r in results):
        return "-"
    return "yes" if all(results) else "no"


def _minutes(seconds: float) -> str:
    m, s = divmod(round(seconds), 60)
    return f"{m} min {s} s" if m else f"{s} s"


class Lookup:
    def __init__(self, rows: list[Row]) -> None:
        self.rows = {(r.bench.split()[0], r.case): r for r in rows}

    def __call__(self, bench: str, case: str) -> Row:
        return self.rows[(bench, case)]  # KeyError: the line is left out


def _request(get: Lookup) -> list[tuple]:
    ours = get("1", "blocking driver: CPU per request")
    loop = get("1", "blocking driver: CPU per request, against the floor")
    aio = get("1", "asyncio client (the app's): CPU per request")
    return [("client CPU per request, full speed: blocking driver (CLI, scripts, poll thread)",
             f"{_num(ours.value)} µs",
             f"yrcom {_num(ours.baseline)} µs: {_x(ours.ratio)}; blocking socket loop {_num(loop.baseline)} µs",
             goals.REQUEST_CPU.text, _met(goals.REQUEST_CPU.met(ours.ratio))),
            ("the same, asyncio client (the app's actions)", f"{_num(aio.value)} µs", f"yrcom: {_x(aio.ratio)}",
             "-", "-")]


def _snapshot(get: Lookup) -> list[tuple]:
    ours = get("2", "full speed: blocking driver CPU per snapshot")
    aio = get("2", "full speed: asyncio client CPU per snapshot")
    lines = [("dashboard snapshot (6 reads, burst), client CPU, full speed: blocking driver",
              f"{_num(ours.value)} µs",
              f"yrcom {_num(ours.baseline)} µs: {_x(ours.ratio)}; asyncio client {_num(aio.value)} µs",
              goals.SNAPSHOT_CPU.text, _met(goals.SNAPSHOT_CPU.met(ours.ratio)))]
    over = get("2", "15 ms overlapping: blocking driver burst")
    serial = get("2", "15 ms serial (§10): blocking driver burst")
    lines.append(("snapshot at 15 ms service, burst",
                  f"{_num(over.value)} ms (overlapping), {_num(serial.value)} ms (serial)",
                  f"yrcom {_num(over.baseline)} / {_num(serial.baseline)} ms: {_x(over.ratio)} / {_x(serial.ratio)}",
                  goals.SNAPSHOT_PACED.text,
                  _met(goals.SNAPSHOT_PACED.met(over.ratio), goals.SNAPSHOT_PACED.met(serial.ratio))))
    return lines


def _plural(get: Lookup) -> list[tuple]:
    b, d = (get("3", f"plural decode {v}000-{v}099 (100 values): CPU") for v in "BD")
    rb, rd = (get("3", f"plural read {v}000-{v}099, full speed: CPU per read") for v in "BD")
    return [("plural decode, 100 B / 100 D values", f"{_num(b.value)} / {_num(d.value)} µs",
              f"yrcom {_num(b.baseline)} / {_num(d.baseline)} µs: {_x(b.ratio)} / {_x(d.ratio)}",
              goals.PLURAL.text, _met(goals.PLURAL.met(b.ratio), goals.PLURAL.met(d.ratio))),
             ("plural read B000-B099 / D000-D099, whole request", f"{_num(rb.value)} / {_num(rd.value)} µs",
              f"yrcom {_num(rb.baseline)} / {_num(rd.baseline)} µs: {_x(rb.ratio)} / {_x(rd.ratio)}",
              goals.PLURAL.text, _met(goals.PLURAL.met(rb.ratio), goals.PLURAL.met(rd.ratio)))]


def _bulk(get: Lookup) -> list[tuple]:
    bulk = [get("3", f"read {name}: datagrams") for name in ("B000-B999", "D000-D999", "P000-P127")]
    # The fewest the protocol allows is the row's own count (b3: fewest_datagrams), its "met".
    return [("bulk B000-B999 / D000-D999 / P000-P127", " / ".join(f"{r.value:.0f}" for r in bulk) + " datagrams",
             " / ".join(f"{r.baseline:.0f}" for r in bulk) + " one by one", goals.BULK.text,
             _met(*(r.met for r in bulk)))]


def _speeds(get: Lookup, case: str) -> tuple[float, float]:
    """A transfer's speed over the lock-step loop's and over yrcom's (>= 1: as fast or faster)."""
    return get("4", f"{case}: MB/s").ratio, get("4", f"{case}: beside the peer").ratio


def _jobs(get: Lookup, served: str = "") -> str:
    """'200 job files' (the count differs in --quick and --smoke runs)."""
    for bench, case in get.rows:
        if bench == "4" and case.startswith("download ") and f"job files{served}, blocking driver: MB/s" in case:
            return case[len("download "):case.index(" job files")] + " job files"
    raise KeyError("4")


def _down_up(get: Lookup, what: str, driver: str) -> tuple[str, str, str]:
    """'x / y of the lock-step loop', 'x / y of yrcom' and the verdict, download then upload."""
    speeds = [_speeds(get, f"{way} {what}, {driver}") for way in ("download", "upload")]
    met = [goals.transfer_met(peer, loop) for loop, peer in speeds]
    verdict = "yes" if all(met) else "no" if not any(met) else \
        "; ".join(f"{way} {'yes' if ok else 'no'}" for way, ok in zip(("down", "up"), met))
    return (" / ".join(_x(loop) for loop, _ in speeds) + " of the lock-step loop",
            " / ".join(_x(peer) for _, peer in speeds) + " of yrcom", verdict)


def _transfer_big(get: Lookup) -> list[tuple]:
    return [("file transfer at 0 ms service, blocking driver (the CLI's): 1 MiB down / up",
             *_down_up(get, "1 MiB", "blocking driver")[:2], goals.TRANSFER_TEXT,
             _down_up(get, "1 MiB", "blocking driver")[2])]


def _transfer_small(get: Lookup) -> list[tuple]:
    jobs = _jobs(get)
    loop, peer, verdict = _down_up(get, jobs, "blocking driver")
    return [(f"{jobs.replace(' job', ' small job')} down / up, blocking driver", loop, peer, goals.TRANSFER_TEXT,
             verdict)]


def _transfer_asyncio(get: Lookup) -> list[tuple]:
    jobs = _jobs(get)
    cases = [f"{way} {what}, asyncio client" for what in ("1 MiB", jobs) for way in ("download", "upload")]
    speeds = [_speeds(get, c) for c in cases]
    at_peer = all(goals.transfer_met(peer, loop) for loop, peer in speeds)
    return [("the same four, asyncio client (the app's transfers)",
             " / ".join(_x(loop) for loop, _ in speeds) + " of the loop",
             " / ".join(_x(peer) for _, peer in speeds) + " of yrcom", "-",
             "at the peer" if at_peer else "below the peer")]


def _transfer_paced(get: Lookup) -> list[tuple]:
    served = " (15 ms service)"
    jobs = _jobs(get, served)
    big = next(case[len("download "):case.index(served)] for bench, case in get.rows
               if bench == "4" and case.startswith("download ") and served in case and "job files" not in case)
    paced = [_speeds(get, f"{way} {what}{served}, {driver}") for way in ("download", "upload")
             for what in (big, jobs) for driver in ("asyncio client", "blocking driver")]
    loops, peers = [s[0] for s in paced], [s[1] for s in paced]
    return [(f"file transfer at 15 ms service ({big}, {jobs.replace(' files', 's')}), both drivers",
             f"{min(loops):.2f}-{max(loops):.2f}x of the loop", f"{min(peers):.2f}-{max(peers):.2f}x of yrcom",
             goals.TRANSFER_TEXT, _met(*(goals.transfer_met(p, lo) for lo, p in paced)))]


def _startup(get: Lookup) -> list[tuple]:
    ours = get("7", "hses-tui status --json beside a one-shot yrcom script")
    bare = get("7", "hses-tui status --json to output")
    return [("`hses-tui status --json`, end to end", f"{_num(ours.value)} ms",
             f"one-shot yrcom script {_num(ours.baseline)} ms: {_x(ours.ratio)}; "
             f"`python -c pass` {_num(bare.baseline)} ms",
             goals.STARTUP.text, _met(goals.STARTUP.met(ours.ratio)))]


def _app(get: Lookup) -> list[tuple]:
    cpu, out = get("5", "CPU, % of one core (10 Hz, axes moving)"), get("5", "terminal output")
    return [("app at 10 Hz, axes moving, trends on: CPU / terminal output",
             f"{cpu.value:.2f} % / {out.value:.2f} KB/s", f"{cpu.baseline:.2f} % / {out.baseline:.2f} KB/s paused",
             f"{goals.APP_CPU_PERCENT.text} / {goals.APP_OUTPUT_KBPS.text}",
             _met(goals.APP_CPU_PERCENT.met(cpu.value), goals.APP_OUTPUT_KBPS.met(out.value)))]


def _scale(get: Lookup) -> list[tuple]:
    rows = [r for (bench, case), r in get.rows.items() if bench == "6" and case.endswith(": CPU per controller")]
    if not rows:
        raise KeyError("6")
    ns = [r.case.split(":")[0].replace("N = ", "") for r in rows]
    return [("one process polling N controllers at 10 Hz, CPU per controller",
             " / ".join(f"{r.value:.2f}" for r in rows) + f" % (N = {'/'.join(ns)})", "N = 1",
             goals.SCALE_FLAT.text, _met(*(goals.SCALE_FLAT.met(r.ratio) for r in rows)))]


def _poll_thread(get: Lookup) -> list[tuple]:
    rows = [r for (bench, case), r in get.rows.items() if bench == "12" and "thread poller" in case]
    if not rows:
        raise KeyError("12")
    ns = [r.case.split(",")[0] for r in rows]
    met = [goals.POLL_THREAD.met(r.ratio) for r in rows]
    verdict = "yes" if all(met) else "no" if not any(met) else \
        ", ".join(n for n, ok in zip(ns, met) if ok) + " only"
    return [("poll thread (opt-in) against the asyncio poller, CPU per controller per round",
             ", ".join(f"{_x(r.ratio)} ({n})" for r, n in zip(rows, ns)),
             "asyncio poller " + " / ".join(f"{r.baseline:.0f}" for r in rows) + " µs", goals.POLL_THREAD.text,
             verdict)]


def _suite(seconds: float | None, tests: int | None) -> list[tuple]:
    if seconds is None:
        return [("the README's test command (`pytest`, three workers a core)", "not measured in this run (--suite-seconds)",
                 "-", goals.SUITE_SECONDS.text, "-")]
    count = f", {tests:,} tests" if tests else ""
    return [(f"the README's test command (`pytest`, three workers a core{count})", _minutes(seconds),
             "measured by the lead just before this run, same machine", goals.SUITE_SECONDS.text,
             _met(goals.SUITE_SECONDS.met(seconds)))]


LINES: list[Callable[[Lookup], list[tuple]]] = [_request, _snapshot, _plural, _bulk, _transfer_big, _transfer_small,
                                                _transfer_asyncio, _transfer_paced, _startup]
AFTER_SUITE: list[Callable[[Lookup], list[tuple]]] = [_app, _scale, _poll_thread]


def machine_line(info: dict) -> str:
    load = info.get("load_avg")
    end = info.get("load_avg_end")
    load_text = "load average ?" if not load else (
        f"load average {load[0]:.2f} at the start" + (f", {end[0]:.2f} at the end" if end else ""))
    when = info.get("date_utc", "?")
    if info.get("finished_utc"):
        when = f"{when[:-4]}-{info['finished_utc'][11:]}"  # '2026-12-15 02:42-02:56 UTC'
    return (f"Machine: {info.get('nproc', '?')} CPUs, {info.get('cpu_model') or '?'}, "
            f"Python {info.get('python', '?')}, "
            f"Textual {info.get('textual', '?')}, {info.get('platform', '?')}. One run, {when}, "
            f"commit {info.get('commit', '?')}, {load_text}.")


def readme_table(rows: list[Row], info: dict, suite_seconds: float | None = None,
                 suite_tests: int | None = None) -> str:
    """The machine line and the table README.md's Performance section carries."""
    get = Lookup(rows)
    lines: list[tuple] = []
    for make in LINES:
        try:
            lines += make(get)
        except KeyError:  # this run did not measure it
            pass
    lines += _suite(suite_seconds, suite_tests)
    for make in AFTER_SUITE:
        try:
            lines += make(get)
        except KeyError:
            pass
    out = [machine_line(info), "", "| what | ours | peer / baseline (same run) | goal | met |",
           "|---|---|---|---|---|"]
    out += ["| " + " | ".join(cells) + " |" for cells in lines]
    return "\n".join(out)
