"""The name files over real UDP: what the simulator serves for every model parses, is cached, and
where the controller cannot give a file the names come from the cache, then the local file, then
nowhere (the bare address). Nothing here writes to the controller."""

from __future__ import annotations

import contextlib
from pathlib import Path

import pytest
from sim_helpers import running_sim

from hses_tui.client import ClientConfig, HSESClient
from hses_tui.context import ControllerFiles, Signal, cached_job, cached_names, load_job, load_names
from hses_tui.protocol import Address, VarType
from hses_tui.sim import MODELS, SimConfig


@contextlib.asynccontextmanager
async def connected(config: SimConfig | None = None):
    async with running_sim(config or SimConfig(motion=False)) as sim:
        host, port = sim.robot_address
        config = ClientConfig(host, robot_port=port, file_port=sim.file_address[1], timeout=0.2,
                              file_timeout=0.2, retries=1)
        async with HSESClient(config) as client:
            yield sim, client


def cache_of(tmp_path: Path, client: HSESClient) -> ControllerFiles:
    return ControllerFiles.of(client.config.host, client.config.robot_port, tmp_path / "cache")


@pytest.mark.parametrize("model", sorted(MODELS))
async def test_every_model_serves_name_files_that_parse(model: str, tmp_path: Path) -> None:
    async with connected(SimConfig(model=model, motion=False)) as (sim, client):
        cache = cache_of(tmp_path, client)
        report = await load_names(client, cache)
        assert [(f.file, f.source, f.warnings) for f in report.files] == [
            ("IONAME.DAT", "controller", []), ("EXIONAME.DAT", "controller", []),
            ("VARNAME.DAT", "controller", [])]
        assert report.fresh and sim.counters.writes == []
        names = report.names
        assert names.lookup("work present") == Signal(10) and names.name_of(Signal(13)) == "ワーク検出"
        assert names.name_of(Signal(14)) == "ｸﾗﾝﾌﾟ開"  # half-width katakana, Shift-JIS on the wire
        assert names.lookup("CLAMP") == Signal(10010) and names.lookup("EXT START") == Signal(20010)
        assert names.lookup("RUN LAMP") == Signal(30010)
        assert names.label(Address(VarType.B, 10)) == "B010 PART_COUNT"
        assert names.lookup("品番") == Address(VarType.S, 1)
        assert names.lookup("track_home") == Address(VarType.BP, 0)
        # what was parsed is exactly what the controller holds, cached byte for byte
        for outcome in report.files:
            assert cache.get(outcome.file).data == sim.state.files.get(outcome.file)


async def test_a_changed_file_is_seen_by_its_content(tmp_path: Path) -> None:
    async with connected() as (sim, client):
        cache = cache_of(tmp_path, client)
        first = await load_names(client, cache)
        assert not first.changed  # nothing cached before: new, not changed
        assert first.names.lookup("NEW_NAME") is None
        data = sim.state.files.get("VARNAME.DAT").replace(b"\r\n12  0,0,\r\n", b"\r\n12  0,0,NEW_NAME\r\n", 1)
        sim.state.files.put("VARNAME.DAT", data)
        second = await load_names(client, cache)
        assert [f.changed for f in second.files] == [False, False, True]
        assert second.names.lookup("new_name") == Address(VarType.B, 12)
        assert cache.get("VARNAME.DAT").data == data


async def test_silent_file_port_falls_back_to_the_cache_marked_as_such(tmp_path: Path) -> None:
    async with connected() as (sim, client):
        cache = cache_of(tmp_path, client)
        await load_names(client, cache)
        sim.faults.file_port_silent = True
        report = await load_names(client, cache)
        assert [f.source for f in report.files] == ["cache"] * 3
        assert not report.fresh and all(not f.confirmed for f in report.files)
        assert all("the file list failed" in f.detail for f in report.files)
        assert report.names.label(Address(VarType.B, 10)) == "B010 PART_COUNT"
        assert "cache" in report.summary()


async def test_missing_files_come_from_the_local_file_then_nowhere(tmp_path: Path) -> None:
    local = tmp_path / "backup"
    local.mkdir()
    (local / "varname.dat").write_bytes("///B\r\n10  0,0,LOCAL_COUNT\r\n".encode("cp932"))
    async with connected() as (sim, client):
        cache = cache_of(tmp_path, client)
        await load_names(client, cache)  # a cached copy exists, but the controller's word wins
        sim.state.files.delete("VARNAME.DAT")
        sim.state.files.delete("EXIONAME.DAT")
        report = await load_names(client, cache, local)
        by_file = {f.file: f for f in report.files}
        assert by_file["IONAME.DAT"].source == "controller"
        assert by_file["VARNAME.DAT"].source == "local" and by_file["VARNAME.DAT"].confirmed
        assert by_file["EXIONAME.DAT"].source == "none" and report.fresh
        assert report.names.label(Address(VarType.B, 10)) == "B010 LOCAL_COUNT"
        assert report.names.name_of(Signal(20010)) is None  # bare address
        bare = await load_names(client, cache, None)
        assert bare.names.label(Address(VarType.B, 10)) == "B010"


async def test_a_listed_file_that_cannot_be_read_uses_the_cache(tmp_path: Path) -> None:
    async with connected() as (sim, client):
        cache = cache_of(tmp_path, client)
        await load_names(client, cache)
        sim.state.files.put("VARNAME.DAT", b"")  # listed, but a save is refused (E29C, users.md P8)
        report = await load_names(client, cache)
        varname = report.files[2]
        assert varname.source == "cache" and "download failed" in varname.detail
        assert not varname.confirmed and report.names.lookup("PART_COUNT") == Address(VarType.B, 10)


async def test_a_single_local_file_holds_every_section(tmp_path: Path) -> None:
    local = tmp_path / "names.dat"
    local.write_bytes("//IN\r\nローカル\r\n///D\r\n0  0,0,LOCAL_D\r\n".encode("cp932"))
    report = cached_names(None, local)
    assert report.names.name_of(Signal(10)) == "ローカル"
    assert report.names.lookup("local_d") == Address(VarType.D, 0)
    assert {f.source for f in report.files} == {"local"} and not report.fresh


def test_a_damaged_cache_is_not_trusted(tmp_path: Path) -> None:
    cache = ControllerFiles("cell", tmp_path)
    cache.put("VARNAME.DAT", b"///B\r\n0  0,0,A\r\n")
    assert cache.get("varname.dat").data.endswith(b"A\r\n")
    (tmp_path / "cell" / "VARNAME.DAT").write_bytes(b"///B\r\n0  0,0,EDITED\r\n")
    assert cache.get("VARNAME.DAT") is None
    assert cached_names(cache).files[2].source == "none"


async def test_the_executing_job_around_its_line(tmp_path: Path) -> None:
    async with connected(SimConfig(motion=False, demo=True)) as (sim, client):
        cache = cache_of(tmp_path, client)
        info = await client.read_job()
        assert cached_job(cache, info.name.text) is None
        job, outcome = await load_job(client, cache, info.name.text)  # MASTER: calls HOME, WELD-A01..
        assert outcome.source == "controller" and job.warnings == [] and job.name == "MASTER"
        assert job.line(0).text == "NOP" and job.line(info.line).text == "CALL JOB:HOME"
        assert job.calls == ["HOME", *(f"WELD-A{n:02d}" for n in range(1, 6))]
        assert cached_job(cache, "master").lines == job.lines
        sim.faults.file_port_silent = True
        again, outcome = await load_job(client, cache, "MASTER.JBI")
        assert outcome.source == "cache" and again.lines == job.lines
        missing, outcome = await load_job(client, cache, "NEVER")
        assert missing is None and outcome.source == "none"
