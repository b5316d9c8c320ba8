"""Savitzky-Golay smoothing of angle series (paper: polynomial order 5, window 13).

Short-sequence rule (a sequence shorter than the window cannot be filtered with it):

* ``"shrink"`` (default): use the largest odd window ≤ n that is still greater than
  the order; if there is none (n ≤ order + 1, roughly), leave the values unchanged.
* ``"skip"``: leave the values unchanged.

:func:`savgol_window_used` says which window was applied (0 = unchanged), so callers
can report it in their quality record. Edges use ``mode="interp"`` (a polynomial
fitted to the first/last window), the filter's standard choice.
"""

from __future__ import annotations

import numpy as np

from pipeline.options import ShortRule, options_of
from pipeline.preprocess.savgol import savgol_filter

SHORT_RULES = options_of(ShortRule)


def _check(window: int, order: int, short_rule: str) -> None:
    if window % 2 == 0 or window < 1:
        raise ValueError(f"window must be a positive odd integer, got {window}")
    if order < 0 or window <= order:
        raise ValueError(f"need 0 ≤ order < window, got order={order}, window={window}")
    if short_rule not in SHORT_RULES:
        raise ValueError(f"short_rule must be one of {SHORT_RULES}, got {short_rule!r}")


def savgol_window_used(n: int, window: int = 13, order: int = 5, short_rule: str = "shrink") -> int:
    """Return the window :func:`savgol_smooth` applies to a sequence of ``n`` frames.

    Returns
    -------
    int
        ``window`` when n ≥ window; under "shrink" the largest odd w ≤ n with w > order;
        0 when the values are left unchanged.
    """
    _check(window, order, short_rule)
    if n >= window:
        return window
    if short_rule == "skip":
        return 0
    w = n if n % 2 == 1 else n - 1
    return w if w > order else 0


def savgol_smooth(
    values: np.ndarray, window: int = 13, order: int = 5, short_rule: str = "shrink"
) -> np.ndarray:
    """Savitzky-Golay filter along the frame axis.

    Parameters
    ----------
    values : array-like, shape (n,) or (n, k)
        Per-frame values (e.g. joint angles in radians). Must be finite: NaN spreads
        over a whole window, so fill gaps first.
    window : int
        Odd window length, frames (paper: 13).
    order : int
        Polynomial order, < window (paper: 5).
    short_rule : {"shrink", "skip"}
        What to do when n < window (module docstring).

    Returns
    -------
    ndarray, same shape as ``values``, float64
        A new array (the input is not modified).
    """
    x = np.asarray(values, dtype=np.float64)
    w = savgol_window_used(x.shape[0], window, order, short_rule)
    if w == 0:
        return x.copy()
    return savgol_filter(x, w, order, axis=0, mode="interp")
