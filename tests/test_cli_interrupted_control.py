"""A control command interrupted (ctrl-c, SIGTERM) while its answer is awaited says OUTCOME
UNKNOWN, not "nothing partial was left behind" (issue 9 follow-up 2): the command was sent and
the controller applied it; it is never resent. The real command in its own process against the
simulator on 127.0.0.1, whose control answers never leave."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time

import pytest

from hses_tui.sim import SimConfig

from cli_helpers import ThreadedSim


@pytest.mark.parametrize("sig", ["SIGINT", "SIGTERM"])
def test_a_control_command_interrupted_while_awaiting_its_answer_says_outcome_unknown(sig) -> None:
    sim = ThreadedSim(SimConfig(motion=False))
    try:
        sim.state.set_mode("PLAY", remote=True)  # a HOLD from the network needs REMOTE
        original = sim.running._sendto

        def send(port, answer, addr):  # the HOLD answer (service 0x10 | 0x80) never leaves
            if answer[24] != 0x90:
                original(port, answer, addr)

        sim.running._sendto = send
        env = {k: v for k, v in os.environ.items() if not k.startswith("HSES_TUI_")}
        env["HSES_TUI_CONFIG"] = os.devnull
        args = [a if a != "0.3" else "30" for a in sim.args()]  # a long timeout
        process = subprocess.Popen([sys.executable, "-m", "hses_tui", "control", "--allow-control",
                                    "-y", "hold", "on", *args], env=env, stdin=subprocess.DEVNULL,
                                   stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        deadline = time.monotonic() + 30
        while ("hold", True) not in sim.counters.controls:  # condition wait: HOLD was applied
            assert time.monotonic() < deadline and process.poll() is None
            time.sleep(0.01)
        process.send_signal(getattr(signal, sig))
        out, err = process.communicate(timeout=30)
        assert process.returncode == 130 and "Traceback" not in err
        assert ("OUTCOME UNKNOWN: control hold on was sent; check the controller before sending it "
                "again") in err
        assert "nothing partial" not in err and "done" not in out
        assert sim.counters.controls.count(("hold", True)) == 1  # sent once, never resent
        assert sim.state.hold_command
    finally:
        sim.close()
