"""Prefect flow: balance (``balance.method``: planned or ABTN) over a dataset's recordings.

Writes ``<processed>/balanced.parquet`` (balanced joint trajectories, ankles included),
``<processed>/balance_frames.parquet`` (the per-frame balance report),
``<processed>/balance_recordings.parquet`` (per-recording stability figures and retime
info, read by the library flow), and ``reports/balance/balance_summary.csv`` (per dataset
and motion: frames, infeasible frames, static and ZMP margins before and after) plus the
Fig. 5/6 analogues. The logic is in :mod:`pipeline.robot.summary` and
:mod:`pipeline.library.retime`.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import pandas as pd
from prefect import flow, task

from flows.common import say, task_runner_for
from pipeline import layout
from pipeline.atomic import write_with_atomic
from pipeline.config import Settings
from pipeline.robot.summary import SUMMARY_COLUMNS, summarise_by_motion

__all__ = ["SUMMARY_COLUMNS", "balance_flow", "run_balance"]

@task(name="balance-motion")
def balance_motion_task(processed_dir: str, recording_ids: list[str], settings: Settings) -> dict[str, Any]:
    """Balance (and retime-check) one motion's recordings; returns the three tables."""
    from pipeline.library.retime import balance_and_retime
    from pipeline.preprocess.store import read_angles

    frames = read_angles(layout.ProcessedLayout(Path(processed_dir)).angles, recording_ids=recording_ids)
    balanced, report, per_recording = balance_and_retime(frames, settings)
    return {"balanced": balanced, "report": report, "per_recording": per_recording}


def _write_parquet(df: pd.DataFrame, path: Path) -> Path:
    return write_with_atomic(path, lambda tmp: df.to_parquet(tmp, index=False), suffix=".parquet")


def _figures(processed: Path, balanced: pd.DataFrame, report: pd.DataFrame, per_rec: pd.DataFrame,
             out_dir: Path, dataset: str) -> list[str]:
    """Fig. 5/6 analogues for the single-support recording whose raw margin is worst."""
    from pipeline.preprocess.store import read_angles
    from pipeline.robot.plots import plot_com_track, plot_hip_ankle_roll

    single = report[report["support"].astype(str).isin(["left", "right"])]
    if single.empty:
        return []
    rid = single.groupby("recording_id")["margin_before"].min().idxmin()
    raw = read_angles(layout.ProcessedLayout(processed).angles, recording_ids=[rid]).sort_values("frame").reset_index(drop=True)
    bal = balanced[balanced["recording_id"] == rid].reset_index(drop=True)
    rep = report[report["recording_id"] == rid].reset_index(drop=True)
    paths = [
        plot_hip_ankle_roll(raw, bal, rep, out_dir / f"{dataset}_hip_ankle_roll.png"),
        plot_com_track(raw, bal, rep, out_dir / f"{dataset}_com_track.png"),
    ]
    return [str(p) for p in paths]


@flow(name="balance", log_prints=False, validate_parameters=False)
def balance_flow(settings: Settings, dataset: str, processed_dir: str | None = None) -> dict[str, Any]:
    """Balance every processed recording of ``dataset``; write tables and figures."""
    from pipeline.ingest.ledger import read_ledger

    processed = Path(processed_dir or Path(settings.paths.processed_dir) / dataset)
    ledger = read_ledger(layout.ProcessedLayout(processed).ledger)
    ok = ledger[ledger["status"] == "processed"]
    by_motion = {m: sorted(g["recording_id"]) for m, g in ok.groupby("motion", sort=True)}
    say(f"[balance] {dataset}: {settings.balance.method} balance on {len(ok)} recordings "
        f"({len(by_motion)} motions)")
    futures = {m: balance_motion_task.submit(str(processed), ids, settings) for m, ids in by_motion.items()}
    parts = {m: f.result() for m, f in futures.items()}
    balanced = pd.concat([p["balanced"] for p in parts.values()], ignore_index=True)
    report = pd.concat([p["report"] for p in parts.values()], ignore_index=True)
    per_rec = pd.concat([p["per_recording"] for p in parts.values()], ignore_index=True)
    where = layout.ProcessedLayout(processed)
    _write_parquet(balanced, where.balanced)
    _write_parquet(report, where.balance_frames)
    _write_parquet(per_rec, where.balance_recordings)
    summary = summarise_by_motion(per_rec, report, dataset)
    out_dir = layout.reports(settings).balance_dir
    out_dir.mkdir(parents=True, exist_ok=True)
    merged_path = out_dir / "balance_summary.csv"
    if merged_path.is_file():
        previous = pd.read_csv(merged_path)
        summary_all = pd.concat([previous[previous["dataset"] != dataset], summary], ignore_index=True)
    else:
        summary_all = summary
    write_with_atomic(merged_path, lambda tmp: summary_all.to_csv(tmp, index=False), suffix=".csv")
    figures = _figures(processed, balanced, report, per_rec, out_dir, dataset)
    n_inf = int(summary["n_infeasible"].sum())
    say(f"[balance] {dataset}: {len(report)} frames, {n_inf} flagged infeasible; inside the true "
        f"support polygon: static CoM {summary_share(report, 'margin')}, ZMP {summary_share(report, 'zmp_margin')}")
    return {"dataset": dataset, "summary": str(merged_path), "figures": figures, "n_infeasible": n_inf}


def summary_share(report: pd.DataFrame, column: str) -> str:
    """"before → after" shares of frames inside the polygon, e.g. "62 % → 100 %"."""
    b, a = (report[f"{column}_{w}"] >= 0 for w in ("before", "after"))
    return f"{100 * b.mean():.0f} % → {100 * a.mean():.0f} %"


def run_balance(settings: Settings, dataset: str, processed_dir: str | None = None) -> dict[str, Any]:
    """Run :func:`balance_flow` with the configured task runner."""
    return balance_flow.with_options(task_runner=task_runner_for(settings))(settings, dataset, processed_dir)
