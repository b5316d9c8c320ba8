"""The one stability summary of a balance report, and the per-recording / per-motion tables.

:func:`stability_summary` is the only place where a balance report is reduced to figures:
the library (``pipeline.library.build``), the balance flow and the report use it.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np
import pandas as pd

from pipeline.config import BalanceSettings

#: Columns of the per-motion table (``reports/balance/balance_summary.csv``).
SUMMARY_COLUMNS: tuple[str, ...] = (
    "dataset", "motion", "n_recordings", "n_frames", "n_infeasible",
    "min_margin_before_m", "min_margin_after_m", "fraction_inside_before", "fraction_inside_after",
    "min_zmp_margin_before_m", "min_zmp_margin_after_m", "fraction_zmp_inside_before",
    "fraction_zmp_inside_after", "fraction_single_support",
)  # fmt: skip


@dataclass(frozen=True)
class StabilitySummary:
    """Stability figures of one balanced trajectory (or any set of report rows).

    Margins are metres, positive inside the support polygon; fractions count frames with
    a margin ≥ 0 (NaN counts as outside); minima ignore NaN (NaN when empty). The ZMP
    figures are NaN for reports without ZMP columns.
    """

    n_frames: int
    min_margin_before_m: float
    min_margin_after_m: float
    fraction_inside_before: float
    fraction_inside_after: float
    min_zmp_margin_before_m: float
    min_zmp_margin_after_m: float
    fraction_zmp_inside_before: float
    fraction_zmp_inside_after: float
    n_infeasible: int
    fraction_single_support: float
    n_corrected: int

    def as_dict(self) -> dict[str, float | int]:
        """Plain dict (field → value)."""
        return asdict(self)

    def keys(self) -> list[str]:
        """Field names: with :meth:`__getitem__`, ``{**summary}`` and ``dict(summary)`` work."""
        return list(self.__dataclass_fields__)

    def __getitem__(self, name: str) -> float | int:
        """Return the field ``name`` (mapping-style read access for callers written for a dict)."""
        if name not in self.__dataclass_fields__:
            raise KeyError(name)
        return getattr(self, name)


def _values(report: pd.DataFrame, column: str) -> np.ndarray:
    if column not in report.columns:
        return np.full(len(report), np.nan)
    return pd.to_numeric(report[column], errors="coerce").to_numpy(dtype=np.float64)


def _min(x: np.ndarray) -> float:
    return float(np.nanmin(x)) if np.isfinite(x).any() else float("nan")


def _inside(x: np.ndarray) -> float:
    if x.size == 0 or not np.isfinite(x).any():
        return float("nan")
    return float(np.mean(x >= 0))


def _flag_count(report: pd.DataFrame, column: str, negate: bool) -> int:
    if column not in report.columns:
        return 0
    v = report[column].fillna(not negate).astype(bool).to_numpy()
    return int((~v if negate else v).sum())


def stability_summary(report_df: pd.DataFrame) -> StabilitySummary:
    """Reduce a balance ``report_df`` (either method, or the legacy ABTN report) to figures.

    Parameters
    ----------
    report_df : DataFrame
        ``margin_before``, ``margin_after`` (or ``*_m``), optional ``zmp_margin_before`` /
        ``zmp_margin_after``, ``feasible``, ``support``, ``corrected``.
    """
    mb = _values(report_df, "margin_before" if "margin_before" in report_df else "margin_before_m")
    ma = _values(report_df, "margin_after" if "margin_after" in report_df else "margin_after_m")
    zb, za = _values(report_df, "zmp_margin_before"), _values(report_df, "zmp_margin_after")
    if "feasible" in report_df.columns:
        n_inf = _flag_count(report_df, "feasible", negate=True)
    else:
        n_inf = int((~(ma >= 0)).sum())
    single = report_df["support"].astype(str) != "double" if "support" in report_df else pd.Series([], dtype=bool)
    return StabilitySummary(
        n_frames=int(len(report_df)),
        min_margin_before_m=_min(mb), min_margin_after_m=_min(ma),
        fraction_inside_before=_inside(mb), fraction_inside_after=_inside(ma),
        min_zmp_margin_before_m=_min(zb), min_zmp_margin_after_m=_min(za),
        fraction_zmp_inside_before=_inside(zb), fraction_zmp_inside_after=_inside(za),
        n_infeasible=n_inf,
        fraction_single_support=float(single.mean()) if len(single) else float("nan"),
        n_corrected=_flag_count(report_df, "corrected", negate=False),
    )  # fmt: skip


def balance_recordings(
    frames: pd.DataFrame, settings: BalanceSettings
) -> tuple[pd.DataFrame, pd.DataFrame, pd.DataFrame]:
    """Balance every recording in ``frames`` (rows of several recordings) in one call.

    Returns
    -------
    balanced : DataFrame
        Sorted by recording and frame, all NAO joints.
    report : DataFrame
        Per-frame report with ``recording_id`` first.
    per_recording : DataFrame
        One row per recording: ``recording_id``, ``motion``, then the
        :class:`StabilitySummary` fields.
    """
    from pipeline.robot.balance import balance_trajectory

    frames = frames.sort_values(["recording_id", "frame"]).reset_index(drop=True)
    balanced, report = balance_trajectory(frames, settings)
    report.insert(0, "recording_id", frames["recording_id"].to_numpy())
    motions = frames.groupby("recording_id", sort=True)["motion"].first()
    rows = [
        {"recording_id": rid, "motion": motions[rid], **stability_summary(g).as_dict()}
        for rid, g in report.groupby("recording_id", sort=True)
    ]
    return balanced, report, pd.DataFrame(rows)


def summarise_by_motion(per_recording: pd.DataFrame, report: pd.DataFrame, dataset: str) -> pd.DataFrame:
    """Per-motion stability table (:data:`SUMMARY_COLUMNS`) from the per-frame reports."""
    motions = per_recording.set_index("recording_id")["motion"]
    rep = report.assign(motion=report["recording_id"].map(motions))
    rows = [
        {"dataset": dataset, "motion": motion, "n_recordings": int(g["recording_id"].nunique()),
         **stability_summary(g).as_dict()}
        for motion, g in rep.groupby("motion", sort=True)
    ]
    return pd.DataFrame(rows, columns=list(SUMMARY_COLUMNS))
