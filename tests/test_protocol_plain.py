"""Status, Operation and LinkStats as plain classes (protocol/_plain.py) behave as the dataclasses
they were: keywords and defaults, ==, hash, repr, frozenness, copy and pickle, --json fields."""

from __future__ import annotations

import copy
import pickle
import subprocess
import sys

import pytest

from hses_tui import protocol as P
from hses_tui.cli.output import jsonable
from hses_tui.client.link import LinkStats


def _op(**changes) -> P.Operation:
    fields = dict(command=0x72, instance=1, attribute=0, service=P.Service.GET_ALL, payload=b"",
                  kind=P.Kind.READ, label="read status", decode=bytes)
    return P.Operation(**{**fields, **changes})


def test_status_keeps_the_dataclass_behaviour() -> None:
    status = P.Status(data1=0x48, data2=0x40)
    assert status == P.Status(0x48, 0x40) and status != P.Status(0x48, 0) and status != (0x48, 0x40)
    assert hash(status) == hash(P.Status(0x48, 0x40)) and len({status, P.Status(0x48, 0x40)}) == 1
    assert repr(status) == "Status(data1=72, data2=64)"
    assert P.Status.decode(status.encode()) == status and status.servo_on and status.play
    for again in (copy.copy(status), copy.deepcopy(status), pickle.loads(pickle.dumps(status))):
        assert again == status and type(again) is P.Status
    with pytest.raises(AttributeError):
        status.data1 = 0
    with pytest.raises(AttributeError):
        del status.data2
    with pytest.raises(AttributeError):
        status.other = 1  # no __dict__: no field can be added either
    assert status == P.Status(0x48, 0x40)
    match status:
        case P.Status(d1, d2):
            assert (d1, d2) == (0x48, 0x40)
    assert jsonable(status) == {"data1": 0x48, "data2": 0x40}


def test_operation_keeps_the_dataclass_behaviour() -> None:
    op = _op()
    assert op == _op() and hash(op) == hash(_op()) and op != _op(label="other")
    assert repr(op).startswith("Operation(command=114, instance=1, attribute=0, service=")
    assert op.datagram(7) == op.request(7).encode()
    assert op == _op()  # the datagram cache is not a field
    with pytest.raises(AttributeError):
        op.kind = P.Kind.WRITE
    assert op.kind is P.Kind.READ and not _op(kind=P.Kind.WRITE).retryable
    assert copy.copy(op) == op


def test_link_stats_keep_the_dataclass_behaviour() -> None:
    stats = LinkStats()
    assert stats == LinkStats(0, 0, 0, 0, 0, 0, 0, 0, None, None, None)
    stats.sent += 2
    stats.discarded_late = 1
    assert stats == LinkStats(sent=2, discarded_late=1) and stats != LinkStats()
    with pytest.raises(TypeError):
        hash(stats)  # mutable with ==: unhashable, as the dataclass
    assert repr(LinkStats(sent=1)) == ("LinkStats(sent=1, answered=0, timeouts=0, retries=0, discarded_late=0, "
                                       "discarded_duplicate=0, discarded_foreign=0, discarded_malformed=0, "
                                       "rtt_last_ms=None, rtt_avg_ms=None, last_ok=None)")
    assert list(stats.as_dict()) == list(LinkStats._FIELDS) and stats.as_dict()["sent"] == 2
    assert jsonable(stats) == stats.as_dict() and stats.discarded == 1
    with pytest.raises(TypeError):
        LinkStats(sent=1, unknown=2)


def test_the_value_classes_load_no_dataclasses() -> None:
    body = ("import sys\nfrom hses_tui.protocol.status import Status\nfrom hses_tui.protocol.operation import Operation\n"
            "from hses_tui.client.link import LinkStats\nfrom hses_tui.cli import output\n"
            "print([m for m in ('dataclasses', 'inspect') if m in sys.modules])")
    done = subprocess.run([sys.executable, "-c", body], capture_output=True, text=True, timeout=60)
    assert done.stdout.strip() == "[]", done.stderr
