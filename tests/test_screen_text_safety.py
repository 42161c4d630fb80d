"""Controller text never reaches the terminal raw (issue 10, item 1): one display form (protocol
``Shown``), file names refused both ways, --print-config, and the real app under a pty against a
controller whose every text field holds control sequences (the simulator's hostile-text mode).
127.0.0.1 only.
"""

from __future__ import annotations

import os
import subprocess
import sys
import unicodedata
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from reliability import screen  # noqa: E402
from reliability.common import Scale, client_for, simulator  # noqa: E402
from hses_tui.protocol import InvalidRequest, Shown, Text, check_file_name, shown  # noqa: E402
from hses_tui.protocol.files import check_pattern  # noqa: E402
from hses_tui.sim import SimConfig  # noqa: E402
from hses_tui.sim import hostile  # noqa: E402

REPO = Path(__file__).resolve().parent.parent
ACTING = ("Cc", "Cf", "Zl", "Zp", "Cs")  # controls, format (bidi, zero-width), separators, surrogates


def test_every_control_format_and_separator_character_is_shown_as_a_visible_symbol():
    missed = [c for c in range(sys.maxunicode + 1)
              if unicodedata.category(chr(c)) in ACTING and unicodedata.category(shown(chr(c))[0]) in ACTING]
    assert missed == [], [hex(c) for c in missed[:20]]


def test_shown_keeps_ordinary_text_and_is_the_one_display_type():
    assert shown("WELD-A01") == "WELD-A01" and type(shown("WELD-A01")) is Shown
    assert shown(Text("テスト".encode("cp932"))) == "テスト"
    assert shown("A\x1bc\x9b\u202eB\u2028") == "A\u241bc\\x9b\\u202eB\\u2028"
    assert shown(shown("\x1b")) == shown("\x1b") == "\u241b"  # idempotent
    text = Text(b"\x1b]0;T\x07\xe2\x80\xae", "utf-8")
    assert isinstance(str(text), Shown) and isinstance(text.shown, Shown)
    assert text.text == "\x1b]0;T\x07\u202e" and text.raw == b"\x1b]0;T\x07\xe2\x80\xae"  # exact, for --json


@pytest.mark.parametrize("name", ["A\x9bB.JBI", "A\x85.JBI", "EVIL\u202eIBJ.JBI", "X\u2066Y\u2069.JBI",
                                  "Z\u200b.JBI", "\ufeffBOM.JBI", "L\u2028S.JBI", "JOB\u2024JBI",
                                  "..\u2215x.JBI", "A\u2215B.JBI", "A\uff0fB.JBI"])
def test_the_name_check_refuses_c1_bidi_zero_width_and_separator_look_alikes(name):
    with pytest.raises(InvalidRequest):
        check_file_name(name)
    with pytest.raises(InvalidRequest):
        check_pattern(name.replace(".JBI", "*.JBI"))
    assert check_file_name("テスト-01.JBI") == "テスト-01.JBI"


async def test_unsafe_names_are_refused_both_ways(tmp_path):
    config = SimConfig(motion=False, hostile_text=True, encoding="utf-8")
    async with simulator(config) as sim:
        async with client_for(sim, writes=True, encoding="utf-8") as client:
            listed = await client.list_files("*")
            # From the controller: listed, but never offered; the refusal quotes them escaped.
            hostile_names = set(hostile.FILES)
            assert not hostile_names & set(listed)
            assert len(listed.refused) == len(hostile.FILES)
            assert all(unicodedata.category(c) not in ACTING for r in listed.refused for c in r)
            # To the controller: refused before anything is sent.
            sent_before = sim.counters.received
            for name in hostile.FILES:
                with pytest.raises(InvalidRequest):
                    await client.download(name, tmp_path)
                with pytest.raises(InvalidRequest):
                    await client.delete(name)
            assert sim.counters.received == sent_before
            assert list(tmp_path.iterdir()) == []


def test_print_config_shows_control_characters_as_symbols(tmp_path):
    folder = tmp_path / "hses-tui"
    folder.mkdir()
    (folder / "config.toml").write_text('name = "cell\\u001b]0;PWN\\u0007\\u202e"\nhost = "127.0.0.1"\n')
    env = dict(os.environ, XDG_CONFIG_HOME=str(tmp_path), PYTHONPATH=str(REPO))
    env = {k: v for k, v in env.items() if not k.startswith("HSES_TUI_")}
    out = subprocess.run([sys.executable, "-m", "hses_tui", "--print-config"], env=env, capture_output=True,
                         timeout=60, check=True).stdout
    assert b"\x1b" not in out and b"\x07" not in out and "\u202e".encode() not in out
    assert "cell\u241b]0;PWN\u2407\\u202e".encode() in out


def test_the_simulator_cli_offers_the_hostile_text_mode():
    import argparse

    from hses_tui.sim.cli import add_arguments, config_from

    parser = argparse.ArgumentParser()
    add_arguments(parser)
    assert config_from(parser.parse_args([]))[0].hostile_text is False
    config, _ = config_from(parser.parse_args(["--hostile-text"]))
    assert config.hostile_text and config.encoding == "utf-8"
    assert config_from(parser.parse_args(["--hostile-text", "cp932"]))[0].encoding == "cp932"


@pytest.mark.skipif(sys.platform != "linux", reason="subprocess + pty")
@pytest.mark.parametrize("scenario", [screen.hostile_text_app, screen.hostile_text_app_cp932],
                         ids=["utf-8", "cp932"])
async def test_the_app_under_a_pty_writes_no_control_sequence_of_any_text_field(tmp_path, scenario):
    row = await scenario(tmp_path, Scale.quick())
    assert row.figures["raw"] == {}, row.figures["raw"]
    assert row.figures["fields not drawn"] == [], row.figures
