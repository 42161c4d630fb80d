"""hses-tui export: real UDP against simulators, /metrics read over real HTTP, outcomes checked in
the exposition text and in the simulators' counters (docs/EXPORTER.md)."""

from __future__ import annotations

import asyncio
import os
import signal
import subprocess
import sys
import urllib.request
from pathlib import Path

import pytest
from prometheus_client.parser import text_string_to_metric_families

from hses_tui.cli import main
from hses_tui.client import ClientConfig, NotPermitted
from hses_tui.config import ConfigError, load_fleet
from hses_tui.export import Exporter, Target, parse_watch
from hses_tui.protocol import InvalidRequest
from hses_tui.sim import SimConfig
from hses_tui.sim.commands import SET_ALL, SET_SINGLE, WRITE_PLURAL

from sim_helpers import LOOPBACK, running_sim, wait_until

FAST = dict(timeout=0.2, retries=0)  # a silent controller is seen in one round


def exporter_of(targets, interval, tmp_path: Path | None = None) -> Exporter:
    """An exporter on a free loopback port; with ``tmp_path`` it also loads the name files
    (cached there), without it the labels carry no names."""
    return Exporter(targets, interval, (LOOPBACK, 0), names=tmp_path is not None,
                    cache_root=tmp_path)


def target(name: str, sim, watch=(), **config) -> Target:
    return Target(name, ClientConfig(LOOPBACK, sim.robot_address[1], sim.file_address[1],
                                     **{**FAST, **config}), parse_watch(watch))


def scrape_now(url: str) -> str:
    """A blocking GET: called straight from a coroutine it blocks the event loop, so the answer
    cannot depend on any poll (or simulator) making progress meanwhile."""
    with urllib.request.urlopen(url, timeout=10) as response:
        return response.read().decode()


def samples(text: str) -> dict[tuple[str, frozenset], float]:
    out = {}
    for family in text_string_to_metric_families(text):
        for s in family.samples:
            out[(s.name, frozenset(s.labels.items()))] = s.value
    return out


def value(text: str, metric: str, **labels: str) -> float | None:
    wanted = set(labels.items())
    for (sample, got), v in samples(text).items():
        if sample == metric and wanted <= got:
            return v
    return None


def series(text: str, controller: str) -> set[str]:
    return {name for name, labels in samples(text) if ("controller", controller) in labels}


async def scrape(url: str) -> str:
    return await asyncio.to_thread(scrape_now, url)


async def scraped_until(url: str, predicate, timeout: float = 15.0) -> str:
    """Scrape until ``predicate(text)`` holds (a condition with a deadline)."""
    last = [""]

    async def check():
        last[0] = await scrape(url)
        return predicate(last[0])
    await wait_until(check, timeout, "the metrics never showed the expected state")
    return last[0]


ALWAYS = {"hses_up", "hses_data_age_seconds", "hses_link_state", "hses_link_changes_total",
          "hses_poll_rounds_total", "hses_requests_sent_total", "hses_answers_total",
          "hses_timeouts_total", "hses_retries_total", "hses_discarded_datagrams_total",
          "hses_controller_info", "hses_names"}


async def test_two_controllers_values_from_the_simulators_state(tmp_path: Path) -> None:
    async with running_sim() as a, running_sim(SimConfig(motion=False, model="dx200")) as b:
        a.sim.state.set_variable("D", 5, 123456)
        a.sim.state.set_variable("B", 1, 77)
        a.sim.state.io[1] = 0b1010_0101
        b.sim.state.set_mode("PLAY", remote=True)
        b.sim.state.set_servo(True)
        b.sim.state.job.job, b.sim.state.job.line = b"WELD-B07", 12
        b.sim.state.job.speed_override = 5000
        b.sim.state.group("R1").set_pulse([100, -200, 300, 0, 0, 0, 0, 0])
        async with exporter_of([target("cell-a", a, ["D000", "D005", "B000-B001", "IO0001"]),
                                target("cell-b", b)], 0.1, tmp_path) as exporter:
            # The names arrive once the name files are downloaded (file port, a read).
            text = await scraped_until(exporter.url, lambda t: value(
                t, "hses_variable", controller="cell-a", address="D000", name="PARTS_MADE")
                is not None and value(t, "hses_job_line", controller="cell-b") is not None)
    assert value(text, "hses_up", controller="cell-a") == 1
    assert value(text, "hses_up", controller="cell-b") == 1
    assert value(text, "hses_variable", controller="cell-a", address="D005") == 123456
    assert value(text, "hses_variable", controller="cell-a", address="B001") == 77
    assert value(text, "hses_io", controller="cell-a", address="IO0001") == 0b1010_0101
    assert value(text, "hses_io_signal", controller="cell-a", signal="#00010",
                 name="WORK PRESENT") == 1
    assert value(text, "hses_io_signal", controller="cell-a", signal="#00011",
                 name="CLAMP CLOSED") == 0
    assert value(text, "hses_io_signal", controller="cell-a", signal="#00017") == 1
    assert value(text, "hses_variable", controller="cell-a", address="B001", name="ｶｳﾝﾀ") == 77
    assert value(text, "hses_variable", controller="cell-a", address="D005", name="") == 123456
    assert value(text, "hses_names", controller="cell-a", source="controller") > 10
    assert value(text, "hses_job_info", controller="cell-b", job_name="WELD-B07") == 1
    assert value(text, "hses_job_line", controller="cell-b") == 12
    assert value(text, "hses_speed_override_ratio", controller="cell-b") == 0.5
    assert value(text, "hses_status", controller="cell-b", bit="servo_on") == 1
    assert value(text, "hses_status", controller="cell-b", bit="play") == 1
    assert value(text, "hses_status", controller="cell-a", bit="teach") == 1
    assert value(text, "hses_axis_position_pulses", controller="cell-b", group="R1",
                 axis="L") == -200
    assert value(text, "hses_controller_info", controller="cell-b") == 1
    assert value(text, "hses_alarms_active", controller="cell-a") == 0
    assert value(text, "hses_rtt_seconds", controller="cell-a") > 0


async def test_alarm_appears_with_its_code_and_a_visible_name() -> None:
    async with running_sim() as sim:
        async with exporter_of([target("c", sim)], 0.1) as exporter:
            await scraped_until(exporter.url, lambda t: value(t, "hses_up", controller="c") == 1)
            sim.sim.state.raise_alarm(4107, "OUT\x1b[31m OF RANGE", data=3)
            text = await scraped_until(exporter.url, lambda t: value(
                t, "hses_alarms_active", controller="c") == 1)
            assert value(text, "hses_alarm_info", controller="c", code="4107", subcode="3") == 1
            assert "\x1b" not in text  # controller text never raw (PROTOCOL.md §4.1)
            assert value(text, "hses_alarm_info", controller="c", name="OUT␛[31m OF RANGE") == 1
            sim.sim.state.clear_alarms()
            text = await scraped_until(exporter.url, lambda t: value(
                t, "hses_alarms_active", controller="c") == 0)
            assert value(text, "hses_alarm_info", controller="c") is None


async def test_a_silent_controller_is_down_and_shows_no_old_values() -> None:
    async with running_sim() as quiet, running_sim() as other:
        quiet.sim.state.set_variable("D", 0, 41)
        other.sim.state.set_variable("D", 0, 42)
        async with exporter_of([target("quiet", quiet, ["D000"]),
                                target("other", other, ["D000"])], 0.1) as exporter:
            text = await scraped_until(exporter.url, lambda t: value(
                t, "hses_variable", controller="quiet", address="D000") == 41)
            assert {"hses_status", "hses_job_info", "hses_axis_torque_ratio"} <= series(text, "quiet")
            changes = value(text, "hses_link_changes_total", controller="quiet")
            quiet.silent = True
            await scraped_until(exporter.url, lambda t: value(t, "hses_up", controller="quiet") == 0)
            # Scraped with the event loop blocked: no poll can run and the silent controller's
            # request cannot complete; the answer comes from the snapshots alone.
            text = scrape_now(exporter.url)
            assert value(text, "hses_up", controller="quiet") == 0
            assert series(text, "quiet") <= ALWAYS  # nothing old shown as current
            assert value(text, "hses_data_age_seconds", controller="quiet", reading="status") > 0
            assert value(text, "hses_up", controller="other") == 1
            assert value(text, "hses_variable", controller="other", address="D000") == 42
            quiet.silent = False  # it answers again: the values come back by themselves
            text = await scraped_until(exporter.url, lambda t: value(
                t, "hses_up", controller="quiet") == 1 and value(
                t, "hses_variable", controller="quiet", address="D000") == 41)
            assert value(text, "hses_link_changes_total", controller="quiet") > changes


async def test_a_refused_read_leaves_only_that_reading_out() -> None:
    # D090 does not exist on a controller with 20 D variables: the watch read is refused, the
    # rest of the controller's data stays current.
    async with running_sim(SimConfig(motion=False, d_count=20)) as sim:
        async with exporter_of([target("c", sim, ["D090"])], 0.1) as exporter:
            text = await scraped_until(exporter.url, lambda t: value(
                t, "hses_job_line", controller="c") is not None and value(
                t, "hses_poll_rounds_total", controller="c") >= 3)
    assert value(text, "hses_up", controller="c") == 1
    assert value(text, "hses_variable", controller="c") is None
    assert value(text, "hses_data_age_seconds", controller="c", reading="watch") is None


async def test_cycle_start_is_seen_when_running_rises() -> None:
    async with running_sim() as sim:
        async with exporter_of([target("c", sim)], 0.1) as exporter:
            text = await scraped_until(exporter.url, lambda t: value(
                t, "hses_poll_rounds_total", controller="c") >= 2)
            assert value(text, "hses_cycle_start_timestamp_seconds", controller="c") is None
            sim.sim.state.set_mode("PLAY", remote=True)
            sim.sim.state.set_servo(True)
            sim.sim.state.running = True
            text = await scraped_until(exporter.url, lambda t: value(
                t, "hses_cycle_start_timestamp_seconds", controller="c") is not None)
    started = value(text, "hses_cycle_start_timestamp_seconds", controller="c")
    import time
    assert abs(time.time() - started) < 600  # a Unix time of this run, not a monotonic stamp


async def test_cycle_start_is_seen_when_a_running_job_loops() -> None:
    # AUTO: RUNNING stays on; the same job going back to an earlier line is a new cycle. RUNNING
    # found on at the exporter's start is not one.
    async with running_sim() as sim:
        state = sim.sim.state
        state.set_mode("PLAY", remote=True)
        state.set_servo(True)
        state.running = True
        state.job.job, state.job.line = b"MASTER", 10
        async with exporter_of([target("c", sim)], 0.1) as exporter:
            text = await scraped_until(exporter.url, lambda t: value(
                t, "hses_poll_rounds_total", controller="c") >= 3 and value(
                t, "hses_job_line", controller="c") == 10)
            assert value(text, "hses_cycle_start_timestamp_seconds", controller="c") is None
            state.job.line = 2
            await scraped_until(exporter.url, lambda t: value(
                t, "hses_cycle_start_timestamp_seconds", controller="c") is not None)


async def test_read_only_by_construction(tmp_path: Path) -> None:
    # Alarms, a watch list, a moving robot, the name files: every kind of read the exporter does,
    # for many rounds. The simulator saw no write, no control command, no file loaded or deleted.
    async with running_sim(SimConfig.demo_preset()) as sim:
        sim.sim.state.raise_alarm(4107, "OUT OF RANGE")
        async with exporter_of([target("c", sim, ["D000-D003", "B000", "M010", "IO0001"])], 0.05,
                               tmp_path) as exporter:
            await scraped_until(exporter.url, lambda t: value(
                t, "hses_poll_rounds_total", controller="c") >= 20
                and value(t, "hses_alarms_active", controller="c") == 1
                and value(t, "hses_variable", controller="c", name="PARTS_MADE") is not None)
            client = exporter.polls[0].client
            assert not client.permissions.writes and not client.permissions.control
            with pytest.raises(NotPermitted):
                await client.write_variable("B", 0, 1)
            with pytest.raises(NotPermitted):
                await client.set_hold(True)
    counters = sim.sim.counters
    assert counters.writes == [] and counters.controls == []
    # "save" is the controller sending a file (a download); nothing was loaded or deleted.
    assert {op for op, _ in counters.files} == {"save"}
    changes = (SET_ALL, SET_SINGLE, WRITE_PLURAL)
    assert not [k for k in counters.executed if k[1] in changes]
    assert not [k for k in counters.refused if k[1] in changes]
    assert sum(counters.executed.values()) > 100


async def test_a_bad_link_never_turns_into_a_wrong_value() -> None:
    # Loss, duplicates, late duplicates, reordering, corruption, stray answers: each scrape shows
    # every value right or not at all (the client discards what does not fit, the stale rule
    # leaves out what was not read).
    from hses_tui.sim import Faults
    faults = Faults(loss=0.15, duplicate=0.1, late_duplicate=0.1, late_duplicate_ms=(50, 400),
                    reorder=0.1, corrupt=0.05, truncate=0.05, stray=0.1, seed=7)
    expected = {"D000": 1111, "D001": 2222, "D002": 3333, "B005": 55, "M010": 1010}
    async with running_sim(faults=faults) as sim:
        for address, v in expected.items():
            sim.sim.state.set_variable(address[0], int(address[1:]), v)
        sim.sim.state.job.job, sim.sim.state.job.line = b"LOSSY", 7
        # 30 ms timeout, no pause before the retry: the same faults, rounds 4x shorter (issue 14).
        async with exporter_of([target("c", sim, list(expected), timeout=0.03, retries=1, retry_delay=0.0)],
                               0.05) as exporter:
            seen_up = seen_values = 0
            poll = exporter.polls[0]
            for _ in range(25):
                rounds = poll.snapshot.rounds
                await wait_until(lambda: poll.snapshot.rounds > rounds, 10)  # one scrape a round
                text = await scrape(exporter.url)
                for address, v in expected.items():
                    got = value(text, "hses_variable", controller="c", address=address)
                    assert got in (None, v), (address, got)
                    seen_values += got is not None
                assert value(text, "hses_job_info", controller="c", job_name="LOSSY") in (None, 1)
                assert value(text, "hses_job_line", controller="c") in (None, 7)
                assert value(text, "hses_status", controller="c", bit="teach") in (None, 1)
                assert value(text, "hses_status", controller="c", bit="play") in (None, 0)
                seen_up += value(text, "hses_up", controller="c") == 1
            discarded = poll.client.stats.discarded
    assert seen_up and seen_values  # the link was bad, not dead: values were exported
    assert faults.stats and discarded  # the faults happened and answers were thrown away


def test_watch_list_refuses_what_is_not_a_number() -> None:
    assert [i.count for i in parse_watch(["D000-D009", "IO1001"])] == [10, 1]
    for bad in (["S001"], ["P000"], ["X1"], ["D000-D2000"]):
        with pytest.raises(InvalidRequest):
            parse_watch(bad)


def test_fleet_from_the_config_file(tmp_path: Path) -> None:
    config = tmp_path / "config.toml"
    config.write_text('watch = ["D000"]\n[controllers.a]\nhost = "127.0.0.1"\nport = 1000\n'
                      '[controllers.b]\nhost = "127.0.0.2"\nwatch = ["B001"]\n'
                      '[fleet.line1]\ncontrollers = ["a", "b"]\n'
                      '[fleet.bad]\ncontrollers = ["a", "nope"]\n')
    import types
    args = types.SimpleNamespace(config=str(config))
    members = load_fleet("line1", args, {"HSES_TUI_HOST": "10.9.9.9"})
    assert [(s.name, s.host, s.robot_port, s.watch) for s in members] == [
        ("a", "127.0.0.1", 1000, ("D000",)), ("b", "127.0.0.2", 10040, ("B001",))]
    with pytest.raises(ConfigError, match="nope"):
        load_fleet("bad", args, {})
    with pytest.raises(ConfigError, match="line1"):
        load_fleet("other", args, {})
    with pytest.raises(ConfigError, match="--host"):
        load_fleet("line1", types.SimpleNamespace(config=str(config), host="h"), {})


@pytest.mark.parametrize("argv, words", [
    (["export"], "--host"),
    (["--allow-writes", "export", "--host", "127.0.0.1"], "read-only"),
    (["export", "--host", "127.0.0.1", "--watch", "S001"], "only numbers"),
    (["export", "--host", "127.0.0.1", "--listen", "9108"], "HOST:PORT"),
    (["export", "--host", "a", "--host", "a"], "twice"),
    (["export", "--host", "a", "--fleet", "line1"], "not both"),
    (["export", "--host", "a", "--interval", "0"], "interval"),
])
def test_usage_errors_say_what_to_do(argv, words, capsys) -> None:
    assert main(argv) == 2
    assert words in capsys.readouterr().err


def test_a_taken_listen_address_is_a_usage_error(capsys) -> None:
    import socket
    with socket.socket() as taken:
        taken.bind((LOOPBACK, 0))
        taken.listen()
        port = taken.getsockname()[1]
        assert main(["export", "--host", LOOPBACK, "--listen", f"{LOOPBACK}:{port}",
                     "--no-names"]) == 2
    err = capsys.readouterr().err
    assert "--listen" in err and "Traceback" not in err


def test_the_command_serves_and_stops_on_sigterm(tmp_path: Path) -> None:
    # The real command in its own process, against a simulator process; SIGTERM ends it cleanly.
    (tmp_path / "empty.toml").write_text("")
    env = dict(os.environ, HSES_TUI_CONFIG=str(tmp_path / "empty.toml"),
               XDG_CACHE_HOME=str(tmp_path / "cache"))  # the name files' cache
    sim = subprocess.Popen([sys.executable, "-m", "hses_tui", "sim", "--port", "0", "--file-port",
                            "0", "--demo"], stdout=subprocess.PIPE, text=True, env=env)
    exporter = None
    try:
        robot = sim.stdout.readline().split("robot=")[1].split()[0]
        exporter = subprocess.Popen(
            [sys.executable, "-m", "hses_tui", "export", "--host", robot, "--listen",
             "127.0.0.1:0", "--interval", "0.2", "--watch", "D000"],
            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env)
        line = exporter.stdout.readline()
        assert "read-only" in line, (line, exporter.wait(timeout=30), exporter.stderr.read())
        url = line.split()[1]
        loop = asyncio.new_event_loop()
        try:
            text = loop.run_until_complete(scraped_until(url, lambda t: value(
                t, "hses_variable", controller=robot, address="D000") is not None))
        finally:
            loop.close()
        assert value(text, "hses_up", controller=robot) == 1
        exporter.send_signal(signal.SIGTERM)
        assert exporter.wait(timeout=30) == 0
        assert "stopped" in exporter.stdout.read()
        assert "Traceback" not in exporter.stderr.read()
    finally:
        for process in (exporter, sim):
            if process is not None and process.poll() is None:
                process.kill()
                process.wait(timeout=30)


def _collected(snapshot, now: float) -> str:
    from prometheus_client import CollectorRegistry, generate_latest

    from hses_tui.export.collector import HsesCollector
    registry = CollectorRegistry(auto_describe=False)
    registry.register(HsesCollector(lambda: [snapshot], lambda: now))
    return generate_latest(registry).decode()


def test_stale_by_age_or_by_failure_is_never_exported_as_current() -> None:
    # The collector alone, on a hand-made snapshot and a clock it is given: no network.
    from hses_tui.export import ControllerSnapshot
    from hses_tui.protocol import JobInfo, Status
    from hses_tui.protocol.text import Text
    from hses_tui.session import Reading
    status = Status.from_flags(play=True, running=True, servo_on=True)
    job = JobInfo(Text(b"WELD-A01"), 12, 3, 10000)
    snap = ControllerSnapshot(name="c", link="ONLINE", stale_after=2.0, readings={
        "status": Reading(status, 100.0), "job": Reading(job, 100.0)})
    fresh = _collected(snap, 101.0)
    assert value(fresh, "hses_up", controller="c") == 1
    assert value(fresh, "hses_job_line", controller="c") == 12
    old = _collected(snap, 102.5)  # no failure reported, but older than the limit
    assert value(old, "hses_up", controller="c") == 0
    assert series(old, "c") <= ALWAYS
    assert value(old, "hses_data_age_seconds", controller="c", reading="status") == 2.5
    failed_job = ControllerSnapshot(name="c", link="ONLINE", stale_after=2.0, readings={
        "status": Reading(status, 100.0),
        "job": Reading(job, 99.0).failed("no answer to the job read", 100.0)})
    text = _collected(failed_job, 100.5)
    assert value(text, "hses_up", controller="c") == 1
    assert value(text, "hses_status", controller="c", bit="running") == 1
    assert value(text, "hses_job_line", controller="c") is None  # its last read failed
    assert value(text, "hses_data_age_seconds", controller="c", reading="job") == 1.5


def test_export_command_loads_neither_textual_nor_rich() -> None:
    from test_import_hygiene import loaded_ui_modules
    body = ("from hses_tui.cli import main\n"
            "import hses_tui.export\n"
            "code = main(['export', '--host', '127.0.0.1', '--listen', 'nowhere'])\n"
            "assert code == 2, code")
    assert loaded_ui_modules(body) == []
