"""File port (10041): an answer with a status byte PROTOCOL.md §3.1 does not define is an answer
(issue 9 follow-up 1), never "no answer" and never a refusal. A load (upload) or a delete says
"answered with unknown status 0xNN: outcome unknown" and is not resent; a save (download) or a
list is a protocol error naming the byte; nothing partial is left on disk. Real UDP on loopback
against the simulator's ``file_answer_status`` option; the CLI in-process through main()."""

from __future__ import annotations

import io
import os
import sys

import pytest
from sim_helpers import running_sim

from hses_tui.cli import main
from hses_tui.client import ClientConfig, HSESClient, OutcomeUnknown, Permissions, TransferError
from hses_tui.protocol import ControllerError, ProtocolError, UnknownStatus
from hses_tui.sim import SimConfig

from test_cli_commands import ThreadedSim

STATUS = 0x42
JOB = b"/JOB\r\n//NAME BIG\r\n" + b"".join(b"MOVJ VJ=10.00\r\n" for _ in range(90)) + b"NOP\r\nEND\r\n"


def _config(on: str = "every", **more) -> SimConfig:
    return SimConfig(motion=False, file_answer_status=STATUS, file_answer_status_on=on,
                     load_needs_teach=False, **more)


def _client(sim) -> HSESClient:
    host, port = sim.robot_address
    _, file_port = sim.file_address
    return HSESClient(ClientConfig(host=host, robot_port=port, file_port=file_port, timeout=0.3,
                                   file_timeout=0.3, retries=1, retry_delay=0.0),
                      permissions=Permissions(writes=True))


def _file_requests(sim) -> int:
    return sim.counters.received  # nothing polls: every datagram the simulator got is ours


async def test_a_delete_answered_with_an_unknown_status_is_outcome_unknown_and_sent_once() -> None:
    async with running_sim(_config()) as sim:
        assert "MASTER.JBI" in sim.state.files
        async with _client(sim) as client:
            with pytest.raises(OutcomeUnknown) as caught:
                await client.delete("MASTER.JBI")
        text = str(caught.value)
        assert "delete MASTER.JBI: answered with unknown status 0x42: outcome unknown" in text
        assert "no answer" not in text and not isinstance(caught.value, ControllerError)
        assert isinstance(caught.value.__context__, UnknownStatus)  # the app's words: "answered with"
        assert sim.counters.files == [("delete", "MASTER.JBI")] and _file_requests(sim) == 1
        assert "MASTER.JBI" not in sim.state.files  # it was applied: calling it refused would lie


@pytest.mark.parametrize("on", ["every", "last"])
async def test_an_upload_answered_with_an_unknown_status_is_outcome_unknown_never_resent(on, tmp_path) -> None:
    source = tmp_path / "BIG.JBI"
    source.write_bytes(JOB)
    blocks = -(-len(JOB) // 479)
    assert blocks >= 3
    async with running_sim(_config(on)) as sim:
        async with _client(sim) as client:
            with pytest.raises(TransferError) as caught:
                await client.upload(source)
        text = str(caught.value)
        assert caught.value.outcome_unknown and "no answer" not in text
        assert "upload BIG.JBI: answered with unknown status 0x42: outcome unknown" in text
        if on == "every":  # the load request's own answer: no data block was sent
            assert "the last block was not sent" in text and _file_requests(sim) == 1
            assert "BIG.JBI" not in sim.state.files
        else:  # the last block's ACK: stored, and the last block was not sent again
            assert "may or may not have stored the file" in text
            assert _file_requests(sim) == 1 + blocks
            assert sim.counters.files == [("load", "BIG.JBI")] and sim.state.files.get("BIG.JBI") == JOB


@pytest.mark.parametrize("on", ["every", "last"])
async def test_a_download_answered_with_an_unknown_status_is_a_protocol_error_and_saves_nothing(on, tmp_path) -> None:
    async with running_sim(_config(on)) as sim:
        sim.state.files.put("BIG.JBI", JOB)  # several blocks: "last" spoils only the final one
        async with _client(sim) as client:
            with pytest.raises(ProtocolError) as caught:
                await client.download("BIG.JBI", tmp_path, None)
            assert "download BIG.JBI: answered with unknown status 0x42" in str(caught.value)
            assert isinstance(caught.value, UnknownStatus) and caught.value.status == STATUS
            with pytest.raises(ProtocolError) as listing:
                await client.list_files("*.JBI")
            assert "list *.JBI: answered with unknown status 0x42" in str(listing.value)
        assert list(tmp_path.iterdir()) == []  # nothing partial, no temporary file


@pytest.fixture
def cli(monkeypatch, capsys, tmp_path):
    monkeypatch.setattr(sys, "stdin", io.StringIO(""))
    monkeypatch.setenv("HSES_TUI_CONFIG", os.devnull)
    for name in list(os.environ):
        if name.startswith("HSES_TUI_") and name != "HSES_TUI_CONFIG":
            monkeypatch.delenv(name)
    sim = ThreadedSim(_config())

    def run(*argv: str) -> tuple[int, str, str]:
        code = main(list(argv) + sim.args())
        out, err = capsys.readouterr()
        assert "Traceback" not in err
        return code, out, err

    yield sim, run
    sim.close()


def test_the_cli_says_outcome_unknown_for_rm_and_names_the_byte_for_get(cli, tmp_path) -> None:
    sim, run = cli
    code, _, err = run("files", "rm", "MASTER.JBI", "--allow-writes", "-y")
    assert code == 3 and "OUTCOME UNKNOWN: delete MASTER.JBI: answered with unknown status 0x42" in err
    assert "no answer" not in err and "refused" not in err
    assert "MASTER.JBI" not in sim.state.files
    source = tmp_path / "BIG.JBI"
    source.write_bytes(JOB)
    code, _, err = run("files", "put", str(source), "--allow-writes", "-y")
    assert code == 3 and "OUTCOME UNKNOWN: upload BIG.JBI: answered with unknown status 0x42" in err
    sim.state.files.put("BIG.JBI", JOB)
    downloads = tmp_path / "downloads"
    downloads.mkdir()
    code, _, err = run("files", "get", "BIG.JBI", str(downloads) + "/")
    assert code == 3 and "unknown status 0x42" in err and "no answer" not in err
    assert list(downloads.iterdir()) == []
