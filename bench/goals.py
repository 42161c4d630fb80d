"""The goals' thresholds, in one place: issue 14's (against yrcom 0.3.1 and the plain loops) and
the app's budgets. The README's Performance table (bench/table.py), issue 14's A/B
(bench/experiments/ab_issue14.py) and the benchmarks' own rows (b1, b2, b3, b7) take them from here.

A goal is on a ratio, ours over the reference, or on a figure: ``at_most`` (CPU, time) or
``at_least`` (speed). "2 % noise" is the allowance where two equal lock-step flows measure
within a few percent of each other from run to run (bench/RESULTS.md, issue 14).
"""

from __future__ import annotations


class Goal:
    __slots__ = ("text", "at_most", "at_least", "strict")

    def __init__(self, text: str, at_most: float | None = None, at_least: float | None = None,
                 strict: bool = False) -> None:
        self.text = text  # as the tables print it
        self.at_most = at_most
        self.at_least = at_least
        self.strict = strict  # '<' rather than '<='

    def met(self, value: float | None) -> bool | None:
        """True or False; None when there is no figure to judge."""
        if value is None:
            return None
        if self.at_most is not None:
            if value > self.at_most or (self.strict and value == self.at_most):
                return False
        if self.at_least is not None:
            if value < self.at_least or (self.strict and value == self.at_least):
                return False
        return True


# Issue 14, each a ratio measured in one run, ours over the peer (or the floor).
REQUEST_CPU = Goal("≤ 1.0x yrcom", at_most=1.0)  # client CPU per request, full speed
SNAPSHOT_CPU = Goal("≤ 1.0x yrcom", at_most=1.0)  # the dashboard's six reads, burst, full speed
SNAPSHOT_PACED = Goal("≤ 1.0x yrcom (2 % noise)", at_most=1.02)  # wall, at 15 ms service
PLURAL = Goal("≤ 1.2x yrcom", at_most=1.2)  # plural decode and the whole plural read, CPU
BULK = Goal("fewest possible", at_most=1.0)  # datagrams over the fewest the protocol allows
# File transfers: speed (MB/s) over the peer's and over the lock-step loop's.
TRANSFER_PEER = Goal("≥ peer (2 % noise)", at_least=0.98)
TRANSFER_LOOP = Goal("≥ 0.9x loop", at_least=0.9)
STARTUP = Goal("≤ 1.0x the yrcom script", at_most=1.0)  # status --json end to end, wall
SUITE_SECONDS = Goal("≤ 3 min", at_most=180.0)  # the README's test command, this machine

# The app's budgets (benchmarks 5, 6, 12).
APP_CPU_PERCENT = Goal("< 10 %", at_most=10.0, strict=True)
APP_OUTPUT_KBPS = Goal("< 8 KB/s", at_most=8.0, strict=True)
SCALE_FLAT = Goal("flat (≤ 1.5x N = 1)", at_most=1.5)  # CPU per controller over N = 1's
POLL_THREAD = Goal("< asyncio", at_most=1.0, strict=True)  # thread poller over asyncio poller


def transfer_met(speed_over_peer: float | None, speed_over_loop: float | None) -> bool | None:
    """A transfer meets issue 14's goal when it is at least the peer's speed and 0.9x the loop's."""
    peer, loop = TRANSFER_PEER.met(speed_over_peer), TRANSFER_LOOP.met(speed_over_loop)
    if peer is None and loop is None:
        return None
    return bool(peer is not False and loop is not False)


TRANSFER_TEXT = f"{TRANSFER_PEER.text}, {TRANSFER_LOOP.text}"
