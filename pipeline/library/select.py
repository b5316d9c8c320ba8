"""Choosing the best exemplar of each motion (the scoring rule of docs/LIBRARY.md).

Every candidate is a recording of a motion, described by plain per-candidate numbers
(computed elsewhere: the recogniser's confidence, the DTW typicality, the stability
figures after ABTN). The rule::

    stability = 0                                  if n_infeasible > 0 or min margin ≤ 0 (or unknown)
              = 1 − exp(−min_margin_after_m / s)   otherwise (s = stability_scale_m, 15 mm)
    total     = (w_c·confidence + w_t·typicality + w_s·stability) / (w_c + w_t + w_s)

Candidates are the motion's recordings the recogniser classifies correctly (column
``correct``; all rows when the column is absent). When none is correct, all of the
motion's recordings compete and the reason says so. The best total wins; ties are broken
by stability, then confidence, then typicality (all higher first), then the smallest
recording id, so the choice is deterministic.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from typing import Any

import numpy as np
import pandas as pd

from pipeline.config import LibrarySettings
from pipeline.errors import DataContractError

#: Columns :func:`score_candidates` needs.
REQUIRED_COLUMNS: tuple[str, ...] = (
    "recording_id",
    "motion",
    "confidence",
    "typicality",
    "min_margin_after_m",
    "n_infeasible",
    "n_frames",
)

#: Default scale of the stability score, metres (LibrarySettings.stability_scale_m).
DEFAULT_STABILITY_SCALE_M = 0.015

#: Score totals closer than this are treated as equal (tie-break applies).
_TIE_DECIMALS = 12


def selection_weights(weights: Mapping[str, float] | LibrarySettings) -> dict[str, float]:
    """Return the three selection weights as ``{"confidence", "typicality", "stability"}``.

    Parameters
    ----------
    weights : mapping or LibrarySettings
        Either the settings section or a mapping with those three keys.

    Raises
    ------
    ValueError
        A key is missing, a weight is negative, or the weights sum to 0.
    """
    if isinstance(weights, LibrarySettings):
        out = {
            "confidence": float(weights.weight_confidence),
            "typicality": float(weights.weight_typicality),
            "stability": float(weights.weight_stability),
        }
    else:
        missing = {"confidence", "typicality", "stability"} - set(weights)
        if missing:
            raise ValueError(f"selection weights lack {sorted(missing)}")
        out = {k: float(weights[k]) for k in ("confidence", "typicality", "stability")}
    if any(w < 0 for w in out.values()) or sum(out.values()) <= 0:
        raise ValueError(f"selection weights must be ≥ 0 with a positive sum, got {out}")
    return out


def stability_score(
    min_margin_after_m: np.ndarray | float,
    n_infeasible: np.ndarray | float,
    scale_m: float = DEFAULT_STABILITY_SCALE_M,
) -> np.ndarray:
    """Stability score in [0, 1) from the balance figures after ABTN.

    Parameters
    ----------
    min_margin_after_m : array-like, metres
        Smallest signed distance of the CoM ground projection inside the support polygon
        over the trajectory after ABTN (positive inside). NaN = unknown.
    n_infeasible : array-like of int
        Frames ABTN could not bring inside the support polygon.
    scale_m : float
        Margin at which the score reaches ``1 − 1/e ≈ 0.63``, metres.

    Returns
    -------
    numpy.ndarray of float
        ``0`` where any frame is infeasible, the margin is ≤ 0 or unknown; otherwise
        ``1 − exp(−margin / scale_m)``.
    """
    margin = np.asarray(min_margin_after_m, dtype=np.float64)
    bad = np.asarray(n_infeasible, dtype=np.float64)
    ok = np.isfinite(margin) & (margin > 0) & np.isfinite(bad) & (bad <= 0)
    return np.where(ok, 1.0 - np.exp(-np.where(ok, margin, 0.0) / scale_m), 0.0)


def candidate_pools(candidates: pd.DataFrame) -> tuple[pd.Series, pd.Series]:
    """Which candidates compete for their motion's entry.

    Parameters
    ----------
    candidates : DataFrame
        Needs ``motion``; optional bool ``correct`` (recognised as their true class).

    Returns
    -------
    eligible : Series of bool
        True for the correctly recognised rows, or for every row of a motion with no
        correctly recognised row (or when ``correct`` is absent).
    pool : Series of str
        Per row: ``"correct"`` (pool = correctly recognised rows), ``"all"`` (no ``correct``
        column) or ``"all_none_correct"`` (fallback).
    """
    if "correct" not in candidates.columns:
        return (
            pd.Series(True, index=candidates.index),
            pd.Series("all", index=candidates.index),
        )
    correct = candidates["correct"].fillna(False).astype(bool)
    any_correct = correct.groupby(candidates["motion"]).transform("any")
    eligible = correct | ~any_correct
    pool = pd.Series(np.where(any_correct, "correct", "all_none_correct"), index=candidates.index)
    return eligible, pool


def _as_float(column: pd.Series) -> np.ndarray:
    """Convert a column to float64 with NaN for missing / non-numeric values (nullable dtypes too)."""
    return pd.to_numeric(column, errors="coerce").to_numpy(dtype=np.float64, na_value=np.nan)


def _check_columns(candidates: pd.DataFrame, needed: tuple[str, ...]) -> None:
    missing = [c for c in needed if c not in candidates.columns]
    if missing:
        raise DataContractError(f"candidates table lacks column(s) {missing}")


def score_candidates(
    candidates: pd.DataFrame,
    weights: Mapping[str, float] | LibrarySettings,
    *,
    stability_scale_m: float = DEFAULT_STABILITY_SCALE_M,
) -> pd.DataFrame:
    """Score every candidate and mark the chosen exemplar of each motion.

    Parameters
    ----------
    candidates : DataFrame
        One row per recording with :data:`REQUIRED_COLUMNS`: ``confidence`` (recogniser
        probability of the true class, [0, 1]), ``typicality`` ([0, 1]),
        ``min_margin_after_m`` (metres), ``n_infeasible``, ``n_frames``; optional
        ``correct`` (bool) and any other columns (kept). Values of rows that do not
        compete (see :func:`candidate_pools`) may be NaN.
    weights : mapping or LibrarySettings
        See :func:`selection_weights`.
    stability_scale_m : float
        See :func:`stability_score`.

    Returns
    -------
    DataFrame
        The input columns plus ``eligible``, ``pool``, ``score_confidence``,
        ``score_typicality``, ``score_stability``, ``score_total`` (all in [0, 1]),
        ``rank`` (1 = best among the motion's eligible rows, 0 for ineligible rows) and
        ``selected``; sorted by motion, then rank (ineligible rows last).

    Raises
    ------
    DataContractError
        A required column is missing, a recording id repeats within a motion, or an
        eligible row's confidence / typicality is missing or outside [0, 1].
    """
    _check_columns(candidates, REQUIRED_COLUMNS)
    w = selection_weights(weights)
    df = _with_ids(candidates)
    eligible, pool = candidate_pools(df)
    df["eligible"] = eligible.to_numpy()
    df["pool"] = pool.to_numpy()
    _add_component_scores(df, stability_scale_m)
    total_w = sum(w.values())
    df["score_total"] = (
        w["confidence"] * df["score_confidence"]
        + w["typicality"] * df["score_typicality"]
        + w["stability"] * df["score_stability"]
    ) / total_w
    return _ranked(df)


def _with_ids(candidates: pd.DataFrame) -> pd.DataFrame:
    """Copy ``candidates`` with string ids and motions; raise on a repeated id per motion."""
    df = candidates.copy().reset_index(drop=True)
    df["recording_id"] = df["recording_id"].astype(str)
    df["motion"] = df["motion"].astype(str)
    dup = df.duplicated(["motion", "recording_id"])
    if dup.any():
        raise DataContractError(
            f"repeated recording ids in candidates: {sorted(df.loc[dup, 'recording_id'])[:5]}"
        )
    return df


def _add_component_scores(df: pd.DataFrame, stability_scale_m: float) -> None:
    """Add ``score_confidence`` / ``score_typicality`` (checked) and ``score_stability``, in place."""
    for col in ("confidence", "typicality"):
        values = _as_float(df[col])
        bad = df["eligible"].to_numpy() & ~((values >= 0) & (values <= 1))
        if bad.any():
            ids = df.loc[bad, "recording_id"].tolist()[:5]
            raise DataContractError(f"candidates {ids}: {col} must be a number in [0, 1]")
        df[f"score_{col}"] = values
    df["score_stability"] = stability_score(
        _as_float(df["min_margin_after_m"]),
        _as_float(df["n_infeasible"]),
        stability_scale_m,
    )


def _ranked(df: pd.DataFrame) -> pd.DataFrame:
    """Sort the scored rows deterministically and add ``rank`` and ``selected``."""
    # Deterministic order: eligible first, best total, then the tie-break keys.
    key = pd.DataFrame(
        {
            "motion": df["motion"],
            "ineligible": ~df["eligible"],
            "neg_total": -df["score_total"].round(_TIE_DECIMALS).fillna(-np.inf),
            "neg_stability": -df["score_stability"],
            "neg_confidence": -df["score_confidence"].fillna(-np.inf),
            "neg_typicality": -df["score_typicality"].fillna(-np.inf),
            "recording_id": df["recording_id"],
        }
    )
    order = key.sort_values(list(key.columns), kind="mergesort").index
    df = df.loc[order].reset_index(drop=True)
    rank = df.groupby("motion").cumcount() + 1
    df["rank"] = np.where(df["eligible"], rank, 0).astype(int)
    df["selected"] = df["rank"] == 1
    return df


def _fmt_margin(margin_m: Any) -> str:
    m = float(margin_m) if margin_m is not None else float("nan")
    return "n/a" if not np.isfinite(m) else f"{m * 1000:.0f} mm"


def _tie_breaker(best: pd.Series, runner: pd.Series) -> str:
    for col, label in (
        ("score_stability", "stability"),
        ("score_confidence", "confidence"),
        ("score_typicality", "typicality"),
    ):
        if best[col] != runner[col]:
            return label
    return "recording id"


def selection_reason(best: pd.Series, pool_rows: pd.DataFrame, pool_kind: str) -> str:
    """Human-readable reason for one motion's choice.

    Parameters
    ----------
    best : Series
        The chosen row of :func:`score_candidates`.
    pool_rows : DataFrame
        The motion's eligible rows, best first.
    pool_kind : str
        ``"correct"``, ``"all"`` or ``"all_none_correct"``.

    Returns
    -------
    str
        E.g. ``"highest score 0.87: confidence 0.99, typicality 0.80, stability 0.75
        (min margin 21 mm, 0 infeasible frames), among 6 correctly recognised candidates;
        runner-up s02_r3 0.81"``.
    """
    n = len(pool_rows)
    n_inf = best["n_infeasible"]
    n_inf_txt = "n/a" if pd.isna(n_inf) else f"{int(n_inf)}"
    text = (
        f"highest score {best['score_total']:.2f}: confidence {best['score_confidence']:.2f}, "
        f"typicality {best['score_typicality']:.2f}, stability {best['score_stability']:.2f} "
        f"(min margin {_fmt_margin(best['min_margin_after_m'])}, {n_inf_txt} infeasible frames), "
    )
    plural = "s" if n != 1 else ""
    if pool_kind == "correct":
        text += f"among {n} correctly recognised candidate{plural}"
    elif pool_kind == "all_none_correct":
        text += (
            f"among all {n} candidate{plural}: none was recognised correctly, "
            "so the recogniser's confidence in the true class still ranks them"
        )
    else:
        text += f"among {n} candidate{plural}"
    if n > 1:
        runner = pool_rows.iloc[1]
        text += f"; runner-up {runner['recording_id']} {runner['score_total']:.2f}"
        if round(float(best["score_total"]), _TIE_DECIMALS) == round(
            float(runner["score_total"]), _TIE_DECIMALS
        ):
            text += f" (tie on score broken by {_tie_breaker(best, runner)})"
    return text


def select_exemplars(
    candidates: pd.DataFrame,
    weights: Mapping[str, float] | LibrarySettings,
    *,
    stability_scale_m: float = DEFAULT_STABILITY_SCALE_M,
) -> pd.DataFrame:
    """Select the best exemplar of each motion.

    Parameters
    ----------
    candidates, weights, stability_scale_m
        As :func:`score_candidates`.

    Returns
    -------
    DataFrame
        One row per motion (sorted by motion): the chosen row of
        :func:`score_candidates` plus ``n_candidates`` (rows that competed),
        ``n_recordings`` (all rows of the motion) and ``reason``.
    """
    return exemplars_from_scores(
        score_candidates(candidates, weights, stability_scale_m=stability_scale_m)
    )


def exemplars_from_scores(scored: pd.DataFrame) -> pd.DataFrame:
    """Return the rank-1 row of each motion of a :func:`score_candidates` table, with its reason.

    Returns
    -------
    DataFrame
        As :func:`select_exemplars`.
    """
    rows = []
    for _motion, group in scored.groupby("motion", sort=True):
        pool_rows = group[group["eligible"]]
        best = pool_rows.iloc[0].copy()
        best["n_candidates"] = len(pool_rows)
        best["n_recordings"] = len(group)
        best["reason"] = selection_reason(best, pool_rows, str(best["pool"]))
        rows.append(best)
    if not rows:
        return scored.iloc[0:0].assign(n_candidates=[], n_recordings=[], reason=[])
    return pd.DataFrame(rows).reset_index(drop=True)


#: ``check(recording_id) -> dict`` with at least ``physics_passed`` (bool) and
#: ``physics_reason`` (str); other keys become candidate columns.
CheckFn = Callable[[str], Mapping[str, Any]]

#: Columns :func:`gate_candidates` adds.
PHYSICS_COLUMNS: tuple[str, ...] = ("physics_checked", "physics_passed", "physics_reason")


def gate_candidates(scored: pd.DataFrame, check: CheckFn, max_checks: int = 0) -> pd.DataFrame:
    """Move each motion's choice to its best-ranked candidate that passes ``check``.

    Parameters
    ----------
    scored : DataFrame
        :func:`score_candidates` output.
    check : callable
        ``check(recording_id) -> {"physics_passed": bool, "physics_reason": str, ...}``,
        called on a motion's eligible candidates in rank order until one passes.
    max_checks : int
        At most this many candidates checked per motion (0 = all eligible ones).

    Returns
    -------
    DataFrame
        ``scored`` plus :data:`PHYSICS_COLUMNS` (``physics_passed`` is NA where not
        checked) and the check's other keys; ``selected`` is True only on the first
        passing row of each motion (no row of a motion where none passed).
    """
    df = scored.copy()
    df["physics_checked"] = False
    df["physics_passed"] = pd.array([pd.NA] * len(df), dtype="boolean")
    df["physics_reason"] = ""
    df["selected"] = False
    eligible = df[df["eligible"]]
    for _motion, group in eligible.groupby("motion", sort=True):
        order = group.sort_values("rank").index
        for i in order[: max_checks or len(order)]:
            result = dict(check(str(df.at[i, "recording_id"])))
            df.at[i, "physics_checked"] = True
            for key, value in result.items():
                if key not in df.columns:
                    df[key] = pd.Series([None] * len(df), index=df.index, dtype=object)
                df.at[i, key] = value
            if bool(result["physics_passed"]):
                df.at[i, "selected"] = True
                break
    return df


def _physics_note(best: pd.Series, failed: pd.DataFrame) -> str:
    note = f"; passed the physics check ({best['physics_reason']})"
    if len(failed):
        first = failed.iloc[0]
        note += (
            f"; {len(failed)} better-ranked candidate{'s' if len(failed) > 1 else ''} failed it "
            f"(rank 1 {first['recording_id']}: {first['physics_reason']})"
        )
    return note


def exemplars_after_gate(gated: pd.DataFrame) -> tuple[pd.DataFrame, pd.DataFrame]:
    """Chosen exemplars and the motions without one, from :func:`gate_candidates` output.

    Returns
    -------
    chosen : DataFrame
        As :func:`exemplars_from_scores`, one row per motion with a passing candidate; its
        ``reason`` adds the physics verdict and the better-ranked candidates that failed.
    unavailable : DataFrame
        One row per motion where no checked candidate passed: ``motion``,
        ``n_candidates``, ``n_checked``, ``reason`` (the best-ranked failure).
    """
    chosen, missing = [], []
    for motion, group in gated.groupby("motion", sort=True):
        pool_rows = group[group["eligible"]].sort_values("rank")
        checked = pool_rows[pool_rows["physics_checked"]]
        pick = pool_rows[pool_rows["selected"]]
        if len(pick):
            best = pick.iloc[0].copy()
            best["n_candidates"] = len(pool_rows)
            best["n_recordings"] = len(group)
            best["reason"] = selection_reason(best, pool_rows, str(best["pool"])) + _physics_note(
                best, checked[checked["rank"] < best["rank"]]
            )
            chosen.append(best)
            continue
        first = checked.iloc[0] if len(checked) else None
        missing.append({
            "motion": motion,
            "n_candidates": len(pool_rows),
            "n_checked": len(checked),
            "reason": (
                f"no candidate passed the physics check ({len(checked)} of {len(pool_rows)} "
                "checked, best-ranked first)"
                + ("" if first is None else f"; rank 1 {first['recording_id']}: {first['physics_reason']}")
            ),
        })  # fmt: skip
    cols = [*gated.columns, "n_candidates", "n_recordings", "reason"]
    chosen_df = (
        pd.DataFrame(chosen).reset_index(drop=True) if chosen else pd.DataFrame(columns=cols)
    )
    missing_df = pd.DataFrame(missing, columns=["motion", "n_candidates", "n_checked", "reason"])
    return chosen_df, missing_df


def selection_rule_text(settings: LibrarySettings) -> str:
    """One-paragraph statement of the rule with the configured numbers (for library.json)."""
    w = selection_weights(settings)
    joints = (
        "all NAO joints"
        if settings.dtw_feature_set == "all"
        else f"{settings.dtw_feature_set} joints"
    )
    return (
        f"total = ({w['confidence']:g}*confidence + {w['typicality']:g}*typicality + "
        f"{w['stability']:g}*stability) / {sum(w.values()):g}. confidence = recogniser "
        "probability of the true class. typicality = exp(-d/s), d = DTW distance (symmetric2, "
        f"Sakoe-Chiba band {settings.dtw_band:g}, {joints}, raw mapped angles) to the class "
        "medoid, s = median d of the other candidates. stability = 0 if any infeasible frame "
        "or min margin <= 0, else 1 - exp(-min_margin_after_m / "
        f"{settings.stability_scale_m:g} m) after ABTN. Candidates: recordings recognised "
        "correctly (all of the motion's recordings if none is). Ties: higher stability, "
        "confidence, typicality, then smallest recording id."
    )
