"""Every convenience method of HSESClient, over loopback UDP against the real simulator.

Each test sets the simulator's state, reads it through the client, and compares; writes and
control commands are checked in the simulator's state and counters.
"""

from __future__ import annotations

import contextlib

import pytest
from sim_helpers import running_sim

from hses_tui import protocol as P
from hses_tui.client import ClientConfig, HSESClient, NotPermitted, Permissions
from hses_tui.protocol import ControllerError, VarType
from hses_tui.sim import SimConfig


@contextlib.asynccontextmanager
async def connected(config: SimConfig | None = None, *, writes=False, control=False, **client_kw):
    async with running_sim(config) as sim:
        host, port = sim.robot_address
        _, file_port = sim.file_address
        client = HSESClient(ClientConfig(host, robot_port=port, file_port=file_port, timeout=0.5,
                                         **client_kw),
                            Permissions(writes=writes, control=control))
        async with client:
            yield sim, client


async def test_status_follows_the_controller() -> None:
    async with connected() as (sim, client):
        st = sim.state
        st.set_mode("PLAY", remote=True)
        st.servo = True
        st.hold_external = True
        st.set_cycle("STEP")
        status = await client.read_status()
        assert status.play and not status.teach and status.command_remote
        assert status.servo_on and status.hold_external and not status.hold_pendant
        assert status.cycle is P.Cycle.STEP and status.mode is P.Mode.PLAY
        assert status.hold_sources == ("external",)
        st.set_mode("TEACH", remote=False)
        status = await client.read_status()
        assert status.teach and not status.command_remote


async def test_active_alarms_newest_first_and_empty_slots_left_out() -> None:
    async with connected() as (sim, client):
        sim.state.clear_alarms()
        assert await client.read_active_alarms() == []
        sim.state.raise_alarm(4107, "OUT OF RANGE (ABSO DATA)", data=3)
        sim.state.raise_alarm(1377, "SERVO POWER SUPPLY ERROR")
        alarms = await client.read_active_alarms()
        assert [a.code for a in alarms] == [1377, 4107]
        assert alarms[1].name.text == "OUT OF RANGE (ABSO DATA)" and alarms[1].data == 3


async def test_alarm_history_by_category() -> None:
    async with connected() as (sim, client):
        history = sim.state.history[1000]
        history.clear()
        for code in (1001, 1002, 1003):
            sim.state.add_history(sim.state.raise_alarm(code, f"MINOR {code}", history=False), 1000)
        alarms = await client.read_alarm_history(P.AlarmCategory.MINOR, count=10)
        assert [a.code for a in alarms] == [1003, 1002, 1001]  # stops at the first empty entry
        assert [a.code for a in await client.read_alarm_history(1000, count=2)] == [1003, 1002]


async def test_alarm_history_with_sub_code_strings() -> None:
    async with connected() as (sim, client):
        sim.state.history[0].clear()
        sim.state.add_history(sim.state.raise_alarm(1377, "SERVO POWER SUPPLY ERROR", data=2, sub_info="[SV#1]",
                                                    sub_data="[SLURBT]", history=False), 0)
        plain, = await client.read_alarm_history(P.AlarmCategory.MAJOR, count=3)
        detailed, = await client.read_alarm_history(P.AlarmCategory.MAJOR, count=3, detail=True)
        assert plain.sub_code_info is None
        assert (detailed.code, detailed.sub_code_info.text, detailed.sub_code_data.text) == (1377, "[SV#1]", "[SLURBT]")
        assert sim.counters.executed[(0x30B, 0x01)] >= 1


async def test_job_axes_position_torque_error() -> None:
    async with connected(SimConfig(motion=False, base_axes=2)) as (sim, client):
        sim.state.job.job, sim.state.job.line, sim.state.job.step = b"WELD-A01", 12, 7
        sim.state.job.speed_override = 5000
        job = await client.read_job()
        assert (job.name.text, job.line, job.step) == ("WELD-A01", 12, 7)
        assert job.speed_override_percent == pytest.approx(50.0)
        robot = sim.state.group("R1")
        robot.set_pulse([100, -200, 300, -400, 500, -600])
        robot.torque = [1, 2, 3, 4, 5, 6, 0, 0]
        robot.position_error = [-1, -2, -3, 0, 0, 0, 0, 0]
        assert (await client.read_axis_config("R1")).present == ("S", "L", "U", "R", "B", "T")
        assert (await client.read_axis_config("B1")).present == ("1", "2")
        pulse = await client.read_position("R1")
        assert pulse.frame is P.Frame.PULSE and pulse.axes[:6] == (100, -200, 300, -400, 500, -600)
        cartesian = await client.read_position("R1", cartesian=True)
        assert cartesian.frame is P.Frame.BASE and list(cartesian.axes[:6]) == robot.cartesian[:6]
        assert (await client.read_torque("R1")).values[:6] == (1, 2, 3, 4, 5, 6)
        assert (await client.read_position_error("R1")).values[:3] == (-1, -2, -3)


@pytest.mark.parametrize("var, index, value", [
    ("B", 5, 200), ("I", 7, -1234), ("D", 9, -2_000_000), ("R", 3, 1.5), ("S", 4, "HELLO"),
    ("M", 12, 65000),
])
async def test_read_and_write_each_scalar_type(var: str, index: int, value) -> None:
    async with connected(writes=True) as (sim, client):
        await client.write_variable(var, index, value)
        stored = sim.state.get_variable(var, index)
        assert (stored.decode() if isinstance(stored, bytes) else stored) == value
        got = await client.read_variable(var, index)
        assert (got.text if isinstance(got, P.Text) else got) == value
        assert sim.counters.writes[-1][0] == str(P.Address(VarType[var], index))


async def test_position_variables_round_trip() -> None:
    async with connected(writes=True) as (sim, client):
        position = P.Position(P.Frame.BASE, (800000, 1000, 500000, 1800000, 0, -900000, 0, 0),
                              figure=4, tool=1)
        await client.write_variable("P", 20, position)
        assert await client.read_variable("P", 20) == position
        base = P.BasePosition(P.Frame.PULSE, (1000, 2000, 0, 0, 0, 0, 0, 0))
        await client.write_variable("BP", 3, base)
        await client.write_variable("EX", 4, base)
        assert await client.read_variable("BP", 3) == base
        assert await client.read_variable("EX", 4) == base


async def test_undefined_position_variable_is_refused_with_b001() -> None:
    async with connected() as (sim, client):
        sim.state.p[50] = None
        with pytest.raises(ControllerError) as caught:
            await client.read_variable("P", 50)
        assert caught.value.code == 0xB001


async def test_io_and_registers() -> None:
    async with connected(writes=True) as (sim, client):
        sim.state.io[1] = 0b1010_0101
        assert await client.read_io(1) == 0b1010_0101
        await client.write_io(2701, 0x0F)  # network input: writable (§8)
        assert sim.state.io[2701] == 0x0F
        before = sim.state.io.get(1001, 0)
        with pytest.raises(ControllerError) as caught:
            await client.write_io(1001, before ^ 0xFF)  # general output: read-only
        assert caught.value.code == 0x2110
        assert sim.state.io.get(1001, 0) == before
        assert not [w for w in sim.counters.writes if w[0] == "IO1001"]
        sim.state.registers[5] = 4242
        assert await client.read_register(5) == 4242
        await client.write_register(6, 17)
        assert sim.state.registers[6] == 17
        with pytest.raises(P.InvalidRequest):
            await client.write_register(600, 1)  # M560+ is read-only: refused before sending


async def test_system_information_and_temperatures() -> None:
    async with connected() as (sim, client):
        info = await client.read_system_info(11)
        assert info.software_version.text == sim.state.profile.software_version
        times = await client.read_management_time(1)
        assert times.elapsed.text == sim.state.management[1].elapsed().decode()
        temps = await client.read_encoder_temperature("R1")
        assert list(temps.values) == sim.state.group("R1").encoder_temperature
        converter = await client.read_converter_temperature(1)
        assert converter.celsius == sim.state.converter_temperature[0]
        regen = await client.read_regen_power()
        assert regen.valid_boards == sim.state.regen_mask
        assert regen.boards[0] == tuple(sim.state.regen_values[0])


async def test_gather_overlaps_reads_and_keeps_their_order() -> None:
    async with connected(max_in_flight=4) as (sim, client):
        for i in range(10):
            sim.state.i[i] = 100 - i
        ops = [P.read_variable(VarType.I, i) for i in range(10)] + [P.read_status()]
        results = await client.gather(ops)
        assert results[:10] == [100 - i for i in range(10)]
        assert results[10] == P.Status(*sim.state.status_words())


async def test_plural_reads_use_the_fewest_datagrams() -> None:
    config = SimConfig(motion=False, b_count=1000, d_count=1000)
    async with connected(config, variable_counts={"B": 1000, "D": 1000}) as (sim, client):
        for i in range(1000):
            sim.state.b[i] = i % 251
            sim.state.d[i] = i * 1000 - 7
        before = client.stats.sent
        values = await client.read_range("B", 0, 1000)
        assert values == [i % 251 for i in range(1000)]
        assert client.stats.sent - before == 3  # 474 + 474 + 52 (§6)
        before = client.stats.sent
        values = await client.read_range(VarType.D, 0, 1000)
        assert values == [i * 1000 - 7 for i in range(1000)]
        assert client.stats.sent - before == 9  # ceil(1000 / 118)
        before = client.stats.sent
        assert await client.read_range("B", 3, 5) == [i % 251 for i in range(3, 8)]
        assert client.stats.sent - before == 1  # odd count widened by one neighbour, one datagram
        assert await client.read_range("B", 999, 1) == [999 % 251]


async def test_plural_reads_of_positions_and_strings() -> None:
    async with connected() as (sim, client):
        before = client.stats.sent
        positions = await client.read_range("P", 0, 10)
        assert client.stats.sent - before == 2  # 9 per datagram
        assert [p.axes[0] for p in positions] == [sim.state.p[i][5] for i in range(10)]
        strings = await client.read_range("S", 0, 5)
        assert [s.text for s in strings] == [sim.state.s[i].decode() for i in range(5)]


async def test_odd_b_write_range_never_clobbers_the_neighbour() -> None:
    config = SimConfig(motion=False, d_count=300)
    async with connected(config, writes=True, variable_counts={"D": 300}) as (sim, client):
        sim.state.b[15] = 99
        await client.write_range("B", 10, [1, 2, 3, 4, 5])
        assert sim.state.b[10:16] == [1, 2, 3, 4, 5, 99]
        assert sim.counters.executed[(0x302, 0x34)] == 1  # plural for the even part
        assert sim.counters.executed[(0x7A, 0x10)] == 1  # single write for the rest
        await client.write_range("D", 0, list(range(250)))
        assert sim.state.d[:250] == list(range(250))
        assert sim.counters.executed[(0x304, 0x34)] == 3  # 118 + 118 + 14


async def test_range_past_the_table_end_is_refused_before_sending() -> None:
    async with connected(writes=True) as (sim, client):
        with pytest.raises(P.InvalidRequest, match="past the end"):
            await client.write_range("D", 50, list(range(60)))
        assert client.stats.sent == 0 and sim.counters.writes == []


async def test_bad_value_in_a_range_sends_nothing() -> None:
    async with connected(writes=True) as (sim, client):
        received = sim.counters.received
        with pytest.raises(P.InvalidRequest):
            await client.write_range("B", 0, [1, 2, 300])
        assert sim.counters.received == received and client.stats.sent == 0


async def test_control_commands_change_the_controller() -> None:
    async with connected(control=True) as (sim, client):
        st = sim.state
        st.set_mode("PLAY", remote=True)
        await client.set_servo(True)
        assert st.servo
        await client.set_cycle("one")
        assert st.cycle == "ONE_CYCLE"
        await client.set_cycle(P.Cycle.AUTO)
        assert st.cycle == "AUTO"
        await client.select_job("WELD-A02", line=3)
        assert st.job.job == b"WELD-A02"
        await client.start_job()
        assert st.running
        await client.set_hold(True)
        assert st.hold_command and not st.running
        await client.set_hold(False)
        assert not st.hold_command
        await client.show_message("HELLO PENDANT")
        assert st.pendant_message.rstrip(b"\x00") == b"HELLO PENDANT"
        st.raise_alarm(4107, "OUT OF RANGE")
        await client.alarm_reset()
        assert not st.alarms
        st.error = True
        await client.error_cancel()
        assert not st.error
        await client.set_servo(False)
        assert not st.servo


async def test_refused_control_carries_the_reason() -> None:
    async with connected(control=True) as (sim, client):
        sim.state.set_mode("PLAY", remote=False)
        with pytest.raises(ControllerError) as caught:
            await client.set_servo(True)
        assert caught.value.code == 0x2100 and "remote" in str(caught.value).lower()
        assert not sim.state.servo


@pytest.mark.parametrize("call", [
    lambda c: c.write_variable("B", 1, 1), lambda c: c.write_range("B", 0, [1, 2]),
    lambda c: c.write_io(2701, 1), lambda c: c.write_register(1, 1),
    lambda c: c.alarm_reset(), lambda c: c.set_servo(True), lambda c: c.start_job(),
    lambda c: c.select_job("TEST"), lambda c: c.show_message("X"), lambda c: c.set_cycle("step"),
    lambda c: c.set_hold(True), lambda c: c.error_cancel(),
])
async def test_not_permitted_sends_nothing(call) -> None:
    async with connected() as (sim, client):
        with pytest.raises(NotPermitted, match="Nothing was sent"):
            await call(client)
        assert client.stats.sent == 0 and sim.counters.received == 0


async def test_permissions_armed_at_run_time() -> None:
    async with connected() as (sim, client):
        with pytest.raises(NotPermitted):
            await client.write_variable("B", 1, 7)
        client.permissions.writes = True
        await client.write_variable("B", 1, 7)
        assert sim.state.b[1] == 7
        with pytest.raises(NotPermitted):  # writes armed does not arm control
            await client.alarm_reset()


async def test_detect_yrc1000() -> None:
    async with connected(SimConfig(motion=False, base_axes=1)) as (sim, client):
        info = await client.detect()
        assert client.info is info
        assert info.s_width == 32 and client.s_width == 32
        assert info.software_version == sim.state.profile.software_version
        assert info.family == "YRC1000"
        assert info.axes == {"R1": ("S", "L", "U", "R", "B", "T"), "B1": ("1",)}
        assert {"encoder_temperature", "converter_temperature"} <= info.optional
        sim.state.s[2] = b"A" * 20 + b"B" * 12  # 32 bytes: only the 0x8C command carries it
        assert (await client.read_variable("S", 2)).text == "A" * 20 + "B" * 12


async def test_detect_dx100_falls_back_to_16_byte_strings() -> None:
    async with connected(SimConfig(model="dx100", motion=False)) as (sim, client):
        info = await client.detect()
        assert info.s_width == 16 and info.family == "DX100"
        assert "encoder_temperature" not in info.optional
        assert (await client.read_variable("S", 0)).text == sim.state.s[0].decode()
