"""The errors the protocol layer raises. Whose fault it was is part of the type (as in h11)."""

from __future__ import annotations


class HSESError(Exception):
    """Base of every error the HSES core raises on purpose."""


class ProtocolError(HSESError):
    """The peer sent bytes that are not valid HSES (their fault).

    ``code`` is the added-status word a controller would answer with for such a datagram
    (PROTOCOL.md §11.1), or ``None`` when a controller would drop it silently.
    """

    def __init__(self, message: str, code: int | None = None) -> None:
        super().__init__(message)
        self.code = code


class UnknownStatus(ProtocolError):
    """An answer with a status byte PROTOCOL.md §3.1 does not define: heard, but neither a normal
    answer nor a refusal. A read's protocol error; a write's outcome is unknown."""

    def __init__(self, message: str, status: int) -> None:
        super().__init__(message)
        self.status = status


class InvalidRequest(HSESError, ValueError):
    """We refuse to build this request (our side): nothing is sent."""


class ControllerError(HSESError):
    """The controller answered with an error status (PROTOCOL.md §3)."""

    def __init__(self, status: int, added_status: tuple[int, ...] = (), label: str = "",
                 model: str | None = None) -> None:
        self.status = status
        self.added_status = tuple(added_status)
        self.label = label
        from . import codes  # the sentences and hints, loaded with the first refusal (start-up)

        self.meaning = codes.describe(status, self.added_status)
        self.hint = codes.hint(self.code, label, model)
        super().__init__(self._line())

    def for_model(self, model: str | None) -> "ControllerError":
        """The hint for ``model`` only (its CMD REMOTE SEL number, §8), once the client knows the
        model (the codec that raised this does not); unchanged for None. Returns self."""
        if model is not None:
            from . import codes

            self.hint = codes.hint(self.code, self.label, model)
            self.args = (self._line(),)
        return self

    @property
    def code(self) -> int:
        """The first added-status word (0 when the answer carried none)."""
        return self.added_status[0] if self.added_status else 0

    @property
    def code_text(self) -> str:
        if self.code:
            return f"status 0x{self.status:02X}, added status 0x{self.code:04X}"
        return f"status 0x{self.status:02X}"

    def _line(self) -> str:
        what = f"{self.label}: " if self.label else ""
        hint = f" Check: {self.hint}" if self.hint else ""
        return f"{what}refused by the controller: {self.meaning} ({self.code_text}).{hint}"
