"""Errors and controller text turned into words an operator can act on, never a traceback."""

from __future__ import annotations

import errno

from rich.text import Text

from hses_tui.client import NotPermitted, OutcomeUnknown, TransferError, Unreachable
from hses_tui.protocol import ControllerError, HSESError, InvalidRequest, ProtocolError


def literal(value: object) -> Text:
    """Controller text (alarm, job, file names, S variables) as a literal ``Text``: markup in it
    such as ``[bold]`` is shown as typed and can never change or break the screen."""
    return Text(str(value) if value is not None else "")


def sentence(text: object) -> str:
    """``text`` ending with a full stop (messages from the core often have none)."""
    text = str(text).rstrip()
    return text if text.endswith((".", "!", "?")) else text + "."


def explain(error: BaseException, what: str = "") -> str:
    """One or two sentences saying what went wrong and what to check."""
    prefix = f"{what}: " if what else ""
    if isinstance(error, NotPermitted):
        return (
            f"{prefix}not allowed: the app is read-only for this. Start with --allow-writes / "
            "--allow-control, or arm from the command palette (ctrl+p, 'Arm'). Nothing was sent."
        )
    if isinstance(error, OutcomeUnknown):
        return (
            f"{prefix}no answer from the controller, so the outcome is unknown (the command was "
            "sent once and not repeated). Check the controller before trying again."
        )
    if isinstance(error, Unreachable):
        return f"{prefix}no answer from the controller. Check the network, the address and that HSES is enabled."
    if isinstance(error, ControllerError):
        hint = f" Check: {error.hint}" if error.hint else ""
        return f"{prefix}refused by the controller: {error.meaning} ({error.code_text}).{hint}"
    if isinstance(error, InvalidRequest):
        return f"{prefix}{sentence(error)} Nothing was sent."
    if isinstance(error, TransferError):
        return f"{prefix}transfer failed: {error}"
    if isinstance(error, ProtocolError):
        return f"{prefix}the controller sent an answer that is not valid HSES ({error})."
    if isinstance(error, HSESError):
        return f"{prefix}{error}"
    if isinstance(error, PermissionError):
        return f"{prefix}no permission for {error.filename or 'the local file'}: choose another folder."
    if isinstance(error, FileExistsError):
        return f"{prefix}{error.filename or 'the file'} exists already."
    if isinstance(error, FileNotFoundError):
        return f"{prefix}{error.filename or 'the file'} does not exist."
    if isinstance(error, OSError):
        if error.errno == errno.ENOSPC:
            return f"{prefix}the local disk is full: free some space or choose another folder."
        return f"{prefix}local file problem: {error.strerror or error}."
    return f"{prefix}unexpected problem ({type(error).__name__}: {error})."
