"""asyncio UDP client for HSES controllers (robot port 10040, file port 10041).

Imports the protocol package and the standard library only (tests/test_import_hygiene.py).
"""

from .client import ClientConfig, HSESClient, Permissions
from .detect import ControllerInfo
from .errors import (LocalFileError, NoAnswer, NotPermitted, OutcomeUnknown, TransferError,
                     Unreachable)
from .files import FileListing
from .link import LinkState, LinkStats

__all__ = [
    "HSESClient", "ClientConfig", "Permissions", "LinkState", "LinkStats", "Unreachable",
    "OutcomeUnknown", "NotPermitted", "TransferError", "LocalFileError", "NoAnswer",
    "ControllerInfo", "FileListing",
]
