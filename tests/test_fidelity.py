"""Issue 9 item 3 (fidelity): real UDP against the simulator on 127.0.0.1.

Each test names the behaviour the corrected PROTOCOL.md (§2, §4.2, §5.20, §8) asks for and
asserts it on the simulator's state, its counters or the values the client returns.
"""

from __future__ import annotations

import pytest

from hses_tui import protocol as P
from hses_tui.client import ClientConfig, HSESClient, OutcomeUnknown, Permissions, Unreachable
from hses_tui.sim import SimConfig

from sim_helpers import running_sim


def client_of(sim, writes: bool = False, **overrides) -> HSESClient:
    host, port = sim.robot_address
    values = dict(timeout=0.3, file_timeout=0.5, retries=1, retry_delay=0.0)
    values.update(overrides)
    return HSESClient(ClientConfig(host, port, sim.file_address[1], **values),
                      Permissions(writes=writes, control=writes))


def status_byte(sim, status: int) -> None:
    """Every robot-port answer leaves with ``status`` in byte 25 (a controller of another
    firmware, or a damaged datagram); the request is executed as usual."""
    original = sim._sendto

    def send(port, answer, addr):
        if port.division == P.Division.ROBOT:
            answer = answer[:25] + bytes([status]) + answer[26:]
        original(port, answer, addr)

    sim._sendto = send


# -- unknown status byte: an answer, not silence ---------------------------------------------------

async def test_a_write_answered_with_an_unknown_status_is_outcome_unknown_not_no_answer():
    async with running_sim(SimConfig(motion=False)) as sim:
        status_byte(sim, 0x42)
        async with client_of(sim, writes=True) as client:
            with pytest.raises(OutcomeUnknown) as caught:
                await client.write_variable("D", 70, 123456)
            assert "answered with unknown status 0x42: outcome unknown" in str(caught.value)
            assert "no answer" not in str(caught.value)
            assert client.stats.timeouts == 0  # it was heard, not waited out
    assert [w for w in sim.counters.writes if w[1] == 123456] == [("D070", 123456)]  # sent once


async def test_a_read_answered_with_an_unknown_status_is_a_protocol_error_naming_the_byte():
    async with running_sim(SimConfig(motion=False)) as sim:
        status_byte(sim, 0x42)
        async with client_of(sim) as client:
            with pytest.raises(P.ProtocolError) as caught:
                await client.read_variable("D", 1)
            assert not isinstance(caught.value, (Unreachable, P.ControllerError))
            assert "unknown status 0x42" in str(caught.value)
            assert client.stats.timeouts == 0


# -- answer sizes: 0x88 of 28 bytes or more, one-element temperatures, short position / torque ---

@pytest.mark.parametrize("size", [28, 32, 40])
async def test_management_time_accepts_28_bytes_or_more(size):
    async with running_sim(SimConfig(motion=False, management_time_size=size)) as sim:
        async with client_of(sim) as client:
            got = await client.read_management_time(1)
    assert got.start.raw == sim.state.management[1].start.rstrip(b"\x00")


async def test_single_temperature_reads_accept_a_one_element_answer():
    config = SimConfig(motion=False, temperature_single_element=True)
    async with running_sim(config) as sim:
        sim.state.group("R1").encoder_temperature[:6] = [31, 32, 33, 34, 35, 36]
        sim.state.converter_temperature[0] = 44
        async with client_of(sim) as client:
            encoder = await client.execute(P.read_encoder_temperature("R1", single=True))
            converter = await client.execute(P.read_converter_temperature(1, single=True))
            whole = await client.read_encoder_temperature("R1")  # 0x01 still answers the record
    assert (encoder.received, encoder.axis(0), encoder.axis(1)) == (1, 31, None)
    assert converter.celsius == 44
    assert whole.values[:6] == (31, 32, 33, 34, 35, 36) and whole.received == 8


@pytest.mark.parametrize("position_size,torque_size", [(44, 24), (48, 28)])
async def test_short_position_and_torque_answers_are_shown_for_the_axes_they_carry(position_size, torque_size):
    config = SimConfig(motion=False, position_answer_size=position_size, torque_answer_size=torque_size)
    async with running_sim(config) as sim:
        r1 = sim.state.group("R1")
        r1.set_pulse([100, -200, 300, -400, 500, -600])
        r1.torque[:6] = [11, -12, 13, -14, 15, -16]
        async with client_of(sim) as client:
            pulse = await client.read_position("R1")
            cartesian = await client.read_position("R1", cartesian=True)
            torque = await client.read_torque("R1")
    assert pulse.axes[:6] == (100, -200, 300, -400, 500, -600)
    assert pulse.received == (position_size - 20) // 4 and pulse.axis(7) is None
    assert cartesian.axes[:6] == tuple(r1.cartesian[:6])
    assert torque.values[:6] == (11, -12, 13, -14, 15, -16)
    assert torque.received == torque_size // 4 and torque.axis(7) is None


# -- I/O ranges at an area's end (PROTOCOL.md §8) ---------------------------------------------------

@pytest.mark.parametrize("model,first,last", [
    ("yrc1000", 2954, 2956),  # the end of network input
    ("yrc1000", 510, 512),  # the end of general input
    ("yrc1000", 7997, 7999),  # the end of the auxiliary relays
    ("fs100", 2001, 2127),  # a whole area of odd length
    ("dx100", 8218, 8220),  # the end of pseudo input
])
async def test_an_odd_io_range_at_an_areas_end_reads_every_byte(model, first, last):
    async with running_sim(SimConfig(motion=False, model=model)) as sim:
        for byte in range(first, last + 1):
            sim.state.io[byte] = byte % 251
        async with client_of(sim) as client:
            values = await client.read_range(P.VarType.IO, first, last - first + 1)
    assert values == [byte % 251 for byte in range(first, last + 1)]


# -- the FS100 I/O table (PROTOCOL.md §8, corrected) -------------------------------------------------

def test_the_codec_and_the_simulator_share_each_models_io_table():
    from hses_tui.sim.models import MODELS
    for key, profile in MODELS.items():
        codec = [(a.name, a.first, a.last, a.writable) for a in P.io_areas(key)]
        sim = [(a.name, a.first, a.last, a.writable) for a in profile.io_areas]
        assert codec == sim, key
    network = next(a for a in P.io_areas("fs100") if a.writable)
    pseudo = next(a for a in P.io_areas("fs100") if a.name == "pseudo input")
    assert (network.first, network.last, pseudo.first, pseudo.last) == (2501, 2628, 8201, 8220)
    assert P.io_area_of(8201, "fs100").name == "pseudo input"
    assert P.io_area_of(8201, "yrc1000").name == "control status"
    assert not P.io_table_known("dx200") and P.io_table_known("fs100") and P.io_table_known("yrc1000")


def test_the_remote_select_hint_names_each_models_number():
    assert P.remote_select_signal("fs100") == P.remote_select_signal("dx100") == "#82015"
    assert P.remote_select_signal("yrc1000") == P.remote_select_signal("yrc1000micro") == "#87015"
    hint = P.codes.hint(0x2100)
    assert "#82015 on DX100/FS100" in hint and "#87015 on YRC1000/YRC1000micro/DX200 [?]" in hint
    assert P.codes.hint(0xE2B2).count("#8") == 2
    assert "CMD REMOTE SEL (#82015)" in P.codes.hint(0x2100, "start job", "fs100")
    assert "CMD REMOTE SEL (#87015)" in P.codes.hint(0xE2B2, "list *.JBI", "yrc1000")
    assert "#82015 on DX100/FS100" in str(P.ControllerError(0x1F, (0x2100,), "start job"))


async def test_an_fs100_takes_network_input_writes_at_2501_and_reads_its_last_bytes():
    async with running_sim(SimConfig(motion=False, model="fs100")) as sim:
        sim.state.io[2627], sim.state.io[2628] = 7, 9
        async with client_of(sim, writes=True) as client:
            await client.write_io(2501, 0x21)  # #25011, as an FS100 user does (§8)
            tail = await client.read_range(P.VarType.IO, 2626, 3)
            with pytest.raises(P.ControllerError):
                await client.write_io(2701, 1)  # no I/O byte of an FS100
    assert ("IO2501", 0x21) in sim.counters.writes
    assert tail == [sim.state.io.get(2626, 0), 7, 9]


# -- a YRC1000 refuses loading and deleting files in PLAY (FILES.md, PROTOCOL.md §9.3) -------------

async def test_a_yrc1000_refuses_file_load_and_delete_in_play_and_says_why(tmp_path):
    job = tmp_path / "NEWJOB.JBI"
    job.write_bytes(b"/JOB\r\n//NAME NEWJOB\r\n//POS\r\n///NPOS 0,0,0,0,0,0\r\n//INST\r\nNOP\r\nEND\r\n")
    async with running_sim(SimConfig(motion=False)) as sim:
        sim.state.set_mode("PLAY", remote=True)
        victim = next(n for n in sim.state.files.names() if n.upper().endswith(".JBI")
                      and n.upper() != sim.state.job.job.decode().upper() + ".JBI")
        async with client_of(sim, writes=True) as client:
            with pytest.raises(P.ControllerError) as upload:
                await client.upload(job)
            with pytest.raises(P.ControllerError) as delete:
                await client.delete(victim)
            assert await client.read_file(victim)  # a download works in any mode
            sim.state.set_mode("TEACH")
            await client.upload(job)
    for refused in (upload.value, delete.value):
        assert refused.code == 0x2080 and "PLAY mode" in str(refused) and "TEACH" in str(refused)
    assert victim in sim.state.files and sim.state.files.get("NEWJOB.JBI") == job.read_bytes()


@pytest.mark.parametrize("config", [SimConfig(motion=False, load_needs_teach=False),
                                    SimConfig(motion=False, model="fs100"),
                                    SimConfig(motion=False, model="dx100")])
async def test_loading_in_play_is_allowed_by_option_and_on_other_models(config, tmp_path):
    job = tmp_path / "NEWJOB.JBI"
    job.write_bytes(b"/JOB\r\n//NAME NEWJOB\r\n//POS\r\n///NPOS 0,0,0,0,0,0\r\n//INST\r\nNOP\r\nEND\r\n")
    async with running_sim(config) as sim:
        sim.state.set_mode("PLAY", remote=True)
        async with client_of(sim, writes=True) as client:
            await client.upload(job)
    assert sim.state.files.get("NEWJOB.JBI") == job.read_bytes()


def test_sim_cli_flags_for_short_answers_and_files_in_play():
    import argparse

    from hses_tui.sim.cli import add_arguments, config_from
    parser = argparse.ArgumentParser()
    add_arguments(parser)
    config, _ = config_from(parser.parse_args([]))
    assert (config.position_answer_size, config.torque_answer_size, config.files_need_teach) == (52, 32, True)
    config, _ = config_from(parser.parse_args(["--short-answers", "--files-in-play"]))
    assert (config.position_answer_size, config.torque_answer_size, config.files_need_teach) == (44, 24, False)
    config, _ = config_from(parser.parse_args(["--model", "fs100"]))
    assert not config.files_need_teach
