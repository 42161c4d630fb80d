"""The CLI's robot-port commands run on the blocking driver, and ``read`` of plain addresses
downloads no name file (issue 14: a script calling the CLI in a loop pays neither an event loop
nor three file transfers per call). Against the simulator on UDP, in-process and as a process."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

from cli_helpers import isolated, run, sim  # noqa: F401 (fixtures)

ROOT = Path(__file__).resolve().parent.parent
NAME_FILES = [("save", "IONAME.DAT"), ("save", "EXIONAME.DAT"), ("save", "VARNAME.DAT")]


def test_read_of_addresses_downloads_no_name_file_and_uses_the_cache(sim, run) -> None:
    sim.state.b[10], sim.state.d[0] = 42, 7
    code, out, err = run("read", "B010", "D000", "#20010", "--json")
    assert code == 0, err
    data = json.loads(out)
    assert data["B010"] == 42 and data["D000"] == 7 and data["names"] == {}
    assert sim.counters.files == []  # no name file was downloaded
    # A name needs the files: downloaded once, and cached.
    code, out, err = run("read", "PART_COUNT", "--json")
    assert code == 0 and json.loads(out)["B010"] == 42, err
    assert sim.counters.files == NAME_FILES
    # Addresses again: their names from the cache, still no download.
    code, out, err = run("read", "B010", "D000", "--json")
    data = json.loads(out)
    assert code == 0 and data["names"]["B010"] == "PART_COUNT" and data["names"]["D000"] == "PARTS_MADE"
    assert set(data["names_from"].values()) == {"cache"}
    assert sim.counters.files == NAME_FILES
    # Unless asked to refresh them.
    code, out, err = run("read", "B010", "--refresh-names", "--json")
    assert code == 0 and json.loads(out)["names_from"]["IONAME.DAT"] == "controller", err
    assert sim.counters.files == NAME_FILES * 2


def test_status_read_and_write_run_without_an_event_loop(sim, run, monkeypatch) -> None:
    import asyncio

    def no_loop(*args, **kwargs):
        raise AssertionError("asyncio.run was called for a robot-port command")

    monkeypatch.setattr(asyncio, "run", no_loop)
    code, out, err = run("status", "--json")
    assert code == 0 and "mode" in json.loads(out), err
    code, out, err = run("read", "B003", "--no-names", "--json")
    assert code == 0 and json.loads(out) == {"B003": sim.state.b[3]}, err
    code, out, err = run("write", "--allow-writes", "--yes", "B003=77", "--json")
    assert code == 0, err
    assert sim.counters.writes == [("B003", 77)]


def test_a_silent_controller_gets_read_retries_and_no_write(sim, run) -> None:
    """write reads the old value first: with every answer lost, that read is tried twice
    (--retries 1) and the write is never sent (exit 3, 'no answer')."""
    sim.running.faults.answer_loss, sim.running.faults.request_loss = 1.0, 0.0
    code, _, err = run("write", "--allow-writes", "--yes", "D004=5")
    assert code == 3 and "no answer" in err
    assert sim.counters.received == 2 and sim.counters.writes == []


def test_status_json_as_a_process_loads_no_ui_and_no_event_loop(sim) -> None:
    body = ("import sys, json\nfrom hses_tui.cli import main\nrc = main(sys.argv[1:])\n"
            "print(json.dumps({'rc': rc, 'textual': 'textual' in sys.modules, 'rich': 'rich' in sys.modules,"
            " 'record': 'hses_tui.record' in sys.modules, 'asyncio': 'asyncio' in sys.modules}),"
            " file=sys.stderr)\n")
    done = subprocess.run([sys.executable, "-c", body, "status", "--json", *sim.args()], cwd=ROOT,
                          capture_output=True, text=True, timeout=60)
    facts = json.loads(done.stderr.strip().splitlines()[-1])
    assert facts == {"rc": 0, "textual": False, "rich": False, "record": False, "asyncio": False}, done.stderr
    assert json.loads(done.stdout)["mode"] == "TEACH"


# What `hses-tui status --json` does not need, and must not load (issue 14, start-up): the event
# loop and the UI, the file transfers and their tempfile/logging, the protocol modules of other
# answers and of writes, the name machinery, the config file reader when there is no config
# file, platformdirs (config.py knows its paths on Linux), the idna codec (an ASCII host is
# resolved as bytes), argparse's shutil (with zlib, bz2, lzma), the sentences of refusals, the
# Text value (no text in a status answer), signal.py's enums (main uses _signal), dataclasses
# (with inspect, ast, dis, tokenize: Status, Operation, LinkStats are plain classes, _plain.py).
NOT_FOR_STATUS = [
    "asyncio", "textual", "rich", "hses_tui.record", "hses_tui.sim", "hses_tui.session",
    "hses_tui.client.files", "hses_tui.client.blocks", "hses_tui.client.detect", "tempfile", "logging",
    "hashlib", "hses_tui.protocol.control", "hses_tui.protocol.data", "hses_tui.protocol.files",
    "hses_tui.protocol.variables", "hses_tui.protocol.alarms", "hses_tui.protocol.job",
    "hses_tui.protocol.axes", "hses_tui.protocol.positions", "hses_tui.protocol.system",
    "hses_tui.protocol.codes", "hses_tui.cli.names", "hses_tui.cli.backup", "hses_tui.cli.record",
    "hses_tui.cli.export", "hses_tui.context", "tomllib", "platformdirs", "shutil", "threading",
    "encodings.cp932", "encodings.idna", "hses_tui.protocol.text", "signal",
    "dataclasses", "inspect", "ast",
]


def test_status_json_loads_only_what_it_uses(sim, tmp_path: Path) -> None:
    env = {k: v for k, v in os.environ.items() if not k.startswith(("HSES_TUI_", "XDG_"))}
    env.update(XDG_CONFIG_HOME=str(tmp_path / "no-config"), XDG_STATE_HOME=str(tmp_path / "state"),
               HOME=str(tmp_path))
    body = ("import sys, json\nfrom hses_tui.cli import main\nrc = main(sys.argv[1:])\n"
            f"print(json.dumps([rc, [m for m in {NOT_FOR_STATUS!r} if m in sys.modules]]), file=sys.stderr)\n")
    done = subprocess.run([sys.executable, "-c", body, "status", "--json", *sim.args()], cwd=ROOT,
                          capture_output=True, text=True, timeout=60, env=env)
    assert json.loads(done.stderr.strip().splitlines()[-1]) == [0, []], done.stderr
    assert json.loads(done.stdout)["mode"] == "TEACH"
