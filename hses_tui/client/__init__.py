"""asyncio UDP client for HSES controllers (robot port 10040, file port 10041).

    from hses_tui.client import HSESClient, ClientConfig, Permissions

    async with HSESClient(ClientConfig("192.168.10.31"), Permissions(writes=False)) as client:
        status = await client.read_status()             # every robot command goes through
        values = await client.read_range("D", 0, 100)   # client.execute(op) underneath
        info = await client.detect()                    # model, S width, axes, options
        await client.download("MASTER.JBI", "backups/") # atomic, never a partial file

Modules: ``transport`` (socket, request ids, answer matching), ``link`` (ONLINE / TIMING OUT /
OFFLINE and counters), ``client`` (execute and the conveniences), ``files`` and ``blocks``
(file transfers), ``detect`` (what controller this is), ``errors``.
Imports the protocol package and the standard library only (tests/test_import_hygiene.py).
"""

from .client import ClientConfig, HSESClient, Permissions
from .detect import ControllerInfo
from .errors import (LocalFileError, NoAnswer, NotPermitted, OutcomeUnknown, RepeatedBlockRefused,
                     TransferCancelled, TransferError, TransferTooLarge, Unreachable)
from .files import FileListing
from .link import LinkState, LinkStats

__all__ = [
    "HSESClient", "ClientConfig", "Permissions", "LinkState", "LinkStats", "Unreachable",
    "OutcomeUnknown", "NotPermitted", "TransferError", "LocalFileError", "NoAnswer",
    "ControllerInfo", "FileListing", "TransferTooLarge", "TransferCancelled",
    "RepeatedBlockRefused",
]
