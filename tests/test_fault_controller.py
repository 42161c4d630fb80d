"""Controller and local faults through the real client and the real app (pilot), 127.0.0.1 only.

Short forms of the matrix rows (scripts/fault_matrix.py runs the same scenarios). Each asserts
outcomes: simulator counters and store, files on disk, what the screen shows.
"""

from __future__ import annotations

import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from reliability import controller, local  # noqa: E402
from reliability.common import Scale  # noqa: E402

SCALE = Scale.quick()


async def test_restart_mid_poll_marks_old_data_stale_and_shows_the_new_state(tmp_path):
    row = await controller.restart_mid_poll(tmp_path, SCALE)
    assert row.figures["old state shown as fresh"] == 0
    assert row.ok is True, row.result


async def test_restart_mid_download_leaves_no_partial_file_and_a_retry_is_identical(tmp_path):
    row = await controller.restart_mid_download(tmp_path, SCALE)
    f = row.figures
    assert f["first attempt"] in ("TransferError", "Unreachable"), f
    assert f["files after failure"] == []
    assert f["second attempt bytes equal"] and f["files after retry"] == [controller.BIG]


async def test_restart_mid_upload_is_not_stored_and_never_restarted(tmp_path):
    row = await controller.restart_mid_upload(tmp_path, SCALE)
    f = row.figures
    assert f["upload"] == "failed, not stored" and not f["stored"] and f["loads"] == []


async def test_a_controller_answering_only_errors_is_shown_and_nothing_is_written(tmp_path):
    row = await controller.error_everything(tmp_path, SCALE)
    assert row.figures["refused"] == 20 and row.figures["writes applied"] == 0
    assert row.ok is True, row.result


async def test_a_silent_file_port_fails_transfers_but_the_robot_port_stays_online(tmp_path):
    row = await controller.file_port_silent(tmp_path, SCALE)
    assert row.ok is True, row.result


async def test_hostile_file_names_are_refused_and_never_escape_the_folder(tmp_path):
    row = await controller.hostile_names(tmp_path, SCALE)
    f = row.figures
    assert f["refused"] >= 6 and "[red]X.JBI" in f["shown"]
    assert all(p.startswith("dl/") and p.count("/") == 1 for p in f["files written"])
    assert row.ok is True, row.result


async def test_invalid_shift_jis_is_replaced_marked_and_shown_without_a_crash(tmp_path):
    row = await controller.invalid_text(tmp_path, SCALE)
    assert row.ok is True, row.result


async def test_download_into_a_read_only_folder_says_so_and_writes_nothing(tmp_path):
    row = await local.read_only_folder(tmp_path, SCALE)
    if row.ok == "SKIP":
        pytest.skip(row.result)
    assert row.figures["files"] == [] and "read-only" in row.figures["client"]
    assert row.ok is True, row.result


@pytest.mark.parametrize("method", ["auto", "rlimit"])
async def test_a_full_disk_leaves_no_partial_file(tmp_path, method):
    row = await local.full_disk(tmp_path, SCALE, method=method)
    assert row.figures["files"] == []
    assert row.ok is True, row.result


async def test_an_existing_local_file_is_never_overwritten_silently(tmp_path):
    row = await local.existing_file(tmp_path, SCALE)
    assert row.figures["unchanged"] and row.figures["transfers after cancel"] == 0
    assert row.ok is True, row.result


async def test_an_upload_source_that_vanishes_cannot_produce_a_partial_upload(tmp_path):
    row = await local.vanishing_source(tmp_path, SCALE)
    assert row.figures["stored equal"] and len(row.figures["loads"]) == 1
    assert row.ok is True, row.result
