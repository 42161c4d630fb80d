"""How a command handler says no: the status / added-status pair of an error answer (PROTOCOL.md §3)."""

from __future__ import annotations

from .config import SimConfig


class Refusal(Exception):
    """Raised by a handler; becomes an error answer with no data part (§3.3)."""

    def __init__(self, added: int | None = None, status: int = 0x1F) -> None:
        super().__init__(f"status 0x{status:02X}" + (f" added 0x{added:04X}" if added is not None else ""))
        self.status = status
        self.added: tuple[int, ...] = (added,) if added is not None else ()

    @classmethod
    def code(cls, added: int) -> "Refusal":
        return cls(added)


def bad_command(cfg: SimConfig) -> Refusal:
    """Unknown command number (§11.1 step 8)."""
    return Refusal(status=0x08) if cfg.error_style == "cip" else Refusal(0xA000)


def bad_service(cfg: SimConfig) -> Refusal:
    """Service the command does not allow (step 9): status 0x08 by default."""
    return Refusal(0xA002) if cfg.service_error == "added" else Refusal(status=0x08)


def bad_instance(cfg: SimConfig) -> Refusal:
    """Instance out of range or not existing in this cell (step 10)."""
    return Refusal(status=0x28) if cfg.error_style == "cip" else Refusal(0xA001)


def bad_attribute(cfg: SimConfig) -> Refusal:
    """Attribute not valid for the service (step 11)."""
    return Refusal(status=0x09) if cfg.error_style == "cip" else Refusal(0xA002)


SIZE_ERROR = 0xB003
RANGE_ERROR = 0xB004
