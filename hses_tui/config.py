"""Settings for one session: command line > environment > config file > defaults.

The file is TOML at ``platformdirs.user_config_path("hses-tui")/config.toml`` (or $HSES_TUI_CONFIG):

    interval = 0.5            # top-level keys are defaults for every controller
    theme = "textual-dark"
    profile = "cell3"         # optional: the controller used when none is named

    [controllers.cell3]
    host = "192.168.10.31"
    port = 10040              # robot port ("robot_port" also accepted)
    file_port = 10041
    watch = ["D000", "B005", "IO1001"]   # what `hses-tui export` reads besides the essentials

    [fleet.line1]             # a list of profiles (`hses-tui export --fleet line1`)
    controllers = ["cell3", "cell4"]

Arming writes or control is deliberately a command-line decision only (``--allow-writes``,
``--allow-control``): a file or an environment variable must never arm a robot silently.
No textual import here: the scripting CLI uses this too.
"""

from __future__ import annotations

import codecs
import os
import sys
import types
from pathlib import Path
from typing import Any, Callable, Mapping

__all__ = ["Settings", "ConfigError", "load_settings", "load_fleet", "config_path", "describe",
           "ENV_PREFIX"]

ENV_PREFIX = "HSES_TUI_"
APP_NAME = "hses-tui"


class ConfigError(Exception):
    """A bad config file, environment value, flag value or unknown profile. Exit status 2."""

    exit_code = 2


def _xdg(variable: str, default: str) -> Path | None:
    """What platformdirs answers on Linux for an XDG folder of ours, without importing it: it
    and the tempfile module it loads were a tenth of ``hses-tui status``'s start-up (issue 14).
    ``$variable`` when it is an absolute path, else ``$HOME/default`` with an absolute $HOME.
    None anywhere else (another platform, no usable $HOME): then platformdirs decides.
    tests/test_config.py checks both agree."""
    if sys.platform != "linux" or "ANDROID_DATA" in os.environ:
        return None
    base = os.environ.get(variable, "")
    if not os.path.isabs(base):
        home = os.environ.get("HOME", "")
        if not os.path.isabs(home):
            return None
        base = os.path.join(home, default)
    return Path(base, APP_NAME)


def _default_log_dir() -> Path:
    state = _xdg("XDG_STATE_HOME", ".local/state")
    if state is not None:
        return state / "log"
    import platformdirs
    return platformdirs.user_log_path(APP_NAME)


class Settings:
    """Everything a session needs; ``sources`` says where each value came from.

    A plain class, not a dataclass: creating that one (28 fields) cost 7 M instructions at every
    start of the CLI (issue 14, start-up). The defaults are class attributes; ``FIELDS`` (every
    setting, in order), ``replace`` (a copy with some values changed), ``==`` and ``repr``
    (``sources`` left out of both) are what the dataclass gave.
    """

    name: str = ""
    host: str = ""
    robot_port: int = 10040
    file_port: int = 10041
    interval: float = 0.5
    timeout: float = 0.5
    file_timeout: float = 2.0
    retries: int = 2
    block_retries: int = 4
    max_download_size: int = 64 * 1024 * 1024
    max_list_size: int = 4 * 1024 * 1024
    transfer_stall: float = 60.0
    encoding: str = "cp932"
    theme: str = "textual-dark"
    allow_writes: bool = False
    allow_control: bool = False
    no_mouse: bool = False
    demo: bool = False
    max_in_flight: int = 1
    download_dir: Path  # the working folder when the Settings were made
    log_dir: Path  # the XDG state folder's log/ (_default_log_dir)
    names_file: Path | None = None  # names where the controller has none: a file or folder (FILES.md format)
    names_refresh: float = 600.0  # seconds between the app's re-reads of the name files (edited on the pendant)
    watch: tuple[str, ...] = ()
    record: str = ""  # a recording of every poll round (strftime codes allowed), "" = none
    profile: str = ""  # the [controllers.NAME] table in use, "" = none (the app saves its watch list there)
    config_file: Path | None = None  # the file read (where the app saves the watch list)
    sources: dict[str, str]  # a new dict for each Settings

    FIELDS: "tuple[str, ...]"  # set below, from the annotations above

    def __init__(self, **values: Any) -> None:
        unknown = values.keys() - _SETTING_NAMES
        if unknown:
            raise TypeError(f"Settings() got unexpected keyword argument(s): {', '.join(sorted(unknown))}")
        self.__dict__.update(values)
        if "download_dir" not in values:
            self.download_dir = Path.cwd()
        if "log_dir" not in values:
            self.log_dir = _default_log_dir()
        if "sources" not in values:
            self.sources = {}

    def replace(self, **changes: Any) -> "Settings":
        """A copy with ``changes`` applied (as ``dataclasses.replace`` did: ``sources`` shared)."""
        values = {name: getattr(self, name) for name in self.FIELDS}
        values.update(changes)
        return Settings(**values)

    def _compared(self) -> tuple:
        return tuple(getattr(self, name) for name in self.FIELDS if name != "sources")

    def __eq__(self, other: object) -> bool:
        return self._compared() == other._compared() if type(other) is type(self) else NotImplemented

    __hash__ = None  # mutable, as the dataclass was

    def __repr__(self) -> str:
        shown = (f"{name}={getattr(self, name)!r}" for name in self.FIELDS if name != "sources")
        return "Settings(" + ", ".join(shown) + ")"

    @property
    def port(self) -> int:
        return self.robot_port

    def client_config(self, **overrides: Any):
        """A ClientConfig for this controller (imported lazily: config stays cheap)."""
        from hses_tui.client import ClientConfig
        values = dict(host=self.host, robot_port=self.robot_port, file_port=self.file_port,
                      timeout=self.timeout, file_timeout=self.file_timeout,
                      retries=self.retries, encoding=self.encoding,
                      max_in_flight=self.max_in_flight, block_retries=self.block_retries,
                      max_download_size=self.max_download_size,
                      max_list_size=self.max_list_size, transfer_stall=self.transfer_stall)
        values.update(overrides)
        return ClientConfig(**values)

    def permissions(self):
        from hses_tui.client import Permissions
        return Permissions(writes=self.allow_writes, control=self.allow_control)


Settings.FIELDS = tuple(name for name in Settings.__annotations__ if name != "FIELDS")
_SETTING_NAMES = frozenset(Settings.FIELDS)


# -- value parsing -----------------------------------------------------------------------------

def _port(value: Any) -> int:
    port = _int(value)
    if not 1 <= port <= 65535:
        raise ValueError("a port is 1-65535")
    return port


def _int(value: Any) -> int:
    if isinstance(value, bool):
        raise ValueError("expected a whole number")
    if isinstance(value, int):
        return value
    if isinstance(value, str):
        return int(value.strip(), 10)
    raise ValueError("expected a whole number")


def _positive_float(value: Any) -> float:
    if isinstance(value, bool):
        raise ValueError("expected a number of seconds")
    number = float(value)
    if not number > 0 or number != number or number == float("inf"):
        raise ValueError("expected a positive number of seconds")
    return number


def _interval(value: Any) -> float:
    number = _positive_float(value)
    if not 0.05 <= number <= 3600:
        raise ValueError("the poll interval is 0.05-3600 s")
    return number


def _retries(value: Any) -> int:
    n = _int(value)
    if not 0 <= n <= 20:
        raise ValueError("retries are 0-20")
    return n


def _block_retries(value: Any) -> int:
    n = _int(value)
    if not 0 <= n <= 100:
        raise ValueError("block retries are 0-100")
    return n


def _byte_limit(value: Any) -> int:
    n = _int(value)
    if not 1024 <= n <= 2**40:
        raise ValueError("a size limit is a number of bytes, at least 1024")
    return n


def _in_flight(value: Any) -> int:
    n = _int(value)
    if not 1 <= n <= 200:
        raise ValueError("max_in_flight is 1-200")
    return n


def _encoding(value: Any) -> str:
    if not isinstance(value, str):
        raise ValueError("expected an encoding name such as cp932")
    try:
        codec = codecs.lookup(value)
    except LookupError:
        raise ValueError(f"unknown encoding {value!r} (try cp932, ascii, latin-1, utf-8)") from None
    # rot13, base64, zlib... are codecs but not text encodings, and UTF-16/32 put NULs into the
    # controller's NUL-terminated fields (PROTOCOL.md §4.1): refuse both here, not at first use.
    if not getattr(codec, "_is_text_encoding", True):
        raise ValueError(f"{value!r} is not a text encoding (try cp932, ascii, latin-1, utf-8)")
    try:
        ascii_compatible = "AZaz09 ".encode(codec.name) == b"AZaz09 "
    except (UnicodeError, LookupError):
        ascii_compatible = False
    if not ascii_compatible:
        raise ValueError(f"{value!r} does not write plain ASCII as ASCII, as the controller's "
                         "text fields need (try cp932, ascii, latin-1, utf-8)")
    return value


def _text(value: Any) -> str:
    if not isinstance(value, str):
        raise ValueError("expected text")
    return value.strip()


def _bool(value: Any) -> bool:
    if isinstance(value, bool):
        return value
    if isinstance(value, str) and value.strip().lower() in ("1", "true", "yes", "on"):
        return True
    if isinstance(value, str) and value.strip().lower() in ("0", "false", "no", "off", ""):
        return False
    raise ValueError("expected true or false")


def _names_file(value: Any) -> Path | None:
    if not isinstance(value, (str, Path)):
        raise ValueError("expected the path of an IONAME.DAT/VARNAME.DAT-format file or of a folder holding them")
    return Path(value).expanduser() if str(value).strip() else None


def _path(value: Any) -> Path:
    if not isinstance(value, (str, Path)) or not str(value):
        raise ValueError("expected a folder path")
    return Path(value).expanduser()


def _watch(value: Any) -> tuple[str, ...]:
    """Addresses as a TOML list, or text separated by commas/spaces (environment); checked by
    the exporter, which knows which ones it can read."""
    items = value.replace(",", " ").split() if isinstance(value, str) else value
    if not isinstance(items, (list, tuple)) or not all(isinstance(i, str) for i in items):
        raise ValueError('expected a list of addresses such as ["D000", "B005-B009", "IO1001"]')
    return tuple(i.strip().upper() for i in items if i.strip())


PARSERS: dict[str, Callable[[Any], Any]] = {
    "name": _text, "host": _text, "robot_port": _port, "file_port": _port,
    "interval": _interval, "timeout": _positive_float, "file_timeout": _positive_float,
    "retries": _retries,
    "block_retries": _block_retries, "max_download_size": _byte_limit,
    "max_list_size": _byte_limit, "transfer_stall": _positive_float,
    "encoding": _encoding, "theme": _text, "allow_writes": _bool, "allow_control": _bool,
    "no_mouse": _bool, "demo": _bool, "max_in_flight": _in_flight, "download_dir": _path,
    "log_dir": _path, "watch": _watch, "names_file": _names_file, "record": _text,
    "names_refresh": _positive_float,
}
# Settings only the command line may give (see module docstring).
FLAG_ONLY = {"allow_writes", "allow_control", "demo"}
FILE_ALIASES = {"port": "robot_port"}
# argparse destination -> setting
ARG_NAMES = {"host": "host", "port": "robot_port", "file_port": "file_port",
             "interval": "interval", "timeout": "timeout", "file_timeout": "file_timeout",
             "retries": "retries", "block_retries": "block_retries",
             "encoding": "encoding", "theme": "theme", "allow_writes": "allow_writes",
             "allow_control": "allow_control", "no_mouse": "no_mouse", "demo": "demo",
             "max_in_flight": "max_in_flight", "download_dir": "download_dir",
             "log_dir": "log_dir", "name": "name", "watch": "watch",
             "record": "record"}


def env_name(setting: str) -> str:
    return ENV_PREFIX + ("PORT" if setting == "robot_port" else setting.upper())


def config_path(environ: Mapping[str, str] = os.environ) -> Path:
    """The config file in use: $HSES_TUI_CONFIG, or the platform's config folder."""
    override = environ.get(ENV_PREFIX + "CONFIG")
    if override:
        return Path(override).expanduser()
    folder = _xdg("XDG_CONFIG_HOME", ".config")
    if folder is None:
        import platformdirs
        folder = platformdirs.user_config_path(APP_NAME)
    return folder / "config.toml"


def _read_file(path: Path, explicit: bool) -> dict[str, Any]:
    try:
        handle = path.open("rb")
    except FileNotFoundError:
        if explicit:
            raise ConfigError(f"config file {path} does not exist (check HSES_TUI_CONFIG / "
                              "--config)") from None
        return {}
    except OSError as exc:
        raise ConfigError(f"cannot read config file {path}: {exc.strerror or exc}") from None
    import tomllib  # only when there is a file to read (start-up, issue 14)

    try:
        with handle:
            return tomllib.load(handle)
    except tomllib.TOMLDecodeError as exc:
        raise ConfigError(f"config file {path} is not valid TOML: {exc}. Fix or remove it.") from None
    except UnicodeDecodeError as exc:
        raise ConfigError(f"config file {path} is not UTF-8 text (byte 0x{exc.object[exc.start]:02X} at "
                          f"offset {exc.start}): TOML files are UTF-8; save it as UTF-8 or remove it.") from None
    except RecursionError:
        raise ConfigError(f"config file {path} nests tables or arrays too deeply to read; a settings file "
                          "needs two levels ([controllers.NAME]). Fix or remove it.") from None
    except OSError as exc:
        raise ConfigError(f"cannot read config file {path}: {exc.strerror or exc}") from None


def _file_table(table: Mapping[str, Any], where: str, path: Path) -> dict[str, Any]:
    """Validated settings from one TOML table (defaults or a [controllers.X] table)."""
    out: dict[str, Any] = {}
    for key, raw in table.items():
        setting = FILE_ALIASES.get(key, key)
        if setting in FLAG_ONLY:
            raise ConfigError(f"{path}: {where}: '{key}' cannot be set in the config file; use "
                              f"--{setting.replace('_', '-')} on the command line")
        if setting not in PARSERS:
            known = ", ".join(sorted(set(PARSERS) - FLAG_ONLY - {"robot_port"} | {"port"}))
            raise ConfigError(f"{path}: {where}: unknown setting '{key}' (known: {known})")
        try:
            out[setting] = PARSERS[setting](raw)
        except (ValueError, TypeError) as exc:
            raise ConfigError(f"{path}: {where}: bad value for '{key}': {raw!r} ({exc})") from None
    return out


def load_settings(args: Any = None, environ: Mapping[str, str] = os.environ) -> Settings:
    """Merge defaults, the config file, the environment and ``args`` (an argparse Namespace whose
    unset options are None/False). Raises ConfigError with a message saying what to fix."""
    settings = Settings()
    sources = {name: "default" for name in Settings.FIELDS if name != "sources"}

    def apply(values: Mapping[str, Any], source: str) -> None:
        for key, value in values.items():
            setattr(settings, key, value)
            sources[key] = source

    # 1. the file
    explicit_path = getattr(args, "config", None)
    path = Path(explicit_path).expanduser() if explicit_path else config_path(environ)
    explicit = bool(explicit_path) or bool(environ.get(ENV_PREFIX + "CONFIG"))
    document = _read_file(path, explicit)
    settings.config_file, sources["config_file"] = path, "file in use" if document else "file missing"
    controllers = document.get("controllers", {})
    if not isinstance(controllers, dict) or not all(isinstance(v, dict) for v in controllers.values()):
        raise ConfigError(f"{path}: 'controllers' must be tables like [controllers.cell3]")
    checked = {name: _file_table(table, f"[controllers.{name}]", path)
               for name, table in controllers.items()}  # a bad entry is reported even if unused
    defaults = {k: v for k, v in document.items()
                if k not in ("controllers", "profile", "defaults", "fleet")}
    if isinstance(document.get("defaults"), dict):
        apply(_file_table(document["defaults"], "[defaults]", path), f"file {path}")
    apply(_file_table(defaults, "top level", path), f"file {path}")

    # 2. which profile: flag > environment > file
    profile = getattr(args, "profile", None) or environ.get(ENV_PREFIX + "PROFILE") or None
    profile_source = "command line --profile" if getattr(args, "profile", None) else (
        f"env {ENV_PREFIX}PROFILE" if profile else "")
    host_given = bool(getattr(args, "host", None) or environ.get(ENV_PREFIX + "HOST"))
    if not profile and not host_given and isinstance(document.get("profile"), str):
        profile, profile_source = document["profile"], f"file {path}"
    if profile:
        if profile not in controllers:
            known = ", ".join(sorted(controllers)) or "none defined"
            raise ConfigError(f"unknown profile {profile!r} (from {profile_source}); profiles in "
                              f"{path}: {known}")
        apply(checked[profile], f"file {path} [controllers.{profile}]")
        settings.profile, sources["profile"] = profile, profile_source
        if sources["name"] == "default":
            settings.name, sources["name"] = profile, profile_source

    # 3. the environment
    for setting, parse in PARSERS.items():
        if setting in FLAG_ONLY or setting == "name":
            continue
        variable = env_name(setting)
        if variable in environ:
            try:
                apply({setting: parse(environ[variable])}, f"env {variable}")
            except (ValueError, TypeError) as exc:
                raise ConfigError(f"environment {variable}={environ[variable]!r}: {exc}") from None

    # 4. the command line
    if args is not None:
        for dest, setting in ARG_NAMES.items():
            value = getattr(args, dest, None)
            if value is None or value is False:
                continue
            try:
                apply({setting: PARSERS[setting](value)}, f"command line --{dest.replace('_', '-')}")
            except (ValueError, TypeError) as exc:
                raise ConfigError(f"--{dest.replace('_', '-')} {value!r}: {exc}") from None

    if not settings.name:
        settings.name = settings.host
        sources["name"] = sources["host"]
    settings.sources = sources
    return settings


def describe(settings: Settings) -> str:
    """One line per setting with where it came from (``hses-tui --print-config``)."""
    from hses_tui.protocol.text import shown  # here: the Text value is no part of `status`'s start-up

    rows = []
    for name in Settings.FIELDS:
        if name == "sources":
            continue
        value = getattr(settings, name)
        # A value or a file name may hold an ESC sequence (an edited config, HSES_TUI_NAME=...):
        # printed as visible symbols, never acting on the terminal (protocol/text.py).
        rows.append((name, shown(value) if value != "" else '""',
                     shown(settings.sources.get(name, "default"))))
    width = max(len(name) for name, _, _ in rows)
    vwidth = max(len(value) for _, value, _ in rows)
    return "\n".join(f"{name:<{width}} = {value:<{vwidth}}  ({source})"
                     for name, value, source in rows)


# Environment values that name one controller: they cannot apply to every member of a fleet.
_ONE_CONTROLLER_ENV = {ENV_PREFIX + n for n in ("HOST", "PORT", "FILE_PORT", "PROFILE")}


def load_fleet(name: str, args: Any = None, environ: Mapping[str, str] = os.environ) -> list[Settings]:
    """The Settings of each profile of ``[fleet.NAME] controllers = [...]``, in the file's order.

    Each member is loaded as with ``--profile MEMBER`` (the file's defaults, then the profile, then
    the environment and the command line), except that an option naming one controller (--host,
    --port, --file-port, HSES_TUI_HOST...) is refused rather than applied to all of them."""
    explicit_path = getattr(args, "config", None)
    path = Path(explicit_path).expanduser() if explicit_path else config_path(environ)
    document = _read_file(path, explicit=True)
    fleets = document.get("fleet", {})
    if not isinstance(fleets, dict) or not all(isinstance(v, dict) for v in fleets.values()):
        raise ConfigError(f'{path}: \'fleet\' must be tables like [fleet.line1] with '
                          'controllers = ["cell3", "cell4"]')
    if name not in fleets:
        known = ", ".join(sorted(fleets)) or "none defined"
        raise ConfigError(f"unknown fleet {name!r}; fleets in {path}: {known}")
    table = fleets[name]
    members = table.get("controllers")
    unknown = set(table) - {"controllers"}
    if unknown or not isinstance(members, list) or not members or not all(
            isinstance(m, str) and m for m in members):
        raise ConfigError(f'{path}: [fleet.{name}] holds one key, controllers = ["cell3", ...] '
                          "(profile names of [controllers.NAME] tables)")
    if len(set(members)) != len(members):
        raise ConfigError(f"{path}: [fleet.{name}] names a controller twice")
    profiles = document.get("controllers", {})
    missing = [m for m in members if not isinstance(profiles, dict) or m not in profiles]
    if missing:
        raise ConfigError(f"{path}: [fleet.{name}] names {', '.join(missing)}, not defined as "
                          "[controllers.NAME] tables")
    for dest in ("host", "port", "file_port", "profile"):
        if getattr(args, dest, None):
            raise ConfigError(f"--{dest.replace('_', '-')} names one controller; it cannot be "
                              f"combined with --fleet {name}")
    env = {k: v for k, v in environ.items() if k not in _ONE_CONTROLLER_ENV}
    if explicit_path is None:
        env[ENV_PREFIX + "CONFIG"] = str(path)
    out = []
    for member in members:
        member_args = types.SimpleNamespace(**{**(vars(args) if args is not None else {}),
                                               "profile": member, "host": None})
        out.append(load_settings(member_args, env))
    return out
