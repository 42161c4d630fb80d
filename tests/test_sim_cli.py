"""``python -m hses_tui.sim`` (what ``hses-tui sim`` runs): one listening line, serves, stops cleanly."""

from __future__ import annotations

import argparse
import asyncio
import re
import signal
import socket
import sys

import pytest

from hses_tui.protocol import Service, decode_answer, file_request, read_status
from hses_tui.sim.cli import add_arguments, config_from

from sim_helpers import udp_peer

LINE = re.compile(r"^listening robot=127\.0\.0\.1:(\d+) file=127\.0\.0\.1:(\d+)$")


async def _start(*args: str) -> tuple[asyncio.subprocess.Process, int, int]:
    proc = await asyncio.create_subprocess_exec(
        sys.executable, "-m", "hses_tui.sim", "--port", "0", "--file-port", "0", *args,
        stdout=asyncio.subprocess.PIPE, stderr=asyncio.subprocess.PIPE)
    assert proc.stdout is not None
    line = (await asyncio.wait_for(proc.stdout.readline(), 30)).decode().strip()
    match = LINE.match(line)
    assert match, line
    return proc, int(match.group(1)), int(match.group(2))


@pytest.mark.parametrize("sig", [signal.SIGTERM, signal.SIGINT])
async def test_runs_until_signal(sig: signal.Signals) -> None:
    proc, port, file_port = await _start("--no-motion", "--model", "dx100")
    try:
        async with udp_peer(("127.0.0.1", port)) as peer:
            answer = decode_answer(await peer.exchange(read_status().request(1).encode(), timeout=5))
            assert answer.ok and len(answer.data) == 8
        async with udp_peer(("127.0.0.1", file_port)) as peer:
            answer = decode_answer(await peer.exchange(file_request(Service.FILE_LIST, 2, b"*.JBI"), timeout=5))
            assert b"MASTER.JBI" in answer.data
    finally:
        proc.send_signal(sig)
        out, err = await asyncio.wait_for(proc.communicate(), 30)
    assert proc.returncode == 0, err
    assert out == b"" and b"Traceback" not in err  # exactly one line was printed


async def test_port_in_use_is_a_clear_error() -> None:
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as busy:
        busy.bind(("127.0.0.1", 0))
        port = busy.getsockname()[1]
        proc = await asyncio.create_subprocess_exec(
            sys.executable, "-m", "hses_tui.sim", "--port", str(port), "--file-port", "0",
            stdout=asyncio.subprocess.PIPE, stderr=asyncio.subprocess.PIPE)
        out, err = await asyncio.wait_for(proc.communicate(), 30)
    assert proc.returncode == 1 and out == b""
    assert b"cannot listen" in err and b"Traceback" not in err


def test_arguments_build_config_and_faults() -> None:
    parser = argparse.ArgumentParser()
    add_arguments(parser)
    args = parser.parse_args(["--model", "fs100", "--loss", "0.2", "--latency-ms", "15", "--seed", "9", "--demo",
                              "--station-axes", "2", "--hostile"])
    config, faults = config_from(args)
    assert (config.model, config.demo, config.seed, config.station_axes, config.hostile_names) == (
        "fs100", True, 9, 2, True)
    assert (faults.loss, faults.delay_ms, faults.seed) == (0.2, 15.0, 9)
    for bad in (["--loss", "2"], ["--port", "70000"], ["--model", "nx100"], ["--latency-ms", "-1"]):
        with pytest.raises(SystemExit) as info:
            parser.parse_args(bad)
        assert info.value.code == 2


def test_transfer_fault_flags() -> None:
    parser = argparse.ArgumentParser()
    add_arguments(parser)
    config, _ = config_from(parser.parse_args([]))
    assert (config.endless_download, config.endless_list, config.repeated_block) == (
        False, False, "ignore")
    config, _ = config_from(parser.parse_args(["--endless-transfers", "--strict-repeats"]))
    assert (config.endless_download, config.endless_list, config.repeated_block) == (
        True, True, "strict")
