"""Benchmark 8, exporter: one ``hses-tui export`` process polling N simulated controllers at 1 Hz
(N = 1, 64, 256), scraped once a second.

The exporter runs as the real command (``--fleet`` from a generated config file) in its own
process; the simulators run in another (bench.simproc, demo cell, axes moving). Measured over the
window, once start-up is over (every controller up, its name files read; how long that took is
reported): the exporter's CPU (/proc) polling alone (half a window without scrapes) and then
scraped every second, its resident memory at the end, the scrape latency seen by the scraper
(median and worst), and, as outcomes, that every controller stayed up and was polled
at about 1 Hz. Baseline of each row: N = 1 in the same run.
"""

from __future__ import annotations

import os
import re
import statistics
import subprocess
import sys
import tempfile
import time
import urllib.request
from pathlib import Path

from .common import LOOPBACK, ROOT, Deadline, Row, SimProcess, proc_cpu_seconds

NAME = "8 exporter"
INTERVAL = 1.0
_SAMPLE = re.compile(
    r'^(hses_up|hses_poll_rounds_total|hses_timeouts_total)\{controller="([^"]+)"\} (\S+)$', re.M)
_NAMED = re.compile(r'^hses_names\{controller="([^"]+)",source="controller"\} [1-9]', re.M)


def _config(folder: Path, addresses: list[tuple[int, int]]) -> Path:
    names = [f"c{i:03d}" for i in range(len(addresses))]
    lines = []
    for name, (robot, file) in zip(names, addresses):
        lines += [f"[controllers.{name}]", f'host = "{LOOPBACK}"', f"port = {robot}",
                  f"file_port = {file}", "timeout = 1.0", ""]
    lines += ["[fleet.bench]", "controllers = [" + ", ".join(f'"{n}"' for n in names) + "]"]
    path = folder / "config.toml"
    path.write_text("\n".join(lines) + "\n")
    return path


def _rss_mb(pid: int) -> float:
    with open(f"/proc/{pid}/status") as f:
        for line in f:
            if line.startswith("VmRSS:"):
                return int(line.split()[1]) / 1024
    return float("nan")


def _scrape(url: str) -> tuple[float, str]:
    t0 = time.perf_counter()
    with urllib.request.urlopen(url, timeout=30) as response:
        text = response.read().decode()
    return time.perf_counter() - t0, text


def _totals(text: str) -> dict[str, dict[str, float]]:
    out: dict[str, dict[str, float]] = {}
    for metric, controller, value in _SAMPLE.findall(text):
        out.setdefault(metric, {})[controller] = float(value)
    return out


def measure(n: int, seconds: float) -> dict:
    with SimProcess(count=n, demo=True, config={"motion": True}) as sims, \
            tempfile.TemporaryDirectory() as folder:
        config = _config(Path(folder), sims.addresses)
        env = dict(os.environ, HSES_TUI_CONFIG=str(config),
                   XDG_CACHE_HOME=str(Path(folder) / "cache"))  # the name files' cache
        exporter = subprocess.Popen(
            [sys.executable, "-m", "hses_tui", "export", "--fleet", "bench", "--listen",
             f"{LOOPBACK}:0", "--interval", str(INTERVAL)],
            cwd=ROOT, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        try:
            line = exporter.stdout.readline()
            if "serving" not in line:
                raise RuntimeError(f"the exporter did not start: {line}{exporter.stderr.read()[-2000:]}")
            url = line.split()[1]
            started = time.perf_counter()
            warm = Deadline(60.0 + n * 0.5)
            while True:  # start-up done: every controller up, its name files read (a condition)
                _, text = _scrape(url)
                up = _totals(text).get("hses_up", {})
                named = len(_NAMED.findall(text))
                if len(up) == n and all(v == 1 for v in up.values()) and named == n:
                    break
                if not warm:
                    raise RuntimeError(f"{sum(up.values()):.0f} of {n} controllers up, {named} "
                                       "with their names, at the deadline")
                time.sleep(0.2)  # pacing of the warm-up scrapes, not synchronisation
            startup = time.perf_counter() - started
            first = _totals(text)
            # The polling alone first (no scrape for a while), then with a scrape every second.
            q0, quiet = proc_cpu_seconds(exporter.pid), time.perf_counter()
            time.sleep(seconds / 2)  # the quiet window: nothing to wait for, only time to pass
            quiet_wall = time.perf_counter() - quiet
            quiet_share = (proc_cpu_seconds(exporter.pid) - q0) / quiet_wall
            cpu0, sim0, t0 = proc_cpu_seconds(exporter.pid), sims.cpu_seconds(), time.perf_counter()
            latencies, sizes = [], []
            window = Deadline(seconds)
            next_scrape = time.perf_counter()
            while window:
                latency, text = _scrape(url)
                scraped_at = time.perf_counter()
                latencies.append(latency)
                sizes.append(len(text))
                next_scrape += 1.0
                time.sleep(max(0.0, next_scrape - time.perf_counter()))  # 1 scrape/s pacing
            wall = time.perf_counter() - t0
            cpu, sim_cpu = proc_cpu_seconds(exporter.pid) - cpu0, sims.cpu_seconds() - sim0
            rss = _rss_mb(exporter.pid)
            last = _totals(text)
        finally:
            exporter.terminate()
            try:
                exporter.wait(30)
            except subprocess.TimeoutExpired:
                exporter.kill()
                exporter.wait(30)
            for stream in (exporter.stdout, exporter.stderr):
                stream.close()
    polled = scraped_at - quiet  # rounds counted from before the quiet window to the last scrape

    def grown(metric: str) -> float:
        return sum(last[metric].values()) - sum(first[metric].values())
    rounds, timeouts = grown("hses_poll_rounds_total"), grown("hses_timeouts_total")
    return {"cpu_share": cpu / wall, "quiet_share": quiet_share, "rss_mb": rss,
            "scrape_median_ms": statistics.median(latencies) * 1000,
            "scrape_max_ms": max(latencies) * 1000, "scrapes": len(latencies),
            "scrape_kb": statistics.median(sizes) / 1024,
            "rounds_per_s_per_controller": rounds / max(polled, 1e-9) / n, "timeouts": timeouts,
            "up_at_end": sum(last["hses_up"].values()), "sim_cpu_share": sim_cpu / wall,
            "startup_s": startup}


def run(quick: bool = False, smoke: bool = False) -> list[Row]:
    sizes = (1, 2) if smoke else (1, 64, 256)
    seconds = 1.0 if smoke else 8.0 if quick else 20.0
    results = {n: measure(n, seconds) for n in sizes}
    base = results[sizes[0]]
    rows = []
    for n in sizes:
        r = results[n]
        extra = {"total_cpu_percent": r["cpu_share"] * 100,
                 "rounds_per_s_per_controller": r["rounds_per_s_per_controller"],
                 "up_at_end": r["up_at_end"], "timeouts": r["timeouts"], "scrapes": r["scrapes"],
                 "scrape_kb": r["scrape_kb"], "sim_cpu_percent": r["sim_cpu_share"] * 100,
                 "startup_s": r["startup_s"]}
        per = r["cpu_share"] * 100 / n
        rows.append(Row(NAME, f"N = {n} at 1 Hz, polling only: exporter CPU per controller",
                        r["quiet_share"] * 100 / n, "% core", base["quiet_share"] * 100, "N = 1", "",
                        None, {"total_cpu_percent": r["quiet_share"] * 100}))
        rows.append(Row(NAME, f"N = {n} at 1 Hz, scraped every second: exporter CPU per controller",
                        per, "% core", base["cpu_share"] * 100, "N = 1", "", None, extra))
        rows.append(Row(NAME, f"N = {n}: exporter memory (RSS)", r["rss_mb"], "MB", base["rss_mb"],
                        "N = 1"))
        rows.append(Row(NAME, f"N = {n}: scrape latency, median", r["scrape_median_ms"], "ms",
                        base["scrape_median_ms"], "N = 1", "", None,
                        {"max_ms": r["scrape_max_ms"]}))
    return rows
