"""The simulator answers every golden vector's request byte for byte (tests/vectors.json).

Each exchange gets a fresh simulator whose state is seeded from the vector's *meaning* (the decoded
values), never from the answer bytes; then the request bytes go in and the answer must come out
identical: directly (sans-IO) and over real UDP on 127.0.0.1.
"""

from __future__ import annotations

import json
import re
from pathlib import Path
from typing import Any

import pytest

from hses_tui.sim import SimConfig, Simulator
from hses_tui.sim.state import PLAY

from sim_helpers import running_sim, udp_peer

VECTORS = json.loads((Path(__file__).with_name("vectors.json")).read_text("utf-8"))["vectors"]


def _exchanges(port: str) -> dict[str, list[dict[str, Any]]]:
    out: dict[str, list[dict[str, Any]]] = {}
    for v in VECTORS:
        if v["port"] == port:
            out.setdefault(v["exchange"], []).append(v)
    return out


ROBOT = _exchanges("robot")
FILE = _exchanges("file")

# error vectors need the configurable facts of PROTOCOL.md §3.3 / §16 set the way the vector shows
CONFIG = {
    "robot.error.status_08_command_not_defined": {"model": "dx100", "error_style": "cip"},
    "robot.error.status_09_invalid_element": {"error_style": "cip"},
    "robot.error.status_28_instance_not_exist": {"error_style": "cip"},
    "robot.error.status_1f_1010_command_error": {"control_value_error": 0x1010},
}


def _text(meaning: dict[str, Any], key: str = "text") -> bytes:
    hex_key = {"text": "text_bytes_hex", "name": "name_bytes_hex"}[key]
    if hex_key in meaning:
        return bytes.fromhex(meaning[hex_key])
    return meaning[key].encode("ascii")


def _position(m: dict[str, Any], size: int) -> tuple[int, ...]:
    axes = [a["raw"] for a in m["axes"]]
    if size == 13:
        return (m["data_type"], m["figure"], m["tool"], m["user_coordinate"], m["extended_figure"], *axes)
    return (m["data_type"], *axes)


def _alarm(st: Any, m: dict[str, Any]) -> Any:
    return st.raise_alarm(m.get("code", 0), bytes.fromhex(m["name_bytes_hex"]) if "name_bytes_hex" in m else b"X",
                          data=m.get("data", 0), type=m.get("type", 1), time=m.get("time", "2024/05/14 09:00"),
                          sub_info=m.get("sub_code_info", ""), sub_data=m.get("sub_code_data", ""),
                          sub_reverse=m.get("sub_code_reverse", ""), history=False)


def seed(sim: Simulator, name: str, req: dict[str, Any], ans: dict[str, Any]) -> None:
    """Put the values the answer's meaning describes into the simulator state."""
    st = sim.state
    f, m, rm = req["fields"], ans["meaning"], req["meaning"]
    command, instance = f["command"], f["instance"]
    st.clear_alarms()
    if command in (0x70, 0x30A):
        _alarm(st, m)
    elif command in (0x71, 0x30B):
        rec = _alarm(st, m)
        st.clear_alarms()
        category = instance // 1000 * 1000
        st.history[category].insert(instance - category - 1, rec)
    elif command == 0x72:
        d1, d2 = m.get("data1"), m.get("data2", 0)
        st.remote = bool(d1 and d1 & 0x80) if d1 is not None else st.remote
        if d1 is not None:
            st.cycle = {1: "STEP", 2: "ONE_CYCLE", 4: "AUTO"}[d1 & 7]
            st.running = bool(d1 & 0x08)
            st.mode = PLAY if d1 & 0x40 else "TEACH"
        st.servo = bool(d2 & 0x40)
        st.error = bool(d2 & 0x20)
    elif command == 0x73:
        task = st.tasks[instance - 1]
        task.job, task.line, task.step, task.speed_override = (
            m["job_name"].encode(), m["line"], m["step"], m["speed_override_raw"])
    elif command == 0x75:
        g = st.group_by_instance(instance % 100)
        if g is not None:
            raw = [a["raw"] for a in m["axes"]]
            if instance > 100:
                g.cartesian, g.figure, g.tool = raw, m["figure"], m["tool"]
            else:
                g.pulse, g.tool = raw, m["tool"]
    elif command in (0x76, 0x77, 0x0411):
        values = [a["value"] for a in m["axes"]]
        attr = {0x76: "position_error", 0x77: "torque", 0x0411: "encoder_temperature"}[command]
        setattr(st.group_by_instance(instance), attr, values)
    elif command == 0x0413:
        st.converter_temperature[instance - 1] = m["converter_temperature"]
    elif command == 0x78 and "value" in m:
        st.io[instance] = m["value"]
    elif command == 0x79 and "value" in m:
        st.registers[instance] = m["value"]
    elif command in (0x7A, 0x7B, 0x7C, 0x7D) and "value" in m:
        st.set_variable(m["variable"], instance, m["value"])
    elif command in (0x7E, 0x8C) and "text" in m:
        st.set_variable("S", instance, _text(m))
    elif command in (0x7F, 0x80, 0x81) and "data_type" in m:
        st.set_variable(m["variable"], instance, _position(m, 13 if command == 0x7F else 9))
    elif command == 0x7F and "index" in rm and "data_type" not in rm:
        st.set_variable("P", instance, None)  # "never taught"
    elif 0x300 <= command <= 0x30C and "values" in m:
        for item in m["values"]:
            var = m["variable"]
            index = item.get("index", item.get("io_byte", item.get("register")))
            if var == "IO":
                st.io[index] = item["value"]
            elif var == "M":
                st.registers[index] = item["value"]
            elif var == "S":
                st.set_variable("S", index, _text(item))
            elif var in ("P", "BP", "EX"):
                st.set_variable(var, index, _position(item, 13 if var == "P" else 9))
            else:
                st.set_variable(var, index, item["value"])
    elif command == 0x88:
        mt = st.management[instance]
        mt.start = m["start_time"].encode()
        mt.seconds = m["elapsed_hours"] * 3600 + m["elapsed_minutes"] * 60 + m["elapsed_seconds"]
    elif command == 0x89:
        st.system_info[instance] = (m["software_version"].encode(), m["model"].encode(),
                                    m["parameter_version"].encode())
    if 0x82 <= command <= 0x8B:  # control commands: a cell that accepts them
        st.set_mode(PLAY, remote=True)
        st.servo = command != 0x83
        st.running = "manipulator_operating" in name


def _robot_pair(exchange: str) -> tuple[dict[str, Any], dict[str, Any]]:
    packets = ROBOT[exchange]
    req = next(p for p in packets if p["direction"] == "request")
    ans = next(p for p in packets if p["direction"] == "answer")
    return req, ans


def _make(exchange: str) -> tuple[Simulator, bytes, bytes]:
    req, ans = _robot_pair(exchange)
    sim = Simulator(SimConfig(motion=False, **CONFIG.get(exchange, {})))
    seed(sim, exchange, req, ans)
    return sim, bytes.fromhex(req["hex"]), bytes.fromhex(ans["hex"])


@pytest.mark.parametrize("exchange", sorted(ROBOT))
def test_robot_vector_direct(exchange: str) -> None:
    sim, request, answer = _make(exchange)
    assert sim.handle_robot(request, ("127.0.0.1", 40000)) == [answer]


def test_every_robot_command_has_a_vector_answered() -> None:
    commands = {_robot_pair(e)[0]["fields"]["command"] for e in ROBOT}
    expected = set(range(0x70, 0x8D)) | set(range(0x300, 0x30D)) | {0x0411, 0x0413}
    assert expected <= commands


async def test_robot_vectors_over_udp() -> None:
    for exchange in sorted(ROBOT):
        sim, request, answer = _make(exchange)
        async with running_sim(simulator=sim) as running, udp_peer(running.robot_address) as peer:
            assert await peer.exchange(request) == answer, exchange


def _seed_files(sim: Simulator, packets: list[dict[str, Any]]) -> None:
    store = sim.state.files
    store.clear()
    for p in packets:
        m = p["meaning"]
        if "file_names_after_reassembly" in m:
            for n in m["file_names_after_reassembly"]:
                store.put(n, b"/JOB\r\nNOP\r\nEND\r\n")
        if m.get("operation", "").startswith("file save"):
            text = next(q["meaning"]["file_text"] for q in packets if "file_text" in q["meaning"]) \
                if any("file_text" in q["meaning"] for q in packets) else None
            if text is not None:
                store.put(m["file"], text.encode("ascii"))
        if m.get("operation") == "file delete":
            store.put(m["file"], b"/JOB\r\nNOP\r\nEND\r\n")


def _file_steps(packets: list[dict[str, Any]]) -> list[tuple[bytes, list[bytes]]]:
    steps: list[tuple[bytes, list[bytes]]] = []
    for p in sorted(packets, key=lambda p: int(re.search(r"\.(\d+)_", p["name"]).group(1))):
        if p["direction"] == "request":
            steps.append((bytes.fromhex(p["hex"]), []))
        else:
            steps[-1][1].append(bytes.fromhex(p["hex"]))
    return steps


def _file_sim(exchange: str) -> Simulator:
    # the small §9.3 example splits its list after 11 bytes: the block size is configurable (§16.4)
    return Simulator(SimConfig(motion=False, file_block_size=11 if "small_example" in exchange else 479))


@pytest.mark.parametrize("exchange", sorted(FILE))
def test_file_vector_direct(exchange: str) -> None:
    sim = _file_sim(exchange)
    _seed_files(sim, FILE[exchange])
    for request, answers in _file_steps(FILE[exchange]):
        assert sim.handle_file(request, ("127.0.0.1", 40001)) == answers
    load = [p["meaning"] for p in FILE[exchange] if "file_text" in p["meaning"] and "load" in p["name"]]
    if load:  # the uploaded bytes are in the store, and the job is selectable
        assert sim.state.files.get(load[0]["file"]) == load[0]["file_text"].encode("ascii")
        assert sim.motion.find_job(b"NEWJOB") == b"NEWJOB"
    if "delete" in exchange:
        assert "OLDJOB.JBI" not in sim.state.files


async def test_file_vectors_over_udp() -> None:
    for exchange in sorted(FILE):
        sim = _file_sim(exchange)
        _seed_files(sim, FILE[exchange])
        async with running_sim(simulator=sim) as running, udp_peer(running.file_address) as peer:
            for request, answers in _file_steps(FILE[exchange]):
                peer.send(request)
                for expected in answers:
                    assert await peer.recv() == expected, exchange
            # the controller sends nothing after the final ACK: a fresh request's answer is the
            # next datagram, so nothing else was sent in between
            probe = bytes.fromhex(FILE[exchange][0]["hex"])
            if "delete" not in exchange and "load" not in exchange:
                first = await peer.exchange(probe)
                assert first == _file_steps(FILE[exchange])[0][1][0], exchange
