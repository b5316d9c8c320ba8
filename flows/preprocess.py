"""Prefect flow: ingest → interpolate → map → smooth → Parquet → tensors.

Raw items are processed in batches (``preprocess.batch_size`` recordings per task) so
Prefect's per-task overhead stays small next to the work (measured in
``benchmarks/bench_flow_overhead.py``). Each batch task is cached on the content
hash of its input files, the ingest/preprocess settings and the source code of the
stages it runs, so a rerun on unchanged inputs recomputes nothing.
"""

from __future__ import annotations

import hashlib
from collections import defaultdict
from pathlib import Path
from typing import Any

import pandas as pd
from prefect import flow, task
from prefect.context import TaskRunContext

from flows.common import Progress, batched, dataset_name_for, say, stable_hash, task_runner_for
from pipeline.config import Settings, write_effective_config
from pipeline.errors import InputFileError, PipelineError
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
    """Ingest, validate and preprocess one batch; write its angle partitions.

    Returns
    -------
    dict
        ``rows``: ledger rows (one per item, processed or quarantined with reason);
        ``parts``: the Parquet files written.
    """
    from pipeline.ingest.sources import ingest_items
    from pipeline.preprocess.run import preprocess_recording
    from pipeline.preprocess.store import write_angles

    recordings, rows = ingest_items(items, settings.ingest)
    row_by_id = {row["recording_id"]: row for row in rows}
    frames_by_group: dict[tuple[str, str], list[pd.DataFrame]] = defaultdict(list)
    for rec in recordings:
        row = row_by_id[rec.recording_id]
        try:
            frames, quality = preprocess_recording(rec, settings.preprocess)
        except InputFileError as exc:
            row.update(status="quarantined", reason_code=exc.code, reason=exc.reason)
            continue
        for key in ("n_frames", "duration_s", "max_gap_s", "n_long_gaps"):
            if key in quality:
                row[key] = quality[key]
        frames_by_group[(rec.dataset, rec.motion)].append(frames)
    part = stable_hash(sorted(it.item_id for it in items))
    parts = []
    for (dataset, motion), frames_list in sorted(frames_by_group.items()):
        path = write_angles(pd.concat(frames_list, ignore_index=True), angles_dir, dataset, motion, part)
        parts.append(str(path))
    return {"rows": rows, "parts": parts}


@task(name="build-tensors")
def build_tensor_file(processed_dir: str, settings: Settings) -> dict[str, Any]:
    """Zero-padded tensors from the angle dataset and the ledger; returns a summary."""
    from pipeline.ingest.ledger import read_ledger
    from pipeline.preprocess.store import read_angles
    from pipeline.preprocess.tensors import build_tensors, save_tensors

    processed = Path(processed_dir)
    ledger = read_ledger(processed / "recordings.parquet")
    usable = ledger[(ledger["status"] == "processed") & (ledger["label"].astype(str) != "")]
    if usable.empty:
        raise PipelineError(f"no processed, labelled recordings in {processed} to build tensors from")
    frames = read_angles(processed / "angles", recording_ids=list(usable["recording_id"]))
    labels = dict(zip(usable["recording_id"], usable["label"], strict=True))
    groups = dict(zip(usable["recording_id"], usable["subject"].astype(str), strict=True))
    ds = build_tensors(frames, labels, groups, settings.tensors)
    save_tensors(ds, processed / "tensors.npz")
    return {
        "n": int(ds.X.shape[0]),
        "shape": list(ds.X.shape),
        "classes": list(ds.classes),
        "n_long": int(ds.n_long),
        "long_rule": ds.long_rule,
    }


ITEMS_FILE = "items.json"


def write_items(items: list, path: Path) -> Path:
    """Record the raw items of a run (so later stages can re-read one recording)."""
    from dataclasses import asdict

    from pipeline.atomic import write_json_atomic

    return write_json_atomic(path, [asdict(it) for it in items])


def read_items(path: Path) -> dict[str, Any]:
    """recording_id → ``RawItem`` from ``items.json``."""
    import json

    from pipeline.ingest.sources import RawItem

    return {d["item_id"]: RawItem(**d) for d in json.loads(Path(path).read_text())}


def _remove_stale_parts(angles_dir: Path, keep: set[str]) -> int:
    removed = 0
    for path in angles_dir.rglob("*.parquet"):
        if str(path) not in keep:
            path.unlink()
            removed += 1
    return removed


@flow(name="preprocess", log_prints=False, validate_parameters=False)
def preprocess_flow(
    settings: Settings,
    raw_dir: str,
    source: str = "canonical",
    label_set: str | None = None,
    processed_dir: str | None = None,
) -> dict[str, Any]:
    """Ingest and preprocess every raw recording of ``raw_dir`` into ``processed_dir``.

    Writes ``recordings.parquet`` (every raw file accounted for), ``angles/``
    (partitioned Parquet), ``tensors.npz`` (+ JSON) and ``config.json``.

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
    angles_dir = out / "angles"
    write_effective_config(settings, out)

    items, early_rows = discover(source, raw_dir, settings.ingest, label_set=label_set)
    write_items(items, out / ITEMS_FILE)
    batches = list(batched(items, settings.preprocess.batch_size))
    say(f"[preprocess] {dataset}: {len(items)} recordings from {raw_dir} in {len(batches)} batches")
    progress = Progress("preprocess", total=len(batches))
    futures = [preprocess_batch.submit(b, settings, str(angles_dir)) for b in batches]
    rows: list[dict] = list(early_rows)
    parts: set[str] = set()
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
        progress.step(note="(cached)" if fut.state.name == "Cached" else "")
    removed = _remove_stale_parts(angles_dir, parts) if angles_dir.exists() else 0
    ledger_path = write_ledger(rows, out / "recordings.parquet")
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
