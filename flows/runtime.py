"""How the flows talk to Prefect: a quiet, project-local Prefect server.

Prefect 3 starts a temporary API server in a subprocess when ``PREFECT_API_URL`` is
unset. That server shares the console and, when it shuts down, prints the
task-run recorder's cancelled last flush (and, under load, SQLite "database is
locked") as tracebacks (PrefectHQ/prefect#18934). A normal run of this project
must print no traceback, so :func:`prefect_session` starts the same local server
itself with its output going to ``$PREFECT_HOME/server.log``, points the client at
it, and on exit scans that log: the known shutdown noise is ignored, anything else
is reported in one line with the log's path. With ``PREFECT_API_URL`` set (a real
Prefect server) nothing is started and the flows run against that server.

``PREFECT_HOME`` defaults to ``.prefect/`` in the working directory (git-ignored) so
the task cache that makes reruns cheap lives with the project.
"""

from __future__ import annotations

import logging
import os
import re
import signal
import socket
import subprocess
import sys
import time
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

#: Settings applied before Prefect is imported (environment defaults; the user's
#: own environment wins).
PREFECT_ENV_DEFAULTS: dict[str, str] = {
    "PREFECT_SERVER_ANALYTICS_ENABLED": "false",
    "PREFECT_SERVER_DATABASE_TIMEOUT": "60",
    "PREFECT_SERVER_DATABASE_CONNECTION_TIMEOUT": "30",
    "PREFECT_LOGGING_LEVEL": "WARNING",
    "PREFECT_UI_ENABLED": "false",
    "PREFECT_CLI_PROMPT": "false",
    "PREFECT_RESULTS_PERSIST_BY_DEFAULT": "false",
}

#: Server-log lines that are the known shutdown noise, not errors of a run.
_KNOWN_NOISE = re.compile(
    r"CancelledError|Cancelled via cancel scope|task_run_recorder|database is locked"
    r"|send_telemetry_heartbeat|Event loop is closed|GeneratorExit"
)

log = logging.getLogger("kinect_nao.prefect")

#: The latest progress of the running command: stage → (batches done, batches in all).
_PROGRESS: dict[str, tuple[int, int]] = {}


def note_progress(stage: str, done: int, total: int) -> None:
    """Record that ``done`` of ``total`` batches of ``stage`` are finished (and kept)."""
    _PROGRESS.clear()
    _PROGRESS[stage] = (int(done), int(total))


def interrupted_message() -> str:
    """Return the one line printed when a command is interrupted."""
    done, total = next(iter(_PROGRESS.values()), (0, 0))
    return f"interrupted; {done} of {total} batches kept; rerun to continue"


def _raise_interrupt(signum: int, frame: object) -> None:
    raise KeyboardInterrupt(signal.Signals(signum).name)


@contextmanager
def interrupts_as_keyboard_interrupt() -> Iterator[None]:
    """SIGTERM behaves like Ctrl-C (SIGINT) inside the block: a ``KeyboardInterrupt``."""
    previous = signal.getsignal(signal.SIGTERM)
    try:
        signal.signal(signal.SIGTERM, _raise_interrupt)
    except ValueError:  # not the main thread: leave signals alone
        yield
        return
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, previous)


def configure_environment(home: str | Path | None = None) -> Path:
    """Set Prefect's environment defaults (call before importing prefect).

    Returns the ``PREFECT_HOME`` in use.
    """
    if home is not None:
        os.environ["PREFECT_HOME"] = str(Path(home).resolve())
    os.environ.setdefault("PREFECT_HOME", str(Path(".prefect").resolve()))
    for key, value in PREFECT_ENV_DEFAULTS.items():
        os.environ.setdefault(key, value)
    if not os.environ.get("PREFECT_API_URL"):
        # the local server stops with the command: nothing should try to ship logs to it
        # afterwards ("Error logging to API"); a real server keeps Prefect's default
        os.environ.setdefault("PREFECT_LOGGING_TO_API_ENABLED", "false")
    prefect_home = Path(os.environ["PREFECT_HOME"])
    _check_writable(prefect_home)
    return prefect_home


def _check_writable(home: Path) -> None:
    """``PREFECT_HOME`` must be a writable folder (the server database and the task cache)."""
    from pipeline.errors import PipelineError

    try:
        home.mkdir(parents=True, exist_ok=True)
        probe = home / f".write-test-{os.getpid()}"
        probe.write_bytes(b"")
        probe.unlink()
    except OSError as exc:
        raise PipelineError(
            f"PREFECT_HOME={home} is not a writable folder ({exc.strerror or exc}); "
            "set PREFECT_HOME to one, e.g. export PREFECT_HOME=$PWD/.prefect"
        ) from None


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


def _start_server(log_path: Path, timeout_s: float = 60.0) -> tuple[subprocess.Popen, str]:
    """Start Prefect's API app under uvicorn with its output in ``log_path``."""
    import httpx
    import prefect

    port = _free_port()
    _check_port_free(port)
    env = {**os.environ, "PREFECT_UI_ENABLED": "0", "PREFECT__SERVER_EPHEMERAL": "1"}
    env.pop("PREFECT_API_URL", None)
    logf = open(log_path, "ab")  # noqa: SIM115 - closed by the caller via proc
    proc = subprocess.Popen(
        [
            sys.executable, "-m", "uvicorn",
            "--app-dir", str(Path(prefect.__file__).parent.parent),
            "--factory", "prefect.server.api.server:create_app",
            "--host", "127.0.0.1", "--port", str(port),
            "--log-level", "error", "--lifespan", "on",
        ],
        env=env,
        stdout=logf,
        stderr=subprocess.STDOUT,
        stdin=subprocess.DEVNULL,
    )  # fmt: skip
    proc._kinect_nao_log = logf  # type: ignore[attr-defined]
    url = f"http://127.0.0.1:{port}/api"
    deadline = time.monotonic() + timeout_s
    with httpx.Client() as client:
        while time.monotonic() < deadline:
            if proc.poll() is not None:
                logf.close()
                raise server_start_error(log_path, proc.returncode, port)
            try:
                if client.get(f"{url}/health", timeout=2).status_code == 200:
                    return proc, url
            except httpx.HTTPError:
                pass
            time.sleep(0.2)
    proc.kill()
    from pipeline.errors import PipelineError

    raise PipelineError(
        f"the local Prefect server did not start in {timeout_s:.0f} s (machine overloaded?); "
        f"see {log_path}, or set PREFECT_API_URL to a running Prefect server"
    )


def _check_port_free(port: int) -> None:
    from pipeline.errors import PipelineError

    with socket.socket() as s:
        try:
            s.bind(("127.0.0.1", port))
        except OSError:
            raise PipelineError(
                f"the local Prefect server cannot start: port {port} on 127.0.0.1 is taken; "
                "stop what uses it, or set PREFECT_API_URL to a running Prefect server"
            ) from None


#: Server-log patterns → the fix to print (first match wins).
_START_FAILURES: tuple[tuple[re.Pattern[str], str], ...] = (
    (re.compile(r"address already in use|Errno 98", re.I),
     "port {port} is taken; stop what uses it, or set PREFECT_API_URL to a running Prefect server"),
    (re.compile(r"file is not a database|database disk image is malformed|"
                r"Can't locate revision|alembic|no such table|sqlite3?\.\w*Error", re.I),
     "its database {db} is stale or corrupted; delete it (rm {db}) — it only holds run "
     "history, the cached results stay"),
    (re.compile(r"readonly database|Permission denied|Read-only file system", re.I),
     "PREFECT_HOME={home} is not writable; set PREFECT_HOME to a writable folder"),
)  # fmt: skip


def server_start_error(log_path: Path, returncode: int | None, port: int) -> Exception:
    """One clear error (with the fix) for a local server that exited while starting."""
    from pipeline.errors import PipelineError

    try:
        text = log_path.read_text(encoding="utf-8", errors="replace")[-20000:]
    except OSError:
        text = ""
    home = log_path.parent
    for pattern, fix in _START_FAILURES:
        if pattern.search(text):
            detail = fix.format(port=port, db=home / "prefect.db", home=home)
            return PipelineError(
                f"the local Prefect server cannot start: {detail} (log: {log_path})"
            )
    return PipelineError(
        f"the local Prefect server exited with code {returncode} while starting; see {log_path}"
    )


def check_api_reachable(url: str, timeout_s: float = 5.0) -> None:
    """Fail fast when ``PREFECT_API_URL`` points at a server that does not answer."""
    import httpx

    from pipeline.errors import PipelineError

    try:
        response = httpx.get(f"{url.rstrip('/')}/health", timeout=timeout_s)
    except httpx.HTTPError as exc:
        reason = type(exc).__name__
        raise PipelineError(
            f"PREFECT_API_URL={url} is unreachable ({reason}); start that Prefect server, "
            "or unset PREFECT_API_URL to run on a local one"
        ) from None
    if response.status_code != 200:
        raise PipelineError(
            f"PREFECT_API_URL={url} answered {response.status_code} to /health: not a Prefect "
            "API (it should end in /api); fix it, or unset it to run on a local server"
        )


def _stop_server(proc: subprocess.Popen, grace_s: float = 1.5) -> None:
    time.sleep(grace_s)  # let the task-run recorder flush its last batch
    proc.terminate()
    try:
        proc.wait(timeout=10)
    except subprocess.TimeoutExpired:
        proc.kill()
        proc.wait()
    proc._kinect_nao_log.close()  # type: ignore[attr-defined]


def unexpected_server_errors(log_text: str) -> list[str]:
    """Error lines of a server log that are not the known shutdown noise.

    Parameters
    ----------
    log_text : str
        The part of ``server.log`` written during this session.

    Returns
    -------
    list of str
        One entry per traceback or ERROR record whose text matches no known noise.
    """
    blocks: list[str] = []
    current: list[str] = []
    for line in log_text.splitlines():
        starts = line.startswith("Traceback") or re.match(r"^\S.*\|\s*(ERROR|CRITICAL)\s*\|", line)
        if starts and current:
            blocks.append("\n".join(current))
            current = []
        if starts or current:
            current.append(line)
    if current:
        blocks.append("\n".join(current))
    return [b for b in blocks if not _KNOWN_NOISE.search(b)]


def _quiet_prefect_loggers() -> None:
    """Prefect's own run loggers stay quiet.

    A failing task or flow re-raises its exception to the caller, where the CLI prints
    a user error (:class:`~pipeline.errors.PipelineError`) as one line and lets any
    other exception (a bug) surface with its traceback; Prefect logging the same
    exception with its traceback first would print it twice.
    """
    for name in ("prefect", "prefect.server"):
        logging.getLogger(name).setLevel(logging.WARNING)
    for name in (
        "prefect.task_runs",
        "prefect.flow_runs",
        "prefect.task_engine",
        "prefect.flow_engine",
        "prefect.engine",  # "Crash detected! ... interrupt signal" + traceback on Ctrl-C
    ):
        logging.getLogger(name).setLevel(logging.CRITICAL)


@contextmanager
def prefect_session(home: str | Path | None = None) -> Iterator[str]:
    """Run the enclosed flows against a quiet local Prefect server (or ``PREFECT_API_URL``).

    Yields
    ------
    str
        The API URL in use.
    """
    prefect_home = configure_environment(home)
    external = os.environ.get("PREFECT_API_URL")
    if external:
        check_api_reachable(external)
        yield external
        return
    from prefect.settings import PREFECT_API_URL, temporary_settings

    log_path = prefect_home / "server.log"
    offset = log_path.stat().st_size if log_path.exists() else 0
    proc, url = _start_server(log_path)
    try:
        with temporary_settings(updates={PREFECT_API_URL: url}):
            _quiet_prefect_loggers()
            yield url
    finally:
        _stop_server(proc)
        with open(log_path, "rb") as f:
            f.seek(offset)
            text = f.read().decode("utf-8", "replace")
        errors = unexpected_server_errors(text)
        if errors:
            first = errors[0].splitlines()[-1][:200]
            print(
                f"warning: the local Prefect server logged {len(errors)} error(s) "
                f"(first: {first}); full log: {log_path}",
                file=sys.stderr,
            )
