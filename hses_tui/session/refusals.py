"""Will the controller refuse this control command now? Read from the status bits, before anything
is sent (issue 10 item 5), so the operator is told why and nothing goes out unless they say
"send anyway". The rules are the controller's (PROTOCOL.md §3.3, §5.14-5.19); the bits may be a
round old, so this is a warning, never a lock.

A stop is never held back: HOLD ON is not checked here (it is sent at once; a refusal is said
after). Everything else, including the release of HOLD, is.
"""

from __future__ import annotations

from typing import Any

__all__ = ["expected_refusal"]


def expected_refusal(name: str, status: Any, *, on: bool | None = None) -> str:
    """Why the controller will refuse control command ``name`` ("reset", "cancel", "hold",
    "servo", "cycle", "select", "start", "message") in ``status``, in words; "" when it should
    not (or the status is unknown). ``on``: for hold / servo, the state asked for."""
    if status is None or (name == "hold" and on):
        return ""
    if not status.command_remote:
        # Every control command needs command remote (0x2100, §0 and §3.3).
        return "the controller is not in REMOTE (command remote is off: it answers 0x2100)"
    reasons: list[str] = []
    if name == "start":  # §5.18: PLAY, servo ON, no alarm or error, no hold
        if status.teach or not status.play:
            reasons.append("it is in TEACH mode (START needs PLAY)")
        if status.alarm or status.error:
            reasons.append("an alarm or error is active (reset it first)")
        if not status.servo_on:
            reasons.append("servo power is OFF")
        if status.hold_sources:
            reasons.append(f"HOLD is on ({', '.join(status.hold_sources)})")
    elif name == "servo" and on and (status.alarm or status.error):
        reasons.append("an alarm or error is active (servo ON is refused while one is: 0x2060)")
    elif name == "select" and status.running:
        reasons.append("a job is running (a job cannot be selected while one runs: 0x2010)")
    return "; ".join(reasons)
