"""The transfers' cheap packet paths send the bytes the codec's builders make (benchmark 4's work).

A download ACKs each block with its transfer's first ACK repacked around the block number, an
upload builds its blocks without protocol.split_blocks' pairs, and file_request packs directly:
each compared here, byte for byte, with the codec's general builders, on real transfers against
the simulator (the datagrams as the client's file channel sent them) and over random inputs.
"""

from __future__ import annotations

import asyncio
import random
from pathlib import Path

from hypothesis import given, strategies as st

from hses_tui.client import ClientConfig, HSESClient, Permissions
from hses_tui.client.blocking import BlockingClient, run
from hses_tui.protocol import (LAST_BLOCK, Division, RequestPacket, Service, file_ack, file_data,
                               file_request, split_blocks)
from hses_tui.protocol.files import FILE_SERVICES

from sim_helpers import running_sim

SAVE, LOAD = Service.FILE_SAVE, Service.FILE_LOAD


@given(st.sampled_from(FILE_SERVICES), st.integers(0, 255), st.binary(max_size=479))
def test_file_request_is_the_request_packet(service: Service, request_id: int, data: bytes) -> None:
    assert file_request(service, request_id, data) == RequestPacket(
        Division.FILE, request_id, 0, 0, 0, service, data).encode()


def _expected_upload(request_id: int, name: bytes, data: bytes) -> list[bytes]:
    return [file_request(LOAD, request_id, name)] + [
        file_data(LOAD, request_id, block & ~LAST_BLOCK, chunk, bool(block & LAST_BLOCK))
        for block, chunk in split_blocks(data)]


def _check_download(sent: list[bytes], request_id: int, name: bytes, blocks: int) -> None:
    assert sent[0] == file_request(SAVE, request_id, name)
    acks = [file_ack(SAVE, request_id, n | (LAST_BLOCK if n == blocks else 0))
            for n in range(1, blocks + 1)]
    assert sent[1:] == acks


async def test_the_asyncio_clients_acks_and_blocks_are_the_codecs(tmp_path: Path) -> None:
    content = random.Random(5).randbytes(479 * 6 + 17)
    async with running_sim() as sim:
        sim.state.files.put("SEVEN.DAT", content)
        config = ClientConfig("127.0.0.1", robot_port=sim.robot_address[1],
                              file_port=sim.file_address[1])
        async with HSESClient(config, Permissions(writes=True)) as client:
            sent: list[bytes] = []
            client._file.on_send = sent.append
            for size in (0, 1, 479, 480, len(content)):
                sim.state.files.put("SOME.DAT", content[:size] or b"x")
                sent.clear()
                assert await client.read_file("SOME.DAT") == (content[:size] or b"x")
                _check_download(sent, sent[0][11], b"SOME.DAT", max(1, -(-size // 479)))
                source = tmp_path / "UP.DAT"
                source.write_bytes(content[:size])
                sent.clear()
                await client.upload(source)
                assert sent == _expected_upload(sent[0][11], b"UP.DAT", content[:size])
                assert sim.state.files.get("UP.DAT") == content[:size]


async def test_the_blocking_drivers_acks_and_blocks_are_the_codecs(tmp_path: Path) -> None:
    content = random.Random(6).randbytes(479 * 4 + 3)
    source = tmp_path / "UP.DAT"
    source.write_bytes(content)
    async with running_sim() as sim:
        sim.state.files.put("FIVE.DAT", content)
        config = ClientConfig("127.0.0.1", robot_port=sim.robot_address[1],
                              file_port=sim.file_address[1])

        def transfers(client: BlockingClient) -> tuple[list[bytes], list[bytes]]:
            sent: list[bytes] = []
            client._file.on_send = sent.append
            assert run(client.read_file("FIVE.DAT")) == content
            downloaded = list(sent)
            sent.clear()
            run(client.upload(source))
            return downloaded, sent

        with BlockingClient(config, Permissions(writes=True)) as client:
            downloaded, uploaded = await asyncio.to_thread(transfers, client)
        _check_download(downloaded, downloaded[0][11], b"FIVE.DAT", 5)
        assert uploaded == _expected_upload(uploaded[0][11], b"UP.DAT", content)
        assert sim.state.files.get("UP.DAT") == content


async def test_a_finished_transfer_leaves_no_cycle_for_the_collector(tmp_path: Path) -> None:
    """Each transfer's objects go when it ends (reference counting), not at the collector's next
    pass: a cycle per file (the transfer and its timer) made collections part of every small
    file's cost (benchmark 4)."""
    import gc

    from hses_tui.client.blocks import Download, Upload

    source = tmp_path / "UP.DAT"
    source.write_bytes(b"x" * 1000)

    def alive() -> int:
        return sum(1 for o in gc.get_objects() if type(o) in (Download, Upload))

    async with running_sim() as sim:
        config = ClientConfig("127.0.0.1", robot_port=sim.robot_address[1],
                              file_port=sim.file_address[1])

        def transfers(client: BlockingClient) -> int:
            for _ in range(5):
                run(client.read_file("MASTER.JBI"))
                run(client.upload(source))
            return alive()

        gc.collect()
        gc.disable()
        try:
            with BlockingClient(config, Permissions(writes=True)) as client:
                left = await asyncio.to_thread(transfers, client)
            async with HSESClient(config, Permissions(writes=True)) as aclient:
                for _ in range(5):
                    await aclient.read_file("MASTER.JBI")
                    await aclient.upload(source)
                left_async = alive() - left  # the blocking client's last one is still there
        finally:
            gc.enable()
    assert left <= 1  # the last one's cancelled timer may still hold it until the next wait
    assert left_async <= 1


def _refused_everywhere(name: str, bad) -> str | None:
    """protocol.files._refused_character without its ASCII shortcut: every pattern searched."""
    from hses_tui.protocol.files import _LOOK_ALIKES
    from hses_tui.protocol.text import unsafe_character

    found = bad.search(name) or _LOOK_ALIKES.search(name)
    return found.group() if found else unsafe_character(name)


@given(st.one_of(st.text(max_size=40), st.text(st.characters(max_codepoint=127), max_size=40)))
def test_the_name_checks_ascii_shortcut_refuses_what_the_full_check_refuses(name: str) -> None:
    from hses_tui.protocol.files import _BAD_NAME, _BAD_PATTERN, _refused_character

    for bad in (_BAD_NAME, _BAD_PATTERN):
        assert _refused_character(name, bad) == _refused_everywhere(name, bad)
