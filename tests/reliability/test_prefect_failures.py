"""Prefect cannot start or cannot be reached: one clear error with the fix, fast."""

from __future__ import annotations

import socket
import time

import pytest

from flows import runtime
from pipeline.errors import PipelineError


def _closed_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


def test_unreachable_api_url_fails_fast(monkeypatch, tmp_path):
    url = f"http://127.0.0.1:{_closed_port()}/api"
    monkeypatch.setenv("PREFECT_API_URL", url)
    monkeypatch.setenv("PREFECT_HOME", str(tmp_path / "home"))
    t0 = time.monotonic()
    with pytest.raises(PipelineError) as info:
        with runtime.prefect_session():
            pytest.fail("the session must not start")
    assert time.monotonic() - t0 < 10
    message = str(info.value)
    assert f"PREFECT_API_URL={url} is unreachable" in message and "unset PREFECT_API_URL" in message


def test_prefect_home_not_writable(monkeypatch, tmp_path):
    blocker = tmp_path / "file"
    blocker.write_text("a file where a folder should be")
    monkeypatch.delenv("PREFECT_API_URL", raising=False)
    # configure_environment sets PREFECT_HOME itself: let pytest restore it afterwards
    monkeypatch.setenv("PREFECT_HOME", str(tmp_path / "home"))
    with pytest.raises(PipelineError) as info:
        runtime.configure_environment(blocker / "home")
    assert "is not a writable folder" in str(info.value) and "export PREFECT_HOME=" in str(
        info.value
    )


def test_port_taken_is_reported_before_starting(monkeypatch, tmp_path):
    with socket.socket() as busy:
        busy.bind(("127.0.0.1", 0))
        busy.listen()
        port = busy.getsockname()[1]
        monkeypatch.setattr(runtime, "_free_port", lambda: port)
        with pytest.raises(PipelineError, match=f"port {port} on 127.0.0.1 is taken"):
            runtime._start_server(tmp_path / "server.log")


@pytest.mark.parametrize(
    ("log", "expected"),
    [
        (
            "ERROR: [Errno 98] error while attempting to bind: address already in use",
            "port 4242 is taken",
        ),
        ("sqlite3.DatabaseError: file is not a database", "is stale or corrupted; delete it (rm "),
        (
            "alembic.util.exc.CommandError: Can't locate revision identified by 'abc'",
            "stale or corrupted",
        ),
        ("sqlite3.OperationalError: attempt to write a readonly database", "stale or corrupted"),
        ("something else entirely", "exited with code 3 while starting"),
    ],
)
def test_server_start_failures_name_the_fix(tmp_path, log, expected):
    path = tmp_path / "server.log"
    path.write_text(f"Traceback (most recent call last):\n  ...\n{log}\n")
    message = str(runtime.server_start_error(path, 3, 4242))
    assert expected in message and "\n" not in message and str(path) in message


def test_stale_database_gives_one_clear_error(monkeypatch, tmp_path):
    home = tmp_path / "home"
    home.mkdir()
    (home / "prefect.db").write_bytes(b"this is not an SQLite database" * 100)
    monkeypatch.delenv("PREFECT_API_URL", raising=False)
    monkeypatch.setenv("PREFECT_HOME", str(home))
    with pytest.raises(PipelineError) as info:
        with runtime.prefect_session():
            pass
    assert "prefect.db is stale or corrupted; delete it" in str(info.value)
