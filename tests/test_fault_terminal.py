"""Terminal injection (found by the fault matrix): a controller's text fields (alarm names, job
names, S variables, system strings) may hold control characters. Written raw, ESC sequences set
the terminal title, clear the screen, or worse (OSC 52 writes the clipboard). They must reach the
operator's terminal only as visible symbols. 127.0.0.1 only; real CLI and real app under a pty.
"""

from __future__ import annotations

import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from reliability import terminal  # noqa: E402
from reliability.common import Scale  # noqa: E402
from hses_tui.protocol import Text  # noqa: E402


@pytest.mark.parametrize("raw", [b"\x1b]0;TITLE\x07", b"\x1b[2J", b"A\rB\nC\tD\x08E\x7f", b"\x9b31m".decode("latin-1").encode("utf-8")])
def test_controller_text_as_shown_holds_no_control_character(raw):
    for encoding in ("cp932", "utf-8", "latin-1"):
        shown = str(Text(raw, encoding))
        assert not any(ord(c) < 0x20 or 0x7F <= ord(c) <= 0x9F for c in shown), repr(shown)
        assert f"{Text(raw, encoding)}" == shown == Text(raw, encoding).shown


def test_visible_symbols_keep_the_text_readable_and_the_raw_bytes_untouched():
    text = Text(b"WELD\x1bA\x07", "cp932")
    assert str(text) == "WELD\u241bA\u2407"  # ␛ and ␇
    assert text.raw == b"WELD\x1bA\x07" and text.text == "WELD\x1bA\x07"  # .text: the exact decoding
    assert str(Text(b"\x83\x65\x83\x58\x83\x67", "cp932")) == "テスト"


@pytest.mark.skipif(sys.platform != "linux", reason="subprocess + pty")
async def test_the_cli_never_writes_controller_control_sequences(tmp_path):
    row = await terminal.escape_sequences_cli(tmp_path, Scale.quick())
    assert row.figures["names printed"]
    assert row.figures["raw sequences reaching the terminal"] == []


@pytest.mark.skipif(sys.platform != "linux", reason="subprocess + pty")
async def test_the_app_never_writes_controller_control_sequences(tmp_path):
    row = await terminal.escape_sequences_app(tmp_path, Scale.quick())
    assert row.figures["S003 row drawn"] and row.figures["S003 shown with visible symbols"]
    assert row.figures["raw sequences reaching the terminal"] == []
