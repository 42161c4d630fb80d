"""What a screen may ask of the app it runs in, as a small Protocol: screens type against this,
never import app.py (which imports them). The data itself is the session's."""

from __future__ import annotations

from pathlib import Path
from typing import Any, Protocol

from hses_tui.protocol import Address
from hses_tui.session import AuditTrail, Clock, ControllerSession, Event


class Shell(Protocol):
    session: ControllerSession
    clock: Clock
    download_dir: Path
    context: Any  # tui/context.py: the controller's names and the executing job

    @property
    def client(self) -> Any: ...

    @property
    def info(self) -> Any: ...

    @property
    def events(self) -> list[Event]: ...

    @property
    def audit(self) -> AuditTrail | None: ...

    def poll_now(self) -> None: ...

    def edit_variable(self, address: Address, old: Any) -> None: ...

    def toggle_signal(self, byte: int, bit: int, old: int) -> None: ...

    def list_files(self, pattern: str) -> Any: ...

    def download_file(self, name: str) -> None: ...

    def upload_file(self) -> Any: ...

    def delete_file(self, name: str) -> None: ...
