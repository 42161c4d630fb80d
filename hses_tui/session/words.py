"""Errors in words an operator can act on (no Textual, no Rich: the session, the exporter and the
TUI all say the same thing), and the short reason a panel shows in its header."""

from __future__ import annotations

import errno

from hses_tui.client import (LocalFileError, NoAnswer, NotPermitted, OutcomeUnknown, TransferCancelled, TransferError,
                             Unreachable)
from hses_tui.protocol import ControllerError, HSESError, InvalidRequest, ProtocolError, UnknownStatus

__all__ = ["sentence", "explain", "reason_of"]


def sentence(text: object) -> str:
    """``text`` ending with a full stop (messages from the core often have none)."""
    text = str(text).rstrip()
    return text if text.endswith((".", "!", "?")) else text + "."


def _asked(label: str) -> str:
    """ "read B000-B015" -> "the B000-B015 read" (what a header can say in few words)."""
    if label.startswith("read "):
        return f"the {label[5:]} read"
    return label or "the request"


def reason_of(error: BaseException) -> str:
    """Why a read failed, in a few words: "no answer to the B000-B015 read"."""
    if isinstance(error, NoAnswer):
        return f"no answer to {_asked(error.label)}"
    if isinstance(error, ControllerError):
        return f"{_asked(error.label or '')} refused: {error.meaning}" if error.label else f"refused: {error.meaning}"
    if isinstance(error, ProtocolError):
        return "garbled answers"
    return f"{type(error).__name__}: {error}"


def explain(error: BaseException, what: str = "") -> str:
    """One or two sentences saying what went wrong and what to check."""
    prefix = f"{what}: " if what else ""
    if isinstance(error, NotPermitted):
        return (
            f"{prefix}not allowed: the app is read-only for this. Start with --allow-writes / "
            "--allow-control, or arm from the command palette (ctrl+p, 'Arm'). Nothing was sent."
        )
    if isinstance(error, OutcomeUnknown) and isinstance(error.__context__, UnknownStatus):
        return (  # heard, so never "no answer" (issue 9)
            f"{prefix}the controller answered with unknown status 0x{error.__context__.status:02X}, so "
            "the outcome is unknown (the command was sent once and not repeated). Check the "
            "controller before trying again."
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
    if isinstance(error, LocalFileError):  # this computer's file or folder: no transfer failed
        return f"{prefix}{sentence(error)}"
    if isinstance(error, TransferCancelled):
        # The operator's Esc, no failure: the client's words say what was kept or stored
        # (client/blocks.py: "... the last block was never sent, so the controller did not store
        # the file"), and they start with what was asked ("upload X: cancelled by the operator").
        text = str(error)
        return sentence(text if what and text.startswith(what) else f"{prefix}{text}")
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
