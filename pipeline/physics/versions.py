"""The physics table: three versions of each recording, simulated and summarised per motion.

Versions (issue 10): ``raw`` (the mapped angles as they are), ``abtn`` (the paper's
Algorithms 1-2, ``balance.method = "abtn"``) and ``planned`` (the planned CoM balance,
``balance.method = "planned"``). All three go through the same export path (the
library's trajectory function: retimed to NAO's limits with a StandInit lead-in where
``pipeline.library.retime`` exists), so only the balance differs between them.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from pipeline import layout
from pipeline.joints import NAO_JOINTS
from pipeline.physics.params import physics_params
from pipeline.physics.verdict import PhysicsVerdict, check_trajectory, run_failure

VERSIONS: tuple[str, ...] = ("raw", "abtn", "planned")

#: Per-recording columns of ``physics_recordings.csv`` (then one ``fell_<run>`` per run).
RECORDING_COLUMNS: tuple[str, ...] = (
    "dataset", "motion", "recording_id", "version", "passed", "reason", "n_falls",
    "min_height_ratio", "max_tilt_deg", "slip_mm", "lift_unloaded", "lifts_foot",
    "duration_s", "sim_s", "wall_s",
)  # fmt: skip


def run_label(stiffness: float, variant: str) -> str:
    """Column tag of one run: ``k50``, ``k100``, ``robust``."""
    return "robust" if variant != "nominal" else f"k{stiffness:g}"


def sample_recordings(recordings: pd.DataFrame, per_motion: int, seed: int) -> pd.DataFrame:
    """Draw a seeded sample of ``per_motion`` recordings of each motion (0 = all).

    Parameters
    ----------
    recordings : DataFrame
        ``recording_id``, ``motion`` (one row per recording).

    Returns
    -------
    DataFrame
        The chosen rows, sorted by motion then recording id.
    """
    rec = recordings.drop_duplicates("recording_id").sort_values(["motion", "recording_id"])
    if per_motion <= 0:
        return rec.reset_index(drop=True)
    rng = np.random.default_rng(seed)
    keys = rng.random(len(rec))
    rank = rec.assign(_k=keys).groupby("motion")["_k"].rank(method="first")
    return rec[rank.to_numpy() <= per_motion].reset_index(drop=True)


def balance_settings_for(balance_settings: Any, method: str) -> Any | None:
    """``balance_settings`` with ``method`` set, or None when the balance has no such method."""
    fields = getattr(type(balance_settings), "model_fields", {})
    if "method" not in fields:
        return balance_settings if method == "abtn" else None
    return balance_settings.model_copy(update={"method": method})


def version_trajectories(
    angles: pd.DataFrame,
    settings: Any,
    trajectory_fn: Callable[[pd.DataFrame], tuple[pd.DataFrame, Any]],
    versions: tuple[str, ...] = VERSIONS,
) -> dict[str, pd.DataFrame | str]:
    """Return the exported trajectory of each version of one recording (or why it has none).

    Parameters
    ----------
    angles : DataFrame
        One recording's mapped angles (``recording_id``, ``frame``, ``time_s``, joints,
        optional contact columns).
    settings : Settings
        ``settings.balance`` is used for the balanced versions.
    trajectory_fn : callable
        Frames → (exported trajectory, info), e.g.
        :func:`pipeline.library.build.default_trajectory_fn`.

    Returns
    -------
    dict version → DataFrame or str
        A string names the reason a version could not be built.
    """
    from pipeline.robot import balance_trajectory

    out: dict[str, pd.DataFrame | str] = {}
    for version in versions:
        if version == "raw":
            frames = angles
        else:
            bs = balance_settings_for(settings.balance, version)
            if bs is None:
                out[version] = f"balance method {version!r} not available"
                continue
            frames = balance_trajectory(angles, bs)[0]
            if "time_s" not in frames.columns:
                frames = frames.assign(time_s=angles["time_s"].to_numpy())
        out[version] = trajectory_fn(frames.reset_index(drop=True))[0]
    return out


def verdict_record(
    verdict: PhysicsVerdict, traj: pd.DataFrame, settings: Any, **keys: Any
) -> dict[str, Any]:
    """One ``physics_recordings.csv`` row: the verdict, worst figures, a fall flag per run."""
    p = physics_params(settings)
    runs = verdict.runs
    lifts = [r.lift_unloaded_fraction for r in runs if not math.isnan(r.lift_unloaded_fraction)]
    row = {
        **keys,
        "passed": verdict.passed,
        "reason": verdict.reason,
        "n_falls": int(sum(r.fell for r in runs)),
        "min_height_ratio": min(r.min_height_ratio for r in runs),
        "max_tilt_deg": max(r.max_tilt_deg for r in runs),
        "slip_mm": max(r.slip_mm for r in runs),
        "lift_unloaded": min(lifts) if lifts else float("nan"),
        "lifts_foot": bool(lifts),
        "duration_s": float(traj["time_s"].iloc[-1] - traj["time_s"].iloc[0]),
        "sim_s": float(sum(r.sim_s for r in runs)),
        "wall_s": float(sum(r.wall_s for r in runs)),
    }
    for r in runs:
        tag = run_label(r.stiffness_nm_per_rad, r.variant)
        row[f"fell_{tag}"] = r.fell
        row[f"ok_{tag}"] = not run_failure(r, p)
    return row


def check_versions(
    angles: pd.DataFrame, settings: Any, trajectory_fn: Callable, **keys: Any
) -> list[dict[str, Any]]:
    """:func:`verdict_record` of every version of one recording (a skipped version says why)."""
    rows = []
    for version, traj in version_trajectories(angles, settings, trajectory_fn).items():
        if isinstance(traj, str):
            rows.append({**keys, "version": version, "passed": pd.NA, "reason": traj})
            continue
        verdict = check_trajectory(traj[["time_s", *NAO_JOINTS]], settings)
        rows.append(verdict_record(verdict, traj, settings, **keys, version=version))
    return rows


def summarise_physics(records: pd.DataFrame) -> pd.DataFrame:
    """Per dataset, motion and version: fall rate of each run, pass rate, slip, lift.

    Parameters
    ----------
    records : DataFrame
        :func:`check_versions` rows of many recordings.

    Returns
    -------
    DataFrame
        ``dataset, motion, version, n_recordings, fall_rate_<run>`` (share of recordings
        that fell in that run), ``fall_rate_any``, ``pass_rate``, ``slip_mm_median``,
        ``slip_mm_max``, ``lift_unloaded_mean`` (over recordings that lift a foot),
        ``n_lifting``; one extra ``motion = "(all)"`` row per dataset and version.
    """
    rec = records[records["passed"].notna()].copy()
    fell_cols = [c for c in rec.columns if c.startswith("fell_")]
    rows = []
    every = rec.assign(motion="(all)")
    for (dataset, motion, version), g in pd.concat([rec, every]).groupby(
        ["dataset", "motion", "version"], sort=False
    ):
        lifting = g[g["lifts_foot"].astype(bool)]
        row = {"dataset": dataset, "motion": motion, "version": version, "n_recordings": len(g)}
        for c in fell_cols:
            row[f"fall_rate_{c.removeprefix('fell_')}"] = float(g[c].astype(float).mean())
        row["fall_rate_any"] = float((g["n_falls"] > 0).mean())
        row["pass_rate"] = float(g["passed"].astype(float).mean())
        row["slip_mm_median"] = float(g["slip_mm"].median())
        row["slip_mm_max"] = float(g["slip_mm"].max())
        row["lift_unloaded_mean"] = (
            float(lifting["lift_unloaded"].mean()) if len(lifting) else float("nan")
        )
        row["n_lifting"] = len(lifting)
        rows.append(row)
    out = pd.DataFrame(rows)
    if out.empty:
        return out
    order = {v: i for i, v in enumerate(VERSIONS)}
    out["_m"] = out["motion"].eq("(all)")
    out["_v"] = out["version"].map(order)
    return (
        out.sort_values(["dataset", "_m", "motion", "_v"])
        .drop(columns=["_m", "_v"])
        .reset_index(drop=True)
    )


def labelled_recordings(ledger: pd.DataFrame) -> pd.DataFrame:
    """``recording_id, motion`` of the processed recordings, ``motion`` = the class label.

    With a label set (KG-10) only the recordings it labels are kept, named by their label.
    """
    ok = ledger[ledger["status"] == "processed"]
    if "label" in ok.columns:
        label = ok["label"].fillna("").astype(str)
        keep = (label != "").to_numpy()
        if keep.any():
            return pd.DataFrame({"recording_id": ok["recording_id"], "motion": label})[keep]
    return ok[["recording_id", "motion"]]


def check_stored_recordings(
    processed_dir: str | Path, recording_ids: list[str], settings: Any, **keys: Any
) -> list[dict[str, Any]]:
    """:func:`check_versions` of stored recordings (the processed angle store), in id order.

    Parameters
    ----------
    processed_dir : path
        A dataset's processed folder (``layout.ProcessedLayout``).
    recording_ids : list of str
    settings : Settings
    **keys
        Extra columns of every row (``dataset``, ``motion``).
    """
    from pipeline.library.build import default_trajectory_fn
    from pipeline.preprocess.store import read_angles

    frames = read_angles(layout.ProcessedLayout(Path(processed_dir)).angles, recording_ids=recording_ids)
    traj_fn = default_trajectory_fn(settings)
    rows: list[dict[str, Any]] = []
    for rid, g in frames.groupby("recording_id", sort=True):
        g = g.sort_values("frame").reset_index(drop=True)
        rows += check_versions(g, settings, traj_fn, **keys, recording_id=str(rid))
    return rows
