"""Small pure pieces of the app: message coalescing, interval steps, words, value display."""

from __future__ import annotations

import errno

import pytest

from hses_tui.client import NotPermitted, OutcomeUnknown, Unreachable
from hses_tui.protocol import Alarm, ControllerError, Frame, InvalidRequest, Position, Text
from hses_tui.tui.clock import FixedClock
from hses_tui.tui.messages import AlarmsUpdated, ScreenData, StatusUpdated
from hses_tui.tui.poller import INTERVALS, Poller
from hses_tui.tui.screens.alarms import sub_code
from hses_tui.tui.screens.io import parse_io
from hses_tui.tui.values import Unavailable, same_value, show_value
from hses_tui.tui.words import explain


def test_frequent_messages_coalesce_with_their_own_kind_only():
    assert StatusUpdated(None, 1.0).can_replace(StatusUpdated(None, 2.0))
    assert not StatusUpdated(None, 1.0).can_replace(AlarmsUpdated([]))
    assert ScreenData("io", 1).can_replace(ScreenData("io", 2))
    assert not ScreenData("io", 1).can_replace(ScreenData("variables", 2))


async def test_interval_steps_stay_within_bounds():
    poller = Poller(client=None, deliver=lambda update: None, clock=FixedClock(), interval=0.5)
    assert poller.faster() == 0.2 and poller.faster() == 0.1 and poller.faster() == INTERVALS[0]
    for _ in range(10):
        poller.slower()
    assert poller.interval == INTERVALS[-1]
    assert poller.set_interval(1000) == INTERVALS[-1] and poller.set_interval(0) == INTERVALS[0]


def test_errors_in_words_say_what_to_check():
    refused = ControllerError(0x1F, (0x2100,), "servo ON")
    text = explain(refused, "servo power")
    assert text.startswith("servo power: refused by the controller") and "Check:" in text
    assert "0x2100" in text
    assert "outcome is unknown" in explain(OutcomeUnknown("no answer", "write B005"))
    assert "not repeated" in explain(OutcomeUnknown("no answer", "write B005"))
    assert "--allow-writes" in explain(NotPermitted("nope", "write B005"))
    assert "Check the network" in explain(Unreachable("silent", "read status"))
    assert explain(InvalidRequest("B values are 0..255, got 300")).endswith("got 300. Nothing was sent.")
    assert "disk is full" in explain(OSError(errno.ENOSPC, "No space left on device"))


def test_values_are_shown_in_the_operators_units():
    cartesian = Position(Frame.BASE, (800000, -1500, 500000, 1800000, 0, -45000))
    assert show_value(cartesian).startswith("BASE (type 16) 800.000 -1.500 500.000 180.0000 0.0000 -4.5000")
    assert show_value(Position(Frame.PULSE, (1, -2, 3))).startswith("PULSE (type 0) 1 -2 3 0")
    # 18/19 are disputed (PROTOCOL.md §4.2): the raw type number is shown beside the frame name
    assert show_value(Position(Frame.TOOL, (1, 2, 3))).startswith("TOOL (type 18) ")
    assert show_value(Position(Frame.USER, (1, 2, 3))).startswith("USER (type 19) ")
    assert show_value(1.5) == "1.5" and show_value(None) == "-"
    assert show_value(Unavailable("undefined position variable", undefined=True)) == "(undefined)"
    assert same_value(Unavailable("x", undefined=True), Unavailable("y", undefined=True))
    assert not same_value(3, 4)


# The alarm data as the CLI prints it, then the pendant's form for the type when it says more.
@pytest.mark.parametrize("kind,data,shown", [(0, 0, "0"), (1, 2, "2"), (2, 5, "5 [00000101]"),
                                             (3, 0b100101, "37 [SUT]"), (9, 0xFFFF, "65535 [-1]"), (9, 5, "5")])
def test_alarm_sub_codes_by_type(kind, data, shown):
    assert sub_code(Alarm(1234, data, kind)) == shown


def test_a_sub_code_string_that_repeats_the_number_is_not_shown_twice():
    # The demo's 8001 WIRE STICK: data 1 with the string "[1]" read "sub 1 [1]" (tryout).
    assert sub_code(Alarm(8001, 1, 0, sub_code_info=Text(b"[1]"))) == "1"
    assert sub_code(Alarm(1377, 2, 0, sub_code_info=Text(b"[SV#1]"))) == "2 [SV#1]"


def test_io_addresses_in_the_pendants_words():
    assert parse_io("#82015") == 8201 and parse_io("IO2701") == 2701 and parse_io("1001") == 1001
    assert parse_io("#") is None and parse_io("x") is None
