"""Two commands on one output folder: the second waits or refuses; stale locks are recovered."""

from __future__ import annotations

import json
import os
import socket
import subprocess
import sys
import threading
import time

import pytest

from pipeline.locking import LOCK_NAME, FolderLockedError, acquire, output_lock, read_lock, release


def _dead_pid() -> int:
    proc = subprocess.Popen([sys.executable, "-c", "pass"])
    proc.wait()
    return proc.pid


def _write_lock(folder, pid, command):
    """A lock file held by a live process ``pid`` on this host, as another command wrote it."""
    lock = {"pid": pid, "host": socket.gethostname(), "command": command, "started_utc": "x"}
    (folder / LOCK_NAME).write_text(json.dumps(lock))


def test_lock_records_the_holder_and_is_released(tmp_path):
    with output_lock([tmp_path / "out"], "train") as (lock,):
        holder = read_lock(lock)
        assert holder["pid"] == os.getpid() and holder["command"] == "train"
        assert holder["host"] == socket.gethostname()
    assert not (tmp_path / "out" / LOCK_NAME).exists()


def test_second_command_refuses_with_the_holder_named(tmp_path):
    holder = subprocess.Popen(
        [sys.executable, "-c", "import time; time.sleep(30)"], stdin=subprocess.DEVNULL
    )
    try:
        folder = tmp_path / "out"
        folder.mkdir()
        _write_lock(folder, holder.pid, "preprocess")
        with pytest.raises(FolderLockedError) as info:
            acquire(folder, "train")
        message = str(info.value)
        assert f"pid {holder.pid}" in message and "kinect-nao preprocess" in message
        assert "\n" not in message and "lock_wait_s" in message
        assert read_lock(folder / LOCK_NAME)["pid"] == holder.pid, "the holder's lock is untouched"
    finally:
        holder.kill()
        holder.wait()


def test_second_command_waits_when_asked(tmp_path):
    folder = tmp_path / "out"
    first = acquire(folder, "preprocess")
    threading.Timer(0.5, release, args=(first,)).start()
    t0 = time.monotonic()
    with output_lock([folder], "train", wait_s=10):
        waited = time.monotonic() - t0
    assert 0.3 < waited < 5


def test_stale_lock_of_a_dead_process_is_taken_over(tmp_path, capsys):
    folder = tmp_path / "out"
    folder.mkdir()
    stale = {
        "pid": _dead_pid(),
        "host": socket.gethostname(),
        "command": "train",
        "started_utc": "x",
    }
    (folder / LOCK_NAME).write_text(json.dumps(stale))
    lock = acquire(folder, "library")
    assert read_lock(lock)["pid"] == os.getpid()
    assert "removed a stale lock" in capsys.readouterr().err


def test_garbage_lock_file_is_stale(tmp_path):
    folder = tmp_path / "out"
    folder.mkdir()
    path = folder / LOCK_NAME
    path.write_text("{not json")
    os.utime(path, (time.time() - 60, time.time() - 60))
    assert read_lock(acquire(folder, "train"))["pid"] == os.getpid()


def test_concurrent_acquirers_get_the_lock_one_at_a_time(tmp_path):
    folder = tmp_path / "out"
    inside, errors = [], []

    def worker(i: int) -> None:
        try:
            with output_lock([folder], f"w{i}", wait_s=20):
                inside.append(i)
                assert len(inside) == 1, "two holders at once"
                time.sleep(0.05)
                inside.remove(i)
        except Exception as exc:  # pragma: no cover - reported below
            errors.append(exc)

    threads = [threading.Thread(target=worker, args=(i,)) for i in range(4)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert not errors


def test_cli_refuses_a_second_ingest_on_the_same_output(tmp_path, canonical_raw):
    folder = tmp_path / "out"
    holder = subprocess.Popen([sys.executable, "-c", "import time; time.sleep(30)"])
    try:
        folder.mkdir()
        _write_lock(folder, holder.pid, "train")
        result = subprocess.run(
            [sys.executable, "-m", "flows.cli", "ingest", "--raw", str(canonical_raw), "--out", str(folder)],
            capture_output=True, text=True, timeout=120,
        )  # fmt: skip
    finally:
        holder.kill()
        holder.wait()
    assert result.returncode == 2
    assert "is in use by `kinect-nao train`" in result.stderr and "Traceback" not in result.stderr
    assert not (folder / "recordings.parquet").exists()
