"""The batched DTW (pipeline.library.dtw) against the independent ``dtw-python`` package.

Both use the *symmetric2* step pattern and the Euclidean local cost. One convention differs:
``dtw-python`` (like R's ``dtw``) gives the first cell ``(0, 0)`` weight 1, ours weight 2 (so
that every path has total weight ``n + m`` and a constant offset ``v`` gives exactly ``|v|``).
Our distance is therefore ``(dtw-python's distance + d(a_0, b_0)) / (n + m)``. The slanted Sakoe-Chiba band of our
implementation (normalised time, widened by :func:`effective_band`) is given to
``dtw-python`` as a user-defined window function.
"""

from __future__ import annotations

import numpy as np
import pytest
from numpy.testing import assert_allclose

from pipeline.library.dtw import dtw_distance, effective_band, pairwise_dtw

dtw_ref = pytest.importorskip("dtw", reason="dtw-python is not installed")


def _slanted_window(
    iw: np.ndarray, jw: np.ndarray, query_size: int, reference_size: int, radius: float
) -> np.ndarray:
    """``|i/(n-1) − j/(m-1)| ≤ radius`` as a dtw-python window function (boolean matrix).

    Computed as ``i · (1/(n-1))`` like the implementation, so that cells lying exactly on the
    band's edge (e.g. n = 9, m = 11, radius 0.3: ``1 − 7/10``) are decided the same way; with
    ``i / (n-1)`` such a tie can round to the other side by one ulp.
    """
    inv_n = 1.0 / (query_size - 1) if query_size > 1 else 0.0
    inv_m = 1.0 / (reference_size - 1) if reference_size > 1 else 0.0
    return np.abs(iw * inv_n - jw * inv_m) <= radius


def _reference(a: np.ndarray, b: np.ndarray, band: float) -> float:
    radius = float(effective_band(band, len(a), len(b)))
    window = "none" if not np.isfinite(radius) else _slanted_window
    args = {} if window == "none" else {"radius": radius}
    result = dtw_ref.dtw(
        a,
        b,
        dist_method="euclidean",
        step_pattern="symmetric2",
        window_type=window,
        window_args=args,
        distance_only=True,
    )
    first = float(np.linalg.norm(a[0] - b[0]))
    return (float(result.distance) + first) / (len(a) + len(b))


def test_unconstrained_matches_dtw_python():
    rng = np.random.default_rng(11)
    for _ in range(20):
        n, m = (int(v) for v in rng.integers(2, 40, size=2))
        a, b = rng.normal(size=(n, 5)), rng.normal(size=(m, 5))
        assert_allclose(dtw_distance(a, b, band=1.0), _reference(a, b, 1.0), rtol=1e-10)


def test_banded_matches_dtw_python():
    rng = np.random.default_rng(12)
    for _ in range(20):
        n, m = (int(v) for v in rng.integers(2, 40, size=2))
        band = float(rng.choice([0.05, 0.1, 0.3]))
        a = np.cumsum(rng.normal(size=(n, 3)), axis=0)  # smooth-ish trajectories
        b = np.cumsum(rng.normal(size=(m, 3)), axis=0)
        assert_allclose(dtw_distance(a, b, band=band), _reference(a, b, band), rtol=1e-10)


def test_pairwise_batch_matches_dtw_python():
    rng = np.random.default_rng(13)
    trajs = [rng.normal(size=(int(n), 4)) for n in rng.integers(3, 30, size=6)]
    dist = pairwise_dtw(trajs, band=0.1)
    for i in range(len(trajs)):
        for j in range(i + 1, len(trajs)):
            assert_allclose(dist[i, j], _reference(trajs[i], trajs[j], 0.1), rtol=1e-10)
