"""Prefect flow: ABTN balance control over every processed recording of a dataset.

Writes ``<processed>/balanced.parquet`` (balanced joint trajectories, ankles included),
``<processed>/balance_frames.parquet`` (the per-frame ABTN report),
``<processed>/balance_recordings.parquet`` (per-recording stability figures, read by
the library flow), and ``reports/balance/balance_summary.csv`` (per dataset and motion:
frames, infeasible frames, margins before and after) plus the Fig. 5/6 analogues.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd
from prefect import flow, task

from flows.common import say, task_runner_for
from pipeline import layout
from pipeline.atomic import write_with_atomic
from pipeline.config import Settings

SUMMARY_COLUMNS = [
    "dataset", "motion", "n_recordings", "n_frames", "n_infeasible", "min_margin_before_m",
    "min_margin_after_m", "fraction_inside_before", "fraction_inside_after",
]  # fmt: skip


def balance_recordings(frames: pd.DataFrame, settings: Settings) -> tuple[pd.DataFrame, pd.DataFrame, pd.DataFrame]:
    """ABTN over every recording in ``frames`` (rows of several recordings).

    Returns
    -------
    balanced : DataFrame
        Balanced frames (same rows, all NAO joints).
    report : DataFrame
        Per-frame ABTN report with ``recording_id``.
    per_recording : DataFrame
        One row per recording: stability figures of ``stability_summary``.
    """
    from pipeline.robot import balance_trajectory, stability_summary

    # one vectorised call: balance_trajectory groups by recording_id (holds and phase
    # debouncing never cross recordings)
    frames = frames.sort_values(["recording_id", "frame"]).reset_index(drop=True)
    balanced, report = balance_trajectory(frames, settings.balance)
    report.insert(0, "recording_id", frames["recording_id"].to_numpy())
    motions = frames.groupby("recording_id", sort=True)["motion"].first()
    rows = [
        {"recording_id": rid, "motion": motions[rid], "n_frames": len(g), **stability_summary(g)}
        for rid, g in report.groupby("recording_id", sort=True)
    ]
    return balanced, report, pd.DataFrame(rows)


@task(name="balance-motion")
def balance_motion_task(processed_dir: str, recording_ids: list[str], settings: Settings) -> dict[str, Any]:
    """ABTN for one motion's recordings; returns the three tables (small: one motion)."""
    from pipeline.preprocess.store import read_angles

    frames = read_angles(layout.ProcessedLayout(Path(processed_dir)).angles, recording_ids=recording_ids)
    balanced, report, per_recording = balance_recordings(frames, settings)
    return {"balanced": balanced, "report": report, "per_recording": per_recording}


def summarise_by_motion(per_recording: pd.DataFrame, report: pd.DataFrame, dataset: str) -> pd.DataFrame:
    """Per-motion stability table (``SUMMARY_COLUMNS``) from the per-frame reports."""
    motions = per_recording.set_index("recording_id")["motion"]
    rep = report.assign(motion=report["recording_id"].map(motions))
    rows = []
    for motion, g in rep.groupby("motion", sort=True):
        rows.append({
            "dataset": dataset,
            "motion": motion,
            "n_recordings": int(g["recording_id"].nunique()),
            "n_frames": int(len(g)),
            "n_infeasible": int((~g["feasible"].astype(bool)).sum()),
            "min_margin_before_m": float(np.nanmin(g["margin_before"])),
            "min_margin_after_m": float(np.nanmin(g["margin_after"])),
            "fraction_inside_before": float(np.mean(g["margin_before"] >= 0)),
            "fraction_inside_after": float(np.mean(g["margin_after"] >= 0)),
        })  # fmt: skip
    return pd.DataFrame(rows, columns=SUMMARY_COLUMNS)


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
    """Run ABTN on every processed recording of ``dataset``; write tables and figures."""
    from pipeline.ingest.ledger import read_ledger

    processed = Path(processed_dir or Path(settings.paths.processed_dir) / dataset)
    ledger = read_ledger(layout.ProcessedLayout(processed).ledger)
    ok = ledger[ledger["status"] == "processed"]
    by_motion = {m: sorted(g["recording_id"]) for m, g in ok.groupby("motion", sort=True)}
    say(f"[balance] {dataset}: ABTN on {len(ok)} recordings ({len(by_motion)} motions)")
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
    say(f"[balance] {dataset}: {len(report)} frames, {n_inf} flagged infeasible; "
        f"min margin before {summary['min_margin_before_m'].min()*1000:.1f} mm → after "
        f"{summary['min_margin_after_m'].min()*1000:.1f} mm")
    return {"dataset": dataset, "summary": str(merged_path), "figures": figures, "n_infeasible": n_inf}


def run_balance(settings: Settings, dataset: str, processed_dir: str | None = None) -> dict[str, Any]:
    """Run :func:`balance_flow` with the configured task runner."""
    return balance_flow.with_options(task_runner=task_runner_for(settings))(settings, dataset, processed_dir)
