"""Small helpers shared by the flows: task runners, batching, dataset names, progress."""

from __future__ import annotations

import hashlib
import json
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
    """The Prefect task runner the settings ask for.

    ``flows.task_runner = "thread"`` → Prefect's ``ThreadPoolTaskRunner``;
    ``"dask"`` → ``prefect_dask.DaskTaskRunner`` (the scale-out path), on an existing
    scheduler when ``flows.dask_address`` is set, else on a local cluster of
    ``flows.max_workers`` single-threaded worker processes.
    """
    from pipeline.errors import ConfigError

    if settings.flows.task_runner == "dask":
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
            }
        )
    from prefect.task_runners import ThreadPoolTaskRunner

    return ThreadPoolTaskRunner(max_workers=settings.flows.max_workers)


def batched(items: Sequence[T], size: int) -> Iterator[list[T]]:
    """Consecutive chunks of ``items`` of at most ``size`` elements."""
    for start in range(0, len(items), size):
        yield list(items[start : start + size])


def dataset_name_for(source: str, raw_dir: str | Path, label_set: str | None) -> str:
    """The short dataset name of a raw folder (:func:`pipeline.ingest.sources.dataset_name`)."""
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


class Progress:
    """Plain progress lines on stdout (Prefect's own loggers are kept at WARNING)."""

    def __init__(self, stage: str, total: int | None = None) -> None:
        self.stage = stage
        self.total = total
        self.done = 0
        _note_progress(self)
        self.t0 = time.monotonic()

    def step(self, n: int = 1, note: str = "") -> None:
        self.done += n
        _note_progress(self)
        elapsed = time.monotonic() - self.t0
        of = f"/{self.total}" if self.total else ""
        extra = f" {note}" if note else ""
        say(f"[{self.stage}] {self.done}{of} ({elapsed:.1f} s){extra}")


def _note_progress(progress: Progress) -> None:
    """Tell the runtime how many batches are done (the interrupt message counts them)."""
    from flows.runtime import note_progress

    note_progress(progress.stage, progress.done, progress.total or 0)


def say(message: str) -> None:
    """Print one progress line and flush (so it shows under `make`)."""
    print(message, file=sys.stdout, flush=True)

