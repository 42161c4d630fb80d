"""A real Prometheus server (Debian's `prometheus`, installed by scripts/install_prometheus.sh)
scrapes the exporter polling two simulators; its HTTP API returns a value written straight into
a simulator's state, and `promtool check metrics` accepts the exporter's output."""

from __future__ import annotations

import asyncio
import json
import shutil
import socket
import subprocess
import urllib.parse
import urllib.request
from pathlib import Path

import pytest

from hses_tui.client import ClientConfig
from hses_tui.export import Exporter, Target, parse_watch

from sim_helpers import LOOPBACK, running_sim, wait_until

PROMETHEUS, PROMTOOL = shutil.which("prometheus"), shutil.which("promtool")
ROOT = Path(__file__).resolve().parent.parent
README = ROOT / "README.md"
DASHBOARD = ROOT / "docs" / "grafana" / "hses-fleet.json"
# The README's example queries, run against the real server below.
IN_ALARM = "hses_alarms_active > 0"
SINCE_CYCLE_START = "time() - hses_cycle_start_timestamp_seconds"
LINK_FLAPS = "increase(hses_link_changes_total[1h])"
pytestmark = pytest.mark.skipif(
    not (PROMETHEUS and PROMTOOL),
    reason="Debian's prometheus package (prometheus, promtool) is not installed and could not be: "
           "run scripts/install_prometheus.sh as root")


def free_port() -> int:
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        s.bind((LOOPBACK, 0))
        return s.getsockname()[1]


def get(url: str) -> str:
    with urllib.request.urlopen(url, timeout=10) as response:
        return response.read().decode()


def start_prometheus(folder: Path, target: str) -> tuple[subprocess.Popen, str]:
    config = folder / "prometheus.yml"
    config.write_text("global:\n  scrape_interval: 1s\n  evaluation_interval: 1s\n"
                      "scrape_configs:\n  - job_name: hses\n    static_configs:\n"
                      f"      - targets: ['{target}']\n")
    port = free_port()
    log = (folder / "prometheus.log").open("w")
    process = subprocess.Popen(
        [PROMETHEUS, f"--config.file={config}", f"--storage.tsdb.path={folder / 'data'}",
         f"--web.listen-address={LOOPBACK}:{port}", "--storage.tsdb.retention.time=1h"],
        stdout=log, stderr=subprocess.STDOUT, cwd=folder)
    return process, f"http://{LOOPBACK}:{port}"


async def query(api: str, promql: str) -> list[dict]:
    url = f"{api}/api/v1/query?" + urllib.parse.urlencode({"query": promql})
    try:
        answer = json.loads(await asyncio.to_thread(get, url))
    except OSError:
        return []  # not listening yet
    assert answer["status"] == "success", answer
    return answer["data"]["result"]


async def test_prometheus_scrapes_two_simulated_controllers(tmp_path: Path) -> None:
    async with running_sim() as a, running_sim() as b:
        a.sim.state.set_variable("D", 7, 918273)
        b.sim.state.raise_alarm(4107, "OUT OF RANGE")
        targets = [Target(name, ClientConfig(LOOPBACK, sim.robot_address[1], sim.file_address[1],
                                             timeout=0.2, retries=0), parse_watch(["D007"]))
                   for name, sim in (("cell-a", a), ("cell-b", b))]
        async with Exporter(targets, 0.2, (LOOPBACK, 0), cache_root=tmp_path / "cache") as exporter:
            host, port = exporter.address
            prometheus, api = start_prometheus(tmp_path, f"{host}:{port}")
            try:
                got = await wait_until(lambda: query(api, 'hses_variable{controller="cell-a",'
                                                          'address="D007"}'), 60,
                                       "Prometheus never stored the exporter's D007 sample "
                                       f"(log: {tmp_path / 'prometheus.log'})")
                assert float(got[0]["value"][1]) == 918273
                # The README's three queries.
                in_alarm = await wait_until(lambda: query(api, IN_ALARM), 30)
                assert [r["metric"]["controller"] for r in in_alarm] == ["cell-b"]
                a.sim.state.set_mode("PLAY", remote=True)
                a.sim.state.set_servo(True)
                a.sim.state.running = True  # a cycle starts on cell-a
                since = await wait_until(lambda: query(api, SINCE_CYCLE_START), 30)
                assert [r["metric"]["controller"] for r in since] == ["cell-a"]
                assert 0 <= float(since[0]["value"][1]) < 600
                flaps = await wait_until(lambda: query(api, LINK_FLAPS), 30)
                assert sorted(r["metric"]["controller"] for r in flaps) == ["cell-a", "cell-b"]
                up = await query(api, "hses_up")
                assert sorted((r["metric"]["controller"], r["value"][1]) for r in up) == [
                    ("cell-a", "1"), ("cell-b", "1")]
                job = await query(api, 'hses_job_info{controller="cell-a"}')
                assert [r["metric"]["job_name"] for r in job] == ["MASTER"]  # not exported_job
                # The scrape itself was healthy (Prometheus' own view of the target).
                assert [r["value"][1] for r in await query(api, 'up{job="hses"}')] == ["1"]
                # Every query of the Grafana dashboard is valid PromQL and finds series.
                dashboard = json.loads(DASHBOARD.read_text())
                for panel in dashboard["panels"]:
                    for t in panel["targets"]:
                        expr = t["expr"].replace("$controller", ".*")
                        assert await query(api, expr), (panel["title"], expr)
            finally:
                prometheus.terminate()
                try:
                    prometheus.wait(timeout=30)
                except subprocess.TimeoutExpired:
                    prometheus.kill()
                    prometheus.wait(timeout=30)
            text = await asyncio.to_thread(get, exporter.url)
    check = subprocess.run([PROMTOOL, "check", "metrics"], input=text, capture_output=True,
                           text=True, timeout=60)
    assert check.returncode == 0, check.stdout + check.stderr
    readme = README.read_text()
    assert all(q in readme for q in (IN_ALARM, SINCE_CYCLE_START, LINK_FLAPS))
