"""The balance stage's inputs and outputs around :func:`pipeline.library.retime.balance_and_retime`.

One motion's recordings are balanced from the angle dataset
(:func:`balance_motion`); the per-motion parts are then joined and written
(:func:`write_balance_outputs`): ``balanced.parquet``, ``balance_frames.parquet``,
``balance_recordings.parquet`` under the processed folder, the merged
``reports/balance/balance_summary.csv`` (one block of rows per dataset) and the Fig. 5/6
analogues. Pure file in, file out; the Prefect wiring is ``flows/balance.py``.
"""

from __future__ import annotations

from collections.abc import Iterable
from pathlib import Path
from typing import Any

import pandas as pd

from pipeline import layout
from pipeline.atomic import write_with_atomic
from pipeline.config import Settings


def balance_motion(
    processed_dir: str | Path, recording_ids: list[str], settings: Settings
) -> dict[str, pd.DataFrame]:
    """Balance (and retime-check) one motion's recordings.

    Parameters
    ----------
    processed_dir : str or Path
        A dataset's processed folder (holds the angle dataset).
    recording_ids : list of str
        The recordings to balance.
    settings : Settings
        ``[balance]``, ``[retime]``, ...

    Returns
    -------
    dict
        ``"balanced"``, ``"report"`` (per frame) and ``"per_recording"`` tables of
        :func:`~pipeline.library.retime.balance_and_retime`.
    """
    from pipeline.library.retime import balance_and_retime
    from pipeline.preprocess.store import read_angles

    angles = layout.ProcessedLayout(Path(processed_dir)).angles
    frames = read_angles(angles, recording_ids=recording_ids)
    balanced, report, per_recording = balance_and_retime(frames, settings)
    return {"balanced": balanced, "report": report, "per_recording": per_recording}


def _write_parquet(df: pd.DataFrame, path: Path) -> Path:
    return write_with_atomic(path, lambda tmp: df.to_parquet(tmp, index=False), suffix=".parquet")


def balance_figures(
    processed: Path, balanced: pd.DataFrame, report: pd.DataFrame, out_dir: Path, dataset: str
) -> list[str]:
    """Fig. 5/6 analogues for the single-support recording whose raw margin is worst.

    Parameters
    ----------
    processed : Path
        The dataset's processed folder (raw angles are read from it).
    balanced, report : pandas.DataFrame
        The balanced trajectories and the per-frame balance report.
    out_dir : Path
        ``reports/balance/``.
    dataset : str
        Prefix of the file names.

    Returns
    -------
    list of str
        ``<dataset>_hip_ankle_roll.png`` and ``<dataset>_com_track.png``; empty when no
        frame is in single support.
    """
    from pipeline.preprocess.store import read_angles
    from pipeline.robot.plots import plot_com_track, plot_hip_ankle_roll

    single = report[report["support"].astype(str).isin(["left", "right"])]
    if single.empty:
        return []
    rid = single.groupby("recording_id")["margin_before"].min().idxmin()
    raw = read_angles(layout.ProcessedLayout(processed).angles, recording_ids=[rid])
    raw = raw.sort_values("frame").reset_index(drop=True)
    bal = balanced[balanced["recording_id"] == rid].reset_index(drop=True)
    rep = report[report["recording_id"] == rid].reset_index(drop=True)
    roll_png, com_png = layout.balance_figure_files(dataset)
    paths = [
        plot_hip_ankle_roll(raw, bal, rep, out_dir / roll_png),
        plot_com_track(raw, bal, rep, out_dir / com_png),
    ]
    return [str(p) for p in paths]


def merge_balance_summary(summary: pd.DataFrame, path: Path, dataset: str) -> Path:
    """Replace ``dataset``'s rows of the merged balance summary CSV with ``summary``.

    Parameters
    ----------
    summary : pandas.DataFrame
        This dataset's per-motion summary (a ``dataset`` column).
    path : Path
        ``reports/balance/balance_summary.csv`` (created when absent).
    dataset : str

    Returns
    -------
    Path
        ``path``, written atomically.
    """
    if path.is_file():
        previous = pd.read_csv(path)
        merged = pd.concat([previous[previous["dataset"] != dataset], summary], ignore_index=True)
    else:
        merged = summary
    return write_with_atomic(path, lambda tmp: merged.to_csv(tmp, index=False), suffix=".csv")


def summary_share(report: pd.DataFrame, column: str) -> str:
    """"Before → after" shares of frames inside the support polygon, e.g. "62 % → 100 %".

    Parameters
    ----------
    report : pandas.DataFrame
        Per-frame balance report with ``<column>_before`` and ``<column>_after`` (m).
    column : str
        ``"margin"`` (static CoM) or ``"zmp_margin"``.

    Returns
    -------
    str
    """
    b, a = (report[f"{column}_{w}"] >= 0 for w in ("before", "after"))
    return f"{100 * b.mean():.0f} % → {100 * a.mean():.0f} %"


def write_balance_outputs(
    parts: Iterable[dict[str, pd.DataFrame]], processed: Path, dataset: str, settings: Settings
) -> dict[str, Any]:
    """Join the per-motion parts and write every balance output.

    Parameters
    ----------
    parts : iterable of dict
        :func:`balance_motion` results, in motion order.
    processed : Path
        The dataset's processed folder.
    dataset : str
    settings : Settings
        ``paths.reports_dir`` (where ``balance/`` goes).

    Returns
    -------
    dict
        ``dataset``, ``summary`` (path of the merged CSV), ``figures`` (paths),
        ``n_infeasible`` (frames flagged infeasible), ``n_frames`` and ``shares``
        (:func:`summary_share` of the static CoM and the ZMP margins).
    """
    from pipeline.robot.summary import summarise_by_motion

    parts = list(parts)
    tables = {
        key: pd.concat([p[key] for p in parts], ignore_index=True)
        for key in ("balanced", "report", "per_recording")
    }
    where = layout.ProcessedLayout(processed)
    _write_parquet(tables["balanced"], where.balanced)
    _write_parquet(tables["report"], where.balance_frames)
    _write_parquet(tables["per_recording"], where.balance_recordings)
    summary = summarise_by_motion(tables["per_recording"], tables["report"], dataset)
    reports = layout.reports(settings)
    reports.balance_dir.mkdir(parents=True, exist_ok=True)
    merged = merge_balance_summary(summary, reports.balance_summary, dataset)
    figures = balance_figures(
        processed, tables["balanced"], tables["report"], reports.balance_dir, dataset
    )
    report = tables["report"]
    return {
        "dataset": dataset,
        "summary": str(merged),
        "figures": figures,
        "n_infeasible": int(summary["n_infeasible"].sum()),
        "n_frames": len(report),
        "shares": (summary_share(report, "margin"), summary_share(report, "zmp_margin")),
    }
