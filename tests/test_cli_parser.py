"""The parser built for one subcommand parses exactly as the parser of every subcommand (issue 14:
``hses-tui status`` builds only its own options), and falls back to every subcommand whenever
the options before the subcommand could change what argparse sees."""

from __future__ import annotations

import shutil

import pytest

from hses_tui.cli import main
from hses_tui.cli.parser import build_parser, only_command, terminal_columns

TARGET = ["--host", "10.0.0.3", "--port", "20040"]

COMMANDS = [
    ["status", "--json"],
    ["status", "--timeout", "0.2", "--retries", "0"],
    ["alarms", "--history", "--category", "minor", "--count", "3"],
    ["alarms", "--history", "--csv"],
    ["job", "--task", "2", "--json"],
    ["position", "--group", "B1"],
    ["system"],
    ["read", "B000", "D005-D007", "PART_COUNT", "--no-names"],
    ["write", "B005=3", "R002=1.5", "-y", "--json"],
    ["files", "ls", "*.JBI", "--json"],
    ["files", "get", "MASTER.JBI", "/tmp/x/", "--overwrite"],
    ["files", "put", "JOB.JBI", "--name", "J.JBI", "-y"],
    ["backup", "/tmp/b", "--cmos", "--cmos-timeout", "30"],
    ["control", "-y", "servo", "off"],
    ["control", "select", "MASTER", "--line", "3", "--json"],
]


def _every_subcommand():
    return build_parser(())  # nothing named: every subcommand's parser


@pytest.mark.parametrize("before", [TARGET, [], ["--host=10.0.0.3", "--allow-writes"],
                                    ["--profile", "status", "--config", "c.toml"]])
@pytest.mark.parametrize("command", COMMANDS, ids=lambda c: " ".join(c))
def test_one_subcommand_parses_as_every_subcommand_does(before, command) -> None:
    argv = before + command
    assert only_command(argv) == command[0]  # the fast path is the one tested
    alone = vars(build_parser(argv).parse_known_args(argv)[0])
    full = vars(_every_subcommand().parse_known_args(argv)[0])
    assert alone == full and alone["command"] == command[0]


@pytest.mark.parametrize("argv, expected", [
    (["status"], "status"),
    (["--host", "h", "--timeout", "1", "status"], "status"),
    (["--profile", "status", "job"], "job"),  # a value that looks like a command
    (["--port=20040", "--no-mouse", "read", "B000"], "read"),
    (["--ho", "h", "status"], None),  # an abbreviation: argparse decides
    (["-h", "status"], None),
    (["--help"], None),
    (["--demo", "status"], None),  # --demo takes an optional value
    (["--json", "status"], None),
    (["record", "x.rec"], None),  # not parsed alone (cli/record.py)
    (["sim"], None),
    (["nonsense"], None),
    ([], None),
])
def test_only_command(argv, expected) -> None:
    assert only_command(argv) == expected


def test_the_full_help_lists_every_subcommand(capsys) -> None:
    assert main(["--help"]) == 0
    out = capsys.readouterr().out
    for name in ("status", "alarms", "job", "position", "system", "read", "names", "write", "files",
                 "backup", "control", "record", "watch", "replay", "export", "sim"):
        assert f"    {name}" in out, name


def test_a_subcommands_help_and_errors_come_from_its_own_parser(capsys) -> None:
    assert main(["status", "--help"]) == 0
    out = capsys.readouterr().out
    assert out.startswith("usage: hses-tui status") and "--json" in out
    assert main(["status", "--jsn"]) == 2
    assert "unrecognized arguments: --jsn" in capsys.readouterr().err


@pytest.mark.parametrize("columns", [None, "", "abc", "0", "-3", "57", "200"])
def test_the_help_width_is_shutils(columns, monkeypatch) -> None:
    if columns is None:
        monkeypatch.delenv("COLUMNS", raising=False)
    else:
        monkeypatch.setenv("COLUMNS", columns)
    assert terminal_columns() == shutil.get_terminal_size().columns
