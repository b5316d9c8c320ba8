"""NAO joint-angle tables as (n_frames, 24) arrays in ``NAO_JOINTS`` order.

Every robot function accepts the angles as a pandas DataFrame whose columns are NAO
joint names (absent joints are 0; other columns such as ``recording_id`` or ``time_s``
are ignored), a mapping joint name → array of shape (n,), or an array of shape
(n, 24) / (24,) in ``NAO_JOINTS`` order. Angles are radians.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np
import pandas as pd

from pipeline.errors import DataContractError
from pipeline.joints import NAO_JOINTS

#: Joint name → column of the (n, 24) angle matrix.
J: dict[str, int] = {name: i for i, name in enumerate(NAO_JOINTS)}

#: The 12 leg joints, left then right (ABTN changes only these).
LEG_JOINTS: tuple[str, ...] = tuple(n for n in NAO_JOINTS if n[1:4] in ("Hip", "Kne", "Ank"))

AnglesLike = pd.DataFrame | Mapping[str, Any] | np.ndarray


def joint_matrix(angles: AnglesLike) -> np.ndarray:
    """Angles as a float64 array of shape (n, 24), radians, in ``NAO_JOINTS`` order.

    Parameters
    ----------
    angles : DataFrame, mapping or array
        See the module docstring. Scalars in a mapping describe one frame.

    Returns
    -------
    ndarray, shape (n, 24), radians
        A new array (the input is never modified). Joint limits are not applied here.

    Raises
    ------
    DataContractError
        A joint column is not numeric or holds NaN / infinite values, columns disagree in
        length, a mapping names an unknown joint, or an array has the wrong shape.
    """
    if isinstance(angles, pd.DataFrame):
        n = len(angles)
        out = np.zeros((n, len(NAO_JOINTS)))
        for name in NAO_JOINTS:
            if name in angles.columns:
                out[:, J[name]] = _column(angles[name].to_numpy(), name, n)
        return _check_finite(out)
    if isinstance(angles, Mapping):
        unknown = sorted(set(map(str, angles)) - set(NAO_JOINTS))
        if unknown:
            raise DataContractError(f"unknown NAO joint names: {unknown[:5]}")
        cols = {k: np.atleast_1d(np.asarray(v)) for k, v in angles.items()}
        lengths = {len(v) for v in cols.values()}
        if len(lengths) > 1:
            raise DataContractError(f"joint arrays of different lengths: {sorted(lengths)}")
        n = lengths.pop() if lengths else 0
        out = np.zeros((n, len(NAO_JOINTS)))
        for name, values in cols.items():
            out[:, J[name]] = _column(values, name, n)
        return _check_finite(out)
    arr = np.asarray(angles)
    if arr.ndim == 1:
        arr = arr[None, :]
    if arr.ndim != 2 or arr.shape[1] != len(NAO_JOINTS):
        raise DataContractError(
            f"angle array must have shape (n, {len(NAO_JOINTS)}) in NAO_JOINTS order, got {arr.shape}"
        )
    return _check_finite(_column(arr, "angles", len(arr)).copy())


def _column(values: np.ndarray, name: str, n: int) -> np.ndarray:
    if values.dtype.kind not in "biuf":
        try:
            values = values.astype(np.float64)
        except (TypeError, ValueError):
            raise DataContractError(
                f"joint {name!r} is not numeric (dtype {values.dtype})"
            ) from None
    if len(values) != n:
        raise DataContractError(f"joint {name!r} has {len(values)} values, expected {n}")
    return values.astype(np.float64, copy=False)


def _check_finite(q: np.ndarray) -> np.ndarray:
    bad = ~np.isfinite(q)
    if bad.any():
        cols = [NAO_JOINTS[j] for j in np.flatnonzero(bad.any(axis=0))]
        raise DataContractError(
            f"{int(bad.sum())} NaN/infinite joint angles (joints {cols[:5]}); "
            "the robot stage needs complete angle frames"
        )
    return q


def tie_hip_yaw_pitch(q: np.ndarray) -> np.ndarray:
    """Set RHipYawPitch := LHipYawPitch in place (one motor; NAOqi drives it as the left).

    Parameters
    ----------
    q : ndarray, shape (n, 24), radians

    Returns
    -------
    ndarray
        ``q`` itself.
    """
    q[:, J["RHipYawPitch"]] = q[:, J["LHipYawPitch"]]
    return q


def clamp_to_limits(q: np.ndarray, limits: Mapping[str, tuple[float, float]]) -> np.ndarray:
    """Clip every joint to its (min, max) limits; returns a new (n, 24) array."""
    lo = np.array([limits[n][0] for n in NAO_JOINTS])
    hi = np.array([limits[n][1] for n in NAO_JOINTS])
    return np.clip(q, lo, hi)
