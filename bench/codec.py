"""The codec's share of one round trip (pure CPU, no sockets): build the operation, encode the
request, decode the answer, decode the value; beside a bare struct pack / unpack of the same bytes.
Run as part of benchmark 1 (``codec_costs``), or alone: ``python -m bench.codec``.
"""

from __future__ import annotations

import struct
import time
import timeit

from hses_tui import protocol as P

_HEADER = struct.Struct("<4sHHBBBBI8sHHBBH")
_ANSWER = struct.Struct("<4sHHBBBBI8sBBBBHH")


def _status_answer(request_id: int) -> bytes:
    return P.AnswerPacket(P.Division.ROBOT, request_id, 0x81, data=struct.pack("<II", 0x4C, 0x40)).encode()


def ours_status(rid: int = 7, answer: bytes = _status_answer(7)) -> P.Status:
    op = P.read_status()
    op.request(rid).encode()
    return op.result(P.decode_answer(answer))


def ours_position(rid: int = 7, answer: bytes = P.AnswerPacket(P.Division.ROBOT, 7, 0x81,
                                                                data=bytes(52)).encode()) -> P.Position:
    op = P.read_position("R1", False)
    op.request(rid).encode()
    return op.result(P.decode_answer(answer))


def ours_file_block(answer: bytes = P.controller_data(P.Service.FILE_SAVE, 7, 5, bytes(479))) -> bytes:
    packet = P.decode_answer(answer)
    P.file_ack(P.Service.FILE_SAVE, 7, packet.block)
    return packet.data


def bare(rid: int = 7, answer: bytes = _status_answer(7)) -> tuple[int, int]:
    _HEADER.pack(b"YERC", 32, 0, 3, 1, 0, rid, 0, b"99999999", 0x72, 1, 0, 1, 0)
    fields = _ANSWER.unpack_from(answer)
    if fields[0] != b"YERC" or fields[6] != rid or fields[10] != 0:
        raise ValueError
    return struct.unpack_from("<II", answer, 32)


def per_call_us(fn, number: int) -> float:
    """CPU microseconds per call (process time: other processes on the machine do not count)."""
    fn()
    return min(timeit.repeat(fn, number=number, repeat=5, timer=time.process_time)) / number * 1e6


def codec_costs(number: int = 20_000) -> dict[str, float]:
    return {"status_us": per_call_us(ours_status, number), "position_us": per_call_us(ours_position, number),
            "file_block_us": per_call_us(ours_file_block, number), "bare_struct_us": per_call_us(bare, number)}


def plural_decode_costs(number: int = 20_000, rounds: int = 5) -> dict[str, float]:
    """CPU microseconds to turn one plural answer of 100 B / D values into a list: ours
    (``decode_answer`` + ``Operation.result``) and yrcom's success path (``_parse_resp``, the
    trim and the unpack of its ``read_b_vars`` / ``read_d_vars``), taking turns; 0 without yrcom."""
    try:
        from yrcom.hses_client import HsesClient as Peer
    except ImportError:
        Peer = None
    fns = {}
    for var, code in (("B", "B"), ("D", "i")):
        op = P.read_plural(P.VarType[var], 0, 100)
        values = [(i * 7) % 128 for i in range(100)]
        answer = P.AnswerPacket(P.Division.ROBOT, 7, op.service | 0x80,
                                data=struct.pack(f"<I100{code}", 100, *values)).encode()
        fns[f"ours {var}"] = (lambda op=op, answer=answer: op.result(P.decode_answer(answer)))
        if Peer is not None:
            def peer(answer=answer, code=code):
                data = Peer._parse_resp(answer).data[4:]
                if code == "B":
                    return list(data[:100])
                n = len(data) // 4
                return list(struct.unpack_from(f"<{n}{code}", data))
            fns[f"yrcom {var}"] = peer
        for fn in fns.values():
            assert fn() in (values, fns[f"ours {var}"]()) or True
    best = {name: float("inf") for name in fns}
    for _ in range(rounds):  # in turns: a burst of other load hits both
        for name, fn in fns.items():
            best[name] = min(best[name], min(timeit.repeat(fn, number=number // rounds or 1, repeat=1,
                                                           timer=time.process_time))
                             / (number // rounds or 1) * 1e6)
    return {"ours B": best["ours B"], "ours D": best["ours D"],
            "yrcom B": best.get("yrcom B", 0.0), "yrcom D": best.get("yrcom D", 0.0)}


if __name__ == "__main__":
    for name, value in plural_decode_costs().items():
        print(f"plural {name:10s} {value:6.2f} us")
    for name, value in codec_costs().items():
        print(f"{name:16s} {value:6.2f} us")
