"""Errors the client raises on purpose, in the operator's terms.

The codec's errors (``ControllerError``, ``ProtocolError``, ``InvalidRequest``) pass through
unchanged; these add what only the I/O layer can know: nothing came back, or we refused to send.
"""

from __future__ import annotations

from hses_tui.protocol import ControllerError, HSESError

__all__ = [
    "NoAnswer",
    "Unreachable",
    "OutcomeUnknown",
    "NotPermitted",
    "TransferError",
    "LocalFileError",
    "TransferTooLarge",
    "TransferCancelled",
    "RepeatedBlockRefused",
]


def known_model(client: object) -> str | None:
    """The detected model family ("YRC1000", "?"), None before detect(): a refusal's hint names
    that model's signal numbers only (ControllerError.for_model, PROTOCOL.md §8)."""
    return getattr(getattr(client, "info", None), "family", None)


class NoAnswer(HSESError):
    """Base of the two timeout errors: the controller did not answer in time."""

    def __init__(self, message: str, label: str = "") -> None:
        super().__init__(message)
        self.label = label


class Unreachable(NoAnswer):
    """A read got no answer after its retries (or could not be sent at all).

    Nothing changed on the controller: reads are side-effect free, and a request that could not
    be sent was never executed.
    """


class OutcomeUnknown(NoAnswer):
    """A write or control command was sent once and no answer came back.

    The controller may or may not have executed it. It was deliberately not resent (a robot
    moves; PROTOCOL.md §10: the controller does no duplicate suppression).
    """


class NotPermitted(HSESError):
    """A write or control command was refused locally because it is not armed; nothing was sent."""

    def __init__(self, message: str, label: str = "") -> None:
        super().__init__(message)
        self.label = label


class TransferError(HSESError):
    """A file transfer (port 10041) failed: blocks or ACKs were lost beyond repair.

    ``outcome_unknown`` is True when the controller may have stored (upload) or deleted the file
    even so: the last packet went out but its confirmation never arrived.
    """

    def __init__(self, message: str, *, outcome_unknown: bool = False) -> None:
        super().__init__(message)
        self.outcome_unknown = outcome_unknown


class LocalFileError(TransferError):
    """A local file problem around a transfer: destination exists, folder not writable, disk
    full, upload source missing. Nothing partial is left behind."""


class TransferTooLarge(TransferError):
    """A download or file list grew past its limit (``max_download_size`` / ``max_list_size``):
    a controller or a network fault that never sends the last block. Nothing was saved."""


class TransferCancelled(TransferError):
    """The operator cancelled a transfer (``HSESClient.cancel_transfer``). Nothing was saved; for
    an upload whose last block had gone out, ``outcome_unknown`` is True."""


class RepeatedBlockRefused(ControllerError):
    """The controller refused an upload's data block as out of sequence (E4A1) after the first:
    we send in order, so that block reached it twice (the network repeated it late, or we repeated
    it after a lost ACK; PROTOCOL.md §10). The file was not stored."""

    def _line(self) -> str:
        what = f"{self.label}: " if self.label else ""
        return (f"{what}the controller refused a repeated block ({self.code_text}: a data block "
                "reached it twice, repeated by the network or after a lost ACK). The file was not "
                "stored; upload it again.")
