"""Prefect flow: read + validate raw recordings into the quarantine ledger.

The ingest stage alone (the preprocess flow runs the same readers and validation
inside its batches): every raw file ends in exactly one ledger row, processed or
quarantined with its reason, in ``<out>/recordings.parquet``.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from prefect import flow, task

from flows.common import Progress, batched, say, task_runner_for
from pipeline import layout
from pipeline.config import Settings, write_effective_config


@task(name="ingest-batch")
def ingest_batch(items: list, settings: Settings) -> list[dict[str, Any]]:
    """Ledger rows of one batch of raw items (never raises for a bad file)."""
    from pipeline.ingest.sources import ingest_items

    _, rows = ingest_items(items, settings.ingest)
    return rows


@flow(name="ingest", log_prints=False, validate_parameters=False)
def ingest_flow(
    settings: Settings, raw_dir: str, source: str, out_dir: str, label_set: str | None = None
) -> dict[str, Any]:
    """Ingest every raw item of ``raw_dir``; write the ledger and the effective config."""
    from pipeline.ingest.accounting import write_accounted_ledger
    from pipeline.ingest.sources import discover

    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    write_effective_config(settings, out, layout.INGEST_CONFIG_FILE)
    items, rows = discover(source, raw_dir, settings.ingest, label_set=label_set)
    batches = list(batched(items, settings.preprocess.batch_size))
    say(f"[ingest] {len(items)} items from {raw_dir} ({source}) in {len(batches)} batches")
    progress = Progress("ingest", total=len(batches))
    futures = [ingest_batch.submit(b, settings) for b in batches]
    for fut in futures:
        rows.extend(fut.result())
        progress.step()
    # raw files seen = processed + quarantined, then the ledger
    path, counts = write_accounted_ledger(source, raw_dir, rows, layout.ProcessedLayout(out).ledger)
    say(f"[ingest] {counts}")
    return {"ledger": str(path), "counts": counts}


def run_ingest(settings: Settings, raw_dir: str, source: str, out_dir: str, label_set: str | None = None) -> dict[str, Any]:
    """Run :func:`ingest_flow` with the configured task runner."""
    return ingest_flow.with_options(task_runner=task_runner_for(settings))(settings, raw_dir, source, out_dir, label_set)
