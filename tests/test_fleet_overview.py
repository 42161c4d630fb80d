"""The overview's lines (hses_tui/fleet/overview.py) from real sessions fed with updates, on a
fixed clock: each cell right and fresh, or saying it is not; the severity order; the filter."""

from __future__ import annotations

from hses_tui.fleet import ALARM, FINE, FLEET_JOB, HELD, LATE, OFFLINE, Fleet, in_order, matches, row_of, summary
from hses_tui.protocol import Alarm, JobInfo, Status, Text
from hses_tui.session import AlarmsRead, ControllerSession, FixedClock, LinkChanged, PanelRead, ReadFailed, StatusRead

PLAYING = Status.from_flags(play=True, command_remote=True, running=True, servo_on=True, auto_continuous=True)


def session(clock: FixedClock, status: Status = PLAYING) -> ControllerSession:
    s = ControllerSession("cell", clock=clock, interval=1.0)
    s.apply(LinkChanged("ONLINE"))
    s.apply(StatusRead(status, 2.0, clock.monotonic()))
    s.apply(PanelRead(FLEET_JOB, JobInfo(Text(b"WELD-A01"), 12, 3, 8000), clock.monotonic()))
    return s


def test_a_fresh_line_says_what_the_controller_does():
    clock = FixedClock()
    row = row_of("cell3", session(clock))
    assert row.cells() == ("cell3", "WELD-A01", "12", "ONLINE 2 ms", "PLAY REMOTE", "RUNNING", "ON", "80 %", "")
    assert row.severity == FINE and not row.stale


def test_an_old_line_keeps_its_values_and_says_how_old():
    clock = FixedClock()
    s = session(clock)
    clock.advance(12.0)
    s.apply(ReadFailed("status", "no answer to the status read", clock.monotonic()))
    row = row_of("cell3", s)
    assert row.stale and row.link == "STALE 12 s" and row.mode == "PLAY REMOTE"
    s.apply(LinkChanged("OFFLINE"))
    row = row_of("cell3", s)
    assert row.link == "OFFLINE 12 s" and row.severity == OFFLINE and row.job == "WELD-A01"


def test_never_read_is_question_marks_not_defaults():
    s = ControllerSession("cell", clock=FixedClock(), interval=1.0)
    row = row_of("cell9", s)
    assert (row.link, row.mode, row.state, row.servo, row.job) == ("OFFLINE", "?", "?", "?", "")
    assert row_of("cell9", s, problem="cannot open the connection to nowhere").link == "NOT OPENED"


def test_the_newest_alarm_and_how_many_more():
    clock = FixedClock()
    s = session(clock, Status.from_flags(play=True, alarm=True, servo_on=True))
    row = row_of("cell3", s)
    assert row.alarm == "ALARM (list not read yet)" and row.severity == ALARM
    older = Alarm(4107, 2, 1, Text(b"2024/05/14 08:30"), Text(b"OUT OF RANGE (ABSO DATA)"))
    newer = Alarm(1234, 0, 1, Text(b"2024/05/14 09:12"), Text(b"SOMETHING NEWER"))
    s.apply(AlarmsRead((older, newer), clock.monotonic()))
    assert row_of("cell3", s).alarm == "1234 SOMETHING NEWER (+1)"


def test_a_job_read_that_failed_is_marked_beside_the_job():
    clock = FixedClock()
    s = session(clock)
    s.apply(ReadFailed(FLEET_JOB, "no answer to the job read", clock.monotonic()))
    s.apply(StatusRead(PLAYING, 2.0, clock.monotonic()))
    row = row_of("cell3", s)
    assert row.job == "WELD-A01 (STALE)" and row.job_stale and not row.stale


def test_alarms_and_silent_controllers_come_first_and_the_filter_matches_words():
    clock = FixedClock()
    fine = row_of("a-fine", session(clock))
    held = row_of("b-held", session(clock, Status.from_flags(teach=True, hold_pendant=True, servo_on=True)))
    alarm = row_of("c-alarm", session(clock, Status.from_flags(play=True, alarm=True)))
    late = session(clock)
    late.apply(LinkChanged("TIMING OUT"))
    offline = ControllerSession("d", clock=clock)
    rows = [fine, held, alarm, row_of("d-late", late), row_of("e-off", offline)]
    assert [r.severity for r in in_order(rows)] == [ALARM, OFFLINE, LATE, HELD, FINE]
    assert [r.name for r in rows if matches(r, "teach")] == ["b-held"]
    assert [r.name for r in rows if matches(r, "weld running")] == ["a-fine", "d-late"]
    assert summary(rows) == "5 controllers: 1 in alarm, 1 offline, 1 late or stale, 2 fine"


def test_a_fleet_refuses_a_controller_given_twice():
    from hses_tui.config import Settings

    try:
        Fleet.of([Settings(host="10.0.0.1"), Settings(host="10.0.0.1")])
    except ValueError as error:
        assert "given twice" in str(error)
    else:
        raise AssertionError("a controller given twice was accepted")
