"""What to check for well-known alarm codes. The controller does not send remedy text (users.md P9:
it is in the manual only), so this table is short and every entry says where it came from.

``GK`` = general knowledge of Yaskawa controllers, not checked against a source in shared/.
"""

from __future__ import annotations

from dataclasses import dataclass

from hses_tui.protocol import AlarmCategory


@dataclass(frozen=True)
class Remedy:
    check: str  # what to check, in the operator's words
    source: str  # where this comes from


REMEDIES: dict[int, Remedy] = {
    1377: Remedy("Check the encoder cable and connectors of the axis or servo board shown in the "
                 "sub-code (an encoder disconnection), then reset the alarm.",
                 "users.md §3 Alarms (latona rows: 1377 encoder disconnection)"),
    1220: Remedy("LAN communication parameter error: check the controller's network settings "
                 "(IP address, subnet mask, gateway) in maintenance mode; ETHERNET must be USED.",
                 "users.md §3 Alarms (latona rows: 1220) and P1 (network set-up)"),
    4460: Remedy("Divide by zero in an arithmetic instruction: check the divisor variable of the "
                 "DIV at the job line shown, then reset.",
                 "users.md §3 Alarms (latona rows: 4460)"),
    4107: Remedy("Absolute encoder data out of range: check the encoder backup battery and whether "
                 "the axis was moved with the power off; the position may need recalibrating.",
                 "GK (alarm name OUT OF RANGE (ABSO DATA))"),
}

_USER_ALARM = Remedy("A user alarm: its meaning is defined by this cell's jobs or ladder, not by "
                     "Yaskawa. See the cell's own documentation for what to check.",
                     "PROTOCOL.md §5.2 (user alarm classes, system and user)")


def remedy_for(code: int, category: AlarmCategory | None = None) -> Remedy | None:
    """The remedy for an alarm code, or for its class (user alarms); None when nothing is known."""
    if code in REMEDIES:
        return REMEDIES[code]
    if category in (AlarmCategory.USER_SYSTEM, AlarmCategory.USER):
        return _USER_ALARM
    return None
