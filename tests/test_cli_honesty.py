"""Issue 9 items 3 and 4 in the scripting CLI: run in-process through ``main(argv)`` against the
simulator on 127.0.0.1 (its own event loop in a thread), asserting exit codes, stdout / stderr
and the simulator's state."""

from __future__ import annotations

import json
import os
import sys

import pytest

from hses_tui.cli import main
from hses_tui.sim import SimConfig

from cli_helpers import ThreadedSim, isolated  # noqa: F401 (fixtures)


@pytest.fixture
def cli(capsys):
    """cli(config) -> (sim, run); run(argv...) -> (exit code, stdout, stderr)."""
    started: list[ThreadedSim] = []

    def start(config: SimConfig | None = None):
        sim = ThreadedSim(config or SimConfig(motion=False))
        started.append(sim)

        def run(*argv: str) -> tuple[int, str, str]:
            code = main(list(argv) + sim.args())
            out, err = capsys.readouterr()
            assert "Traceback" not in err
            return code, out, err
        return sim, run

    yield start
    for sim in started:
        sim.close()


# -- short answers and raw position types -----------------------------------------------------------

def test_position_from_short_answers_shows_the_axes_sent_and_marks_the_rest(cli) -> None:
    sim, run = cli(SimConfig(motion=False, position_answer_size=44, robots=1))
    sim.state.group("R1").set_pulse([10, 20, 30, 40, 50, 60])
    code, out, _ = run("position", "--json")
    data = json.loads(out)
    assert code == 0
    assert data["pulse"]["axes"] == [10, 20, 30, 40, 50, 60, None, None]
    assert data["pulse"]["received_axes"] == 6
    code, out, _ = run("position")
    assert code == 0 and "60" in out


def test_a_p_variable_shows_its_raw_type_number_beside_the_frame(cli) -> None:
    sim, run = cli()
    sim.state.p[3] = [18, 0, 2, 0, 0, 1000, 2000, 3000, 0, 0, 0, 0, 0]  # a TOOL-frame record
    code, out, _ = run("read", "P003", "--json")
    assert code == 0 and json.loads(out)["P003"]["frame"] == "TOOL" and json.loads(out)["P003"]["type"] == 18
    code, out, _ = run("read", "P003")
    assert code == 0 and "TOOL (type 18)" in out


def test_an_odd_io_range_at_an_areas_end_is_read(cli) -> None:
    sim, run = cli()
    sim.state.set_variable("IO", 2956, 0x3C)
    for argv in (("IO2954-IO2956",), ("IO0510-IO0512",), ("IO7997-IO7999",)):
        code, out, err = run("read", *argv, "--json")
        assert code == 0, err
    code, out, _ = run("read", "IO2954-IO2956", "--json")
    data = json.loads(out)
    assert [data["IO2954"], data["IO2955"], data["IO2956"]] == [0, 0, 0x3C]


# -- write: a read-back that fails is not "verified: none" --------------------------------------------

def test_a_write_whose_read_back_fails_says_it_was_written_and_to_check(cli) -> None:
    sim, run = cli()
    original = sim.running._sendto
    answered_write = []

    def send(port, answer, addr):  # the link goes after the write's answer has left
        if answered_write:
            return
        if answer[24] == 0x90:
            answered_write.append(True)
        original(port, answer, addr)

    sim.running._sendto = send
    code, out, err = run("--allow-writes", "write", "D010=42", "D011=43", "--json")
    assert code == 3
    assert "D010: written (the controller answered), read-back failed: check before writing again" in err
    assert "verified: none" not in err and "not sent: D011" in err
    (entry,) = json.loads(out)
    assert entry["address"] == "D010" and entry["written"] is True and entry["verified"] is None
    assert sim.counters.writes.count(("D010", 42)) == 1 and sim.state.d[11] != 43


# -- --json is strict JSON; DEL, C1, bidi and zero-width characters are escaped -------------------------

def _strict(out: str):
    def refuse(name):
        raise AssertionError(f"{name} is not JSON")
    return json.loads(out, parse_constant=refuse)


def test_json_output_has_no_nan_and_says_why_a_value_is_null(cli) -> None:
    sim, run = cli()
    sim.state.set_variable("R", 0, float("nan"))
    sim.state.set_variable("R", 1, float("inf"))
    sim.state.set_variable("R", 2, float("-inf"))
    sim.state.set_variable("R", 3, 1.5)
    code, out, _ = run("read", "R000-R003", "--json")
    assert code == 0
    data = _strict(out)
    assert data["R000"] == {"value": None, "non_finite": "NaN"}
    assert data["R001"] == {"value": None, "non_finite": "Infinity"}
    assert data["R002"] == {"value": None, "non_finite": "-Infinity"}
    assert data["R003"] == 1.5


def test_json_output_escapes_del_c1_bidi_and_zero_width_characters(cli) -> None:
    sim, run = cli()
    text = "A\x7fB\x85C\u202eD\u200bE\u2066F\ufeffG"
    sim.state.set_variable("S", 0, text.encode("utf-8"))
    sim.state.raise_alarm(4107, "X\u202eY\x9bZ".encode("utf-8"))
    for argv in (("read", "S000"), ("alarms",)):
        code, out, _ = run("--encoding", "utf-8", *argv, "--json")
        assert code == 0
        assert not any(ch in out for ch in "\x7f\x85\x9b\u202e\u200b\u2066\ufeff"), out
        _strict(out)
    code, out, _ = run("--encoding", "utf-8", "read", "S000", "--json")
    assert "\\u007f" in out and "\\u0085" in out and "\\u202e" in out and "\\u200b" in out
    assert _strict(out)["S000"] == text  # escaped, not changed


def test_the_audit_trail_writes_strict_json(tmp_path) -> None:
    from hses_tui.session.audit import AuditTrail
    from hses_tui.session.clock import FixedClock

    trail = AuditTrail(tmp_path, "cell\u202e1", FixedClock())
    trail.record("R000", float("nan"), 2.5, "ok")
    line = (tmp_path / "audit.jsonl").read_text(encoding="utf-8")
    entry = _strict(line)
    assert entry["old"] == {"value": None, "non_finite": "NaN"} and entry["new"] == 2.5
    assert "\u202e" not in line and entry["controller"] == "cell\u202e1"


# -- config and encoding mistakes are usage errors (exit 2), not internal errors (70) ------------------

def test_a_config_file_that_is_not_utf8_is_a_usage_error(tmp_path, monkeypatch, capsys) -> None:
    config = tmp_path / "config.toml"
    config.write_bytes(b'interval = 0.5\ntheme = "\xff\xfe"\n')
    monkeypatch.setenv("HSES_TUI_CONFIG", str(config))
    assert main(["status", "--host", "127.0.0.1"]) == 2
    err = capsys.readouterr().err
    assert "not UTF-8" in err and "0xFF" in err and "Traceback" not in err


def test_a_too_deep_config_file_is_a_usage_error(tmp_path, monkeypatch, capsys) -> None:
    config = tmp_path / "config.toml"
    config.write_text("interval = " + "[" * 100_000 + "]" * 100_000 + "\n", encoding="utf-8")
    monkeypatch.setenv("HSES_TUI_CONFIG", str(config))
    assert main(["status", "--host", "127.0.0.1"]) == 2
    err = capsys.readouterr().err
    assert "too deeply" in err and "internal error" not in err


@pytest.mark.parametrize("codec", ["rot13", "base64", "zlib", "hex", "utf-16"])
def test_a_codec_that_is_no_text_encoding_is_a_usage_error(codec, tmp_path, monkeypatch, capsys) -> None:
    assert main(["status", "--host", "127.0.0.1", "--encoding", codec]) == 2
    err = capsys.readouterr().err
    assert codec in err and "internal error" not in err
    config = tmp_path / "config.toml"
    config.write_text(f'encoding = "{codec}"\n', encoding="utf-8")
    monkeypatch.setenv("HSES_TUI_CONFIG", str(config))
    assert main(["status", "--host", "127.0.0.1"]) == 2
    assert "bad value for 'encoding'" in capsys.readouterr().err


# -- a refused file operation says why (PLAY mode on a YRC1000) ----------------------------------------

def test_files_put_and_rm_in_play_say_the_controller_is_in_play(cli, tmp_path) -> None:
    sim, run = cli()
    sim.state.set_mode("PLAY", remote=True)
    job = tmp_path / "NEWJOB.JBI"
    job.write_bytes(b"/JOB\r\n//NAME NEWJOB\r\n//POS\r\n///NPOS 0,0,0,0,0,0\r\n//INST\r\nNOP\r\nEND\r\n")
    code, _, err = run("files", "put", str(job), "--allow-writes")
    assert code == 1 and "PLAY mode" in err and "TEACH" in err
    code, _, err = run("files", "rm", "MASTER.JBI", "--allow-writes")
    assert code == 1 and "PLAY mode" in err and "MASTER.JBI" in sim.state.files
    assert "NEWJOB.JBI" not in sim.state.files


@pytest.mark.parametrize("encoding", ["utf-8", "latin-1", "cp932"])
def test_every_read_command_prints_strict_json_without_raw_control_characters(cli, encoding) -> None:
    """hostile_text puts ESC, OSC, C0, C1, DEL, bidi, zero-width and separators into every text
    field of every answer; R000 holds a NaN. No command's --json may carry one of them raw."""
    sim, run = cli(SimConfig(motion=False, hostile_text=True, encoding=encoding))
    sim.state.set_variable("R", 0, float("nan"))
    raw = set(chr(c) for c in (*range(0x20), 0x7F, *range(0x80, 0xA0), 0x200B, 0x200E, 0x202E, 0x2028,
                               0x2066, 0xFEFF)) - {"\n"}
    commands = [("status",), ("alarms",), ("alarms", "--history", "--count", "3"), ("job",),
                ("position",), ("system",), ("files", "ls"),
                ("read", "B000", "I000", "D000", "R000-R001", "S000-S003", "P000", "BP000", "EX000",
                 "M000", "IO0001-IO0003")]
    for argv in commands:
        code, out, err = run("--encoding", encoding, *argv, "--json")
        assert code == 0, (argv, err)
        _strict(out)
        assert not raw & set(out), (argv, sorted(hex(ord(c)) for c in raw & set(out)))


def test_a_write_that_fails_midway_says_what_was_written_and_what_was_not_sent(cli) -> None:
    sim, run = cli()
    original = sim.running._sendto
    writes = []

    def send(port, answer, addr):  # the second write's answer is lost
        if answer[24] == 0x90:
            writes.append(True)
            if len(writes) == 2:
                return
        original(port, answer, addr)

    sim.running._sendto = send
    code, _, err = run("--allow-writes", "write", "D020=1", "D021=2", "D022=3")
    assert code == 3 and "OUTCOME UNKNOWN" in err
    assert "stopped at D021; before it, written and read back: D020; not sent: D022" in err
    assert sim.state.d[20] == 1 and sim.state.d[21] == 2 and sim.state.d[22] != 3


def test_watch_jsonl_is_strict_json_too(cli) -> None:
    sim, run = cli()
    sim.state.set_variable("R", 0, float("inf"))
    code, out, _ = run("watch", "R000", "--jsonl", "--count", "1", "--no-names")
    assert code == 0
    assert _strict(out.splitlines()[0])["values"]["R000"] == {"value": None, "non_finite": "Infinity"}


@pytest.mark.parametrize("sig", ["SIGINT", "SIGTERM"])
def test_a_write_interrupted_while_awaiting_its_answer_says_outcome_unknown(sig) -> None:
    import signal
    import subprocess
    import time

    sim = ThreadedSim(SimConfig(motion=False))
    try:
        original = sim.running._sendto

        def send(port, answer, addr):  # write answers never leave: the command waits
            if answer[24] != 0x90:
                original(port, answer, addr)

        sim.running._sendto = send
        env = {k: v for k, v in os.environ.items() if not k.startswith("HSES_TUI_")}
        env["HSES_TUI_CONFIG"] = os.devnull
        args = [a if a != "0.3" else "30" for a in sim.args()]  # a long timeout
        process = subprocess.Popen([sys.executable, "-m", "hses_tui", "write", "--allow-writes",
                                    "D030=7", "D031=8", *args], env=env, stdin=subprocess.DEVNULL,
                                   stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        deadline = time.monotonic() + 30
        while ("D030", 7) not in sim.counters.writes:  # condition wait: the write was applied
            assert time.monotonic() < deadline and process.poll() is None
            time.sleep(0.01)
        process.send_signal(getattr(signal, sig))
        _, err = process.communicate(timeout=30)
        assert process.returncode == 130 and "Traceback" not in err
        assert "D030: interrupted while waiting for its answer: OUTCOME UNKNOWN" in err
        assert "nothing partial was left behind" not in err  # the outcome is unknown
        assert "not sent: D031" in err and ("D031", 8) not in sim.counters.writes
    finally:
        sim.close()
