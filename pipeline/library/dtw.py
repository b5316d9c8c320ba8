"""Dynamic time warping of joint-angle trajectories, class medoids and typicality.

The distance is DTW with the *symmetric2* step pattern (a diagonal step costs twice the
local cost, a horizontal or vertical step once) and a Sakoe-Chiba band drawn around the
straight line between the two sequences' ends in normalised time. Every warping path from
``(0, 0)`` to ``(n-1, m-1)`` then has total weight ``n + m``, so the accumulated cost divided
by ``n + m`` is a *mean per-frame distance*: for two trajectories that differ by a constant
offset ``v`` it is exactly ``|v|`` whatever their lengths. The local cost is the Euclidean
distance between two frames in joint space (radians).

The dynamic programme runs over anti-diagonals, vectorised over the cells of a diagonal
and over a batch of sequence pairs at once (no per-cell Python loop).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from pipeline.errors import DataContractError

#: Working-set size of one batch of pairs (float64 elements of its local-cost matrices).
_BATCH_ELEMENTS = 4_000_000


def _as_trajectory(x: np.ndarray, name: str) -> np.ndarray:
    arr = np.asarray(x, dtype=np.float64)
    if arr.ndim == 1:
        arr = arr[:, None]
    if arr.ndim != 2 or arr.shape[0] < 1 or arr.shape[1] < 1:
        raise DataContractError(
            f"{name}: expected a (n_frames, n_joints) array, got shape {arr.shape}"
        )
    if not np.all(np.isfinite(arr)):
        raise DataContractError(f"{name}: trajectory contains NaN or infinite angles")
    return arr


def effective_band(band: float, n: np.ndarray, m: np.ndarray) -> np.ndarray:
    """Sakoe-Chiba band radius actually used for sequences of lengths ``n`` and ``m``.

    A cell ``(i, j)`` is inside the band when ``|i/(n-1) − j/(m-1)| ≤ r``. The radius is
    widened to ``(1/(n-1) + 1/(m-1)) / 2`` when ``band`` is narrower, which is the
    smallest radius that always leaves a monotone path from the first to the last cell
    (very unequal lengths), and it is infinite when a sequence has a single frame.

    Parameters
    ----------
    band : float
        Requested radius in normalised time, in (0, 1]; 1 means no constraint.
    n, m : array-like of int
        Sequence lengths (broadcast together).

    Returns
    -------
    numpy.ndarray of float
        Radius per pair (``inf`` where unconstrained).
    """
    n = np.asarray(n, dtype=np.float64)
    m = np.asarray(m, dtype=np.float64)
    with np.errstate(divide="ignore"):
        floor = 0.5 * (1.0 / (n - 1.0) + 1.0 / (m - 1.0)) + 1e-12
    radius = np.maximum(float(band), floor)
    return np.where((n <= 1) | (m <= 1) | (band >= 1.0), np.inf, radius)


def _local_costs(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Euclidean distances of every frame pair, shape (p, n_max, m_max), radians.

    All cells at once: ``|a_i − b_j| = sqrt(|a_i|² + |b_j|² − 2 a_i·b_j)`` for ``a`` of
    shape (p, n_max, k) and ``b`` of shape (p, m_max, k).
    """
    sq = (
        (a * a).sum(-1)[:, :, None] + (b * b).sum(-1)[:, None, :] - 2.0 * (a @ b.transpose(0, 2, 1))
    )
    return np.sqrt(np.maximum(sq, 0.0))


def _band_rows(
    d: int, lo: int, hi: int, inv_m: np.ndarray, radius: np.ndarray, slope: np.ndarray
) -> tuple[int, int]:
    """Narrow the rows ``lo..hi`` of anti-diagonal ``d`` to those inside some pair's band.

    Row ``i`` is inside pair ``q``'s band when
    ``(d·inv_m − r)/(inv_n + inv_m) ≤ i ≤ (d·inv_m + r)/(inv_n + inv_m)``; ``inv_m``,
    ``radius`` and ``slope`` (= ``inv_n + inv_m``) have shape (p,). ``hi < lo`` when none is.
    """
    centre = d * inv_m
    lo = max(lo, int(np.floor(np.min((centre - radius) / slope))))
    hi = min(hi, int(np.ceil(np.max((centre + radius) / slope))))
    return lo, hi


def _advance(
    prev2: np.ndarray,
    prev1: np.ndarray,
    cost: np.ndarray,
    i: np.ndarray,
    inside: np.ndarray,
    first: bool,
) -> np.ndarray:
    """Accumulated symmetric2 cost on the next anti-diagonal.

    Parameters
    ----------
    prev2, prev1 : numpy.ndarray, shape (p, n_max + 1)
        The two previous anti-diagonals, indexed by row + 1 (column 0 is +inf).
    cost : numpy.ndarray, shape (p, len(i))
        Local costs of this diagonal's cells (rows ``i``).
    i : numpy.ndarray of int
        The rows computed.
    inside : numpy.ndarray, shape (p, len(i)), bool
        Cells inside the pair's sequences and band.
    first : bool
        The diagonal of cell (0, 0), weighted 2.

    Returns
    -------
    numpy.ndarray, shape (p, n_max + 1)
        +inf outside the band and the rows computed.
    """
    cur = np.full(prev1.shape, np.inf)
    if first:
        acc = 2.0 * cost
    else:
        acc = np.minimum(
            prev2[:, i] + 2.0 * cost,  # from (i-1, j-1)
            np.minimum(prev1[:, i], prev1[:, i + 1]) + cost,  # from (i-1, j), (i, j-1)
        )
    cur[:, i + 1] = np.where(inside, acc, np.inf)
    return cur


def _dtw_batch(
    a: np.ndarray, na: np.ndarray, b: np.ndarray, nb: np.ndarray, band: float
) -> np.ndarray:
    """Normalised DTW distances of a batch of padded pairs.

    Parameters
    ----------
    a : numpy.ndarray, shape (p, n_max, k)
    na : numpy.ndarray of int, shape (p,)
        True lengths of the sequences in ``a`` (rows beyond are padding, never read).
    b : numpy.ndarray, shape (p, m_max, k)
    nb : numpy.ndarray of int, shape (p,)
    band : float
        Sakoe-Chiba radius in normalised time (see :func:`effective_band`).

    Returns
    -------
    numpy.ndarray, shape (p,)
        Accumulated symmetric2 cost divided by ``na + nb``.
    """
    p, n_max, _ = a.shape
    m_max = b.shape[1]
    local = _local_costs(a, b)
    radius = effective_band(band, na, nb)[:, None]
    inv_n = np.where(na > 1, 1.0 / np.maximum(na - 1, 1), 0.0)[:, None]
    inv_m = np.where(nb > 1, 1.0 / np.maximum(nb - 1, 1), 0.0)[:, None]
    end_diag = na + nb - 2
    out = np.full(p, np.inf)
    # Accumulated cost on the two previous anti-diagonals, indexed by row i + 1
    # (column 0 is a permanent +inf sentinel for i = -1).
    prev2 = np.full((p, n_max + 1), np.inf)
    prev1 = np.full((p, n_max + 1), np.inf)
    rows = np.arange(p)
    # Rows of diagonal d inside some pair's band: see _band_rows.
    slope = (inv_n + inv_m)[:, 0]
    finite = np.isfinite(radius[:, 0]) & (slope > 0)
    for d in range(n_max + m_max - 1):
        lo, hi = max(0, d - m_max + 1), min(n_max - 1, d)
        if np.all(finite):
            lo, hi = _band_rows(d, lo, hi, inv_m[:, 0], radius[:, 0], slope)
            if hi < lo:
                prev2, prev1 = prev1, np.full((p, n_max + 1), np.inf)
                continue
        i = np.arange(lo, hi + 1)
        j = d - i
        cost = local[:, i, j]  # (p, len(i))
        inside = (
            (i[None, :] < na[:, None])
            & (j[None, :] < nb[:, None])
            & (np.abs(i[None, :] * inv_n - j[None, :] * inv_m) <= radius)
        )
        cur = _advance(prev2, prev1, cost, i, inside, first=d == 0)
        done = end_diag == d
        if np.any(done):
            out[done] = cur[rows[done], na[done]]  # cell (na-1, nb-1) sits at index na
        prev2, prev1 = prev1, cur
    return out / (na + nb)


def dtw_distance(a: np.ndarray, b: np.ndarray, band: float = 1.0) -> float:
    """DTW distance between two joint-angle trajectories.

    Parameters
    ----------
    a : array-like, shape (n, k), radians
    b : array-like, shape (m, k), radians
        Same joints (columns) in the same order; lengths may differ.
    band : float
        Sakoe-Chiba radius as a fraction of normalised time, in (0, 1]; 1 = none.

    Returns
    -------
    float
        Mean per-frame Euclidean joint-space distance along the optimal warping path,
        radians (symmetric2 cost / (n + m)).
    """
    return float(pairwise_dtw([a, b], band=band)[0, 1])


def pairwise_dtw(trajectories: Sequence[np.ndarray], band: float = 0.1) -> np.ndarray:
    """Symmetric matrix of DTW distances between every pair of trajectories.

    Parameters
    ----------
    trajectories : sequence of array-like, each shape (n_i, k), radians
        One trajectory per candidate, same joints, any lengths.
    band : float
        Sakoe-Chiba radius in normalised time, in (0, 1].

    Returns
    -------
    numpy.ndarray, shape (p, p)
        ``D[i, j]`` = :func:`dtw_distance` of trajectories i and j; zero diagonal.

    Raises
    ------
    DataContractError
        A trajectory is not 2-D, is empty, holds NaN, or the joint counts differ.
    """
    if not 0 < band <= 1:
        raise ValueError(f"band must be in (0, 1], got {band}")
    trajs = [_as_trajectory(t, f"trajectory {i}") for i, t in enumerate(trajectories)]
    n_traj = len(trajs)
    dist = np.zeros((n_traj, n_traj))
    if n_traj < 2:
        return dist
    k = trajs[0].shape[1]
    if any(t.shape[1] != k for t in trajs):
        raise DataContractError(
            f"trajectories have different joint counts: {sorted({t.shape[1] for t in trajs})}"
        )
    lengths = np.array([t.shape[0] for t in trajs])
    n_max = int(lengths.max())
    padded = np.zeros((n_traj, n_max, k))
    for idx, t in enumerate(trajs):
        padded[idx, : t.shape[0]] = t
    ii, jj = np.triu_indices(n_traj, k=1)
    batch = max(1, _BATCH_ELEMENTS // (n_max * n_max))
    for start in range(0, ii.size, batch):
        sel_i, sel_j = ii[start : start + batch], jj[start : start + batch]
        d = _dtw_batch(padded[sel_i], lengths[sel_i], padded[sel_j], lengths[sel_j], band)
        dist[sel_i, sel_j] = d
        dist[sel_j, sel_i] = d
    return dist


def class_medoid(dist: np.ndarray) -> int:
    """Index of the medoid: the candidate with the smallest sum of distances to the others.

    Parameters
    ----------
    dist : array-like, shape (p, p)
        Symmetric distance matrix of one class (e.g. :func:`pairwise_dtw`).

    Returns
    -------
    int
        Row index of the medoid; ties go to the lowest index (order the candidates
        deterministically, e.g. by recording id, before calling).
    """
    dist = np.asarray(dist, dtype=np.float64)
    if dist.ndim != 2 or dist.shape[0] != dist.shape[1] or dist.shape[0] == 0:
        raise ValueError(f"dist must be a non-empty square matrix, got shape {dist.shape}")
    sums = dist.sum(axis=1)
    return int(np.flatnonzero(sums <= sums.min() * (1 + 1e-12) + 1e-15)[0])


def typicality_from_distances(dist: np.ndarray) -> tuple[int, np.ndarray, np.ndarray]:
    """Typicality of each candidate: closeness to the class medoid under DTW.

    ``typicality_i = exp(−d_i / s)`` where ``d_i`` is the DTW distance of candidate i to
    the medoid and ``s`` the median of ``d`` over the candidates other than the medoid
    (the class's own spread, so the score is scale-free). The medoid scores 1, a
    candidate at the class's typical distance ``1/e ≈ 0.37``. If ``s`` is 0 the largest
    distance is used instead; if every distance is 0 (or the class has one candidate)
    every typicality is 1.

    Parameters
    ----------
    dist : array-like, shape (p, p)
        Symmetric DTW distances within one class.

    Returns
    -------
    medoid : int
        Index of the medoid (:func:`class_medoid`).
    d_medoid : numpy.ndarray, shape (p,)
        DTW distance of each candidate to the medoid, radians.
    typicality : numpy.ndarray, shape (p,)
        In (0, 1].
    """
    dist = np.asarray(dist, dtype=np.float64)
    medoid = class_medoid(dist)
    d = dist[medoid].copy()
    others = np.delete(d, medoid)
    scale = float(np.median(others)) if others.size else 0.0
    if scale <= 0:
        scale = float(d.max())
    typicality = np.exp(-d / scale) if scale > 0 else np.ones_like(d)
    return medoid, d, typicality
