"""Files the product saves (downloads, backups, the alarm history's CSV) get the user's umask, as
any new file: they were made by ``tempfile.mkstemp`` (mode 0o600), so a job downloaded or backed
up on a cell PC was readable by its owner alone (client/files.py ``create_beside``). Real UDP
against the simulator on a thread, the CLI in process."""

from __future__ import annotations

import os
import stat
from datetime import datetime
from pathlib import Path
from typing import Iterator

import pytest
from cli_helpers import isolated, run, sim  # noqa: F401 (fixtures)

from hses_tui.context import history_csv
from hses_tui.tui.alarm_export import export_history


@pytest.fixture(params=[0o022, 0o027])
def umask(request: pytest.FixtureRequest) -> Iterator[int]:
    saved = os.umask(request.param)
    try:
        yield request.param
    finally:
        os.umask(saved)


def _mode(path: Path) -> int:
    return stat.S_IMODE(path.stat().st_mode)


def test_a_download_and_a_backup_get_the_users_umask(run, sim, umask: int, tmp_path: Path) -> None:
    got, folder = tmp_path / "got", tmp_path / "backup"
    got.mkdir()
    assert run("files", "get", "MASTER.JBI", str(got))[0] == 0
    assert (got / "MASTER.JBI").read_bytes() == sim.state.files.get("MASTER.JBI")
    assert _mode(got / "MASTER.JBI") == 0o666 & ~umask
    assert run("backup", str(folder))[0] == 0
    saved = sorted(folder.iterdir())
    assert len(saved) > 2 and (folder / "MANIFEST.json") in saved
    assert {path.name: _mode(path) for path in saved} == {path.name: 0o666 & ~umask for path in saved}
    assert not [path for path in tmp_path.rglob(".*.part")]  # no temporary file left


def test_the_alarm_history_export_gets_the_users_umask(umask: int, tmp_path: Path) -> None:
    path = export_history([], tmp_path, "cell 3", datetime(2026, 12, 15, 10, 30))
    assert path.read_bytes().decode("utf-8") == history_csv([], clean=str)  # written whole
    assert _mode(path) == 0o666 & ~umask
    assert [p.name for p in tmp_path.iterdir()] == [path.name]
