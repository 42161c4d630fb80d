"""One controller given as ``--host H:PORT`` (as the fleet view and the exporter take it)."""

from __future__ import annotations

import json

from cli_helpers import ThreadedSim

from hses_tui.cli import main
from hses_tui.sim import SimConfig


def test_one_host_with_its_port_reaches_that_port(capsys, monkeypatch, tmp_path) -> None:
    (tmp_path / "config.toml").write_text("", encoding="utf-8")
    monkeypatch.setenv("HSES_TUI_CONFIG", str(tmp_path / "config.toml"))
    sim = ThreadedSim(SimConfig(motion=False))
    try:
        sim.state.set_variable("D", 7, 424242)
        robot, files = sim.running.robot_address[1], sim.running.file_address[1]
        code = main(["--host", f"127.0.0.1:{robot}", "--file-port", str(files), "--timeout", "0.3",
                     "read", "D007", "--json", "--no-names"])
        out, err = capsys.readouterr()
        assert code == 0, err
        assert "424242" in out and json.loads(out), out
        # An explicit --port wins over the one after the colon (here a port nobody answers on).
        code = main(["--port", str(robot), "--host", "127.0.0.1:9", "--file-port", str(files),
                     "--timeout", "0.3", "read", "D007", "--json", "--no-names"])
        out, err = capsys.readouterr()
        assert code == 0, err
    finally:
        sim.close()
