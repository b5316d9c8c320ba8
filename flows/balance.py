"""Prefect flow: balance (``balance.method``: planned or ABTN) over a dataset's recordings.

Writes ``<processed>/balanced.parquet`` (balanced joint trajectories, ankles included),
``<processed>/balance_frames.parquet`` (the per-frame balance report),
``<processed>/balance_recordings.parquet`` (per-recording stability figures and retime
info, read by the library flow), and ``reports/balance/balance_summary.csv`` (per dataset
and motion: frames, infeasible frames, static and ZMP margins before and after) plus the
Fig. 5/6 analogues. The logic is in :mod:`pipeline.balance_outputs`,
:mod:`pipeline.robot.summary` and :mod:`pipeline.library.retime`; each task calls one
function of it.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import pandas as pd
from prefect import flow, task

from flows.common import say, task_runner_for
from pipeline import layout
from pipeline.balance_outputs import summary_share
from pipeline.config import Settings
from pipeline.robot.summary import SUMMARY_COLUMNS

__all__ = ["SUMMARY_COLUMNS", "balance_flow", "run_balance", "summary_share"]


@task(name="balance-motion")
def balance_motion_task(
    processed_dir: str, recording_ids: list[str], settings: Settings
) -> dict[str, pd.DataFrame]:
    """Balance (and retime-check) one motion's recordings (``pipeline.balance_outputs.balance_motion``)."""
    from pipeline.balance_outputs import balance_motion

    return balance_motion(processed_dir, recording_ids, settings)


@task(name="write-balance-outputs")
def write_outputs_task(
    parts: list[dict[str, pd.DataFrame]], processed: Path, dataset: str, settings: Settings
) -> dict[str, Any]:
    """Join and write the tables, the merged summary and the figures (``write_balance_outputs``)."""
    from pipeline.balance_outputs import write_balance_outputs

    return write_balance_outputs(parts, processed, dataset, settings)


@flow(name="balance", log_prints=False, validate_parameters=False)
def balance_flow(
    settings: Settings, dataset: str, processed_dir: str | None = None
) -> dict[str, Any]:
    """Balance every processed recording of ``dataset``; write tables and figures."""
    from pipeline.ingest.ledger import processed_by_motion, read_ledger

    processed = Path(processed_dir or Path(settings.paths.processed_dir) / dataset)
    by_motion = processed_by_motion(read_ledger(layout.ProcessedLayout(processed).ledger))
    n_recordings = sum(len(ids) for ids in by_motion.values())
    say(
        f"[balance] {dataset}: {settings.balance.method} balance on {n_recordings} recordings "
        f"({len(by_motion)} motions)"
    )
    futures = [
        balance_motion_task.submit(str(processed), ids, settings) for ids in by_motion.values()
    ]
    out = write_outputs_task([f.result() for f in futures], processed, dataset, settings)
    static, zmp = out["shares"]
    say(
        f"[balance] {dataset}: {out['n_frames']} frames, {out['n_infeasible']} flagged infeasible; "
        f"inside the true support polygon: static CoM {static}, ZMP {zmp}"
    )
    return {k: out[k] for k in ("dataset", "summary", "figures", "n_infeasible")}


def run_balance(
    settings: Settings, dataset: str, processed_dir: str | None = None
) -> dict[str, Any]:
    """Run :func:`balance_flow` with the configured task runner."""
    return balance_flow.with_options(task_runner=task_runner_for(settings))(
        settings, dataset, processed_dir
    )
