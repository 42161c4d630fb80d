"""Local faults (issue 5): a read-only download folder, a full disk, an existing file of the same
name, an upload source that disappears mid-transfer. Nothing partial may be left behind, and the
operator gets a sentence saying what to do.

A read-only folder and a full disk are real file systems when possible: a read-only / 16 kB tmpfs
mounted for the test (needs root; root ignores permission bits, so chmod alone proves nothing).
Without root the read-only case uses chmod 0555 and the full disk a size-limited process
(RLIMIT_FSIZE, SIGXFSZ ignored, so writes fail with EFBIG) in a subprocess.
"""

from __future__ import annotations

import asyncio
import contextlib
import os
import subprocess
import sys
import textwrap
from pathlib import Path
from typing import Any, Iterator

from hses_tui.client import LocalFileError
from hses_tui.sim import SimConfig

from .common import Row, Scale, app_on, client_for, run_scenarios, simulator
from .controller import BIG, big_job, files_in

REPO = Path(__file__).resolve().parents[1]


@contextlib.contextmanager
def tmpfs(path: Path, options: str) -> Iterator[bool]:
    """Mount a tmpfs at ``path`` with ``options`` ("ro", "size=16k"); yields False when impossible."""
    path.mkdir(parents=True, exist_ok=True)
    mounted = False
    if os.geteuid() == 0:
        mounted = subprocess.run(["mount", "-t", "tmpfs", "-o", options, "tmpfs", str(path)],
                                 capture_output=True, timeout=10).returncode == 0
    try:
        yield mounted
    finally:
        if mounted:
            subprocess.run(["umount", "-l", str(path)], capture_output=True, timeout=10)


async def read_only_folder(folder: Path, scale: Scale) -> Row:
    done = "download into a read-only folder (client and app)"
    f: dict[str, Any] = {}
    target = folder / "ro"
    with tmpfs(target, "ro,size=64k") as mounted:
        if not mounted:
            if os.geteuid() == 0:
                return Row("read-only folder", done, "skipped: cannot mount a read-only tmpfs as root", "SKIP")
            target.mkdir(exist_ok=True)
            target.chmod(0o555)
        f["how"] = "read-only tmpfs" if mounted else "chmod 0555"
        async with simulator(SimConfig(motion=False)) as sim:
            async with client_for(sim) as client:
                try:
                    await client.download("MASTER.JBI", target)
                    f["client"] = "written?!"
                except LocalFileError as exc:
                    f["client"] = str(exc)
            async with app_on(sim, folder / "app", download_dir=target) as run:
                await run.show("files")
                await run.until(lambda: "MASTER.JBI" in run.text(), 10.0, "file list not shown")
                await run.press("d")
                await run.until(lambda: any("read-only" in n or "permission" in n.lower() for n in run.notes()),
                                10.0, "the app did not say why")
                f["app"] = [n for n in run.notes() if "MASTER" in n][-1]
        f["files"] = files_in(target)
        if not mounted:
            target.chmod(0o755)
    ok = "read-only" in f["client"] and not f["files"]
    return Row("read-only folder", done,
               f"{f['how']}: client says {f['client']!r}; app says it too; files left: {len(f['files'])}", ok, f)


_LIMITED = textwrap.dedent("""
    import asyncio, resource, signal, sys
    sys.path.insert(0, {repo!r})
    from hses_tui.client import ClientConfig, HSESClient, LocalFileError
    signal.signal(signal.SIGXFSZ, signal.SIG_IGN)
    resource.setrlimit(resource.RLIMIT_FSIZE, (8192, 8192))
    async def main():
        async with HSESClient(ClientConfig("127.0.0.1", {port}, {file_port}, timeout=0.5)) as c:
            try:
                await c.download({name!r}, {dest!r})
                print("WRITTEN")
            except LocalFileError as exc:
                print("REFUSED", exc)
    asyncio.run(main())
""")


async def full_disk(folder: Path, scale: Scale, method: str = "auto") -> Row:
    """``method``: "auto" (a 16 kB tmpfs when it can be mounted) or "rlimit" (always the subprocess)."""
    data = big_job()
    done = f"download of a {len(data)} B file onto a full disk"
    f: dict[str, Any] = {}
    target = folder / "full"
    with tmpfs(target, "size=16k") if method == "auto" else contextlib.nullcontext(False) as mounted:
        async with simulator(SimConfig(motion=False, file_block_size=479)) as sim:
            sim.state.files.put(BIG, data)
            if mounted:
                f["how"] = "16 kB tmpfs"
                async with client_for(sim) as client:
                    try:
                        await client.download(BIG, target)
                        f["client"] = "written?!"
                    except LocalFileError as exc:
                        f["client"] = str(exc)
            else:
                f["how"] = "RLIMIT_FSIZE 8 kB subprocess"
                target.mkdir(parents=True, exist_ok=True)
                _, port = sim.robot_address
                _, file_port = sim.file_address
                code = _LIMITED.format(repo=str(REPO), port=port, file_port=file_port, name=BIG, dest=str(target))
                proc = await asyncio.create_subprocess_exec(sys.executable, "-c", code,
                                                            stdout=asyncio.subprocess.PIPE,
                                                            stderr=asyncio.subprocess.PIPE)
                out, err = await asyncio.wait_for(proc.communicate(), 60)
                f["client"] = (out.decode() + err.decode()[-300:]).strip()
        f["files"] = files_in(target)
    ok = ("space" in f["client"] or "size limit" in f["client"]) and not f["files"]
    return Row("full disk", done, f"{f['how']}: {f['client']!r}; files left: {len(f['files'])}", ok, f)


async def existing_file(folder: Path, scale: Scale) -> Row:
    done = "download over an existing local file of the same name (client; app: operator cancels)"
    f: dict[str, Any] = {}
    dest = folder / "downloads"
    dest.mkdir(parents=True, exist_ok=True)
    local = dest / "MASTER.JBI"
    local.write_bytes(b"operator's own copy\r\n")
    async with simulator(SimConfig(motion=False)) as sim:
        async with client_for(sim) as client:
            try:
                await client.download("MASTER.JBI", dest)
                f["client"] = "overwritten?!"
            except LocalFileError as exc:
                f["client"] = str(exc)
        async with app_on(sim, folder) as run:
            await run.show("files")
            await run.until(lambda: "MASTER.JBI" in run.text(), 10.0, "file list not shown")
            # The app reads the name files and the job's listing at start (into its cache, not the
            # download folder): count only what happens once they are done.
            await run.until(lambda: not any(w.group in ("names", "job listing") and not w.is_finished
                                            for w in run.app.workers), 20.0, "context still loading")
            saves_before = len(sim.counters.files)
            await run.press("d")
            await run.until(lambda: "exists already" in run.text(), 10.0, "no overwrite question")
            await run.press("escape")
            await run.until(lambda: not run.app._busy, 5.0, "still busy")
        f["transfers after cancel"] = len(sim.counters.files) - saves_before
    f["unchanged"] = local.read_bytes() == b"operator's own copy\r\n"
    f["files"] = files_in(dest)
    ok = "already exists" in f["client"] and f["unchanged"] and f["files"] == ["MASTER.JBI"]
    return Row("existing local file", done,
               f"client refuses ({f['client'][:60]}...); app asks yes or no, cancel leaves it; "
               f"file unchanged: {f['unchanged']}, no extra files", ok, f)


async def vanishing_source(folder: Path, scale: Scale) -> Row:
    data = big_job()
    done = "upload whose local source is deleted after the first block; and one missing at the start"
    f: dict[str, Any] = {}
    src = folder / "GONE.JBI"
    src.write_bytes(data)
    async with simulator(SimConfig(motion=False)) as sim:
        def progress(done_bytes: int, total: int | None) -> None:
            if src.exists():
                src.unlink()

        async with client_for(sim, writes=True) as client:
            stored = await client.upload(src, "GONE.JBI", progress)
            f["stored equal"] = sim.state.files.get(stored) == data
            f["source gone"] = not src.exists()
            try:
                await client.upload(folder / "MISSING.JBI")
                f["missing"] = "sent?!"
            except LocalFileError as exc:
                f["missing"] = str(exc)
        f["loads"] = [x for x in sim.counters.files if x[0] == "load"]
    ok = f["stored equal"] and f["source gone"] and "MISSING" in f["missing"] and len(f["loads"]) == 1
    return Row("upload source vanishes", done,
               f"the whole file is read before sending: controller holds the complete original "
               f"({f['stored equal']}); missing source: {f['missing'][:70]!r}, nothing sent", ok, f)


SCENARIOS = [read_only_folder, full_disk, existing_file, vanishing_source]


async def local_rows(scale: Scale, folder: Path) -> list[Row]:
    return await run_scenarios(SCENARIOS, scale, folder)
