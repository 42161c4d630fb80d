"""Settings precedence: command line > environment > config file > defaults (issue 3 "Start")."""

from __future__ import annotations

import argparse
from pathlib import Path

import pytest

from hses_tui.cli import build_parser, main
from hses_tui.config import ConfigError, Settings, describe, load_settings

CONFIG = """
interval = 1.5
theme = "nord"
encoding = "ascii"

[controllers.cell3]
host = "10.0.0.3"
port = 20040
file_port = 20041
interval = 0.25

[controllers.cell4]
host = "10.0.0.4"
"""


def args(*argv: str) -> argparse.Namespace:
    return build_parser(list(argv)).parse_args(list(argv))


@pytest.fixture
def config_file(tmp_path: Path) -> Path:
    path = tmp_path / "config.toml"
    path.write_text(CONFIG, encoding="utf-8")
    return path


def env_for(path: Path, **extra: str) -> dict[str, str]:
    return {"HSES_TUI_CONFIG": str(path), **extra}


def test_defaults_without_a_file(tmp_path: Path) -> None:
    settings = load_settings(args("--host", "h"), {})
    assert (settings.robot_port, settings.file_port, settings.interval) == (10040, 10041, 0.5)
    assert settings.allow_writes is False and settings.allow_control is False
    assert settings.sources["interval"] == "default"
    assert settings.host == "h" and settings.sources["host"] == "command line --host"


def test_file_defaults_and_profile(config_file: Path) -> None:
    settings = load_settings(args("--profile", "cell3"), env_for(config_file))
    assert settings.name == "cell3"
    assert settings.host == "10.0.0.3"
    assert (settings.robot_port, settings.file_port) == (20040, 20041)
    assert settings.interval == 0.25  # the profile beats the file's defaults
    assert settings.theme == "nord" and settings.encoding == "ascii"
    assert "[controllers.cell3]" in settings.sources["interval"]


def test_environment_beats_file_and_flags_beat_environment(config_file: Path) -> None:
    env = env_for(config_file, HSES_TUI_INTERVAL="2", HSES_TUI_HOST="10.9.9.9", HSES_TUI_THEME="x")
    settings = load_settings(args("--profile", "cell4", "--theme", "flag-theme"), env)
    assert settings.interval == 2.0 and settings.sources["interval"] == "env HSES_TUI_INTERVAL"
    assert settings.host == "10.9.9.9"  # env over the profile's host
    assert settings.theme == "flag-theme"
    settings = load_settings(args("--profile", "cell4", "--interval", "0.1"), env)
    assert settings.interval == 0.1 and settings.sources["interval"] == "command line --interval"


def test_profile_from_environment(config_file: Path) -> None:
    settings = load_settings(args(), env_for(config_file, HSES_TUI_PROFILE="cell4"))
    assert settings.host == "10.0.0.4" and settings.name == "cell4"


def test_unknown_profile_is_a_clear_error(config_file: Path) -> None:
    with pytest.raises(ConfigError, match="unknown profile 'cell9'.*cell3, cell4"):
        load_settings(args("--profile", "cell9"), env_for(config_file))


@pytest.mark.parametrize("text, message", [
    ("interval = [", "not valid TOML"),
    ("intervall = 1", "unknown setting 'intervall'"),
    ("interval = -1", "bad value for 'interval'"),
    ("[controllers.a]\nport = 70000", "bad value for 'port'"),
    ("encoding = 'klingon'", "unknown encoding"),
    ("allow_writes = true", "cannot be set in the config file"),
])
def test_bad_files_are_refused_with_a_reason(tmp_path: Path, text: str, message: str) -> None:
    path = tmp_path / "config.toml"
    path.write_text(text, encoding="utf-8")
    with pytest.raises(ConfigError, match=message):
        load_settings(args("--host", "h"), env_for(path))


def test_missing_explicit_file_is_an_error(tmp_path: Path) -> None:
    with pytest.raises(ConfigError, match="does not exist"):
        load_settings(args("--host", "h"), env_for(tmp_path / "absent.toml"))


def test_bad_environment_value(tmp_path: Path) -> None:
    with pytest.raises(ConfigError, match="HSES_TUI_PORT"):
        load_settings(args("--host", "h"), {"HSES_TUI_PORT": "ten"})


def test_arming_comes_only_from_the_command_line() -> None:
    settings = load_settings(args("--host", "h"), {"HSES_TUI_ALLOW_WRITES": "1"})
    assert settings.allow_writes is False
    settings = load_settings(args("--host", "h", "--allow-writes", "--allow-control"), {})
    assert settings.allow_writes and settings.allow_control
    assert settings.permissions().writes and settings.permissions().control


def test_client_config_carries_the_settings() -> None:
    settings = load_settings(args("--host", "h", "--port", "1234", "--timeout", "0.2"), {})
    config = settings.client_config()
    assert (config.host, config.robot_port, config.timeout) == ("h", 1234, 0.2)


def test_print_config_exit_code_and_sources(config_file: Path, capsys, monkeypatch) -> None:
    monkeypatch.setenv("HSES_TUI_CONFIG", str(config_file))
    monkeypatch.setenv("HSES_TUI_TIMEOUT", "0.7")
    assert main(["--profile", "cell3", "--print-config"]) == 0
    out = capsys.readouterr().out
    lines = {line.split("=")[0].strip(): line for line in out.splitlines()}
    assert "10.0.0.3" in lines["host"] and "[controllers.cell3]" in lines["host"]
    assert "0.7" in lines["timeout"] and "env HSES_TUI_TIMEOUT" in lines["timeout"]
    assert "(default)" in lines["retries"]


def test_cli_exit_2_for_unknown_profile(config_file: Path, capsys, monkeypatch) -> None:
    monkeypatch.setenv("HSES_TUI_CONFIG", str(config_file))
    assert main(["status", "--profile", "nope"]) == 2
    err = capsys.readouterr().err
    assert "unknown profile 'nope'" in err and "Traceback" not in err


def test_describe_lists_every_setting() -> None:
    text = describe(load_settings(args("--host", "h"), {}))
    names = {line.split("=")[0].strip() for line in text.splitlines()}
    assert names == {f for f in Settings.FIELDS if f != "sources"}


@pytest.mark.parametrize("env", [
    {"HOME": "/home/op"},
    {"HOME": "/home/op/", "XDG_CONFIG_HOME": "/etc/op-config", "XDG_STATE_HOME": "/var/op-state"},
    {"HOME": "/home/op", "XDG_CONFIG_HOME": "relative/config", "XDG_STATE_HOME": ""},
    {"HOME": "relative/home"},
    {},
])
def test_the_config_file_and_log_folder_are_where_platformdirs_puts_them(env, monkeypatch) -> None:
    # config.py finds them without importing platformdirs on Linux (issue 14, start-up).
    import platformdirs

    from hses_tui.config import config_path

    for name in ("HOME", "XDG_CONFIG_HOME", "XDG_STATE_HOME", "HSES_TUI_CONFIG"):
        monkeypatch.delenv(name, raising=False)
    for name, value in env.items():
        monkeypatch.setenv(name, value)
    assert config_path({}) == platformdirs.user_config_path("hses-tui") / "config.toml"
    assert Settings().log_dir == platformdirs.user_log_path("hses-tui")


def test_settings_keep_what_the_dataclass_gave() -> None:
    # Settings is a plain class since issue 14's start-up work: the same keywords, defaults,
    # replace (dataclasses.replace's copy, sources shared), == and repr without sources.
    made = Settings(host="10.0.0.1", interval=0.25, sources={"host": "command line"})
    assert (made.robot_port, made.watch, made.download_dir) == (10040, (), Path.cwd())
    copy = made.replace(host="10.0.0.2", demo=True)
    assert (copy.host, copy.interval, copy.demo, made.host, made.demo) == ("10.0.0.2", 0.25, True, "10.0.0.1", False)
    assert copy.sources is made.sources and copy.log_dir == made.log_dir
    assert made == Settings(host="10.0.0.1", interval=0.25) != copy  # sources not compared
    assert "host='10.0.0.1'" in repr(made) and "sources" not in repr(made)
    assert Settings().sources == {} and Settings().sources is not Settings().sources
    with pytest.raises(TypeError, match="hots"):
        Settings(hots="10.0.0.1")
    with pytest.raises(TypeError, match="hots"):
        made.replace(hots="10.0.0.1")


def test_client_config_and_permissions_keep_what_the_dataclasses_gave() -> None:
    from hses_tui.client import ClientConfig, Permissions

    config = ClientConfig("10.0.0.1", 10040, 10041, timeout=0.3)
    assert config == ClientConfig("10.0.0.1", timeout=0.3) and hash(config) == hash(ClientConfig("10.0.0.1", timeout=0.3))
    assert config != ClientConfig("10.0.0.1") and "timeout=0.3" in repr(config)
    with pytest.raises(AttributeError):
        config.host = "10.0.0.2"  # type: ignore[misc]
    with pytest.raises(ValueError, match="timeouts"):
        ClientConfig("10.0.0.1", timeout=0)
    permissions = Permissions(writes=True)
    permissions.control = True  # the app arms control at run time
    assert permissions == Permissions(True, True) and repr(permissions) == "Permissions(writes=True, control=True)"


def test_the_settings_module_loads_no_dataclasses() -> None:
    # Every command loads config.py first: its dataclass (and dataclasses with inspect, ast, dis)
    # were 12 M instructions of `hses-tui status`'s start-up (issue 14).
    import subprocess
    import sys

    done = subprocess.run([sys.executable, "-c", "import sys, hses_tui.config; "
                           "print(sorted({'dataclasses', 'inspect'} & set(sys.modules)))"],
                          capture_output=True, text=True, timeout=60, check=True)
    assert done.stdout.strip() == "[]"
