"""Issue 9 items 3 and 4 in the scripting CLI: run in-process through ``main(argv)`` against the
simulator on 127.0.0.1 (its own event loop in a thread), asserting exit codes, stdout / stderr
and the simulator's state."""

from __future__ import annotations

import io
import json
import os
import sys

import pytest

from hses_tui.cli import main
from hses_tui.sim import SimConfig

from test_cli_commands import ThreadedSim


@pytest.fixture(autouse=True)
def no_terminal_stdin(monkeypatch) -> None:
    monkeypatch.setattr(sys, "stdin", io.StringIO(""))


@pytest.fixture(autouse=True)
def no_user_config(tmp_path_factory, monkeypatch) -> None:
    empty = tmp_path_factory.mktemp("config") / "config.toml"
    empty.write_text("", encoding="utf-8")
    monkeypatch.setenv("HSES_TUI_CONFIG", str(empty))
    for name in list(os.environ):
        if name.startswith("HSES_TUI_") and name != "HSES_TUI_CONFIG":
            monkeypatch.delenv(name)


@pytest.fixture
def cli(capsys):
    """cli(config) -> (sim, run); run(argv...) -> (exit code, stdout, stderr)."""
    started: list[ThreadedSim] = []

    def start(config: SimConfig | None = None):
        sim = ThreadedSim(config or SimConfig(motion=False))
        started.append(sim)

        def run(*argv: str) -> tuple[int, str, str]:
            code = main(list(argv) + sim.args())
            out, err = capsys.readouterr()
            assert "Traceback" not in err
            return code, out, err
        return sim, run

    yield start
    for sim in started:
        sim.close()


# -- short answers and raw position types -----------------------------------------------------------

def test_position_from_short_answers_shows_the_axes_sent_and_marks_the_rest(cli) -> None:
    sim, run = cli(SimConfig(motion=False, position_answer_size=44, robots=1))
    sim.state.group("R1").set_pulse([10, 20, 30, 40, 50, 60])
    code, out, _ = run("position", "--json")
    data = json.loads(out)
    assert code == 0
    assert data["pulse"]["axes"] == [10, 20, 30, 40, 50, 60, None, None]
    assert data["pulse"]["received_axes"] == 6
    code, out, _ = run("position")
    assert code == 0 and "60" in out


def test_a_p_variable_shows_its_raw_type_number_beside_the_frame(cli) -> None:
    sim, run = cli()
    sim.state.p[3] = [18, 0, 2, 0, 0, 1000, 2000, 3000, 0, 0, 0, 0, 0]  # a TOOL-frame record
    code, out, _ = run("read", "P003", "--json")
    assert code == 0 and json.loads(out)["P003"]["frame"] == "TOOL" and json.loads(out)["P003"]["type"] == 18
    code, out, _ = run("read", "P003")
    assert code == 0 and "TOOL (type 18)" in out
