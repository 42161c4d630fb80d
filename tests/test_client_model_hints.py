"""A refusal's hint names the signal numbers of the controller's own model once the client knows it
(issue 9 follow-up 3): CMD REMOTE SEL is #82015 on DX100/FS100 and #87015 on the YRC1000 tables
(PROTOCOL.md §8), and before detect() the hint names both. The robot port (0x2100), the file port
(0xE2B2: a delete and an upload) and the session the app runs on, over loopback UDP."""

from __future__ import annotations

import asyncio

import pytest
from sim_helpers import running_sim, wait_until

from hses_tui.client import ClientConfig, HSESClient, Permissions
from hses_tui.protocol import ControllerError
from hses_tui.session import ControllerSession
from hses_tui.sim import SimConfig

OWN = {"yrc1000": "#87015", "fs100": "#82015"}
OTHER = {"yrc1000": "#82015", "fs100": "#87015"}


def _client(sim) -> HSESClient:
    host, port = sim.robot_address
    _, file_port = sim.file_address
    return HSESClient(ClientConfig(host=host, robot_port=port, file_port=file_port, timeout=0.5,
                                   file_timeout=0.5, retries=1, retry_delay=0.0),
                      permissions=Permissions(writes=True, control=True))


@pytest.mark.parametrize("model", ["yrc1000", "fs100"])
async def test_a_remote_refusal_names_the_detected_models_signal_only(model: str) -> None:
    async with running_sim(SimConfig(motion=False, model=model)) as sim:
        sim.state.set_mode("PLAY", remote=False)  # command remote off: HOLD gives 0x2100
        async with _client(sim) as client:
            with pytest.raises(ControllerError) as unknown:
                await client.set_hold(True)
            assert unknown.value.code == 0x2100
            assert "#82015" in str(unknown.value) and "#87015" in str(unknown.value)  # not known yet
            await client.detect()
            with pytest.raises(ControllerError) as known:
                await client.set_hold(True)
            assert OWN[model] in str(known.value) and OWN[model] in known.value.hint
            assert OTHER[model] not in str(known.value) and OTHER[model] not in known.value.hint
        assert not sim.state.hold_command


@pytest.mark.parametrize("model", ["yrc1000", "fs100"])
async def test_a_file_refusal_names_the_detected_models_signal_only(model: str, tmp_path) -> None:
    config = SimConfig(motion=False, model=model, files_need_remote=True, load_needs_teach=False)
    async with running_sim(config) as sim:
        sim.state.set_mode("PLAY", remote=False)  # file control with remote off: 0x1F + E2B2
        source = tmp_path / "NEW.JBI"
        source.write_bytes(b"/JOB\r\n//NAME NEW\r\nNOP\r\nEND\r\n")
        async with _client(sim) as client:
            await client.detect()
            for attempt in (lambda: client.delete("MASTER.JBI"), lambda: client.upload(source)):
                with pytest.raises(ControllerError) as refused:
                    await attempt()
                assert refused.value.code == 0xE2B2
                assert OWN[model] in str(refused.value) and OTHER[model] not in str(refused.value)
        assert sim.counters.files == []


async def test_the_apps_session_says_the_detected_models_signal_only() -> None:
    async with running_sim(SimConfig(motion=False, model="fs100")) as sim:
        sim.state.set_mode("PLAY", remote=False)
        async with _client(sim) as client:
            session = ControllerSession("cell", client, interval=0.1)
            task = asyncio.create_task(session.run())
            try:
                await wait_until(lambda: session.info is not None)
                outcome = await session.actions.control("HOLD ON", lambda: client.set_hold(True))
            finally:
                task.cancel()
                await asyncio.gather(task, return_exceptions=True)
        assert not outcome.done and "CMD REMOTE SEL (#82015)" in outcome.text
        assert "#87015" not in outcome.text
