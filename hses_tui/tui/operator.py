"""The dialogs around what the operator changes: variable and network-input writes, control
commands, arming (the file port's in file_flows.py). The app asks (a confirmation, a typed name); the session does
it (hses_tui/session/actions.py: permission first, one attempt, never resent, an audit line, the
result in words). One slot per kind of work: a transfer does not block a control command.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any, Awaitable, Callable

from rich.text import Text
from textual import work

from hses_tui.client.errors import TransferCancelled
from hses_tui.protocol import Address, Cycle, HSESError
from hses_tui.session import Outcome, expected_refusal

from .screens.choice import Choice
from .screens.dialogs import Confirm, Prompt
from .screens.editor import VariableEditor
from .screens.page_reads import read_one
from .values import show_value
from .widgets.safe_text import safe
from .words import explain

if TYPE_CHECKING:
    from .shell import AppShell  # never app.py: it imports this module

#: Which slot each control command holds (they all use the robot port; files use "file").
CONTROL_TITLES = {"reset": "alarm reset", "cancel": "error cancel", "hold": "HOLD", "servo": "servo power",
                  "cycle": "cycle", "select": "job select", "start": "job START", "message": "pendant message"}
#: The command behind each (PROTOCOL.md §5.14-§5.19): in the Log screen and the audit file, never
#: in the operator's dialogs.
CONTROL_COMMANDS = {"reset": "0x82 instance 1", "cancel": "0x82 instance 2", "hold": "0x83 instance 1",
                    "servo": "0x83 instance 2", "cycle": "0x84", "select": "0x87", "start": "0x86",
                    "message": "0x85"}
#: What arming promises (the arming dialog, the fleet's too): armed, h holds at once, with no
#: dialog (a stop must not wait, issue 10 item 5); everything else asks first.
ARMED_WORDS = {"writes": "Each one still asks for confirmation and is sent once.",
               "control": "HOLD goes out at once (a stop needs no dialog); every other one still "
                          "asks for confirmation and is sent once."}


class OperatorFlows:
    """Mixed into HsesApp (typed against shell.AppShell): the dialogs before the session's
    actions, and what is said after."""

    def notify(self, message: str, *, title: str = "", **options: Any) -> None:
        """Every toast goes through the door every widget's text does (widgets/safe_text.py): a
        value quoted in one can never act on the terminal either."""
        super().notify(safe(message).plain, title=safe(title).plain, **options)  # type: ignore[misc]

    # ------------------------------------------------------------------ helpers
    def _refuse(self: "AppShell", kind: str, what: str) -> bool:
        """True (and say why) when ``kind`` ("writes" / "control") is not armed: nothing is sent."""
        text = self.session.actions.refusal(kind, what)
        if not text:
            return False
        self.notify(text, title="Not armed", severity="warning", markup=False, timeout=8)
        return True

    def _claim(self: "AppShell", kind: str, what: str) -> bool:
        """Take the slot of ``kind`` ("control", "write", "file"); say who holds it if taken."""
        if self.session.slots.take(kind, what):
            if kind == "file":
                self.context.give_way()  # a name file or job being read in the background stops for it
            return True
        self.notify(f"Wait: {self.session.slots.held(kind)} is still in progress.", severity="warning",
                    markup=False)
        return False

    def _said(self: "AppShell", outcome: Outcome) -> None:
        """Tell the operator how an action ended (and whether the audit file could be written)."""
        timeout = 10 if outcome.severity != "information" else 5
        self.notify(outcome.text, title=outcome.title, severity=outcome.severity,  # type: ignore[arg-type]
                    markup=False, timeout=timeout)
        audit = self.session.audit
        if audit is not None and audit.problem:
            self.notify(audit.problem, severity="warning", markup=False)

    # ------------------------------------------------------------------ arming
    @work(group="operator", exit_on_error=False)
    async def arm(self: "AppShell", kind: str) -> None:
        """Arm (after a confirmation) or disarm writes / control for this session."""
        if self.client is None:
            return
        if self._perm(kind):
            self.session.actions.arm(kind, False)
        else:
            what = ("variable, network-input and file writes" if kind == "writes"
                    else "alarm reset, hold, servo, cycle, job select and start, pendant message")
            body = Text(f"This allows {what} on {self.controller_name} ({self.address_label}).\n"
                        + ARMED_WORDS[kind])
            if not await self.push_screen_wait(Confirm(f"Arm {kind}?", body, f"Arm {kind}")):
                return
            self.session.actions.arm(kind, True)
        self.bar.change(writes=self._perm("writes"), control=self._perm("control"))

    # ------------------------------------------------------------------ variables
    def edit_variable(self: "AppShell", address: Address, old: Any) -> None:
        if self._refuse("writes", f"write {address}") or not self._claim("write", f"editing {address}"):
            return
        self._edit_variable(address, old)

    @work(group="operator", exit_on_error=False)
    async def _edit_variable(self: "AppShell", address: Address, old: Any) -> None:
        try:
            await self._edit_flow(address, old)
        finally:
            self.session.slots.give("write")

    async def _edit_flow(self: "AppShell", address: Address, old: Any) -> None:
        client = self.client
        assert client is not None
        var, index = address.var, address.index
        s_width, encoding = client.s_width, client.config.encoding
        name = self.context.names.name_of(address) if self.context.names else None
        new = await self.push_screen_wait(VariableEditor(address, old, encoding=encoding, s_width=s_width,
                                                         name=name))
        if new is None:
            return
        label = f"{address} {name}" if name else str(address)  # "B010 PART_COUNT: 12 -> 13"
        body = Text(f"{label}:  {show_value(old)}  ->  {show_value(new)}\n\n"
                    f"on {self.controller_name} ({self.address_label}); it is read again first, and "
                    "not written if it changed meanwhile.")
        if not await self.push_screen_wait(Confirm(f"Write {address}?", body, "Write", kind="write")):
            return
        await self.write_checked(str(address), old, new,
                                 lambda: read_one(client, var, index),
                                 lambda: client.write_variable(var, index, new),
                                 var.normalize(new, s_width, encoding))

    async def write_checked(self: "AppShell", target: str, old: Any, new: Any,
                            read: Callable[[], Awaitable[Any]], write: Callable[[], Awaitable[Any]],
                            expected: Any) -> bool:
        """Compare on confirm, write once, read back (the session's), and say how it went."""
        outcome = await self.session.actions.write_checked(target, old, new, read, write, expected)
        self._said(outcome)
        return outcome.done

    # ------------------------------------------------------------------ network inputs
    def toggle_signal(self: "AppShell", byte: int, bit: int, old: int) -> None:
        signal = f"#{byte * 10 + bit:05d}"
        if self._refuse("writes", f"toggle {signal}") or not self._claim("write", f"toggling {signal}"):
            return
        self._toggle_signal(byte, bit, old)

    @work(group="operator", exit_on_error=False)
    async def _toggle_signal(self: "AppShell", byte: int, bit: int, old: int) -> None:
        try:
            client = self.client
            assert client is not None
            signal = f"#{byte * 10 + bit:05d}"
            new = old ^ (1 << bit)
            state = "ON" if new >> bit & 1 else "OFF"
            named = self.context.label(_signal(byte * 10 + bit))  # "#27010 EXT START" or the number
            body = Text(f"Network input {named}: {'ON' if old >> bit & 1 else 'OFF'} -> {state}\n"
                        f"(I/O byte {byte}: {old:08b} -> {new:08b})")
            if not await self.push_screen_wait(Confirm(f"Set {signal} {state}?", body, f"Set {state}",
                                                       kind="write")):
                return
            await self.write_checked(f"IO{byte} ({signal})", old, new, lambda: client.read_io(byte),
                                     lambda: client.write_io(byte, new), new)
        finally:
            self.session.slots.give("write")

    # ------------------------------------------------------------------ control commands
    def action_control(self: "AppShell", name: str) -> None:
        what = CONTROL_TITLES.get(name, name)
        if self._refuse("control", what):
            return
        status = self.status
        if name == "hold" and not (status is not None and status.hold_command):
            self._hold_now()  # a stop: at once, no dialog, waits for no other work
            return
        if not self._claim("control", what):
            return
        self._control(name, what)

    @work(group="stop", exit_on_error=False)
    async def _hold_now(self: "AppShell") -> None:
        """HOLD ON, sent once at once (issue 10 item 5); releasing it asks first (_control_flow)."""
        client = self.client
        assert client is not None
        self._said(await self.session.actions.control("HOLD", lambda: client.set_hold(True), "OFF", "ON"))

    @work(group="operator", exit_on_error=False)
    async def _control(self: "AppShell", name: str, what: str) -> None:
        try:
            await self._control_flow(name, what)
        finally:
            self.session.slots.give("control")

    async def _control_flow(self: "AppShell", name: str, what: str) -> None:
        client = self.client
        assert client is not None
        status = self.status
        old: Any = None
        new: Any = None
        if name == "reset":
            call, body = client.alarm_reset, "RESET the active alarms" + _alarm_list(self.alarms) + "."
        elif name == "cancel":
            call, body = client.error_cancel, "CANCEL the error shown on the status line (ERROR)."
        elif name == "hold":
            on = not (status is not None and status.hold_command)
            old, new = ("ON" if not on else "OFF"), ("ON" if on else "OFF")
            call, body = (lambda: client.set_hold(on)), (
                "HOLD ON: the robot stops where it is." if on else
                "HOLD OFF: release the hold. The job does not restart until START.")
        elif name == "servo":
            on = not (status is not None and status.servo_on)
            old, new = ("ON" if not on else "OFF"), ("ON" if on else "OFF")
            call, body = (lambda: client.set_servo(on)), (
                "SERVO ON: power to the robot's motors." if on else "SERVO OFF: the motors lose power.")
        elif name == "cycle":
            now = status.cycle if status is not None else None
            picked = await self.push_screen_wait(_said_if_cancelled(Choice(
                "Set cycle", "The cycle mode:", [(c.label, c) for c in Cycle], current=now), what))
            if picked is None:
                return
            cycle = Cycle(picked)
            old = status.cycle.label if status is not None and status.cycle is not None else None
            new = cycle.label
            call, body = (lambda: client.set_cycle(cycle)), f"Cycle {old or '?'} -> {new}."
        elif name == "select":
            jobs = await self._job_names(client)
            if jobs is None:
                return
            running = self.context.job_name
            text = await self.push_screen_wait(_said_if_cancelled(Choice(
                "Select job", "A job of the controller's list:", [(j, j) for j in jobs],
                current=running, filter=True), what))
            if text is None:
                return
            problem = _check_job(text, client.config.encoding)
            if problem:
                self.notify(f"{text}: {problem} Nothing was sent.", severity="warning", markup=False)
                return
            job = text.strip()
            new = job
            call, body = (lambda: client.select_job(job)), f"Select job {job} as the executing job."
        elif name == "start":
            call, body = client.start_job, f"START {await _job_words(client)}. The robot will move."
        elif name == "message":
            text = await self.push_screen_wait(_said_if_cancelled(Prompt(
                "Pendant message", "Text to show on the pendant (30 characters at most):",
                check=lambda t: _check_message(t, client.config.encoding)), what))
            if text is None:
                return
            new = text
            call, body = (lambda: client.show_message(text)), f"Show \"{text}\" on the pendant."
        else:
            return
        where = f"on {self.controller_name} ({self.address_label})"
        on = new == "ON" if name in ("hold", "servo") else None
        refusal = expected_refusal(name, status, on=on)
        if refusal:
            # Said before anything is sent; only an explicit "send anyway" sends it.
            warning = Text(f"{body}\n\n{where}\n\nThe controller will refuse this now: {refusal}. "
                           "Nothing has been sent.")
            if not await self.push_screen_wait(Confirm(
                    f"{what}: the controller will refuse it", warning, "Send anyway",
                    cancelled=f"{what}: not sent (the controller would refuse: {refusal})", kind="control")):
                return
        elif not await self.push_screen_wait(Confirm(f"{what}?", Text(f"{body}\n\n{where}"), "Send",
                                                     kind="control")):
            return
        self._said(await self.session.actions.control(what, call, old, new, command=CONTROL_COMMANDS[name]))

    async def _job_names(self: "AppShell", client: Any) -> list[str] | None:
        """The controller's jobs (a file list: a read), ``.JBI`` stripped, in name order; None
        (and said) when the list cannot be read. The operator's file work (tui/context.py): the
        app's own name files give way to it, the Files screen names it, Esc cancels it."""
        try:
            async with self.context.operators("job list *.JBI") as job_list:
                names = await job_list.run(client.list_files("*.JBI"))
        except TransferCancelled:  # Esc: the Log has the line (file_flows.action_cancel_transfer)
            self.notify("the job list: cancelled, nothing sent", title="Cancelled", markup=False, timeout=5)
            return None
        except (HSESError, ValueError) as error:
            self.notify(explain(error, "the job list") + " Nothing was sent.", severity="warning",
                        markup=False, timeout=8)
            return None
        return sorted({n[:-4] if n.upper().endswith(".JBI") else n for n in names}, key=str.upper)


# ---------------------------------------------------------------------- what a dialog names
def _said_if_cancelled(dialog: Any, what: str) -> Any:
    """A control command's list or prompt, cancelled, says so (CONTROL in the Log), as its
    confirmation does: closed with nothing said looked like "nothing happened"."""
    dialog.cancel_words, dialog.cancel_kind = f"{what}: cancelled, nothing sent", "control"
    return dialog


def _signal(logical: int) -> Any:
    from hses_tui.context import Signal
    return Signal(logical)


def _alarm_list(alarms: Any) -> str:
    """": 1377 SERVO POWER SUPPLY ERROR, 4107 ..." for the alarms on screen (none: "")."""
    shown = [f"{a.code} {a.name}" for a in alarms or () if not a.empty]
    return (": " + ", ".join(shown)) if shown else ""


async def _job_words(client: Any) -> str:
    """"job WELD-A01 at line 4", read now (a read: nothing changes); what is known if it fails."""
    try:
        job = await client.read_job()
    except HSESError as error:
        return f"the selected job (its name could not be read: {explain(error)})"
    return f"job {job.name} at line {job.line}" if job.name.raw else "the selected job (no job name is set)"


# ---------------------------------------------------------------------- input checks (in place)
def _check_job(text: str, encoding: str) -> str:
    name = text.strip()
    if not name:
        return "Type a job name."
    if name.upper().endswith(".JBI"):
        return "Without the .JBI extension (the controller refuses it)."
    try:
        raw = name.encode(encoding)
    except UnicodeEncodeError:
        return f"The name cannot be written in {encoding}."
    if len(raw) > 32:
        return f"At most 32 bytes ({len(raw)} given)."
    return ""


def _check_message(text: str, encoding: str) -> str:
    try:
        raw = text.encode(encoding)
    except UnicodeEncodeError:
        return f"The text cannot be written in {encoding}."
    if not raw:
        return "Type a message."
    if len(raw) > 30:
        return f"At most 30 bytes ({len(raw)} given)."
    return ""
