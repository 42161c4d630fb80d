"""Saving the app's watch list into the profile's ``watch`` line (hses_tui/watch_config.py): only
that line changes, the result is read back as the config loader reads it, a save that cannot be
done leaves the file as it was."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

from hses_tui.config import ConfigError, load_settings
from hses_tui.watch_config import save_watch, with_watch

FILE = """# my cell
interval = 0.5

[controllers.cell3]   # the welding cell
host = "10.0.0.3"
watch = [
  "D000",   # part count
  "B005",
]
timeout = 0.4

[controllers."line 2"]
host = "10.0.0.4"

[fleet.all]
controllers = ["cell3", "line 2"]
"""


def test_the_watch_line_is_replaced_and_nothing_else_changes() -> None:
    new = with_watch(FILE, "cell3", ["D010", "#20010", "P005"])
    assert new == FILE.replace('watch = [\n  "D000",   # part count\n  "B005",\n]\n',
                               'watch = ["D010", "#20010", "P005"]\n')


def test_a_profile_without_a_watch_line_gets_one_under_its_header() -> None:
    new = with_watch(FILE, "line 2", ["IO1001"])
    assert '[controllers."line 2"]\nwatch = ["IO1001"]\nhost = "10.0.0.4"\n' in new
    assert new.replace('watch = ["IO1001"]\n', "", 1) == FILE


def test_saved_lists_load_back_through_the_settings(tmp_path: Path) -> None:
    path = tmp_path / "config.toml"
    path.write_text(FILE, encoding="utf-8")
    os.chmod(path, 0o600)
    save_watch(path, "cell3", ["D010", "#20010"])
    settings = load_settings(None, {"HSES_TUI_CONFIG": str(path), "HSES_TUI_PROFILE": "cell3"})
    assert settings.watch == ("D010", "#20010") and settings.profile == "cell3"
    assert settings.config_file == path and settings.timeout == 0.4
    assert path.stat().st_mode & 0o777 == 0o600  # the operator's permissions kept
    assert [p.name for p in tmp_path.iterdir()] == ["config.toml"]  # no temporary file left


def test_an_unknown_profile_or_unreadable_file_is_refused_and_the_file_unchanged(tmp_path: Path) -> None:
    path = tmp_path / "config.toml"
    path.write_text(FILE, encoding="utf-8")
    with pytest.raises(ConfigError, match=r"no \[controllers.nope\] table"):
        save_watch(path, "nope", ["D000"])
    path.write_bytes(b"\xff\xfe not text")
    with pytest.raises(ConfigError, match="not UTF-8"):
        save_watch(path, "cell3", ["D000"])
    assert path.read_bytes() == b"\xff\xfe not text"
    with pytest.raises(ConfigError, match="cannot read"):
        save_watch(tmp_path / "missing.toml", "cell3", ["D000"])
