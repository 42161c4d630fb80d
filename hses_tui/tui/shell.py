"""What a screen may ask of the app it runs in, as a small Protocol: screens type against this,
never import app.py (which imports them). The data itself is the session's."""

from __future__ import annotations

from pathlib import Path
from typing import Any, Awaitable, Callable, Protocol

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


class AppShell(Shell, Protocol):
    """The whole shell, as its own pieces (operator.py, file_flows.py, updates.py, navigation.py,
    palette.py) see it: what a screen may use, plus the App's own (notify, dialogs, the DOM) and
    the shell's state. They type ``self`` against this, never HsesApp (app.py imports them)."""

    settings: Any
    controller_name: str
    handle_signals: bool
    _registered: set[str]
    _owner: dict[str, str]
    _pending: dict[Any, Any]
    _paint_timer: Any
    _next_paint: float

    @property
    def status(self) -> Any: ...

    @property
    def alarms(self) -> list[Any]: ...

    @property
    def bar(self) -> Any: ...

    @property
    def active_id(self) -> str: ...

    @property
    def address_label(self) -> str: ...

    @property
    def painting(self) -> bool: ...

    @property
    def screens_shown(self) -> bool: ...

    @property
    def paused_shown(self) -> bool: ...

    @property
    def _interval(self) -> float: ...

    @property
    def _paused(self) -> bool: ...

    def panel(self, screen_id: str) -> Any: ...

    def built(self, screen_id: str) -> Any: ...

    def built_panels(self) -> list[Any]: ...

    async def ready_panel(self, screen_id: str) -> Any: ...

    def with_panel(self, screen_id: str, then: Callable[[Any], Any]) -> None: ...

    def _catch_up(self, panel: Any) -> None: ...

    def log_event(self, kind: str, text: str) -> None: ...

    def _perm(self, kind: str) -> bool: ...

    def _tick(self) -> None: ...

    def _terminal_gone(self) -> None: ...

    # What the pieces call on one another (operator.py, file_flows.py, updates.py, navigation.py, palette.py).
    _refuse: Callable[[str, str], bool]
    _claim: Callable[[str, str], bool]
    _said: Callable[[Any], None]
    write_checked: Callable[..., Awaitable[bool]]
    arm: Callable[[str], Any]
    action_control: Callable[[str], None]
    action_show: Callable[[str], None]
    action_pause: Callable[[], None]
    set_poll_interval: Callable[[float], None]
    choose_interval: Callable[[], Any]
    _register_visible: Callable[[], None]
    _focus_panel: Callable[[str], None]
    _paint_screen_data: Callable[[], None]
    _show_freshness: Callable[[], None]
    _visible_parts: Callable[[], list[str]]
    # operator.py's and file_flows.py's own steps (workers and flows), called on self
    _edit_variable: Callable[..., Any]
    _edit_flow: Callable[..., Awaitable[None]]
    _toggle_signal: Callable[..., Any]
    _hold_now: Callable[[], Any]
    _control: Callable[[str, str], Any]
    _control_flow: Callable[[str, str], Awaitable[None]]
    _job_names: Callable[[Any], Awaitable[list[str] | None]]
    _download: Callable[[str], Any]
    _upload: Callable[[], Any]
    _upload_flow: Callable[[], Awaitable[None]]
    _delete: Callable[[str], Any]

    # Textual's App, as far as the pieces use it.
    def notify(self, message: str, *, title: str = "", **options: Any) -> None: ...

    async def push_screen_wait(self, screen: Any) -> Any: ...

    def push_screen(self, screen: Any, callback: Any = None) -> Any: ...

    def post_message(self, message: Any) -> bool: ...

    def query(self, selector: Any = None) -> Any: ...

    def query_one(self, selector: Any, expect_type: Any = None) -> Any: ...

    def set_timer(self, delay: float, callback: Any = None) -> Any: ...

    def call_later(self, callback: Any, *args: Any) -> bool: ...

    def call_after_refresh(self, callback: Any, *args: Any) -> bool: ...
