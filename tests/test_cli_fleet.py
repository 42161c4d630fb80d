"""The fleet view from the command line: --host A --host B, --fleet NAME, --demo N (cli/fleet.py).
What is refused is refused before anything is opened (exit 2, what to do instead)."""

from __future__ import annotations

import pytest

from hses_tui.cli import fleet as fleet_cli
from hses_tui.cli.exits import UsageError
from hses_tui.cli.main import main
from hses_tui.cli.parser import build_parser


@pytest.fixture
def empty_config(tmp_path):
    path = tmp_path / "config.toml"
    path.write_text("")
    return str(path)


def parsed(*argv: str):
    args = build_parser(argv).parse_args(argv)
    hosts = fleet_cli.normalise(args)
    return args, hosts


def test_one_host_stays_one_controller_and_a_repeated_one_is_a_fleet():
    args, hosts = parsed("--host", "10.0.0.1")
    assert args.host == "10.0.0.1" and hosts == [] and not fleet_cli.wanted(args, hosts)
    args, hosts = parsed("--host", "10.0.0.1", "--host", "10.0.0.2:10050")
    assert hosts == ["10.0.0.1", "10.0.0.2:10050"] and args.host is None and fleet_cli.wanted(args, hosts)
    args, hosts = parsed("--demo", "8")
    assert args.demo is True and args.demo_count == 8 and fleet_cli.wanted(args, hosts)
    args, hosts = parsed("--demo")
    assert args.demo is True and args.demo_count == 1 and not fleet_cli.wanted(args, hosts)


def test_each_host_gets_its_settings_and_its_name(empty_config):
    env = {"HSES_TUI_CONFIG": empty_config}
    args, hosts = parsed("--host", "10.0.0.1", "--host", "10.0.0.2:10050", "--interval", "2")
    settings = fleet_cli.settings_of(args, hosts, env)
    assert [(s.name, s.host, s.robot_port, s.interval) for s in settings] == [
        ("10.0.0.1", "10.0.0.1", 10040, 2.0), ("10.0.0.2:10050", "10.0.0.2", 10050, 2.0)]
    assert not any(s.allow_writes or s.allow_control for s in settings)


def test_a_fleet_of_the_config_file(tmp_path):
    config = tmp_path / "config.toml"
    config.write_text('[controllers.cell3]\nhost = "10.0.0.3"\n[controllers.cell4]\nhost = "10.0.0.4"\n'
                      'port = 10050\n[fleet.line1]\ncontrollers = ["cell4", "cell3"]\n')
    args, hosts = parsed("--fleet", "line1", "--config", str(config))
    settings = fleet_cli.settings_of(args, hosts, {})
    assert [(s.name, s.host, s.robot_port) for s in settings] == [("cell4", "10.0.0.4", 10050),
                                                                   ("cell3", "10.0.0.3", 10040)]


@pytest.mark.parametrize("argv, words", [
    (("--host", "a", "--host", "b", "--allow-writes"), "arm the one you open"),
    (("--host", "a", "--host", "b", "--allow-control"), "one at a time"),
    (("--host", "a", "--host", "b", "--record", "x.jsonl"), "records one controller"),
    (("--host", "a", "--host", "a"), "given twice"),
    (("--fleet", "line1", "--demo", "4"), "not together"),
])
def test_what_a_fleet_cannot_have_is_refused(argv, words, empty_config):
    args, hosts = parsed(*argv)
    with pytest.raises(UsageError, match=words):
        fleet_cli.settings_of(args, hosts, {"HSES_TUI_CONFIG": empty_config})


def test_the_command_line_refuses_with_exit_2_before_opening_anything(capsys, empty_config, monkeypatch):
    monkeypatch.setenv("HSES_TUI_CONFIG", empty_config)
    assert main(["--demo", "0"]) == 2
    assert "1 to 256" in capsys.readouterr().err
    assert main(["--demo", "300"]) == 2
    assert main(["--host", "a", "--host", "b", "status"]) == 2
    assert "one controller" in capsys.readouterr().err
    assert main(["--host", "a", "--host", "b", "--allow-writes"]) == 2
    assert "one at a time" in capsys.readouterr().err
    assert main(["--fleet", "nope"]) == 2
    assert "nope" in capsys.readouterr().err


def test_hosts_before_export_are_exported_too(monkeypatch):
    seen = {}

    def fake_run(args, environ):
        seen["hosts"] = args.hosts
        return 0

    monkeypatch.setattr("hses_tui.cli.export.run", fake_run)
    assert main(["--host", "a", "--host", "b", "export", "--host", "c"]) == 0
    assert seen["hosts"] == ["a", "b", "c"]
