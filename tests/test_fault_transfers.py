"""File-transfer faults through the real client and CLI (short forms of the fault matrix's
"endless download", "endless file list", "late repeated upload blocks" and "backup at 30 % loss"
rows, reliability/transfers.py)."""

from __future__ import annotations

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from reliability import transfers  # noqa: E402
from reliability.common import Scale  # noqa: E402

SCALE = Scale.quick()


async def test_an_endless_download_ends_with_nothing_on_disk_and_memory_bounded(tmp_path):
    row = await transfers.endless_download(tmp_path, SCALE)
    f = row.figures
    assert f["outcome"] == "TransferTooLarge" and f["files left"] == [] and f["read after"], f
    assert row.ok is True, row.result


async def test_an_endless_list_ends_and_the_next_list_works(tmp_path):
    row = await transfers.endless_list(tmp_path, SCALE)
    assert row.figures["outcome"] == "TransferTooLarge" and row.figures["list after"] > 0
    assert row.ok is True, row.result


async def test_uploads_survive_late_repeated_blocks_and_strict_refusals_say_why(tmp_path):
    row = await transfers.late_repeated_blocks(tmp_path, SCALE)
    f = row.figures
    assert f["repeats (ignore)"] > 0 and f["strict other"] == [], f
    assert row.ok is True, row.result


async def test_a_backup_at_30_percent_loss_saves_every_file_intact(tmp_path):
    row = await transfers.backup_at_loss(tmp_path, SCALE)
    f = row.figures
    assert f["exit"] == 0 and f["intact"] == f["saved"] and f["lost"] > 0, f
    assert row.ok is True, row.result
