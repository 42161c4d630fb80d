"""``hses-tui names``, ``read`` by name and ``alarms --history --csv`` against the simulator on UDP."""

from __future__ import annotations

import csv
import io
import json
from pathlib import Path

from cli_helpers import isolated, run, sim  # noqa: F401 (fixtures)


def test_read_takes_names_wherever_it_takes_addresses(sim, run) -> None:
    st = sim.state
    st.b[10], st.io[2001], st.io[1001], st.d[0] = 42, 0b0000_0001, 0b1000_1001, 7
    code, out, err = run("read", "part_count", "EXT START", "#20011", "IO1001", "D000-D001", "--json")
    assert code == 0, err
    data = json.loads(out)
    assert data["B010"] == 42 and data["#20010"] == 1 and data["#20011"] == 0
    assert data["IO1001"] == 0b1000_1001 and data["D000"] == 7
    assert data["names"]["B010"] == "PART_COUNT" and data["names"]["#20010"] == "EXT START"
    assert data["names"]["D000"] == "PARTS_MADE" and "D001" in data["names"]
    assert data["names"]["#10013"] == "溶接完了"  # the named signals of I/O byte 1001
    assert data["names_from"] == {"IONAME.DAT": "controller", "EXIONAME.DAT": "controller",
                                  "VARNAME.DAT": "controller"}
    assert sim.counters.writes == []  # reads only: three downloads ("save" is controller -> PC)
    assert sim.counters.files == [("save", "IONAME.DAT"), ("save", "EXIONAME.DAT"), ("save", "VARNAME.DAT")]
    code, out, _ = run("read", "品番", "B010")
    assert code == 0 and "PART_COUNT" in out and "品番" in out and "S001" in out
    before = sim.counters.executed[(0x7A, 0x0E)] + sim.counters.executed[(0x7A, 0x01)]
    code, out, _ = run("read", "B010", "part_count", "--no-names", "B010", "--json")
    assert code == 2  # a name needs the names
    code, out, _ = run("read", "B010", "part_count", "--json")
    after = sim.counters.executed[(0x7A, 0x0E)] + sim.counters.executed[(0x7A, 0x01)]
    assert code == 0 and after - before == 1  # one variable, read once


def test_read_refuses_an_unknown_name_and_says_where_to_look(sim, run) -> None:
    code, _, err = run("read", "NO_SUCH_NAME")
    assert code == 2 and "NO_SUCH_NAME" in err and "hses-tui names" in err
    assert sim.counters.writes == []


def test_no_names_reads_no_file_and_refuses_a_name_before_reading(sim, run) -> None:
    code, out, _ = run("read", "B010", "--json", "--no-names")
    assert code == 0 and json.loads(out) == {"B010": sim.state.b[10]}
    assert sim.counters.received == 1  # the one read, no file transfer
    code, _, err = run("read", "PART_COUNT", "--no-names")
    assert code == 2 and "--no-names" in err and sim.counters.received == 1


def test_names_lists_them_with_where_they_came_from(sim, run) -> None:
    code, out, err = run("names", "--json")
    assert code == 0, err
    data = json.loads(out)
    assert data["variables"]["B010"] == "PART_COUNT" and data["variables"]["S001"] == "品番"
    assert data["signals"]["#00013"] == "ワーク検出" and data["signals"]["#30010"] == "RUN LAMP"
    assert [f["source"] for f in data["files"]] == ["controller"] * 3
    code, out, _ = run("names")
    assert code == 0 and "ｸﾗﾝﾌﾟ開" in out and "VARNAME.DAT: 14 names from controller" in out


def test_names_without_the_file_port_use_the_cache_or_exit_3(sim, run) -> None:
    sim.running.faults.file_port_silent = True
    code, _, err = run("names")
    assert code == 3  # nothing cached yet, nothing from the controller
    sim.running.faults.file_port_silent = False
    assert run("names")[0] == 0
    sim.running.faults.file_port_silent = True
    code, out, err = run("read", "part_count", "--json")
    assert code == 0 and json.loads(out)["names_from"]["VARNAME.DAT"] == "cache"
    assert "note: names:" in err and "cache" in err  # said, not silent
    # the one reason once, for the three files together (it was repeated for each file)
    assert err.count("the file list failed") == 1, err
    assert "IONAME.DAT, EXIONAME.DAT, VARNAME.DAT cache" in " ".join(err.split()), err
    code, out, _ = run("names", "--cached", "--json")
    assert code == 0 and json.loads(out)["variables"]["B010"] == "PART_COUNT"


def test_a_local_names_file_from_the_config(sim, run, isolated: Path, tmp_path: Path) -> None:
    local = tmp_path / "NAMES.DAT"
    local.write_bytes("///B\r\n10  0,0,ローカル\r\n".encode("cp932"))
    isolated.write_text(f"names_file = {str(local)!r}\n", encoding="utf-8")
    sim.state.files.delete("VARNAME.DAT")
    code, out, err = run("read", "ローカル", "--json")
    assert code == 0, err
    data = json.loads(out)
    assert data["names"] == {"B010": "ローカル"} and data["names_from"]["VARNAME.DAT"] == "local"


def test_alarm_history_csv_is_merged_newest_first(sim, run) -> None:
    sim.state.raise_alarm(4460, b"BAD\x1b[31m NAME", data=3)  # active and in the minor history
    code, out, err = run("alarms", "--history", "--csv", "--count", "5")
    assert code == 0, err
    rows = list(csv.reader(io.StringIO(out)))
    assert rows[0] == ["time", "code", "sub_code", "name", "category"]
    body = rows[1:]
    times = [r[0] for r in body]
    assert times == sorted(times, reverse=True) and len(body) > 5
    assert {r[4] for r in body} <= {"major", "minor", "user (system)", "user (user)", "off-line"}
    expected = sum(min(5, len(h)) for h in sim.state.history.values())
    assert len(body) == expected
    bad = next(r for r in body if r[1] == "4460" and r[2] == "3")
    assert bad[3] == "BAD\\x1b[31m NAME" and bad[4] == "minor" and "\x1b" not in out
    code, out, _ = run("alarms", "--history", "--csv", "--category", "user")
    assert code == 0 and {r[4] for r in list(csv.reader(io.StringIO(out)))[1:]} == {"user (user)"}
    code, _, err = run("alarms", "--csv")
    assert code == 2 and "--history" in err


def test_control_characters_in_names_never_reach_the_terminal(sim, run) -> None:
    sim.state.files.put("VARNAME.DAT", b"///B\r\n10  0,0,\x1b[2JWIPE\x07\r\n")
    code, out, _ = run("names")
    assert code == 0 and "\x1b" not in out and "\x07" not in out and "WIPE" in out
    code, out, _ = run("read", "B010")
    assert code == 0 and "\x1b" not in out and "WIPE" in out
    code, out, _ = run("read", "B010", "--json")
    assert json.loads(out)["names"]["B010"] == "\x1b[2JWIPE\x07" and "\x1b" not in out


def test_read_by_name_loads_neither_textual_nor_rich_with_json() -> None:
    from test_import_hygiene import loaded_ui_modules
    body = ("import socket\n"
            "s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM); s.bind(('127.0.0.1', 0))\n"
            "port = str(s.getsockname()[1])\n"
            "from hses_tui.cli import main\n"
            "code = main(['read', '--host', '127.0.0.1', '--port', port, '--file-port', port,"
            " '--timeout', '0.05', '--file-timeout', '0.05', '--retries', '0', '--json', 'PART_COUNT'])\n"
            "assert code == 2, code")  # no names from a silent controller: the name is unknown
    assert loaded_ui_modules(body) == []
