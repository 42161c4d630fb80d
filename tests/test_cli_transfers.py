"""The CLI's file transfers and backup under faults (issue 9, items 2 and 4), through ``main``
or a real subprocess, against the simulator on a thread (test_cli_commands.ThreadedSim).
"""

from __future__ import annotations

import hashlib
import json
import os
import random
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from cli_helpers import ThreadedSim, isolated, run, sim  # noqa: F401 (fixtures)

from hses_tui.cli import main
from hses_tui.sim import SimConfig

MIB = 1024 * 1024
JOB = b"/JOB\r\n//NAME %s\r\nNOP\r\nEND\r\n"


def where(sim: ThreadedSim, *timing: str) -> list[str]:
    return sim.args(*timing)


def manifest_of(folder: Path) -> dict:
    return json.loads((folder / "MANIFEST.json").read_text("utf-8"))


# -- settings ---------------------------------------------------------------------------------------

def test_block_retries_is_a_flag_an_environment_variable_and_a_config_key(tmp_path, monkeypatch,
                                                                          capsys) -> None:
    assert main(["--host", "h", "--block-retries", "17", "--print-config"]) == 0
    assert "block_retries     = 17" in capsys.readouterr().out
    config = tmp_path / "config.toml"
    config.write_text("block_retries = 9\nmax_download_size = 1048576\ntransfer_stall = 30\n",
                      encoding="utf-8")
    monkeypatch.setenv("HSES_TUI_CONFIG", str(config))
    monkeypatch.setenv("HSES_TUI_MAX_LIST_SIZE", "65536")
    from hses_tui.config import load_settings
    client = load_settings(None, os.environ).client_config(host="h")
    assert (client.block_retries, client.max_download_size, client.max_list_size,
            client.transfer_stall) == (9, MIB, 65536, 30.0)
    assert main(["--host", "h", "--block-retries", "-1", "--print-config"]) == 2


def test_files_get_at_30_percent_loss_with_more_block_retries(sim, run, tmp_path: Path) -> None:
    # 128 KiB, ~270 blocks: a block lost twice running (block retries 1) is certain, one lost 41
    # times (40) all but impossible; 1 MiB proved the same in 16 s of 4 ms timeouts (issue 14).
    data = random.Random(3).randbytes(128 * 1024)
    sim.state.files.put("CMOS.BIN", data)
    sim.running.faults.loss = 0.3
    fast = ("--timeout", "0.05", "--file-timeout", "0.004", "--retries", "20")
    code, _, err = run("files", "get", "CMOS.BIN", str(tmp_path), "--block-retries", "1",
                       timing=fast)
    assert code == 3 and "stopped sending" in err and list(tmp_path.iterdir()) == []
    code, _, err = run("files", "get", "CMOS.BIN", str(tmp_path), "--block-retries", "40",
                       timing=fast)
    assert code == 0, err
    assert (tmp_path / "CMOS.BIN").read_bytes() == data


# -- bounds -----------------------------------------------------------------------------------------

def test_an_endless_download_or_list_is_exit_3_and_leaves_nothing(tmp_path: Path, monkeypatch,
                                                                  capsys) -> None:
    monkeypatch.setenv("HSES_TUI_MAX_DOWNLOAD_SIZE", str(128 * 1024))
    monkeypatch.setenv("HSES_TUI_MAX_LIST_SIZE", str(16 * 1024))
    threaded = ThreadedSim(SimConfig(motion=False, endless_download=True, endless_list=True))
    try:
        code = main(["files", "get", "MASTER.JBI", str(tmp_path), *where(threaded)])
        err = capsys.readouterr().err
        assert code == 3 and "max_download_size" in err and "Nothing was saved" in err
        assert list(tmp_path.iterdir()) == []
        code = main(["files", "ls", "*.*", *where(threaded)])
        captured = capsys.readouterr()
        assert code == 3 and "max_list_size" in captured.err and captured.out == ""
        code = main(["backup", str(tmp_path / "b"), *where(threaded)])
        assert code == 3 and not any((tmp_path / "b").iterdir())  # the list itself is endless
    finally:
        threaded.close()


# -- backup -----------------------------------------------------------------------------------------

def test_backup_goes_on_after_a_file_without_answer_and_stops_when_the_controller_is_gone(
        sim, run, tmp_path: Path) -> None:
    files = sim.running.sim.files
    handle = files.handle
    sim.state.files.put("LOST.JBI", JOB % b"LOST")

    def no_answer_for_lost(req, addr):  # the controller ignores one file's save request
        if req.ack == 0 and req.service == 0x16 and req.data == b"LOST.JBI":
            return []
        return handle(req, addr)

    files.handle = no_answer_for_lost
    folder = tmp_path / "b1"
    code, _, err = run("backup", str(folder))
    manifest = manifest_of(folder)
    jobs = [n for n in sim.state.files.names() if n.endswith(".JBI")]
    saved = [e["name"] for e in manifest["files"]]
    assert code == 1 and saved == [n for n in jobs if n != "LOST.JBI"]
    assert [f["name"] for f in manifest["failed"]] == ["LOST.JBI"]
    assert "no answer" in manifest["failed"][0]["error"] and "LOST.JBI" in err

    # now the controller goes away after two more files: the rest is not attempted
    def gone_after_two(req, addr):
        if len([x for x in sim.counters.files if x[0] == "save"]) >= len(saved) + 2:
            return []
        return no_answer_for_lost(req, addr)

    files.handle = gone_after_two
    folder = tmp_path / "b2"
    code, _, err = run("backup", str(folder))
    manifest = manifest_of(folder)
    reasons = [f["error"] for f in manifest["failed"]]
    assert code == 3 and len(manifest["files"]) == 2
    assert all("not attempted" in r for r in reasons[1:]) and reasons[1:]
    assert len(manifest["files"]) + len(reasons) == len(jobs)
    assert sorted(p.name for p in folder.iterdir()) == sorted(
        [e["name"] for e in manifest["files"]] + ["MANIFEST.json"])


@pytest.mark.parametrize("name", ["MANIFEST.json", "manifest.JSON"])
def test_a_controller_file_named_like_the_manifest(sim, run, tmp_path: Path, name: str) -> None:
    sim.state.files.put(name, b'{"files": "the controller\'s, not ours"}')
    code, _, err = run("backup", str(tmp_path), "--pattern", "*.*")
    manifest = manifest_of(tmp_path)
    assert code == 1 and [f["name"] for f in manifest["failed"]] == [name]
    assert "manifest's name" in manifest["failed"][0]["error"]
    assert "MASTER.JBI" in [e["name"] for e in manifest["files"]]
    code, _, _ = run("backup", str(tmp_path), "--pattern", "*.*", "--overwrite")
    assert code == 1 and isinstance(manifest_of(tmp_path)["files"], list)  # still ours
    assert sorted(p.name for p in tmp_path.iterdir() if p.name.casefold() == "manifest.json") == [
        "MANIFEST.json"]


def test_a_second_backup_without_overwrite_keeps_the_first_runs_checksums(sim, run,
                                                                         tmp_path: Path) -> None:
    code, _, _ = run("backup", str(tmp_path))
    first = manifest_of(tmp_path)
    assert code == 0 and first["files"]
    sim.state.files.put("MASTER.JBI", JOB % b"CHANGED")  # the controller's copy changes
    code, out, _ = run("backup", str(tmp_path))
    second = manifest_of(tmp_path)
    assert code == 0 and "kept from before" in " ".join(out.split())
    assert [(e["name"], e["sha256"]) for e in second["files"]] == [
        (e["name"], e["sha256"]) for e in first["files"]]
    assert all(e["kept"] for e in second["files"]) and second["failed"] == []
    for entry in second["files"]:
        data = (tmp_path / entry["name"]).read_bytes()
        assert hashlib.sha256(data).hexdigest() == entry["sha256"]
    (tmp_path / "HOME.JBI").write_bytes(b"edited locally")  # not what the first run saved
    code, _, err = run("backup", str(tmp_path))
    third = manifest_of(tmp_path)
    assert code == 1 and [f["name"] for f in third["failed"]] == ["HOME.JBI"]
    assert "differs from the previous manifest" in " ".join(err.split())


# -- interrupts (real subprocesses) -----------------------------------------------------------------

def _start(sim: ThreadedSim, *argv: str) -> subprocess.Popen:
    env = {k: v for k, v in os.environ.items() if not k.startswith("HSES_TUI_")}
    env["HSES_TUI_CONFIG"] = os.devnull
    return subprocess.Popen([sys.executable, "-m", "hses_tui", *argv, *where(sim)], env=env,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


def _wait_for(condition, process: subprocess.Popen, timeout: float = 60) -> None:
    deadline = time.monotonic() + timeout
    while not condition():  # a condition wait with a deadline
        assert time.monotonic() < deadline and process.poll() is None, process.stderr.read()
        time.sleep(0.01)


def test_ctrl_c_during_a_download_and_an_upload(sim, tmp_path: Path) -> None:
    sim.state.files.put("BIG.DAT", bytes(range(256)) * 800)  # 205 KB, 428 blocks
    sim.running.faults.service_ms = 3
    process = _start(sim, "files", "get", "BIG.DAT", str(tmp_path))
    _wait_for(lambda: sim.counters.received >= 20, process)
    process.send_signal(signal.SIGINT)
    _, err = process.communicate(timeout=30)
    err = " ".join(err.split())  # the error lines may be wrapped
    assert process.returncode == 130 and "Traceback" not in err
    assert "download BIG.DAT: interrupted" in err and "Nothing was saved" in err
    assert list(tmp_path.iterdir()) == []

    source = tmp_path.parent / f"{tmp_path.name}.JBI"
    source.write_bytes(b"/JOB\r\nNOP\r\n" + b"MOVJ VJ=10.00\r\n" * 4000 + b"END\r\n")
    before = sim.counters.received
    process = _start(sim, "files", "put", str(source), "--name", "UP.JBI", "--allow-writes")
    _wait_for(lambda: sim.counters.received >= before + 20, process)
    process.send_signal(signal.SIGINT)
    _, err = process.communicate(timeout=30)
    err = " ".join(err.split())  # the error lines may be wrapped
    assert process.returncode == 130 and "Traceback" not in err
    assert "upload UP.JBI: interrupted" in err and "did not store the file" in err
    assert "UP.JBI" not in sim.state.files


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM])
def test_an_interrupted_backup_writes_the_manifest_of_what_is_saved(sim, tmp_path: Path,
                                                                    sig) -> None:
    for n in range(60):  # about 3 s at this pace: the signal comes long before the end
        sim.state.files.put(f"J{n:03d}.JBI", JOB % b"J" + b"MOVJ VJ=1\r\n" * 300)
    sim.running.faults.service_ms = 3
    process = _start(sim, "backup", str(tmp_path))
    _wait_for(lambda: len([x for x in sim.counters.files if x[0] == "save"]) >= 3, process)
    process.send_signal(sig)
    _, err = process.communicate(timeout=30)
    err = " ".join(err.split())  # the error lines may be wrapped
    assert process.returncode == 130 and "Traceback" not in err
    manifest = manifest_of(tmp_path)
    saved = [e["name"] for e in manifest["files"]]
    on_disk = sorted(p.name for p in tmp_path.iterdir() if p.name != "MANIFEST.json")
    assert manifest["interrupted"] is True and saved and sorted(saved) == on_disk
    for entry in manifest["files"]:
        data = (tmp_path / entry["name"]).read_bytes()
        assert data == sim.state.files.get(entry["name"])
        assert hashlib.sha256(data).hexdigest() == entry["sha256"]
    total = len([n for n in sim.state.files.names() if n.endswith(".JBI")])
    assert len(saved) + len(manifest["failed"]) == total
    assert all("interrupted" in f["error"] for f in manifest["failed"])
    assert f"backup interrupted: {len(saved)} file(s) saved" in err


def test_a_backup_interrupted_after_its_last_file_still_writes_the_manifest(sim,
                                                                           tmp_path: Path) -> None:
    # Every file saved, then the controller's identity (0x89 on the robot port, here silent) is
    # being read when ctrl-c comes: the files are on disk, so the manifest must say what they are.
    sim.running.faults.robot_port_silent = True
    total = len([n for n in sim.state.files.names() if n.endswith(".JBI")])
    process = _start(sim, "backup", str(tmp_path), "--timeout", "5")
    _wait_for(lambda: len([x for x in sim.counters.files if x[0] == "save"]) == total
              and sim.running.faults.stats["silent_drop"] >= 1, process)
    process.send_signal(signal.SIGINT)
    _, err = process.communicate(timeout=30)
    err = " ".join(err.split())
    assert process.returncode == 130 and "Traceback" not in err
    manifest = manifest_of(tmp_path)
    assert manifest["interrupted"] is True and manifest["failed"] == []
    assert len(manifest["files"]) == total and f"backup interrupted: {total} file(s) saved" in err


def test_files_get_into_a_configured_download_folder_that_does_not_exist(sim, run, isolated: Path,
                                                                         tmp_path: Path) -> None:
    # The settings' download_dir is a folder by meaning: a missing one is said, not taken as the
    # file's own path (the file saved under the folder's name).
    missing = tmp_path / "backups"
    isolated.write_text(f'download_dir = "{missing}"\n', encoding="utf-8")
    code, out, err = run("files", "get", "MASTER.JBI")
    assert code != 0 and out == ""
    assert f"the download folder {missing} does not exist" in err, err
    assert list(tmp_path.iterdir()) == []  # nothing written, under no name
