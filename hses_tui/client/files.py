"""File transfers on the file port (PROTOCOL.md §9): list, save (download), load (upload), delete.

Every transfer is lock-step: one block, one ACK. UDP can lose either, so (§10 leaves recovery to
us) a download repeats its last ACK and an upload repeats its last data block a few times before
giving up; the simulator, like a careful controller, resends or re-ACKs idempotently. A list or
download that has received nothing yet may start again with a new request id (it only reads); an
upload is never restarted as a whole, and a delete is sent exactly once.

A list or download is held in memory up to its limit (``max_list_size`` / ``max_download_size``)
and written to disk only when complete (``write_atomically``): a cancelled, stopped or failed
transfer leaves nothing on disk.
"""

from __future__ import annotations

import errno
import logging
import os
import time
from pathlib import Path
from typing import TYPE_CHECKING, Any, Callable, Coroutine

from hses_tui.protocol import (ControllerError, InvalidRequest, Kind, Service, UnknownStatus,
                               check_file_name, encode_name, file_data, file_request,
                               parse_file_list)
from hses_tui.protocol.files import file_name_bytes
from hses_tui.protocol.framing import ANSWER_STATUSES, LAST_BLOCK, MAX_DATA

from . import followed
from ._aio import asyncio
from .blocks import Download, NothingArrived, Upload
from .errors import LocalFileError, OutcomeUnknown, TransferError, Unreachable, known_model

if TYPE_CHECKING:
    from .client import HSESClient
    from .transport import Exchange

__all__ = ["FileListing", "list_files", "read_file", "download", "upload", "delete",
           "download_cmos_backup", "read_file_now", "download_now", "upload_now", "receive_now"]

log = logging.getLogger(__name__)
_SAVE = Service.FILE_SAVE
_monotonic = time.monotonic
NO_MATCH = 0xE2A7  # "file not in the requested file list"
Progress = Callable[[int, "int | None"], None]


class FileListing(list):
    """The controller's file names that are safe to use; ``refused`` holds the others (repr'd).

    A name from the controller is only ever used as one path component inside the target folder,
    and only after protocol.check_file_name accepted it.
    """

    def __init__(self, names: list[str], refused: list[str]) -> None:
        super().__init__(names)
        self.refused: tuple[str, ...] = tuple(refused)


def _answer_service(service: Service) -> int:
    return int(service) | 0x80


def _name_bytes(client: "HSESClient", name: str, pattern: bool = False) -> bytes:
    return encode_name(name, client.config.encoding, pattern=pattern)


def _start_download(client: "HSESClient", exchange: "Exchange", service: Service, payload: bytes,
                    label: str, progress: Progress | None,
                    first_timeout: float | None) -> Download:
    """Send the request first: the transfer is set up while the controller works on it (nothing
    is read before the transfer takes its answers)."""
    exchange.channel.send(file_request(service, exchange.request_id, payload))  # no Exchange hop
    return Download(client, exchange, service, label, progress, first_timeout)


async def _loops_turn(port: Any) -> None:
    """A small file begun inside a follow whose budget is spent (the task ran on in it): the
    loop has its turn first, as the budget says (one pass, not the general path's await of the
    answer), then the file is followed from the task (``Port.follow_in_task``)."""
    await asyncio.sleep(0)
    port.follow_in_task()


def _unreachable(client: "HSESClient", label: str, exc: OSError, more: str = "") -> Unreachable:
    config = client.config
    return Unreachable(f"{label}: cannot send to {config.host}:{config.file_port}: "
                       f"{exc.strerror or exc}{more}")


def _no_answer(client: "HSESClient", label: str, attempts: int,
               first_timeout: float | None) -> Unreachable:
    config = client.config
    wait = first_timeout if first_timeout is not None else config.file_timeout
    return Unreachable(f"{label}: no answer from {config.host}:{config.file_port} after "
                       f"{attempts} attempt(s) of {wait:g} s. Check the address, the file port "
                       "and that HSES file control is enabled.", label)


async def _receive_blocks(client: "HSESClient", service: Service, payload: bytes, label: str,
                          progress: Progress | None, *, first_timeout: float | None = None,
                          attempts: int | None = None, lock: "asyncio.Lock | None" = None,
                          name: str | None = None) -> bytes:
    """Run a controller -> PC transfer (list or save) and return the concatenated data.

    The whole read is this one coroutine: the file lock (``lock``, taken here when given), each
    attempt's transfer awaited here (``_Transfer.begin``); a small job file is one block and
    would pay every coroutine layer per round trip (bench 4). ``name``: a file's save, its name
    checked here (``payload`` and ``label`` follow from it). ``receive_now`` is the same for the
    blocking driver, as a plain function; its own coroutines (a list) come here too and run
    their transfer with ``run_now``."""
    if name is not None:
        payload = file_name_bytes(name, client.config.encoding)  # the name checked here
        label = f"download {name}"
    if lock is not None:
        await lock.acquire()
    try:
        channel = client._file_channel()
        blocking = getattr(channel, "open_now", None) is not None  # the blocking driver's
        attempts = 1 + client.config.retries if attempts is None else attempts
        for attempt in range(attempts):
            if attempt:
                client.stats.retries += 1
            exchange = channel.try_open_exchange(service) or await channel.open_exchange(service)
            timed_out = False
            try:
                try:
                    if blocking:
                        return _start_download(client, exchange, service, payload, label,
                                               progress, first_timeout).run_now()
                    port = exchange.channel
                    if (service is _SAVE and first_timeout is None
                            and (port._follow_end or port.follow_in_task())):
                        # Inside the port's follow: a one-block file read right here.
                        if _monotonic() >= port._follow_end:  # its budget spent: the loop's
                            await _loops_turn(port)  # turn first, then a follow of our own
                        transfer = followed.read(client, exchange, payload, label, progress)
                        if type(transfer) is bytes:
                            return transfer
                    else:
                        transfer = _start_download(client, exchange, service, payload, label,
                                                   progress, first_timeout)
                    try:
                        outcome = transfer.begin()
                        # Done already when begun inside the port's follow (Port.follow_now).
                        return outcome.result() if outcome._state else await outcome
                    except asyncio.CancelledError as cancel:
                        raise transfer.interrupted(cancel) from None
                    finally:
                        transfer.end()
                except NothingArrived:
                    timed_out = True  # nothing came: again with a new id (a list/save only reads)
                except (TransferError, UnknownStatus, asyncio.CancelledError):
                    timed_out = True  # blocks for this id may still come: retire it (quarantine)
                    raise
                except OSError as exc:
                    raise _unreachable(client, label, exc) from None
            finally:
                exchange.close(timed_out=timed_out)
        raise _no_answer(client, label, attempts, first_timeout)
    finally:
        if lock is not None:
            lock.release()


def receive_now(client: "HSESClient", service: Service, payload: bytes, label: str,
                progress: Progress | None, *, first_timeout: float | None = None,
                attempts: int | None = None) -> bytes:
    """``_receive_blocks`` on the blocking driver, with no coroutine (the transfer reads its
    port itself: ``run_now``). A Ctrl-C retires the id as a cancel does."""
    channel = client._file_channel()
    attempts = 1 + client.config.retries if attempts is None else attempts
    for attempt in range(attempts):
        if attempt:
            client.stats.retries += 1
        exchange = channel.try_open_exchange(service) or channel.open_now(service)
        timed_out = False
        try:
            try:
                transfer = _start_download(client, exchange, service, payload, label, progress,
                                           first_timeout)
                return transfer.run_now()
            except NothingArrived:
                timed_out = True
            except (TransferError, UnknownStatus, KeyboardInterrupt):
                timed_out = True
                raise
            except OSError as exc:
                raise _unreachable(client, label, exc) from None
        finally:
            exchange.close(timed_out=timed_out)
    raise _no_answer(client, label, attempts, first_timeout)


async def list_files(client: "HSESClient", pattern: str = "*.JBI") -> FileListing:
    try:
        data = await _receive_blocks(client, Service.FILE_LIST, _name_bytes(client, pattern, True),
                                     f"list {pattern}", None)
    except ControllerError as error:
        if error.code != NO_MATCH:
            raise
        data = b""  # some controllers answer "no file matches" with E2A7 (users.md P8)
    names: list[str] = []
    refused: list[str] = []
    for name in parse_file_list(data, client.config.encoding):
        try:
            names.append(check_file_name(name))
        except InvalidRequest as exc:
            refused.append(repr(name))
            log.warning("refused a file name from the controller: %r (%s)", name, exc)
    return FileListing(names, refused)


def read_file(client: "HSESClient", name: str, progress: Progress | None = None,
              lock: "asyncio.Lock | None" = None) -> Coroutine[Any, Any, bytes]:
    """The coroutine that reads one controller file, under ``lock`` when given (the client's
    file lock): ``_receive_blocks`` itself, not a coroutine around it (bench 4)."""
    return _receive_blocks(client, Service.FILE_SAVE, b"", "", progress, lock=lock, name=name)


def read_file_now(client: "HSESClient", name: str, progress: Progress | None = None) -> bytes:
    """``read_file`` on the blocking driver, as a plain function."""
    return receive_now(client, Service.FILE_SAVE, file_name_bytes(name, client.config.encoding),
                       f"download {name}", progress)


# Batch CMOS backup (PROTOCOL.md §9.5): a save of this fixed path. The path is ours, a constant,
# so it is sent without the file-name check that refuses "/" in every other name.
CMOS_BACKUP_PATH = b"/SPDRV/CMOSBK.BIN"
CMOS_BACKUP_NAME = "CMOSBK.BIN"


async def download_cmos_backup(client: "HSESClient", dest: Path, progress: Progress | None,
                               overwrite: bool, first_block_timeout: float) -> Path:
    """Save the controller's batch CMOS backup as CMOSBK.BIN (atomic, like ``download``).

    Sent once, never restarted: each request makes the controller build a new backup, which
    takes seconds to minutes (hence ``first_block_timeout``). The controller's auto-backup
    device must be RAMDISK (§9.5).
    """
    target = target_path(CMOS_BACKUP_NAME, dest)
    if target.exists() and not overwrite:
        raise LocalFileError(f"{target} already exists; not overwritten (use overwrite / "
                             "--overwrite to replace it). Nothing was downloaded.")
    data = await _receive_blocks(client, Service.FILE_SAVE, CMOS_BACKUP_PATH, "CMOS backup",
                                 progress, first_timeout=first_block_timeout, attempts=1)
    write_atomically(target, data, overwrite=overwrite)
    return target


def _local_error(exc: OSError, what: str) -> LocalFileError:
    # ``what`` says whether it was a read ("cannot read ...") or a write: the advice follows it.
    writing = not what.startswith("cannot read")
    if exc.errno in (errno.ENOSPC, errno.EDQUOT, errno.EFBIG):
        reason = "not enough space on the disk (or file size limit)"
    elif exc.errno == errno.EROFS:
        reason = "the disk is mounted read-only"
    elif exc.errno in (errno.EACCES, errno.EPERM):
        reason = ("permission denied: choose a folder you can write to" if writing
                  else "permission denied: the file is not readable by you")
    elif exc.errno == errno.ENOENT:
        reason = "no such file or folder"
    elif exc.errno == errno.ENOTDIR:
        reason = "a part of the path is not a folder"
    else:
        reason = exc.strerror or str(exc)
    return LocalFileError(f"{what}: {reason}. Nothing was written.")


def target_path(name: str, dest: Path) -> Path:
    """Where a download of ``name`` into ``dest`` (folder or file path) lands."""
    name = check_file_name(name)
    if dest.is_dir():
        return dest / name
    if not dest.parent.is_dir():
        raise LocalFileError(f"cannot save to {dest}: the folder {dest.parent} does not exist")
    return dest


def _download_target(name: str, dest: Path, overwrite: bool) -> Path:
    target = target_path(name, dest)
    if not overwrite and target.exists():
        raise LocalFileError(f"{target} already exists; not overwritten (use overwrite / "
                             "--overwrite to replace it). Nothing was downloaded.")
    check_writable(target.parent)
    return target


def check_writable(folder: Path) -> None:
    """Before a transfer, not after it: a folder the user cannot create files in is said at once,
    with what to do (a download, or a backup's every file, would fail after its transfer)."""
    if not os.access(folder, os.W_OK | os.X_OK):
        raise LocalFileError(f"cannot save into {folder}: the folder is read-only for you; "
                             "choose a folder you can write to. Nothing was downloaded.")


async def download(client: "HSESClient", name: str, dest: "str | Path", progress: Progress | None,
                   overwrite: bool, lock: "asyncio.Lock | None" = None) -> Path:
    """Save one controller file into folder or file ``dest``, under ``lock`` when given."""
    if lock is not None:
        await lock.acquire()
    try:
        target = _download_target(name, Path(dest), overwrite)
        data = await _receive_blocks(client, Service.FILE_SAVE, b"", "", progress, name=name)
        write_atomically(target, data, overwrite=overwrite)
        return target
    finally:
        if lock is not None:
            lock.release()


def download_now(client: "HSESClient", name: str, dest: Path, progress: Progress | None,
                 overwrite: bool) -> Path:
    """``download`` on the blocking driver, as a plain function."""
    target = _download_target(name, dest, overwrite)
    data = read_file_now(client, name, progress)
    write_atomically(target, data, overwrite=overwrite)
    return target


_O_NEW = os.O_WRONLY | os.O_CREAT | os.O_EXCL | getattr(os, "O_BINARY", 0)


def create_beside(target: Path) -> tuple[int, Path]:
    """A new temporary file beside ``target`` (``.NAME.xxxxxxxx.part``), open for writing.

    Made with mode 0o666 less the user's umask, as any new file: ``tempfile.mkstemp`` makes
    0o600, which left every downloaded job, backup and alarm export readable by its owner alone.
    """
    for _ in range(100):
        path = target.with_name(f".{target.name}.{os.urandom(4).hex()}.part")
        try:
            return os.open(path, _O_NEW, 0o666), path
        except FileExistsError:
            continue
    raise FileExistsError(errno.EEXIST, "no free temporary name", str(target.parent))


def write_atomically(target: Path, data: bytes, *, overwrite: bool) -> None:
    """Write to a temporary file beside ``target``, verify, then put it in place in one step.

    Without ``overwrite`` the final step is a hard link, which fails instead of replacing a file
    that appeared meanwhile. On any failure the temporary file is removed: nothing partial stays.
    """
    try:
        fd, tmp = create_beside(target)
    except OSError as exc:
        raise _local_error(exc, f"cannot write into {target.parent}") from None
    try:
        try:
            with os.fdopen(fd, "wb") as out:
                out.write(data)
                out.flush()
                os.fsync(out.fileno())
            if tmp.stat().st_size != len(data):
                raise LocalFileError(f"cannot save {target}: the written size does not match")
            if overwrite:
                os.replace(tmp, target)
            else:
                try:
                    os.link(tmp, target)
                except FileExistsError:
                    raise LocalFileError(f"{target} already exists; not overwritten.") from None
                except OSError:
                    # File systems without hard links: check, then rename (tiny race accepted).
                    if target.exists():
                        raise LocalFileError(f"{target} already exists; not overwritten.") from None
                    os.replace(tmp, target)
        except OSError as exc:
            raise _local_error(exc, f"cannot save {target}") from None
    finally:
        try:
            tmp.unlink()
        except FileNotFoundError:
            pass


_O_READ = os.O_RDONLY | getattr(os, "O_BINARY", 0)


def _read_whole(path: Path) -> bytes:
    """The whole file, read with bare ``os`` calls: ``open`` builds a FileIO and a buffered
    reader around them (10 us against 3.7 us for a job file: a small upload's local cost)."""
    fd = os.open(path, _O_READ)
    try:
        size = os.fstat(fd).st_size
        data = os.read(fd, size + 1)
        if len(data) == size:  # one byte short of the request: the end of a regular file
            return data
        parts = [data]  # grown or shrunk since fstat, a size fstat does not give (/proc), or
        # a read cut at its 2 GiB cap: read on to the end
        while chunk := os.read(fd, 1 << 16):
            parts.append(chunk)
        return b"".join(parts)
    finally:
        os.close(fd)


def upload_source(client: "HSESClient", local_path: Path,
                  name: str | None) -> tuple[str, bytes, bytes]:
    """The name it is stored as, the whole content and the name's bytes: the name checked first,
    then the whole file read (a source vanishing later cannot matter). A bad name or an
    unreadable file fails here, with nothing sent."""
    if name is None:
        name = local_path.name
    name_bytes = file_name_bytes(name, client.config.encoding)
    try:
        data = _read_whole(local_path)
    except OSError as exc:
        raise _local_error(exc, f"cannot read {local_path}") from None
    return name, data, name_bytes


def _start_upload(client: "HSESClient", exchange: "Exchange", label: str, name_bytes: bytes,
                  data: bytes, progress: Progress | None) -> Upload:
    """The request goes first, and the data blocks are built while the controller answers it
    (nothing is read before the transfer takes its answers): blocks of MAX_DATA bytes numbered
    from 1, bit 31 on the last, empty data one empty block (§9.3, as protocol.split_blocks,
    without its list of pairs)."""
    service = Service.FILE_LOAD
    request_id = exchange.request_id
    request = file_request(service, request_id, name_bytes)
    exchange.channel.send(request)  # no Exchange hop
    size = len(data)
    if size <= MAX_DATA:  # one block (every job file): no loop, no slicing
        return Upload(client, exchange, label, [0, 1 | LAST_BLOCK],
                      [request, file_data(service, request_id, 1, data, True)], size, progress)
    datagrams = [request]
    count = -(-size // MAX_DATA)
    blocks = [0]
    for number in range(1, count + 1):
        last = number == count
        blocks.append(number | LAST_BLOCK if last else number)
        datagrams.append(file_data(service, request_id, number,
                                   data[(number - 1) * MAX_DATA:number * MAX_DATA], last))
    return Upload(client, exchange, label, blocks, datagrams, len(data), progress)


async def upload(client: "HSESClient", local_path: "str | Path", name: str | None,
                 progress: Progress | None, lock: "asyncio.Lock | None" = None) -> str:
    """Load a local file into the controller (a write: permitted or refused first), under
    ``lock`` when given; the whole upload is this one coroutine (``_receive_blocks``' why)."""
    path = local_path if isinstance(local_path, Path) else Path(local_path)
    if not client.permissions.writes:
        client.check_permitted(Kind.WRITE, f"upload {name or path.name}")
    if lock is not None:
        await lock.acquire()
    try:
        name, data, name_bytes = upload_source(client, path, name)
        channel = client._file_channel()
        blocking = getattr(channel, "open_now", None) is not None  # the blocking driver's
        service = Service.FILE_LOAD
        label = f"upload {name}"
        exchange = channel.try_open_exchange(service) or await channel.open_exchange(service)
        timed_out = False
        try:
            try:
                port = exchange.channel
                if len(data) <= MAX_DATA and not blocking and (port._follow_end
                                                               or port.follow_in_task()):
                    # Inside the port's follow: a one-block load done right here, the request
                    # sent first and the block built while the controller answers it.
                    if _monotonic() >= port._follow_end:  # its budget spent: the loop's turn
                        await _loops_turn(port)  # first, then a follow of our own
                    request_id = exchange.request_id
                    request = file_request(service, request_id, name_bytes)
                    port.send(request)
                    transfer = followed.load(client, exchange, label, request,
                                             file_data(service, request_id, 1, data, True),
                                             len(data), progress)
                    if transfer is None:
                        return name
                else:
                    transfer = _start_upload(client, exchange, label, name_bytes, data, progress)
                    if blocking:
                        transfer.run_now()
                        return name
                try:
                    outcome = transfer.begin()
                    if outcome._state:  # done: begun inside the port's follow (Port.follow_now)
                        outcome.result()
                    else:
                        await outcome
                except asyncio.CancelledError as cancel:
                    raise transfer.interrupted(cancel) from None
                finally:
                    transfer.end()
            except (TransferError, asyncio.CancelledError):
                timed_out = True  # ACKs for this id may still come: retire it (quarantine)
                raise
            except OSError as exc:
                raise _unreachable(client, label, exc) from None
            return name
        finally:
            exchange.close(timed_out=timed_out)
    finally:
        if lock is not None:
            lock.release()


def upload_now(client: "HSESClient", local_path: Path, name: str | None,
               progress: Progress | None) -> str:
    """``upload`` on the blocking driver, as a plain function (no coroutine per transfer). A
    Ctrl-C retires the id as a cancel does."""
    return load_now(client, *upload_source(client, local_path, name), progress)


def load_now(client: "HSESClient", name: str, data: bytes, name_bytes: bytes,
             progress: Progress | None) -> str:
    """``upload_now`` of a source already read (``upload_source``)."""
    channel = client._file_channel()
    service = Service.FILE_LOAD
    label = f"upload {name}"
    exchange = channel.try_open_exchange(service) or channel.open_now(service)
    timed_out = False
    try:
        try:
            _start_upload(client, exchange, label, name_bytes, data, progress).run_now()
        except (TransferError, KeyboardInterrupt):
            timed_out = True
            raise
        except OSError as exc:
            raise _unreachable(client, label, exc) from None
        return name
    finally:
        exchange.close(timed_out=timed_out)


async def delete(client: "HSESClient", name: str) -> None:
    name = check_file_name(name)
    channel = client._file_channel()
    config = client.config
    label = f"delete {name}"
    service = Service.FILE_DELETE
    exchange = await channel.open_exchange(service)
    timed_out = False
    try:
        try:
            exchange.send(file_request(service, exchange.request_id, _name_bytes(client, name)))
        except OSError as exc:
            raise Unreachable(f"{label}: cannot send to {config.host}:{config.file_port}: "
                              f"{exc.strerror or exc}. Nothing was sent.") from None
        while True:
            try:
                answer = await exchange.receive(config.file_timeout)
            except TimeoutError:
                timed_out = True
                client.stats.timeouts += 1  # the file port does not move the link state
                raise OutcomeUnknown(
                    f"{label}: no answer from {config.host}:{config.file_port} within "
                    f"{config.file_timeout:g} s. The file may or may not have been deleted; the "
                    "request was NOT resent. List the files to check.", label) from None
            if answer.service != _answer_service(service):
                client.stats.discarded_foreign += 1
                continue
            client.stats.answered += 1
            if answer.status not in ANSWER_STATUSES:  # heard, but neither done nor refused (§3.1)
                try:
                    raise UnknownStatus(f"{label}: unknown status 0x{answer.status:02X}", answer.status)
                except UnknownStatus:  # its context tells the app's words what was heard
                    raise OutcomeUnknown(
                        f"{label}: answered with unknown status 0x{answer.status:02X}: outcome unknown "
                        "(PROTOCOL.md §3.1 does not define it). The file may or may not have been "
                        "deleted; the request was NOT resent. List the files to check.", label) from None
            if not answer.ok:
                raise ControllerError(answer.status, answer.added_status, label, known_model(client))
            return
    finally:
        exchange.close(timed_out=timed_out)
