"""One command at a time per output folder: a lock file holding the holder's pid.

:func:`output_lock` creates ``<folder>/.kinect-nao.lock`` atomically (written
beside it, then hard-linked into place, so a reader never sees a half-written
lock) with the holder's pid, host, command and start time. A second command on the
same folder waits up to ``wait_s`` seconds for it to go, then refuses with one
line naming the holder. A lock whose process is gone (same host, pid not alive) is
stale: it is removed and taken over, with a note on stderr.
"""

from __future__ import annotations

import json
import os
import socket
import sys
import tempfile
import time
from collections.abc import Iterator, Sequence
from contextlib import ExitStack, contextmanager
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

from pipeline.errors import PipelineError
from pipeline.layout import LOCK_FILE

LOCK_NAME = LOCK_FILE


class FolderLockedError(PipelineError):
    """Another live command holds the output folder's lock."""


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:  # exists, owned by someone else
        return True
    return True


def read_lock(path: str | Path) -> dict[str, Any] | None:
    """Return the holder recorded in a lock file (None when absent or unreadable)."""
    try:
        holder = json.loads(Path(path).read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return None
    return holder if isinstance(holder, dict) else None


def is_stale(holder: dict[str, Any] | None) -> bool:
    """Whether a lock's holder is gone: unreadable, or on this host with a dead pid."""
    if holder is None:
        return True
    if holder.get("host") != socket.gethostname():
        return False  # cannot tell for another machine: treat as live
    try:
        return not _alive(int(holder["pid"]))
    except (KeyError, TypeError, ValueError):
        return True


def _try_create(path: Path, command: str) -> bool:
    holder = {
        "pid": os.getpid(),
        "host": socket.gethostname(),
        "command": command,
        "started_utc": datetime.now(UTC).isoformat(timespec="seconds"),
    }
    fd, name = tempfile.mkstemp(prefix=f"{path.name}.", suffix=".tmp", dir=path.parent)
    with os.fdopen(fd, "w", encoding="utf-8") as fh:
        fh.write(json.dumps(holder))
    tmp = Path(name)
    try:
        os.link(tmp, path)  # atomic: fails if the lock exists
        return True
    except FileExistsError:
        return False
    finally:
        tmp.unlink(missing_ok=True)


def _describe(holder: dict[str, Any] | None) -> str:
    if not holder:
        return "another command"
    return (
        f"`kinect-nao {holder.get('command', '?')}` (pid {holder.get('pid', '?')} on "
        f"{holder.get('host', '?')}, since {holder.get('started_utc', '?')})"
    )


def acquire(folder: str | Path, command: str, wait_s: float = 0.0, poll_s: float = 0.5) -> Path:
    """Take the lock of ``folder`` (created if missing); returns the lock file.

    Raises
    ------
    FolderLockedError
        A live holder kept it for longer than ``wait_s``.
    """
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    path = folder / LOCK_NAME
    deadline = time.monotonic() + wait_s
    while True:
        if _try_create(path, command):
            return path
        holder = read_lock(path)
        if holder is None and time.time() - _mtime(path) < 2.0:
            time.sleep(0.05)  # being replaced right now
            continue
        if is_stale(holder):
            print(f"note: removed a stale lock of {_describe(holder)} in {folder}", file=sys.stderr)
            path.unlink(missing_ok=True)
            continue
        if time.monotonic() >= deadline:
            raise FolderLockedError(
                f"{folder} is in use by {_describe(holder)}; wait for it to finish, or pass "
                f"--set flows.lock_wait_s=600 to wait (if that process is gone, delete {path})"
            )
        time.sleep(poll_s)


def _mtime(path: Path) -> float:
    try:
        return path.stat().st_mtime
    except OSError:
        return 0.0


def release(path: str | Path) -> None:
    """Remove a lock file if this process holds it."""
    path = Path(path)
    holder = read_lock(path)
    if holder and holder.get("pid") == os.getpid() and holder.get("host") == socket.gethostname():
        path.unlink(missing_ok=True)


@contextmanager
def output_lock(folders: Sequence[str | Path], command: str, wait_s: float = 0.0) -> Iterator[list[Path]]:
    """Hold the locks of several output folders (taken in sorted order, released on exit).

    Parameters
    ----------
    folders : sequence of str or Path
        Output folders (duplicates and nested repeats are fine).
    command : str
        Recorded in the lock (e.g. ``"train"``).
    wait_s : float
        How long to wait for a live holder before refusing.
    """
    unique = sorted({str(Path(f).resolve()) for f in folders})
    with ExitStack() as stack:
        held = []
        for folder in unique:
            lock = acquire(folder, command, wait_s)
            stack.callback(release, lock)
            held.append(lock)
        yield held
