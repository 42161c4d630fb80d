"""File transfers on the file port against the simulator: list, get, put, rm, and every way they fail.

Assertions are on bytes: what the simulator stores, what lands on disk, and that nothing partial
is ever left behind.
"""

from __future__ import annotations

import contextlib
import hashlib
import os
import random
import resource
import signal
from pathlib import Path

import pytest
from sim_helpers import running_sim, wait_until

from hses_tui import protocol as P
from hses_tui.client import (ClientConfig, HSESClient, LocalFileError, NotPermitted,
                             OutcomeUnknown, Permissions, TransferError, Unreachable)
from hses_tui.sim import Faults, SimConfig

BIG = bytes(random.Random(7).randrange(256) for _ in range(20_000))  # 42 blocks of 479 bytes
JOB = b"/JOB\r\n//NAME NEWJOB\r\n//POS\r\n///NPOS 0,0,0,0,0,0\r\n//INST\r\nNOP\r\nEND\r\n"


@contextlib.asynccontextmanager
async def connected(config: SimConfig | None = None, faults: Faults | None = None, *,
                    writes=False, **client_kw):
    async with running_sim(config or SimConfig(motion=False), faults) as sim:
        host, port = sim.robot_address
        _, file_port = sim.file_address
        kw = {"timeout": 0.2, "file_timeout": 0.2, "retries": 2, **client_kw}
        client = HSESClient(ClientConfig(host, robot_port=port, file_port=file_port, **kw),
                            Permissions(writes=writes))
        async with client:
            yield sim, client


def leftovers(folder: Path) -> list[str]:
    return sorted(p.name for p in folder.iterdir())


async def test_list_matches_the_store() -> None:
    async with connected() as (sim, client):
        names = await client.list_files("*.JBI")
        expected = [n for n in sim.state.files.names() if n.upper().endswith(".JBI")]
        assert list(names) == expected and names.refused == ()
        assert all(n.upper().endswith(".DAT") for n in await client.list_files("*.DAT"))


async def test_hostile_names_from_the_controller_are_refused() -> None:
    async with connected(SimConfig(motion=False, hostile_names=True)) as (sim, client):
        names = await client.list_files("*.*")
        for name in names:
            assert P.check_file_name(name) == name
            assert "/" not in name and "\\" not in name and ".." not in name
        assert len(names.refused) == 7  # every hostile name the simulator seeds
        assert any("etc" in r for r in names.refused)
        assert "MASTER.JBI" in names  # the good ones still come through


async def test_download_into_a_folder_and_to_a_file_path(tmp_path: Path) -> None:
    async with connected() as (sim, client):
        sim.state.files.put("BIG.DAT", BIG)
        seen: list[tuple[int, int | None]] = []
        path = await client.download("BIG.DAT", tmp_path, progress=lambda d, t: seen.append((d, t)))
        assert path == tmp_path / "BIG.DAT" and path.read_bytes() == BIG
        assert seen[-1] == (len(BIG), len(BIG)) and len(seen) == 42
        assert [d for d, _ in seen] == sorted(d for d, _ in seen)
        other = await client.download("MASTER.JBI", tmp_path / "copy.jbi")
        assert other.read_bytes() == sim.state.files.get("MASTER.JBI")
        assert leftovers(tmp_path) == ["BIG.DAT", "copy.jbi"]


async def test_existing_file_is_never_clobbered_without_overwrite(tmp_path: Path) -> None:
    async with connected() as (sim, client):
        target = tmp_path / "MASTER.JBI"
        target.write_bytes(b"precious local edit")
        received = sim.counters.received
        with pytest.raises(LocalFileError, match="already exists"):
            await client.download("MASTER.JBI", tmp_path)
        assert target.read_bytes() == b"precious local edit"
        assert sim.counters.received == received  # refused before asking the controller
        await client.download("MASTER.JBI", tmp_path, overwrite=True)
        assert target.read_bytes() == sim.state.files.get("MASTER.JBI")
        assert leftovers(tmp_path) == ["MASTER.JBI"]


async def test_missing_file_is_the_controllers_error_and_leaves_nothing(tmp_path: Path) -> None:
    async with connected() as (sim, client):
        with pytest.raises(P.ControllerError) as caught:
            await client.download("NOSUCH.JBI", tmp_path)
        assert caught.value.code == 0xE2B3
        assert leftovers(tmp_path) == []


async def test_transfer_cut_mid_way_leaves_no_partial_file(tmp_path: Path) -> None:
    async with connected(file_timeout=0.05) as (sim, client):
        sim.state.files.put("BIG.DAT", BIG)

        def cut(done: int, total: int | None) -> None:
            if done >= 5 * 479:
                sim.faults.file_port_silent = True

        with pytest.raises(TransferError, match="stopped sending"):
            await client.download("BIG.DAT", tmp_path, progress=cut)
        assert leftovers(tmp_path) == []


async def test_unwritable_destination_is_a_clear_local_error(tmp_path: Path) -> None:
    async with connected() as (sim, client):
        not_a_folder = tmp_path / "file"
        not_a_folder.write_bytes(b"x")
        with pytest.raises(LocalFileError):
            await client.download("MASTER.JBI", not_a_folder / "MASTER.JBI")
        with pytest.raises(LocalFileError, match="does not exist"):
            await client.download("MASTER.JBI", tmp_path / "missing" / "MASTER.JBI")
        assert leftovers(tmp_path) == ["file"]


async def test_full_disk_leaves_nothing_behind(tmp_path: Path) -> None:
    # A file-size limit makes the write fail like a full disk would (EFBIG instead of ENOSPC).
    async with connected() as (sim, client):
        sim.state.files.put("BIG.DAT", BIG)
        soft, hard = resource.getrlimit(resource.RLIMIT_FSIZE)
        previous = signal.signal(signal.SIGXFSZ, signal.SIG_IGN)
        resource.setrlimit(resource.RLIMIT_FSIZE, (4096, hard))
        try:
            with pytest.raises(LocalFileError, match="not enough space"):
                await client.download("BIG.DAT", tmp_path)
        finally:
            resource.setrlimit(resource.RLIMIT_FSIZE, (soft, hard))
            signal.signal(signal.SIGXFSZ, previous)
        assert leftovers(tmp_path) == []


async def test_upload_then_delete(tmp_path: Path) -> None:
    async with connected(writes=True) as (sim, client):
        source = tmp_path / "NEWJOB.JBI"
        source.write_bytes(JOB)
        seen: list[tuple[int, int | None]] = []
        assert await client.upload(source, progress=lambda d, t: seen.append((d, t))) == "NEWJOB.JBI"
        assert sim.state.files.get("NEWJOB.JBI") == JOB
        assert seen[-1] == (len(JOB), len(JOB))
        big = tmp_path / "BIG.DAT"
        big.write_bytes(BIG)
        await client.upload(big, name="COPY.DAT")
        assert sim.state.files.get("COPY.DAT") == BIG
        await client.delete("NEWJOB.JBI")
        assert "NEWJOB.JBI" not in sim.state.files
        assert ("delete", "NEWJOB.JBI") in sim.counters.files
        with pytest.raises(P.ControllerError) as caught:
            await client.delete("NEWJOB.JBI")
        assert caught.value.code == 0xE2B3


async def test_invalid_job_is_refused_by_the_controller(tmp_path: Path) -> None:
    async with connected(writes=True) as (sim, client):
        source = tmp_path / "BROKEN.JBI"
        source.write_bytes(b"not a job at all")
        with pytest.raises(P.ControllerError) as caught:
            await client.upload(source)
        assert caught.value.code in (0x5130, 0x5170)
        assert "BROKEN.JBI" not in sim.state.files


async def test_upload_source_missing_or_unarmed_sends_nothing(tmp_path: Path) -> None:
    async with connected(writes=False) as (sim, client):
        source = tmp_path / "NEWJOB.JBI"
        source.write_bytes(JOB)
        with pytest.raises(NotPermitted):
            await client.upload(source)
        with pytest.raises(NotPermitted):
            await client.delete("MASTER.JBI")
        client.permissions.writes = True
        with pytest.raises(LocalFileError, match="cannot read"):
            await client.upload(tmp_path / "GONE.JBI")
        with pytest.raises(P.InvalidRequest):
            await client.upload(source, name="../evil.JBI")
        assert client.stats.sent == 0 and sim.counters.received == 0


async def test_upload_stalled_mid_way_is_not_restarted(tmp_path: Path) -> None:
    async with connected(writes=True, file_timeout=0.05) as (sim, client):
        source = tmp_path / "BIG.DAT"
        source.write_bytes(BIG)

        def cut(done: int, total: int | None) -> None:
            if done >= 3 * 479:
                sim.faults.file_port_silent = True

        with pytest.raises(TransferError) as caught:
            await client.upload(source, progress=cut)
        assert not caught.value.outcome_unknown and "not stored" in str(caught.value)
        assert "BIG.DAT" not in sim.state.files
        drops = sim.faults.stats["silent_drop"]
        assert drops == 1 + client.config.block_retries  # one block, repeated; never a new request


async def test_delete_without_answer_is_outcome_unknown() -> None:
    async with connected(None, Faults(file_port_silent=True), writes=True, file_timeout=0.05) as (sim, client):
        with pytest.raises(OutcomeUnknown, match="may or may not have been deleted"):
            await client.delete("MASTER.JBI")
        assert sim.faults.stats["silent_drop"] == 1


async def test_silent_file_port_is_unreachable_for_listing() -> None:
    async with connected(None, Faults(file_port_silent=True), file_timeout=0.05) as (sim, client):
        with pytest.raises(Unreachable):
            await client.list_files()
        assert sim.faults.stats["silent_drop"] == 3  # a list is a read: restarted with new ids


@pytest.mark.parametrize("seed", [1, 2, 3])
async def test_download_and_upload_under_loss(tmp_path: Path, seed: int) -> None:
    faults = Faults(loss=0.25, duplicate=0.1, reorder=0.1, seed=seed)
    async with connected(faults=faults, writes=True, file_timeout=0.05, retries=4,
                         block_retries=12) as (sim, client):
        sim.state.files.put("BIG.DAT", BIG)
        try:
            path = await client.download("BIG.DAT", tmp_path)
        except (TransferError, Unreachable):
            assert leftovers(tmp_path) == []
        else:
            assert hashlib.sha256(path.read_bytes()).digest() == hashlib.sha256(BIG).digest()
            assert leftovers(tmp_path) == ["BIG.DAT"]
        source = tmp_path / "UP.DAT"
        source.write_bytes(BIG[:5000])
        try:
            await client.upload(source)
        except TransferError as exc:
            stored = sim.state.files.get("UP.DAT")
            assert stored is None or (exc.outcome_unknown and stored == BIG[:5000])
        else:
            assert sim.state.files.get("UP.DAT") == BIG[:5000]
            assert sim.counters.files.count(("load", "UP.DAT")) == 1


async def test_controller_restart_mid_download_and_mid_upload(tmp_path: Path) -> None:
    import asyncio

    async with connected(writes=True, file_timeout=0.05) as (sim, client):
        sim.state.files.put("BIG.DAT", BIG)
        restarts: list[asyncio.Task] = []

        def restart_once(done: int, total: int | None) -> None:
            if done >= 10 * 479 and not restarts:
                restarts.append(asyncio.ensure_future(sim.restart(silent_for=0.1)))

        with pytest.raises(TransferError):
            await client.download("BIG.DAT", tmp_path, progress=restart_once)
        await restarts.pop()
        assert leftovers(tmp_path) == []
        source = tmp_path / "UP.DAT"
        source.write_bytes(BIG)
        with pytest.raises(TransferError) as caught:
            await client.upload(source, progress=restart_once)
        await restarts.pop()
        assert not caught.value.outcome_unknown and "UP.DAT" not in sim.state.files
        # and the link is usable again without reopening the client
        assert (await client.read_file("MASTER.JBI")) == sim.state.files.get("MASTER.JBI")


async def test_closing_the_client_ends_a_transfer_at_once(tmp_path: Path) -> None:
    import asyncio

    async with connected(None, Faults(file_port_silent=True), file_timeout=30) as (sim, client):
        task = asyncio.ensure_future(client.download("MASTER.JBI", tmp_path))
        await wait_until(lambda: client._file._in_flight)
        await client.close()
        with pytest.raises(Unreachable, match="closed"):
            await task  # not after the 30 s block timeout
        assert leftovers(tmp_path) == []


@pytest.mark.parametrize("no_match", ["empty", "error"])
async def test_a_pattern_without_matches_is_an_empty_list(no_match: str) -> None:
    async with connected(SimConfig(motion=False, no_match=no_match)) as (sim, client):
        names = await client.list_files("*.XYZ")
        assert list(names) == [] and names.refused == ()


async def test_cmos_batch_backup(tmp_path: Path) -> None:
    config = SimConfig(motion=False, cmos_backup_size=30_000, seed=4)
    async with connected(config) as (sim, client):
        path = await client.download_cmos_backup(tmp_path)
        assert path == tmp_path / "CMOSBK.BIN"
        assert path.read_bytes() == random.Random(4).randbytes(30_000)
        with pytest.raises(LocalFileError, match="already exists"):
            await client.download_cmos_backup(tmp_path)
        assert leftovers(tmp_path) == ["CMOSBK.BIN"]


async def test_cmos_backup_is_requested_once(tmp_path: Path) -> None:
    async with connected(None, Faults(file_port_silent=True), retries=3) as (sim, client):
        with pytest.raises(Unreachable, match="1 attempt"):
            await client.download_cmos_backup(tmp_path, first_block_timeout=0.1)
        assert sim.faults.stats["silent_drop"] == 1 and leftovers(tmp_path) == []


async def test_the_files_module_is_a_plain_global_once_imported() -> None:
    # client.py's ``_files`` stands in for the files module until first used (``status`` never
    # loads it), then is the module itself: no ``Later.__getattr__`` call per transfer.
    from hses_tui.client import _aio, client as client_module, files

    namespace: dict = {}
    namespace["later"] = later = _aio.Later("json", namespace, "later")
    assert later.dumps([1]) == "[1]" and namespace["later"].__name__ == "json"
    async with connected() as (sim, client):
        assert await client.read_file("MASTER.JBI") == sim.state.files.get("MASTER.JBI")
    assert client_module._files is files
