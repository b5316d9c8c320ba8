"""Imitation fidelity of a library entry before and after balancing.

Thin glue around the similarity metrics of ``pipeline.preprocess.similarity`` (WBF / LLF,
reference/mapping.md §4), which are passed in as a callable so that this module imports
without them: *before* scores the raw mapped angles against the human skeleton, *after*
the balanced angles; and the plain baseline, the mean absolute joint-angle change that
ABTN made.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from typing import Any

import numpy as np
import pandas as pd

from pipeline.errors import DataContractError
from pipeline.joints import NAO_JOINTS

#: ``similarity_fn(positions (n, 25, 3) Kinect m, angles_df[NAO_JOINTS] rad) -> scores``;
#: scores = mapping / DataFrame with per-frame (or mean) ``wbf`` and ``llf``.
SimilarityFn = Callable[[np.ndarray, pd.DataFrame], Any]

_WBF_KEYS = ("wbf", "WBF", "wbf_mean")
_LLF_KEYS = ("llf", "LLF", "llf_mean")


def mean_abs_change_rad(
    before: pd.DataFrame, after: pd.DataFrame, joints: Sequence[str] = NAO_JOINTS
) -> float:
    """Mean absolute joint-angle change between two aligned trajectories.

    Parameters
    ----------
    before, after : DataFrame, n frames each
        Joint columns in radians (e.g. raw mapped and balanced angles).
    joints : sequence of str
        Columns compared; those absent from either table are skipped.

    Returns
    -------
    float
        ``mean |after − before|`` over frames and joints, radians (NaN if nothing to compare).

    Raises
    ------
    DataContractError
        The two tables have different frame counts.
    """
    if len(before) != len(after):
        raise DataContractError(
            f"cannot compare trajectories of {len(before)} and {len(after)} frames"
        )
    cols = [j for j in joints if j in before.columns and j in after.columns]
    if not cols or len(before) == 0:
        return float("nan")
    a = before[cols].to_numpy(dtype=np.float64)
    b = after[cols].to_numpy(dtype=np.float64)
    return float(np.nanmean(np.abs(b - a)))


def _lookup(scores: Any, keys: tuple[str, ...]) -> Any:
    if isinstance(scores, pd.DataFrame):
        for k in keys:
            if k in scores.columns:
                return scores[k].to_numpy()
        return None
    if isinstance(scores, Mapping):
        for k in keys:
            if k in scores:
                return scores[k]
        return None
    for k in keys:
        if hasattr(scores, k):
            return getattr(scores, k)
    return None


def mean_similarity(scores: Any) -> tuple[float, float]:
    """Mean WBF and LLF from whatever a similarity function returned.

    Parameters
    ----------
    scores : mapping, DataFrame, object with attributes, or (wbf, llf) tuple
        Per-frame series (or already averaged numbers) under ``wbf``/``WBF``/``wbf_mean``
        and ``llf``/``LLF``/``llf_mean``. A 2-D LLF (frames × links) is averaged over both.

    Returns
    -------
    (float, float)
        NaN-ignoring means of WBF and LLF, each in [0, 1] (NaN where unavailable).
    """
    if isinstance(scores, tuple) and len(scores) == 2:
        wbf, llf = scores
    else:
        wbf, llf = _lookup(scores, _WBF_KEYS), _lookup(scores, _LLF_KEYS)

    def _mean(x: Any) -> float:
        if x is None:
            return float("nan")
        arr = np.asarray(x, dtype=np.float64)
        return float(np.nanmean(arr)) if arr.size and np.isfinite(arr).any() else float("nan")

    return _mean(wbf), _mean(llf)


def imitation_fidelity(
    positions: np.ndarray | None,
    raw_angles: pd.DataFrame,
    balanced_angles: pd.DataFrame,
    similarity_fn: SimilarityFn | None,
) -> dict[str, float]:
    """WBF / LLF before and after balancing, and the mean absolute change ABTN made.

    Parameters
    ----------
    positions : numpy.ndarray, shape (n, 25, 3), Kinect metres, or None
        The human skeleton the angles were mapped from (same n frames). Without it (or
        without ``similarity_fn``) the four similarity figures are NaN.
    raw_angles : DataFrame, n frames
        Mapped NAO angles before ABTN, radians.
    balanced_angles : DataFrame, n frames
        The same after ABTN, radians.
    similarity_fn : callable or None
        ``similarity_fn(positions, angles_df) -> scores`` (see :func:`mean_similarity`).

    Returns
    -------
    dict
        ``wbf_before, wbf_after, llf_before, llf_after`` (in [0, 1], 1 = identical
        posture) and ``mean_abs_change_rad``.
    """
    out = {
        "wbf_before": float("nan"),
        "wbf_after": float("nan"),
        "llf_before": float("nan"),
        "llf_after": float("nan"),
        "mean_abs_change_rad": mean_abs_change_rad(raw_angles, balanced_angles),
    }
    if positions is None or similarity_fn is None:
        return out
    positions = np.asarray(positions)
    if positions.shape[0] != len(raw_angles) or positions.shape[0] != len(balanced_angles):
        raise DataContractError(
            f"skeleton has {positions.shape[0]} frames but the angles have "
            f"{len(raw_angles)} (raw) / {len(balanced_angles)} (balanced)"
        )
    out["wbf_before"], out["llf_before"] = mean_similarity(similarity_fn(positions, raw_angles))
    out["wbf_after"], out["llf_after"] = mean_similarity(similarity_fn(positions, balanced_angles))
    return out
