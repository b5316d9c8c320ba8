"""DTW, class medoid and typicality (pipeline.library.dtw)."""

from __future__ import annotations

import numpy as np
import pytest
from numpy.testing import assert_allclose

from pipeline.errors import DataContractError
from pipeline.library.dtw import (
    class_medoid,
    dtw_distance,
    effective_band,
    pairwise_dtw,
    typicality_from_distances,
)


def reference_dtw(a: np.ndarray, b: np.ndarray, radius: float) -> float:
    """Plain O(n·m) symmetric2 DTW with the slanted band, cell by cell (independent check)."""
    n, m = len(a), len(b)
    acc = np.full((n, m), np.inf)
    for i in range(n):
        for j in range(m):
            u = i / (n - 1) if n > 1 else 0.0
            v = j / (m - 1) if m > 1 else 0.0
            if abs(u - v) > radius:
                continue
            c = float(np.sqrt(np.sum((a[i] - b[j]) ** 2)))
            if i == 0 and j == 0:
                acc[i, j] = 2 * c
                continue
            best = np.inf
            if i and j:
                best = min(best, acc[i - 1, j - 1] + 2 * c)
            if i:
                best = min(best, acc[i - 1, j] + c)
            if j:
                best = min(best, acc[i, j - 1] + c)
            acc[i, j] = best
    return acc[-1, -1] / (n + m)


def test_matches_cell_by_cell_reference():
    rng = np.random.default_rng(0)
    for _ in range(25):
        n, m = rng.integers(1, 20, size=2)
        band = float(rng.choice([0.05, 0.2, 1.0]))
        a, b = rng.normal(size=(n, 4)), rng.normal(size=(m, 4))
        radius = float(effective_band(band, n, m))
        assert_allclose(dtw_distance(a, b, band), reference_dtw(a, b, radius), rtol=1e-9, atol=1e-7)


def test_constant_offset_gives_its_norm_for_any_lengths():
    rng = np.random.default_rng(1)
    base = rng.normal(size=(1, 3))
    offset = np.array([0.3, -0.4, 0.0])  # norm 0.5
    for n, m, band in [(10, 10, 0.1), (7, 31, 0.1), (40, 12, 1.0)]:
        a = np.repeat(base, n, axis=0)
        b = np.repeat(base + offset, m, axis=0)
        assert_allclose(dtw_distance(a, b, band), 0.5, rtol=1e-9)


def test_time_warped_copy_is_close_and_band_limits_warping():
    t = np.linspace(0, 1, 60)
    a = np.stack([np.sin(2 * np.pi * t), np.cos(2 * np.pi * t)], axis=1)
    tw = t**1.6  # same path, uneven speed
    b = np.stack([np.sin(2 * np.pi * tw), np.cos(2 * np.pi * tw)], axis=1)
    free = dtw_distance(a, b, band=1.0)
    lockstep = float(np.mean(np.linalg.norm(a - b, axis=1)))
    assert free < 0.2 * lockstep
    assert dtw_distance(a, b, band=0.02) > free  # the band forbids the needed warp


def test_pairwise_matrix_symmetric_zero_diagonal_and_identity():
    rng = np.random.default_rng(2)
    trajs = [rng.normal(size=(int(n), 5)) for n in (12, 30, 3, 18)]
    trajs.append(trajs[1].copy())
    dist = pairwise_dtw(trajs, band=0.1)
    assert dist.shape == (5, 5)
    assert_allclose(dist, dist.T)
    assert_allclose(np.diag(dist), 0.0)
    assert dist[1, 4] == pytest.approx(0.0, abs=1e-6)
    assert np.all(np.isfinite(dist))
    assert np.all(dist[np.triu_indices(4, 1)] > 0.1)


def test_very_unequal_lengths_still_have_a_path():
    rng = np.random.default_rng(3)
    d = pairwise_dtw(
        [rng.normal(size=(2, 3)), rng.normal(size=(90, 3)), rng.normal(size=(1, 3))], 0.05
    )
    assert np.all(np.isfinite(d))


def test_bad_trajectories_raise():
    with pytest.raises(DataContractError, match="NaN"):
        pairwise_dtw([np.array([[0.0, np.nan]]), np.zeros((3, 2))])
    with pytest.raises(DataContractError, match="joint counts"):
        pairwise_dtw([np.zeros((4, 2)), np.zeros((4, 3))])
    with pytest.raises(ValueError, match="band"):
        pairwise_dtw([np.zeros((4, 2))] * 2, band=0.0)


def test_medoid_minimises_distance_sum_ties_to_lowest_index():
    dist = np.array([[0, 4, 5], [4, 0, 1], [5, 1, 0]], dtype=float)
    assert class_medoid(dist) == 1
    tie = np.array([[0, 1], [1, 0]], dtype=float)
    assert class_medoid(tie) == 0


def test_typicality_scale_free_in_unit_interval():
    # Candidates on a line at 0, 1, 2, 4: the medoid is the one at 1.
    x = np.array([0.0, 1.0, 2.0, 4.0])
    dist = np.abs(x[:, None] - x[None, :])
    medoid, d, typ = typicality_from_distances(dist)
    assert medoid == 1
    assert_allclose(d, [1, 0, 1, 3])
    assert_allclose(typ, np.exp(-d / 1.0))  # median of (1, 1, 3) = 1
    assert typ[medoid] == 1.0 and np.all((typ > 0) & (typ <= 1))
    # Scale-free: multiplying every distance leaves typicality unchanged.
    assert_allclose(typicality_from_distances(dist * 7.5)[2], typ)


def test_typicality_degenerate_classes():
    assert_allclose(typicality_from_distances(np.zeros((1, 1)))[2], [1.0])
    assert_allclose(typicality_from_distances(np.zeros((3, 3)))[2], [1.0, 1.0, 1.0])
