"""Every scripting subcommand, run in-process through ``main(argv)`` against the simulator.

The simulator runs on its own event loop in a thread (``main`` runs ``asyncio.run`` itself); the
tests change its state between commands and check outputs, exit codes and the simulator's state.
"""

from __future__ import annotations

import contextlib
import hashlib
import json
import os
import shutil
import subprocess
import sys
from pathlib import Path
from typing import Iterator

import pytest

from cli_helpers import ThreadedSim, isolated, run, sim  # noqa: F401 (fixtures)

from hses_tui.cli import main
from hses_tui.sim import SimConfig

JOB = b"/JOB\r\n//NAME NEWJOB\r\n//POS\r\n///NPOS 0,0,0,0,0,0\r\n//INST\r\nNOP\r\nEND\r\n"


def as_json(out: str):
    return json.loads(out)


def test_status_json_and_table(sim, run) -> None:
    sim.state.set_mode("PLAY", remote=True)
    sim.state.servo = True
    code, out, _ = run("status", "--json")
    assert code == 0
    data = as_json(out)
    assert data["mode"] == "PLAY" and data["servo_on"] and data["command_remote"]
    assert data["bits"]["teach"] is False and data["cycle"] == "AUTO"
    code, out, _ = run("status")
    assert code == 0 and "PLAY" in out and "servo_on" in out


def test_connection_flags_before_the_subcommand(sim, capsys) -> None:
    assert main(sim.args() + ["status", "--json"]) == 0
    assert as_json(capsys.readouterr().out)["mode"] in ("TEACH", "PLAY")


def test_alarms_active_and_history(sim, run) -> None:
    sim.state.clear_alarms()
    sim.state.raise_alarm(4107, "OUT OF RANGE [bold]X[/bold]", data=8)
    code, out, _ = run("alarms", "--json")
    assert code == 0
    (alarm,) = as_json(out)["active"]
    assert alarm["code"] == 4107 and alarm["name"] == "OUT OF RANGE [bold]X[/bold]"
    code, out, _ = run("alarms")
    assert "[bold]X[/bold]" in out  # controller text shown literally, markup not interpreted
    code, out, _ = run("alarms", "--history", "--category", "minor", "--count", "3", "--json")
    minor = as_json(out)["history"]["minor"]
    assert code == 0 and minor[0]["code"] == 4107 and len(minor) <= 3
    code, out, _ = run("alarms", "--history")
    assert code == 0 and "Alarm history: major" in out


def test_job_and_position(sim, run) -> None:
    sim.state.job.job, sim.state.job.line, sim.state.job.step = b"WELD-A01", 4, 2
    code, out, _ = run("job", "--json")
    assert code == 0 and as_json(out)["name"] == "WELD-A01" and as_json(out)["line"] == 4
    robot = sim.state.group("R1")
    robot.set_pulse([10, 20, 30, 40, 50, 60])
    code, out, _ = run("position", "--json")
    data = as_json(out)
    assert code == 0 and data["pulse"]["axes"][:6] == [10, 20, 30, 40, 50, 60]
    assert data["cartesian"]["axes"][:6] == robot.cartesian[:6]
    assert data["axis_names"][:6] == ["S", "L", "U", "R", "B", "T"]
    code, out, _ = run("position")
    assert code == 0 and "mm" in out


def test_system(sim, run) -> None:
    code, out, _ = run("system", "--json")
    data = as_json(out)
    assert code == 0 and data["controller"]["s_width"] == 32
    assert data["controller"]["software_version"] == sim.state.profile.software_version
    assert "control power on" in data["management_time"]
    code, out, _ = run("system")
    assert code == 0 and "YRC1000" in out


def test_read_every_kind_of_address(sim, run) -> None:
    st = sim.state
    st.b[0], st.i[0], st.d[5], st.s[0] = 9, -5, 123456, b"WELD CELL 1"
    st.set_variable("R", 2, 1.5)
    st.registers[0] = 77
    st.io[1001] = 0xA5
    for i in range(10, 20):
        st.b[i] = i
    argv = ["read", "B000", "B010-B019", "I000", "D005", "R002", "S000", "P001", "BP000", "EX000",
            "M000", "IO1001", "--json"]
    code, out, _ = run(*argv)
    assert code == 0
    data = as_json(out)
    assert data["B000"] == 9 and [data[f"B{i:03d}"] for i in range(10, 20)] == list(range(10, 20))
    assert (data["I000"], data["D005"], data["R002"], data["S000"]) == (-5, 123456, 1.5, "WELD CELL 1")
    assert data["M000"] == 77 and data["IO1001"] == 0xA5
    assert data["P001"]["axes"] == list(st.p[1][5:])
    assert data["BP000"]["axes"] == list(st.bp[0][1:]) and data["EX000"]["axes"] == list(st.ex[0][1:])
    code, out, _ = run("read", "B000", "S000")
    assert code == 0 and '"WELD CELL 1"' in out


def test_read_refuses_a_bad_address_before_sending(sim, run) -> None:
    code, _, err = run("read", "Q000")
    assert code == 2 and "Q000" in err and sim.counters.received == 0


def test_write_is_refused_without_allow_writes(sim, run) -> None:
    code, _, err = run("write", "B005=3")
    assert code == 2 and "--allow-writes" in err and "Nothing was sent" in err
    assert sim.counters.received == 0


def test_write_validates_everything_before_sending(sim, run) -> None:
    for bad in (["B005=3", "B006=256"], ["R002=abc"], ["B005"], ["S001=" + "X" * 40], ["P001=3"]):
        code, _, err = run("write", "--allow-writes", *bad)
        assert code == 2, bad
    assert sim.counters.received == 0 and sim.counters.writes == []


def test_write_reads_back_and_reports(sim, run) -> None:
    sim.state.b[5] = 1
    code, out, _ = run("write", "--allow-writes", "B005=3", "R002=1.5", "S001=TEXT", "M010=9",
                       "IO2701=255", "--json")
    assert code == 0
    report = {r["address"]: r for r in as_json(out)}
    assert report["B005"] == {"address": "B005", "old": 1, "new": 3, "verified": True}
    assert report["R002"]["new"] == 1.5 and report["S001"]["new"] == "TEXT"
    assert all(r["verified"] for r in report.values())
    assert sim.state.b[5] == 3 and sim.state.s[1] == b"TEXT" and sim.state.registers[10] == 9
    assert sim.state.io[2701] == 255
    assert [w for w in sim.counters.writes if w[0] == "B005"] == [("B005", 3)]  # once


def test_write_refused_by_the_controller_exits_1(sim, run) -> None:
    code, _, err = run("write", "--allow-writes", "IO1001=1")
    assert code == 1 and "refused by the controller" in err
    assert sim.counters.writes == []


def test_files_ls_get_put_rm(sim, run, tmp_path: Path) -> None:
    code, out, _ = run("files", "ls", "--json")
    assert code == 0 and "MASTER.JBI" in as_json(out)["files"]
    code, out, _ = run("files", "ls", "*.DAT")
    assert code == 0 and all(line.endswith(".DAT") for line in out.split())
    code, out, _ = run("files", "get", "MASTER.JBI", str(tmp_path), "--json")
    assert code == 0
    saved = (tmp_path / "MASTER.JBI").read_bytes()
    assert saved == sim.state.files.get("MASTER.JBI")
    assert as_json(out)["sha256"] == hashlib.sha256(saved).hexdigest()
    (tmp_path / "MASTER.JBI").write_bytes(b"local")
    code, _, err = run("files", "get", "MASTER.JBI", str(tmp_path))
    assert code == 2 and "already exists" in err and (tmp_path / "MASTER.JBI").read_bytes() == b"local"
    code, _, _ = run("files", "get", "MASTER.JBI", str(tmp_path), "--overwrite")
    assert code == 0 and (tmp_path / "MASTER.JBI").read_bytes() == saved
    job = tmp_path / "NEWJOB.JBI"
    job.write_bytes(JOB)
    code, _, err = run("files", "put", str(job))
    assert code == 2 and "--allow-writes" in err and "NEWJOB.JBI" not in sim.state.files
    code, _, _ = run("files", "put", str(job), "--allow-writes")
    assert code == 0 and sim.state.files.get("NEWJOB.JBI") == JOB
    code, _, err = run("files", "rm", "NEWJOB.JBI")
    assert code == 2 and "NEWJOB.JBI" in sim.state.files
    code, _, _ = run("files", "rm", "NEWJOB.JBI", "--allow-writes")
    assert code == 0 and "NEWJOB.JBI" not in sim.state.files
    code, _, err = run("files", "rm", "NEWJOB.JBI", "--allow-writes")
    assert code == 1 and "file not found" in err.lower()
    code, _, err = run("files", "get", "MASTER.JBI", str(tmp_path / "nosuchdir") + "/")
    assert code == 2 and "does not exist" in err
    code, _, err = run("files", "get", "../etc/passwd", str(tmp_path))
    assert code == 2 and sorted(p.name for p in tmp_path.iterdir()) == ["MASTER.JBI", "NEWJOB.JBI"]


def test_files_ls_reports_hostile_names(capsys) -> None:
    threaded = ThreadedSim(SimConfig(motion=False, hostile_names=True))
    try:
        code = main(["files", "ls", "*.*", "--json"] + threaded.args())
        out, err = capsys.readouterr()
        assert code == 0
        data = as_json(out)
        assert len(data["refused"]) == 7 and "refused a file name" in err
        assert all("/" not in n and "\\" not in n for n in data["files"])
    finally:
        threaded.close()


def test_backup_writes_files_and_manifest(sim, run, tmp_path: Path) -> None:
    folder = tmp_path / "backup"
    code, out, _ = run("backup", str(folder), "--pattern", "*.JBI", "--json")
    assert code == 0
    manifest = json.loads((folder / "MANIFEST.json").read_text("utf-8"))
    names = [entry["name"] for entry in manifest["files"]]
    assert names == [n for n in sim.state.files.names() if n.endswith(".JBI")]
    for entry in manifest["files"]:
        data = (folder / entry["name"]).read_bytes()
        assert data == sim.state.files.get(entry["name"])
        assert entry["size"] == len(data) and entry["sha256"] == hashlib.sha256(data).hexdigest()
    assert manifest["controller"]["host"] == "127.0.0.1" and manifest["time"]
    assert manifest["failed"] == []


def test_backup_with_the_cmos_batch_backup(sim, run, tmp_path: Path) -> None:
    folder = tmp_path / "backup"
    code, _, _ = run("backup", str(folder), "--cmos", "--cmos-timeout", "5")
    assert code == 0
    manifest = json.loads((folder / "MANIFEST.json").read_text("utf-8"))
    entry = manifest["files"][-1]
    data = (folder / "CMOSBK.BIN").read_bytes()
    assert entry == {"name": "CMOSBK.BIN", "size": len(data),
                     "sha256": hashlib.sha256(data).hexdigest()}
    assert len(data) == sim.running.sim.config.cmos_backup_size


def test_backup_when_the_controller_goes_away_midway(sim, run, tmp_path: Path) -> None:
    running = sim.running
    original = running._sendto

    def silence_after_first_file(port, answer, addr):
        if sim.counters.files:  # one file saved: the file port goes quiet
            running.faults.file_port_silent = True
        original(port, answer, addr)

    running._sendto = silence_after_first_file
    folder = tmp_path / "backup"
    code, _, err = run("backup", str(folder))
    assert code == 3 and "no answer" in err
    manifest = json.loads((folder / "MANIFEST.json").read_text("utf-8"))
    saved = [f["name"] for f in manifest["files"]]
    assert 1 <= len(saved) <= 2 and all((folder / n).exists() for n in saved)
    reasons = [f["error"] for f in manifest["failed"]]
    assert "not attempted" in reasons[-1] and len(saved) + len(reasons) == 10


def test_backup_partial_failure_is_reported_per_file(sim, run, tmp_path: Path) -> None:
    folder = tmp_path / "backup"
    folder.mkdir()
    (folder / "HOME.JBI").write_bytes(b"keep me")
    code, _, err = run("backup", str(folder))
    assert code == 1 and "HOME.JBI" in err
    manifest = json.loads((folder / "MANIFEST.json").read_text("utf-8"))
    assert [f["name"] for f in manifest["failed"]] == ["HOME.JBI"]
    assert (folder / "HOME.JBI").read_bytes() == b"keep me"
    assert "MASTER.JBI" in [f["name"] for f in manifest["files"]]


def test_a_decimal_comma_in_a_real_value_says_how_to_write_it(sim, run) -> None:
    code, _, err = run("write", "--allow-writes", "B005=3", "R002=1,5")
    err = " ".join(err.split())
    assert code == 2 and "R002: '1,5' is not a number: write it with a decimal point" in err, err
    assert "Nothing was sent" in err and sim.counters.writes == []  # all or nothing: B005 neither


def test_a_write_whose_first_read_gets_no_answer_says_nothing_was_written(sim, run) -> None:
    sim.running.faults.robot_port_silent = True
    code, _, err = run("write", "--allow-writes", "B005=4", "--timeout", "0.05", "--retries", "0")
    err = " ".join(err.split())
    assert code == 3 and "write: nothing was written" in err and "no answer" in err, err
    assert sim.counters.writes == []


def test_control_refused_without_allow_control(sim, run) -> None:
    for action in (["reset"], ["servo", "on"], ["start"], ["message", "HI"]):
        code, _, err = run("control", *action)
        assert code == 2 and "--allow-control" in err
    assert sim.counters.received == 0


def test_control_commands(sim, run) -> None:
    st = sim.state
    st.set_mode("PLAY", remote=True)
    steps = [(["servo", "on"], lambda: st.servo), (["cycle", "step"], lambda: st.cycle == "STEP"),
             (["cycle", "auto"], lambda: st.cycle == "AUTO"),
             (["select", "WELD-A02"], lambda: st.job.job == b"WELD-A02"),
             (["start"], lambda: st.running), (["hold", "on"], lambda: st.hold_command),
             (["hold", "off"], lambda: not st.hold_command),
             (["message", "HELLO"], lambda: st.pendant_message.rstrip(b"\0") == b"HELLO"),
             (["servo", "off"], lambda: not st.servo)]
    for action, check in steps:
        code, out, _ = run("control", "--allow-control", *action, "--json")
        assert code == 0 and as_json(out) == {"done": action[0]}, action
        assert check(), action
    st.raise_alarm(4107, "OUT OF RANGE")
    st.error = True
    assert run("control", "--allow-control", "reset")[0] == 0 and not st.alarms
    assert run("control", "--allow-control", "cancel")[0] == 0 and not st.error


def test_control_options_may_come_before_the_action(sim, run) -> None:
    sim.state.set_mode("PLAY", remote=True)
    code, out, _ = run("control", "--allow-control", "-y", "--json", "servo", "on")
    assert code == 0 and as_json(out) == {"done": "servo"} and sim.state.servo
    assert sim.counters.controls == [("servo", True)]


def test_control_refused_by_the_controller_says_why(sim, run) -> None:
    sim.state.set_mode("PLAY", remote=False)
    code, _, err = run("control", "--allow-control", "servo", "on")
    assert code == 1 and "command remote" in err.lower() and not sim.state.servo


def test_unreachable_is_exit_3_and_lost_write_says_outcome_unknown(sim, run) -> None:
    sim.running.silent = True
    code, _, err = run("status")
    assert code == 3 and "no answer" in err
    code, _, err = run("control", "--allow-control", "servo", "on")
    assert code == 3 and "OUTCOME UNKNOWN" in err and "NOT resent" in err
    sim.running.silent = False
    sim.running.faults.file_port_silent = True
    code, _, err = run("files", "rm", "MASTER.JBI", "--allow-writes")
    assert code == 3 and "OUTCOME UNKNOWN" in err and "may or may not have been deleted" in err


def test_usage_errors_exit_2(run) -> None:
    assert run("status", connect=False)[0] == 2  # no host
    assert run("frobnicate", connect=False)[0] == 2
    assert run("control", "--allow-control", "servo", "maybe")[0] == 2
    code, out, _ = run("--help", connect=False)
    assert code == 0 and "status" in out


def test_an_unknown_host_name_says_what_to_check(capsys) -> None:
    # "cannot reach nosuch.invalid: Name or service not known" said what, not what to do.
    assert main(["status", "--host", "nosuch.invalid"]) == 3  # .invalid never resolves (RFC 6761)
    err = capsys.readouterr().err
    assert "the host name is not known" in err and "give the controller's IP address" in err, err
    assert "Traceback" not in err


def test_app_without_host_is_a_usage_error(run) -> None:
    code, _, err = run(connect=False)
    assert code == 2 and "--demo" in err


@pytest.fixture
def read_only(tmp_path: Path) -> Iterator[Path]:
    """A folder unwritable even for root (chattr +i), made writable again after the test."""
    folder = tmp_path / "ro"
    folder.mkdir()
    if os.geteuid() != 0:
        folder.chmod(0o555)
        undo = lambda: folder.chmod(0o755)  # noqa: E731
    elif shutil.which("chattr") and subprocess.run(["chattr", "+i", str(folder)],
                                                   capture_output=True).returncode == 0:
        undo = lambda: subprocess.run(["chattr", "-i", str(folder)], check=True)  # noqa: E731
    else:
        pytest.skip("cannot make a read-only folder here")
    try:
        yield folder
    finally:
        undo()


def test_download_into_a_read_only_folder(sim, run, read_only: Path) -> None:
    code, _, err = run("files", "get", "MASTER.JBI", str(read_only))
    assert code == 2 and "read-only" in err and list(read_only.iterdir()) == []
    # Said before the transfer, with what to do, not after the file came (tryout).
    assert "choose a folder you can write to" in err and sim.counters.files == [], err


def test_backup_into_a_read_only_folder_downloads_nothing(sim, run, read_only: Path) -> None:
    code, out, err = run("backup", str(read_only))
    # One message before any transfer, not one failure per file after its download.
    assert code == 2 and "choose a folder you can write to" in err, err
    assert err.count(str(read_only)) == 1 and "MASTER.JBI" not in err and out == ""
    assert sim.counters.files == [] and list(read_only.iterdir()) == []


@contextlib.contextmanager
def tiny_disk(path: Path, size: str = "8k"):
    path.mkdir()
    mounted = os.geteuid() == 0 and subprocess.run(
        ["mount", "-t", "tmpfs", "-o", f"size={size}", "tmpfs", str(path)],
        capture_output=True).returncode == 0
    if not mounted:
        pytest.skip("cannot mount a small tmpfs here")
    try:
        yield path
    finally:
        subprocess.run(["umount", str(path)], check=True)


def test_download_onto_a_full_disk(sim, run, tmp_path: Path) -> None:
    sim.state.files.put("BIG.DAT", bytes(range(256)) * 200)  # 51 KB > the 8 KB disk
    with tiny_disk(tmp_path / "disk") as disk:
        code, _, err = run("files", "get", "BIG.DAT", str(disk))
        assert code == 2 and "not enough space" in err
        assert list(disk.iterdir()) == []


def test_as_a_subprocess(sim) -> None:
    env = {k: v for k, v in os.environ.items() if not k.startswith("HSES_TUI_")}
    env["HSES_TUI_CONFIG"] = os.devnull
    result = subprocess.run([sys.executable, "-m", "hses_tui", "read", "B000", "D005", "--json", "--no-names",
                             *sim.args()], capture_output=True, text=True, timeout=60, env=env)
    assert result.returncode == 0, result.stderr
    assert json.loads(result.stdout) == {"B000": sim.state.b[0], "D005": sim.state.d[5]}
    result = subprocess.run([sys.executable, "-m", "hses_tui", "write", "B000=1", *sim.args()],
                            capture_output=True, text=True, timeout=60, env=env)
    assert result.returncode == 2 and "Traceback" not in result.stderr


def test_hangup_during_a_download_leaves_nothing(tmp_path: Path) -> None:
    import signal
    import time

    threaded = ThreadedSim(SimConfig(motion=False))
    try:
        threaded.state.files.put("BIG.DAT", bytes(range(256)) * 800)  # 205 KB, 428 blocks
        threaded.running.faults.service_ms = 3  # a controller's pace: the transfer takes a while
        env = {k: v for k, v in os.environ.items() if not k.startswith("HSES_TUI_")}
        env["HSES_TUI_CONFIG"] = os.devnull
        process = subprocess.Popen([sys.executable, "-m", "hses_tui", "files", "get", "BIG.DAT",
                                    str(tmp_path), *threaded.args()], env=env,
                                   stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        deadline = time.monotonic() + 30
        while threaded.counters.received < 20:  # condition wait: the transfer is under way
            assert time.monotonic() < deadline and process.poll() is None
            time.sleep(0.01)
        process.send_signal(signal.SIGHUP)
        _, err = process.communicate(timeout=30)
        assert process.returncode == 130 and "interrupted" in err and "Traceback" not in err
        assert list(tmp_path.iterdir()) == []
    finally:
        threaded.close()


def test_sim_subcommand_serves_until_interrupted() -> None:
    import re
    import signal

    process = subprocess.Popen([sys.executable, "-m", "hses_tui", "sim", "--port", "0",
                                "--file-port", "0", "--no-motion"],
                               stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        line = process.stdout.readline()
        match = re.match(r"listening robot=127\.0\.0\.1:(\d+) file=127\.0\.0\.1:(\d+)", line)
        assert match, line
        # the scripting CLI talks to it
        result = subprocess.run([sys.executable, "-m", "hses_tui", "status", "--json", "--host",
                                 "127.0.0.1", "--port", match[1], "--file-port", match[2]],
                                capture_output=True, text=True, timeout=60,
                                env={**os.environ, "HSES_TUI_CONFIG": os.devnull})
        assert result.returncode == 0 and json.loads(result.stdout)["mode"] == "TEACH"
        process.send_signal(signal.SIGINT)
        assert process.wait(timeout=30) == 0
    finally:
        if process.poll() is None:
            process.kill()
            process.wait()


@pytest.mark.parametrize("answer, applied", [("n\n", False), ("y\n", True)])
def test_a_change_is_confirmed_on_a_terminal(answer: str, applied: bool) -> None:
    import pty
    import select
    import time

    threaded = ThreadedSim(SimConfig(motion=False))
    primary, secondary = pty.openpty()
    try:
        threaded.state.b[7] = 1
        env = {k: v for k, v in os.environ.items() if not k.startswith("HSES_TUI_")}
        env["HSES_TUI_CONFIG"] = os.devnull
        process = subprocess.Popen([sys.executable, "-m", "hses_tui", "write", "--allow-writes",
                                    "B007=42", *threaded.args()], stdin=secondary,
                                   stdout=subprocess.PIPE, stderr=secondary, env=env)
        os.close(secondary)

        def read_until(marker: bytes) -> bytes:
            seen = b""
            deadline = time.monotonic() + 30
            while marker not in seen:  # condition wait on what the terminal shows
                assert time.monotonic() < deadline, seen
                ready, _, _ = select.select([primary], [], [], 0.5)
                if ready:
                    try:
                        seen += os.read(primary, 1024)
                    except OSError:  # the process closed the terminal
                        break
            return seen

        prompt = read_until(b"[y/N]")
        assert b"write B007=42 on 127.0.0.1" in prompt
        os.write(primary, answer.encode())
        err = read_until(b"\n" if applied else b"not confirmed").decode(errors="replace")
        process.communicate(timeout=30)
        assert (process.returncode == 0) is applied, err
        assert (threaded.state.b[7] == 42) is applied
        if not applied:
            assert "not confirmed" in err and threaded.counters.received == 0
    finally:
        os.close(primary)
        threaded.close()


def test_control_characters_from_the_controller_never_reach_the_terminal(sim, run) -> None:
    sim.state.s[3] = b"\x1b[2JCLEAR\x07"
    sim.state.clear_alarms()
    sim.state.raise_alarm(1234, b"BAD\x1b]0;title\x07NAME")
    code, out, _ = run("read", "S003")
    assert code == 0 and "\x1b" not in out and "\x07" not in out and "CLEAR" in out
    code, out, _ = run("alarms")
    assert code == 0 and "\x1b" not in out and "\x07" not in out and "title" in out
    code, out, _ = run("read", "S003", "--json")
    assert json.loads(out)["S003"] == "\x1b[2JCLEAR\x07"  # JSON keeps the text, escaped
    assert "\x1b" not in out


def test_a_put_whose_job_inside_is_named_otherwise_says_so(sim, run, tmp_path: Path) -> None:
    """TEST.OLD.JBI holding //NAME TEST may be stored as job TEST (context.inner_name): a script's
    put says so on stderr (its confirmation, on a terminal, asks with the same words)."""
    local = tmp_path / "TEST.OLD.JBI"
    local.write_bytes(JOB.replace(b"//NAME NEWJOB", b"//NAME TEST"))
    code, _, err = run("files", "put", str(local), "--allow-writes")
    assert code == 0 and sim.state.files.get("TEST.OLD.JBI") == local.read_bytes()
    assert "its //NAME line says TEST: the controller may store it as job TEST" in err, err
    code, _, err = run("files", "put", str(tmp_path / "NEWJOB.JBI"), "--allow-writes")
    assert code == 2 and "//NAME" not in err  # not readable: the upload's own error says why
