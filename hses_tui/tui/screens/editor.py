"""The variable editor: validation by type, in place; nothing is sent from here.

It returns the new value; the app then shows old -> new, re-reads, writes and reads back.
"""

from __future__ import annotations

from typing import Any

from rich.text import Text
from textual.app import ComposeResult
from textual.containers import Grid, Horizontal, Vertical
from textual.widgets import Input, Label, Select

from hses_tui.protocol import (Address, BasePosition, Frame, InvalidRequest, Position, VarType, shown,
                               write_variable)

from ..widgets.steady_input import SteadyInput
from ..values import Unavailable, show_value
from ..words import sentence
from .dialogs import Dialog

INT32 = (-2**31, 2**31 - 1)
#: Field labels by frame (issue 11 item 7): a robot's pulse axes, a cartesian frame's X..Rz.
PULSE_LABELS = ("S", "L", "U", "R", "B", "T", "E", "W")
CARTESIAN_LABELS = ("X mm", "Y mm", "Z mm", "Rx deg", "Ry deg", "Rz deg", "Re deg", "Axis 8")
#: A cartesian angle is -180..180 degrees (the pendant's range for Rx, Ry, Rz).
ANGLE = (-180.0, 180.0)
#: What a scalar field takes, said when it is empty or refused (PROTOCOL.md §4.6 ranges).
EXPECTED = {VarType.B: "a whole number from 0 to 255", VarType.I: "a whole number from -32768 to 32767",
            VarType.D: f"a whole number from {INT32[0]} to {INT32[1]}",
            VarType.M: "a whole number from 0 to 65535", VarType.R: "a number such as 1.5 or -0.25"}


def _number(text: str, what: str, *, integer: bool = False, low: float | None = None,
            high: float | None = None) -> float:
    try:
        value: float = int(text.strip(), 0) if integer else float(text)
    except ValueError:
        raise InvalidRequest(f"{what}: {text!r} is not {_what_to_type(text, integer)}") from None
    if value != value or value in (float("inf"), float("-inf")):
        raise InvalidRequest(f"{what}: {text!r} is not a finite number")
    if (low is not None and value < low) or (high is not None and value > high):
        raise InvalidRequest(f"{what}: {value:g} is outside {low:g}..{high:g}")
    return value


def _what_to_type(text: str, integer: bool) -> str:
    """The refusal's second half: what to type instead. A decimal comma is common on a site PC;
    the dot form is not offered as the value (1,200 may mean 1200 mm or 1.2 mm)."""
    if integer:
        return "a whole number: type one without a decimal point"
    if "," in text:
        return "a number: write it with a decimal point, such as 12.5 (not 12,5)"
    return "a number: type one such as 12.5 or -0.25"


class VariableEditor(Dialog["Any | None"]):
    """Edit one variable. Scalars in one field; P / BP / EX field by field in display units."""

    def __init__(self, address: Address, old: Any, *, encoding: str = "cp932", s_width: int = 16,
                 name: str | None = None) -> None:
        super().__init__()
        self.address = address
        self.var_name = name  # the controller's name of the variable (VARNAME.DAT), if it has one
        self.shown_old = old
        if isinstance(old, Unavailable):  # an undefined position: start from zeros
            old = Position(Frame.PULSE, (0,) * 8) if address.var is VarType.P else BasePosition(Frame.PULSE, (0,) * 8)
        self.old = old
        self._frame = getattr(old, "frame", None)  # the frame the fields are in
        self.encoding = encoding
        self.s_width = s_width
        # Esc or Cancel before the confirmation is said like a cancelled confirmation (dialogs.py):
        # closed with nothing said looked like "nothing happened".
        self.cancel_words, self.cancel_kind = f"Edit {address}: cancelled, nothing sent", "write"

    @property
    def var(self) -> VarType:
        return self.address.var

    def compose(self) -> ComposeResult:
        var = self.var
        with Vertical(classes="dialog", id="editor"):
            # The name comes from the controller's VARNAME.DAT: shown, like any controller text.
            title = f"{self.address} {shown(self.var_name)}" if self.var_name else str(self.address)
            # " · ", not "( )": a description may have its own brackets ("real (32-bit float)").
            yield Label(Text(f"Edit {title} · {var.description}", style="bold"))
            yield Label(Text("Now: " + show_value(self.shown_old)))
            if var.positional:
                frames = [Frame.PULSE, Frame.BASE, Frame.ROBOT, Frame.TOOL, Frame.USER] if var is VarType.P \
                    else ([Frame.PULSE, Frame.BASE] if var is VarType.BP else [Frame.PULSE])
                with Horizontal(classes="bar"):
                    yield Label("Frame")
                    yield Select([(f"{f.name} (type {int(f)})", f) for f in frames],  # raw number: §4.2
                                 value=self.old.frame, allow_blank=False, id="frame", compact=True)
                if var is VarType.P:
                    with Grid(classes="fields", id="p-extra"):
                        for key, label, value in (("tool", "Tool", self.old.tool),
                                                  ("user", "User frame", self.old.user_frame),
                                                  ("figure", "Figure", int(self.old.figure))):
                            yield Label(label)
                            yield SteadyInput(str(value), id=key, compact=True)
                with Grid(classes="fields", id="axes"):
                    values = self.old.values()
                    for axis in range(8):
                        yield Label(self._axis_label(self.old.frame, axis), id=f"label{axis}")
                        yield SteadyInput(self._axis_text(values[axis], self.old.frame, axis), id=f"axis{axis}",
                                          compact=True)
            else:
                yield SteadyInput(self._scalar_text(), id="value")
            yield Label(Text(self._rule()), classes="rule")
            yield Label("", id="problem", classes="problem")
            yield from self.buttons("Next: confirm")

    def _scalar_text(self) -> str:
        if isinstance(self.old, float):
            return f"{self.old:.7g}"
        return str(self.old)

    @staticmethod
    def _axis_text(value: float, frame: Frame, axis: int) -> str:
        if not frame.cartesian:
            return str(int(value))
        return f"{value:.3f}" if axis < 3 else f"{value:.4f}"

    def _axis_label(self, frame: Frame, axis: int) -> str:
        if frame.cartesian:
            return CARTESIAN_LABELS[axis]
        return PULSE_LABELS[axis] if self.var is VarType.P else f"Axis {axis + 1}"

    def on_select_changed(self, event: Select.Changed) -> None:
        """A new frame: nothing is converted (a pulse count is no millimetre). The fields are
        relabelled and emptied, or given back their old values when the old frame returns."""
        if event.control.id != "frame" or event.value is Select.NULL:
            return
        event.stop()
        frame = Frame(event.value)
        if frame == self._frame:
            return  # the Select's own first message on opening: nothing changed
        self._frame = frame
        back = frame == self.old.frame
        values = self.old.values()
        for axis in range(8):
            self.query_one(f"#label{axis}", Label).update(self._axis_label(frame, axis))
            self.query_one(f"#axis{axis}", Input).value = self._axis_text(values[axis], frame, axis) if back else ""
        if back:
            self.problem(f"Back to {frame.name}: the values read are in the fields again.")
        else:
            unit = "mm and degrees" if frame.cartesian else "pulses"
            self.problem(f"Frame {frame.name}: the fields were cleared (nothing is converted); "
                         f"type every axis in {unit}.")

    def _rule(self) -> str:
        var = self.var
        problem = self._not_writable()
        if problem:
            return problem
        if var is VarType.S:
            return f"Text of at most {self.s_width} bytes in {self.encoding}."
        if var is VarType.R:
            return "A 32-bit floating point number (stored rounded to float32)."
        if var.positional:
            return "Axes in pulses, or mm (X Y Z) and degrees (Rx Ry Rz) for cartesian frames."
        return f"A whole number: {var.description}."

    def _not_writable(self) -> str:
        """Why this variable cannot be written at all, before anything is typed ("" if it can)."""
        try:
            write_variable(self.var, self.address.index, self.old, s_width=self.s_width, encoding=self.encoding)
        except InvalidRequest as error:
            if "read-only" in str(error):
                return f"{self.address} is read-only: {sentence(error)} Nothing can be written here."
        return ""

    def on_mount(self) -> None:
        first = self.query("Input").first()
        first.focus()

    def value(self) -> Any:
        """The new value, validated; InvalidRequest says what is wrong."""
        var = self.var
        if not var.positional:
            text = self.query_one("#value", Input).value
            expected = EXPECTED.get(var)
            if expected and not text.strip():
                raise InvalidRequest(f"Type {expected}")
            try:
                value = var.parse_value(text, self.encoding, self.s_width)
            except InvalidRequest as error:
                if expected:  # what is wrong, and what is expected instead
                    raise InvalidRequest(f"{sentence(error)} Type {expected}") from None
                raise
            write_variable(var, self.address.index, value, s_width=self.s_width, encoding=self.encoding)
            return value
        frame = Frame(self.query_one("#frame", Select).value)
        values = []
        for axis in range(8):
            text = self.query_one(f"#axis{axis}", Input).value
            what = self._axis_label(frame, axis).split()[0]
            if not text.strip():
                raise InvalidRequest(f"{what} is empty: type a value")
            angle = frame.cartesian and 3 <= axis <= 5
            number = _number(text, what, integer=not frame.cartesian,
                             low=ANGLE[0] if angle else None, high=ANGLE[1] if angle else None)
            values.append(number)
        if var is VarType.P:
            tool = int(_number(self.query_one("#tool", Input).value, "tool", integer=True, low=0, high=63))
            user = int(_number(self.query_one("#user", Input).value, "user frame", integer=True, low=0, high=63))
            figure = int(_number(self.query_one("#figure", Input).value, "figure", integer=True, low=0,
                                 high=255))
            template = Position(frame, (0,) * 8, figure, tool, user, self.old.extended_figure)
            value: Any = template.with_values(values)
        else:
            scale = 1000 if frame.cartesian else 1
            value = BasePosition(frame, tuple(round(v * scale) for v in values))
        for raw in value.axes:
            if not INT32[0] <= raw <= INT32[1]:
                raise InvalidRequest(f"an axis value ({raw}) does not fit in 32 bits")
        # Built, not sent: the request refuses what the controller would (M560-M999 read-only, §5.10).
        write_variable(var, self.address.index, value, s_width=self.s_width, encoding=self.encoding)
        return value

    def submit(self) -> None:
        try:
            value = self.value()
        except InvalidRequest as error:
            self.problem(f"{sentence(error)} Nothing was sent.")
            return
        self.dismiss(value)
