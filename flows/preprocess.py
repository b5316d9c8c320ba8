"""Prefect flow: ingest → interpolate → map → smooth → Parquet → tensors.

Raw items are processed in batches (``preprocess.batch_size`` recordings per task) so
Prefect's per-task overhead stays small next to the work (measured in
``benchmarks/bench_flow_overhead.py``). Each batch task is cached on the content
hash of its input files, the ingest/preprocess settings and the source code of the
stages it runs, so a rerun on unchanged inputs recomputes nothing.
"""

from __future__ import annotations

import hashlib
from pathlib import Path
from typing import Any

import pandas as pd
from prefect import flow, task
from prefect.context import TaskRunContext

from flows.common import Progress, batched, dataset_name_for, say, stable_hash, task_runner_for
from pipeline import layout
from pipeline.config import Settings, write_effective_config
from pipeline.ingest.sources import read_items, write_items  # noqa: F401  (read_items: re-export)
from pipeline.preprocess.batch import preprocess_items, remove_stale_parts, write_tensor_file
from pipeline.recording import sha256_file

#: Source folders whose code, when changed, invalidates the batch cache.
_CODE_DIRS = ("ingest", "preprocess")


def _code_fingerprint() -> str:
    root = Path(__file__).resolve().parent.parent / "pipeline"
    h = hashlib.sha256()
    for sub in _CODE_DIRS:
        for path in sorted((root / sub).rglob("*.py")):
            h.update(path.name.encode())
            h.update(path.read_bytes())
    h.update((root / "joints.py").read_bytes())
    return h.hexdigest()[:16]


def batch_cache_key(context: TaskRunContext, parameters: dict[str, Any]) -> str:
    """Cache key of one batch: input file contents + settings + code.

    Parameters
    ----------
    context : TaskRunContext
        Prefect's task-run context (unused).
    parameters : dict
        The task's bound parameters (``items``, ``settings``, ``angles_dir``).
    """
    items = parameters["items"]
    settings: Settings = parameters["settings"]
    digests: dict[str, str] = {}
    for item in items:
        if item.path not in digests:
            try:
                digests[item.path] = sha256_file(item.path)
            except OSError:
                digests[item.path] = "unreadable"
    described = [(it.item_id, it.source, it.path, digests[it.path], sorted(it.metadata.items())) for it in items]
    return "preprocess-" + stable_hash(
        described,
        settings.ingest,
        settings.preprocess,
        settings.contacts,
        str(Path(parameters["angles_dir"]).resolve()),
        _code_fingerprint(),
    )


@task(
    name="preprocess-batch",
    cache_key_fn=batch_cache_key,
    persist_result=True,
    log_prints=False,
)
def preprocess_batch(items: list, settings: Settings, angles_dir: str) -> dict[str, Any]:
    """One batch (:func:`pipeline.preprocess.batch.preprocess_items`), cached on its inputs."""
    return preprocess_items(items, settings, angles_dir)


@task(name="build-tensors")
def build_tensor_file(processed_dir: str, settings: Settings) -> dict[str, Any]:
    """Zero-padded tensors from the angle dataset and the ledger; returns a summary."""
    return write_tensor_file(processed_dir, settings)


# re-exported for the other flows (the functions live in pipeline/)
ITEMS_FILE = layout.ITEMS_FILE
_remove_stale_parts = remove_stale_parts


def _run_batches(
    batches: list[list], settings: Settings, angles_dir: Path, early_rows: list[dict]
) -> tuple[list[dict], set[str], list[dict], int]:
    """Submit every batch task and collect its results, in batch order.

    A cached result whose part files were deleted is recomputed (cache refreshed).

    Parameters
    ----------
    batches : list of list
        Raw items per batch.
    settings : Settings
    angles_dir : Path
        The dataset's ``angles/`` folder.
    early_rows : list of dict
        Ledger rows from discovery (quarantined before preprocessing); copied, then extended.

    Returns
    -------
    rows : list of dict
        Ledger rows: ``early_rows`` then every batch's.
    parts : set of str
        Parquet part files written.
    floors : list of dict
        Floor records of every batch.
    n_cached : int
        Batches whose cached result was used.
    """
    progress = Progress("preprocess", total=len(batches), unit="batches")
    futures = [preprocess_batch.submit(b, settings, str(angles_dir)) for b in batches]
    rows: list[dict] = list(early_rows)
    parts: set[str] = set()
    floors: list[dict] = []
    n_cached = 0
    for batch, fut in zip(batches, futures, strict=True):
        result = fut.result()
        if not all(Path(p).exists() for p in result["parts"]):
            # a cached result whose files were deleted: recompute this batch
            result = preprocess_batch.with_options(refresh_cache=True)(batch, settings, str(angles_dir))
        elif fut.state.name == "Cached":
            n_cached += 1
        rows.extend(result["rows"])
        parts.update(result["parts"])
        floors.extend(result.get("floors", []))
        progress.step(note="(cached)" if fut.state.name == "Cached" else "")
    return rows, parts, floors, n_cached


@flow(name="preprocess", log_prints=False, validate_parameters=False)
def preprocess_flow(
    settings: Settings,
    raw_dir: str,
    source: str = "canonical",
    label_set: str | None = None,
    processed_dir: str | None = None,
) -> dict[str, Any]:
    """Ingest and preprocess every raw recording of ``raw_dir`` into ``processed_dir``.

    Writes ``recordings.parquet`` (every raw file accounted for), ``angles/`` and
    ``skeleton/`` (partitioned Parquet), ``floors.parquet``, ``tensors.npz`` (+ JSON)
    and ``config.json``.

    Returns
    -------
    dict
        Counts (processed, quarantined, by reason), batches run/cached, tensor shape.
    """
    from pipeline.ingest.ledger import ledger_counts, write_ledger
    from pipeline.ingest.sources import discover

    dataset = dataset_name_for(source, raw_dir, label_set)
    out = Path(processed_dir or Path(settings.paths.processed_dir) / dataset)
    out.mkdir(parents=True, exist_ok=True)
    angles_dir = layout.ProcessedLayout(out).angles
    write_effective_config(settings, out)

    items, early_rows = discover(source, raw_dir, settings.ingest, label_set=label_set)
    write_items(items, out / ITEMS_FILE)
    batches = list(batched(items, settings.preprocess.batch_size))
    say(f"[preprocess] {dataset}: {len(items)} recordings from {raw_dir} in {len(batches)} batches")
    rows, parts, floors, n_cached = _run_batches(batches, settings, angles_dir, early_rows)
    removed = _remove_stale_parts(angles_dir, parts) if angles_dir.exists() else 0
    removed += remove_stale_parts(layout.ProcessedLayout(out).skeleton, parts)
    from pipeline.preprocess.store import write_floors

    write_floors(floors, layout.ProcessedLayout(out).floors)
    from pipeline.ingest.accounting import check_accounting

    check_accounting(source, raw_dir, pd.DataFrame(rows))  # raw files seen = processed + quarantined
    ledger_path = write_ledger(rows, layout.ProcessedLayout(out).ledger)
    counts = ledger_counts(pd.DataFrame(rows))
    summary: dict[str, Any] = {
        "dataset": dataset,
        "processed_dir": str(out),
        "ledger": str(ledger_path),
        "counts": counts,
        "n_batches": len(batches),
        "n_cached": n_cached,
        "stale_parts_removed": removed,
    }
    say(f"[preprocess] {dataset}: {counts}")
    if counts.get("processed", 0):
        summary["tensors"] = build_tensor_file(str(out), settings)
        say(f"[preprocess] tensors {summary['tensors']['shape']} ({summary['tensors']['n_long']} long sequences: {summary['tensors']['long_rule']})")
    return summary


def run_preprocess(settings: Settings, raw_dir: str, source: str, label_set: str | None = None,
                   processed_dir: str | None = None) -> dict[str, Any]:
    """Run :func:`preprocess_flow` with the task runner the settings ask for."""
    return preprocess_flow.with_options(task_runner=task_runner_for(settings))(
        settings, raw_dir, source, label_set, processed_dir
    )
