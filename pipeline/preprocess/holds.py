"""Vectorised "hold the previous value" and nearest-valid filling along the frame axis.

The mapping's singular cases (mapping.md §2: shoulder pitch with a lateral arm,
elbow yaw with a straight arm, ...) reuse the previous frame's value. Done frame
by frame this is a Python loop; here it is a forward-fill of a masked array:
the index of the last usable frame is a running maximum of masked frame indices.
"""

from __future__ import annotations

import numpy as np


def _last_index(usable: np.ndarray) -> np.ndarray:
    n = usable.shape[0]
    idx = np.arange(n).reshape((n,) + (1,) * (usable.ndim - 1))
    idx = np.where(usable, idx, -1)
    return np.maximum.accumulate(idx, axis=0)


def hold_previous(values: np.ndarray, hold: np.ndarray, initial: float = 0.0) -> np.ndarray:
    """Replace held frames by the value of the last non-held frame.

    Parameters
    ----------
    values : array-like, shape (n,) or (n, k)
        Raw per-frame values.
    hold : array-like of bool, same shape as ``values``
        True where the value cannot be determined and the previous one is kept.
    initial : float
        Value used while no earlier non-held frame exists (mapping.md: 0).

    Returns
    -------
    ndarray, same shape as ``values``, float64
    """
    values = np.asarray(values, dtype=np.float64)
    hold = np.asarray(hold, dtype=bool)
    if values.shape != hold.shape:
        raise ValueError(f"values {values.shape} and hold {hold.shape} differ in shape")
    if values.shape[0] == 0:
        return values.copy()
    last = _last_index(~hold)
    taken = np.take_along_axis(values, np.maximum(last, 0), axis=0)
    return np.where(last >= 0, taken, initial)


def fill_from_nearest(values: np.ndarray) -> np.ndarray:
    """Fill NaN frames from the previous valid frame, leading NaNs from the first valid one.

    Parameters
    ----------
    values : array-like, shape (n,) or (n, k)
        Per-frame values, NaN where unknown. Columns are filled independently;
        a column with no finite value stays NaN.

    Returns
    -------
    ndarray, same shape, float64
    """
    values = np.asarray(values, dtype=np.float64)
    if values.shape[0] == 0:
        return values.copy()
    finite = np.isfinite(values)
    last = _last_index(finite)
    forward = np.take_along_axis(values, np.maximum(last, 0), axis=0)
    forward = np.where(last >= 0, forward, np.nan)
    first = np.argmax(finite, axis=0)  # index of the first finite value per column
    first_value = np.take_along_axis(values, first[None, ...], axis=0)
    return np.where(last >= 0, forward, first_value)


def blend_towards_held(values: np.ndarray, weight: np.ndarray) -> np.ndarray:
    """Blend each value with the last fully-weighted one: ``w·x + (1 − w)·x_held``.

    Used at the mapping's singular poses: where an angle is ill-determined (weight < 1)
    it moves towards the last value measured with weight 1 (before the first such
    frame: towards the first one), so a continuous weight gives a continuous output.
    Columns without any weight-1 frame are returned unchanged.

    Parameters
    ----------
    values : array-like, shape (n,) or (n, k), finite
    weight : array-like, same shape, in [0, 1]

    Returns
    -------
    ndarray, same shape, float64
    """
    x = np.asarray(values, dtype=np.float64)
    w = np.clip(np.asarray(weight, dtype=np.float64), 0.0, 1.0)
    if x.shape != w.shape:
        raise ValueError(f"values {x.shape} and weight {w.shape} differ in shape")
    if x.shape[0] == 0:
        return x.copy()
    good = w >= 1.0
    held = fill_from_nearest(hold_previous(x, ~good, initial=np.nan))  # leading: first good
    held = np.where(np.isfinite(held), held, x)  # no good frame at all
    return w * x + (1.0 - w) * held
