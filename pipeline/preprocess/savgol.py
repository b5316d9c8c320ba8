"""Savitzky-Golay filtering as two precomputed linear operators (no ``scipy.signal``).

The filter with ``mode="interp"`` is linear in the data: interior samples are a
convolution with the Savitzky-Golay coefficients; the first and last
``window // 2`` samples are the values of a polynomial of the given order fitted by
least squares to the first / last ``window`` samples, i.e. a fixed
``(window // 2) × window`` matrix times those samples. Both operators are computed
once per ``(window, order)`` and cached, so filtering a recording is one strided
matrix product plus two small ones, for every column at once.

Results equal ``scipy.signal.savgol_filter(x, window, order, axis=0, mode="interp")``
to float64 rounding (``tests/preprocess/test_kernels.py``) without importing
``scipy.signal``, which alone costs about 0.7 s of a cold ``predict``.
"""

from __future__ import annotations

import math
from functools import lru_cache

import numpy as np


@lru_cache(maxsize=64)
def savgol_operators(
    window: int, order: int, deriv: int = 0, delta: float = 1.0
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Return the interior coefficients and the two edge matrices of the filter.

    Parameters
    ----------
    window : int
        Odd window length, samples (> ``order``).
    order : int
        Polynomial order.
    deriv : int
        Derivative of the fitted polynomial to return (0 = smoothed values).
    delta : float
        Sample spacing (e.g. seconds per frame), used when ``deriv > 0``.

    Returns
    -------
    centre : ndarray, shape (window,)
        Weights of a window's samples for its centre value.
    head : ndarray, shape (window // 2, window)
        Values at samples ``0 … window//2 − 1`` from the first ``window`` samples.
    tail : ndarray, shape (window // 2, window)
        Values at the last ``window // 2`` samples from the last ``window`` samples.
    """
    if window % 2 == 0 or window <= order or order < 0:
        raise ValueError(f"need an odd window > order ≥ 0, got window={window}, order={order}")
    half = window // 2
    pos = np.arange(window, dtype=np.float64)
    vander = np.vander(pos - half, order + 1, increasing=True)  # centred: well conditioned
    fit = np.linalg.pinv(vander)  # (order+1, window): least-squares polynomial coefficients
    dvander = np.zeros_like(vander)  # d^deriv/du^deriv of u^j = j!/(j-deriv)! u^(j-deriv)
    if deriv <= order:
        scale = np.array([math.perm(j, deriv) for j in range(deriv, order + 1)], dtype=np.float64)
        dvander[:, deriv:] = vander[:, : order + 1 - deriv] * scale
    smoother = dvander @ fit / delta**deriv  # (window, window): fitted values at each position
    return smoother[half].copy(), smoother[:half].copy(), smoother[window - half :].copy()


def savgol_filter(
    x: np.ndarray,
    window: int,
    order: int,
    deriv: int = 0,
    delta: float = 1.0,
    axis: int = 0,
    mode: str = "interp",
) -> np.ndarray:
    """Savitzky-Golay smoothing (or derivative) along an axis with polynomial-fit edges.

    A drop-in for ``scipy.signal.savgol_filter`` with ``mode="interp"`` (the only
    mode implemented).

    Parameters
    ----------
    x : ndarray, shape (..., n, ...) with n ≥ window along ``axis``
        Samples (e.g. frames × joints, radians).
    window : int
        Odd window length, samples.
    order : int
        Polynomial order, < window.
    deriv : int
        Derivative order (0 = smoothed values).
    delta : float
        Sample spacing for derivatives (e.g. seconds per frame).
    axis : int
        The sample axis.
    mode : {"interp"}

    Returns
    -------
    ndarray, same shape as ``x``, float64 (derivatives in units per ``delta``)
    """
    if mode != "interp":
        raise ValueError(f"only mode='interp' is implemented, got {mode!r}")
    x = np.moveaxis(np.asarray(x, dtype=np.float64), axis, 0)
    n = x.shape[0]
    if n < window:
        raise ValueError(f"need at least window={window} samples, got {n}")
    centre, head, tail = savgol_operators(window, order, deriv, float(delta))
    half = window // 2
    if half == 0:  # a window of one sample: the values themselves (or zero slope)
        return np.moveaxis(x.copy() if deriv == 0 else np.zeros_like(x), 0, axis)
    flat = x.reshape(n, -1)
    out = np.empty_like(flat)
    windows = np.lib.stride_tricks.sliding_window_view(flat, window, axis=0)  # (n-w+1, k, w)
    out[half : n - half] = windows @ centre
    out[:half] = head @ flat[:window]
    out[n - half :] = tail @ flat[n - window :]
    return np.moveaxis(out.reshape(x.shape), 0, axis)
