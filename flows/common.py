"""Small helpers shared by the flows: task runners, batching, dataset names, progress."""

from __future__ import annotations

import hashlib
import json
import logging
import os
import sys
import time
from collections.abc import Iterator, Sequence
from dataclasses import asdict, is_dataclass
from pathlib import Path
from typing import Any, TypeVar

from pydantic import BaseModel

from pipeline.config import Settings

T = TypeVar("T")


def task_runner_for(settings: Settings) -> Any:
    """Return the Prefect task runner the settings ask for.

    ``flows.task_runner = "thread"`` → Prefect's ``ThreadPoolTaskRunner``;
    ``"dask"`` → ``prefect_dask.DaskTaskRunner`` (the scale-out path), on an existing
    scheduler when ``flows.dask_address`` is set, else on a local cluster of
    ``flows.max_workers`` single-threaded worker processes.
    """
    from pipeline.errors import ConfigError

    if settings.flows.task_runner == "dask":
        dask_logs_to_file()
        try:
            from prefect_dask import DaskTaskRunner
        except ImportError:  # pragma: no cover - depends on the install
            raise ConfigError(
                "flows.task_runner = 'dask' needs prefect-dask: pip install -e '.[dask]'"
            ) from None
        if settings.flows.dask_address:
            return DaskTaskRunner(address=settings.flows.dask_address)
        return DaskTaskRunner(
            cluster_kwargs={
                "n_workers": settings.flows.max_workers,
                "threads_per_worker": 1,
                "processes": True,
                "dashboard_address": None,
                "silence_logs": False,  # their INFO lines go to the run log (dask_logs_to_file)
            }
        )
    from prefect.task_runners import ThreadPoolTaskRunner

    return ThreadPoolTaskRunner(max_workers=settings.flows.max_workers)


#: Loggers of the Dask stack whose INFO lines go to the run log instead of the console.
_DASK_LOGGERS = ("distributed", "dask", "bokeh", "tornado")


def dask_logs_to_file() -> Path:
    """Send distributed's logs to the run log (:func:`log_path`), not the console.

    Sets dask's ``logging`` configuration through the environment (``DASK_LOGGING``)
    before ``distributed`` is imported, so the scheduler and the worker processes a
    ``LocalCluster`` spawns (they inherit the environment) log there too; a
    ``distributed`` already imported is re-pointed directly. Warnings and errors go
    to the same file; a failing task still raises in the flow.

    Returns
    -------
    Path
        The log file.
    """
    path = log_path().resolve()
    path.parent.mkdir(parents=True, exist_ok=True)
    config = {
        "version": 1,
        "disable_existing_loggers": False,
        "formatters": {"plain": {"format": "%(asctime)s %(name)s %(levelname)s %(message)s"}},
        "handlers": {"file": {"class": "logging.FileHandler", "filename": str(path), "formatter": "plain"}},
        "loggers": {n: {"level": "INFO", "handlers": ["file"], "propagate": False} for n in _DASK_LOGGERS},
    }
    os.environ["DASK_LOGGING"] = repr(config)
    if "distributed" in sys.modules:
        import logging.config

        logging.config.dictConfig(config)
    return path


def batched(items: Sequence[T], size: int) -> Iterator[list[T]]:
    """Consecutive chunks of ``items`` of at most ``size`` elements."""
    for start in range(0, len(items), size):
        yield list(items[start : start + size])


def dataset_name_for(source: str, raw_dir: str | Path, label_set: str | None) -> str:
    """Return the short dataset name of a raw folder (:func:`pipeline.ingest.sources.dataset_name`)."""
    from pipeline.ingest.sources import dataset_name

    return dataset_name(source, raw_dir, label_set)


def stable_hash(*parts: Any) -> str:
    """SHA-256 (hex, 16 chars) of JSON-serialisable parts (dataclasses and settings models allowed)."""

    def default(obj: Any) -> Any:
        if isinstance(obj, BaseModel):
            return obj.model_dump(mode="json")
        if is_dataclass(obj):
            return asdict(obj)
        if isinstance(obj, Path):
            return str(obj)
        return repr(obj)

    blob = json.dumps(parts, sort_keys=True, default=default).encode()
    return hashlib.sha256(blob).hexdigest()[:16]


#: Environment variable naming the run log (default ``$PREFECT_HOME/run.log``, i.e.
#: ``.prefect/run.log``): per-fit and per-batch lines and distributed's INFO logs.
LOG_ENV = "KINECT_NAO_LOG"


def log_path() -> Path:
    """Return the run log file (per-fit lines, per-batch lines, Dask's INFO logs)."""
    default = Path(os.environ.get("PREFECT_HOME", ".prefect")) / "run.log"
    return Path(os.environ.get(LOG_ENV) or default)


def run_logger() -> logging.Logger:
    """Return the ``kinect_nao.run`` logger, writing to :func:`log_path` only (never the console)."""
    logger = logging.getLogger("kinect_nao.run")
    path = log_path()
    if not any(getattr(h, "baseFilename", None) == str(path.resolve()) for h in logger.handlers):
        path.parent.mkdir(parents=True, exist_ok=True)
        handler = logging.FileHandler(path, encoding="utf-8")
        handler.setFormatter(logging.Formatter("%(asctime)s %(name)s %(levelname)s %(message)s"))
        logger.addHandler(handler)
        logger.setLevel(logging.INFO)
        logger.propagate = False
    return logger


def log_only(message: str) -> None:
    """Write one line to the run log, not the console (e.g. a fit's epoch line)."""
    run_logger().info(message)


def _duration(seconds: float) -> str:
    seconds = max(0.0, seconds)
    if seconds < 60:
        return f"{seconds:.0f} s"
    m, s = divmod(int(round(seconds)), 60)
    return f"{m} min {s:02d} s" if m < 60 else f"{m // 60} h {m % 60:02d} min"


class Progress:
    """One overall progress line per stage: counts, elapsed time and an ETA.

    On a terminal the line is rewritten in place; otherwise (``make``, a pipe, CI) a
    line is printed at the first step, then at most every ``every_s`` seconds, and
    at the end. Every step also goes to the run log (:func:`log_only`).

    Parameters
    ----------
    stage : str
        E.g. ``"preprocess"``.
    total : int, optional
        Steps expected (no ETA without it).
    unit : str
        What a step is (``"batches"``, ``"fits"``).
    every_s : float
        Minimum seconds between two printed lines when not on a terminal.
    """

    def __init__(self, stage: str, total: int | None = None, unit: str = "", every_s: float = 10.0) -> None:
        self.stage = stage
        self.total = total
        self.unit = unit
        self.every_s = every_s
        self.done = 0
        _note_progress(self)
        self.t0 = time.monotonic()
        self._last_print = -float("inf")
        self._tty = sys.stdout.isatty()

    def line(self, note: str = "") -> str:
        """Return the progress line for the current count."""
        elapsed = time.monotonic() - self.t0
        of = f"/{self.total}" if self.total else ""
        unit = f" {self.unit}" if self.unit else ""
        eta = ""
        if self.total and 0 < self.done < self.total:
            eta = f", ETA {_duration(elapsed / self.done * (self.total - self.done))}"
        extra = f" {note}" if note else ""
        return f"[{self.stage}] {self.done}{of}{unit} ({_duration(elapsed)} elapsed{eta}){extra}"

    def step(self, n: int = 1, note: str = "") -> None:
        """Count ``n`` finished steps and show the line (throttled)."""
        self.done += n
        _note_progress(self)
        text = self.line(note)
        log_only(text)
        finished = self.total is not None and self.done >= self.total
        now = time.monotonic()
        if self._tty:
            print("\r\033[K" + text, end="\n" if finished else "", file=sys.stdout, flush=True)
        elif finished or self.done == n or now - self._last_print >= self.every_s:
            print(text, file=sys.stdout, flush=True)  # already logged above
            self._last_print = now


def _note_progress(progress: Progress) -> None:
    """Tell the runtime how many batches are done (the interrupt message counts them)."""
    from flows.runtime import note_progress

    note_progress(progress.stage, progress.done, progress.total or 0)


def say(message: str) -> None:
    """Print one progress line and flush (so it shows under `make`); also logged."""
    print(message, file=sys.stdout, flush=True)
    log_only(message)


