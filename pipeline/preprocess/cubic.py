"""Not-a-knot cubic spline interpolation, vectorised over many series sharing knots.

The same spline as ``scipy.interpolate.CubicSpline(x, y, axis=0)`` with its default
``bc_type="not-a-knot"`` (values agree to float64 rounding; ``tests/preprocess/
test_kernels.py`` checks it), without that class's per-call validation and
``PPoly`` machinery and without importing ``scipy.interpolate`` (0.6 s of a cold
``predict``): knot slopes from one banded solve (``scipy.linalg.solve_banded``, O(n); a dense
solve was tried and dropped: with a threaded BLAS on a loaded machine it is slower),
then Hermite evaluation of every query point at once.

Special cases as in SciPy: 2 knots give the straight line; 3 knots give the
parabola through them.
"""

from __future__ import annotations

import numpy as np
from scipy.linalg import solve_banded


def _knot_slopes(x: np.ndarray, y: np.ndarray, dx: np.ndarray, slope: np.ndarray) -> np.ndarray:
    """First derivatives at the knots, shape (n, k), for ``y`` of shape (n, k)."""
    n = x.shape[0]
    if n == 2:
        return np.stack([slope[0], slope[0]])
    dxr = dx[:, None]
    if n == 3:
        a = np.array([[1.0, 1.0, 0.0], [dx[1], 2 * (dx[0] + dx[1]), dx[0]], [0.0, 1.0, 1.0]])
        b = np.stack([2 * slope[0], 3 * (dxr[0] * slope[1] + dxr[1] * slope[0]), 2 * slope[1]])
        return np.linalg.solve(a, b)
    ab = np.zeros((3, n))
    ab[1, 1:-1] = 2 * (dx[:-1] + dx[1:])
    ab[0, 2:] = dx[:-1]
    ab[-1, :-2] = dx[1:]
    b = np.empty_like(y)
    b[1:-1] = 3 * (dxr[1:] * slope[:-1] + dxr[:-1] * slope[1:])
    d0, d1 = x[2] - x[0], x[-1] - x[-3]
    ab[1, 0], ab[0, 1] = dx[1], d0
    b[0] = ((dxr[0] + 2 * d0) * dxr[1] * slope[0] + dxr[0] ** 2 * slope[1]) / d0
    ab[1, -1], ab[-1, -2] = dx[-2], d1
    b[-1] = (dxr[-1] ** 2 * slope[-2] + (2 * d1 + dxr[-1]) * dxr[-2] * slope[-1]) / d1
    return solve_banded((1, 1), ab, b, overwrite_ab=True, overwrite_b=True, check_finite=False)


def cubic_spline(x: np.ndarray, y: np.ndarray, xq: np.ndarray) -> np.ndarray:
    """Evaluate the not-a-knot cubic spline through ``(x, y)`` at ``xq``.

    Parameters
    ----------
    x : ndarray, shape (n,), strictly increasing, n ≥ 2
        Knot positions (e.g. sample times, seconds).
    y : ndarray, shape (n, ...)
        Knot values; every trailing column is its own series (e.g. joint coordinates, m).
    xq : ndarray, shape (q,)
        Query positions, normally within ``[x[0], x[-1]]`` (outside, the end
        polynomials are extrapolated, as SciPy does).

    Returns
    -------
    ndarray, shape (q, ...), float64
    """
    x = np.asarray(x, dtype=np.float64)
    y = np.asarray(y, dtype=np.float64)
    xq = np.asarray(xq, dtype=np.float64)
    if x.ndim != 1 or x.shape[0] < 2 or y.shape[0] != x.shape[0]:
        raise ValueError(
            f"need x of shape (n≥2,) and y of shape (n, ...), got {x.shape}, {y.shape}"
        )
    dx = np.diff(x)
    if np.any(dx <= 0):
        raise ValueError("x must be strictly increasing")
    flat = y.reshape(x.shape[0], -1)
    slope = np.diff(flat, axis=0) / dx[:, None]
    s = _knot_slopes(x, flat, dx, slope)
    i = np.clip(np.searchsorted(x, xq, side="right") - 1, 0, x.shape[0] - 2)
    h = dx[i][:, None]
    t = (xq - x[i])[:, None]
    s0, s1, m = s[i], s[i + 1], slope[i]
    c3 = (s0 + s1 - 2 * m) / h**2
    c2 = (m - s0) / h - c3 * h
    out = ((c3 * t + c2) * t + s0) * t + flat[i]
    return out.reshape(xq.shape[0], *y.shape[1:])
