"""Cubic-spline resampling of a skeleton recording onto a uniform time grid.

The paper: "human skeleton positions are interpolated using cubic spline
interpolation. It samples the data uniformly". One not-a-knot cubic spline
(:func:`~pipeline.preprocess.cubic.cubic_spline`, equal to ``scipy.interpolate.CubicSpline``)
per joint coordinate, over that joint's valid samples (tracked,
plus inferred when ``inferred="use"``). Joints with the same valid-sample mask (the
common case) share their knots and are fitted together as one 2-D spline.

Rules (docs/PREPROCESS.md):

* Grid: ``t0 + k / rate`` from the first to the last timestamp at which any joint
  is valid (``k = 0 … floor((t1 − t0)·rate)``).
* No extrapolation: a joint is invalid on grid points before its first or after its
  last valid sample; a joint with fewer than 2 valid samples is invalid throughout.
* Gaps (missing samples between two valid ones) are bridged by the spline and stay
  valid; the quality dict reports the longest gap and the gaps longer than ``max_gap_s``.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from pipeline.errors import InputFileError
from pipeline.joints import INFERRED, KINECT_V2_JOINTS, TRACKED
from pipeline.options import InferredRule, options_of
from pipeline.preprocess.cubic import cubic_spline
from pipeline.recording import Recording

#: A spacing between valid samples above this multiple of the median frame
#: interval means samples are missing (the grid points inside it are "interpolated").
MISSING_SAMPLE_FACTOR = 1.5
_EPS_S = 1e-9


@dataclass(frozen=True)
class Resampled:
    """A recording on a uniform time grid.

    Attributes
    ----------
    time_s : ndarray, shape (n,), float64, seconds
        Grid times (same clock as ``Recording.time_s``).
    positions : ndarray, shape (n, 25, 3), float64, metres
        Spline values, Kinect camera space; NaN where not ``valid``.
    valid : ndarray, shape (n, 25), bool
        Joint is inside the span of its valid samples.
    """

    time_s: np.ndarray
    positions: np.ndarray
    valid: np.ndarray

    @property
    def n_frames(self) -> int:
        """Number of grid frames."""
        return int(self.time_s.shape[0])


def knot_mask(rec: Recording, inferred: str = "use") -> np.ndarray:
    """Return the samples usable as spline knots, shape (T, 25), bool.

    Tracked samples (state 2), plus inferred ones (state 1) when ``inferred="use"``;
    non-finite coordinates are never knots.
    """
    if inferred not in options_of(InferredRule):
        raise ValueError(f"inferred must be 'use' or 'drop', got {inferred!r}")
    ok = rec.states == TRACKED
    if inferred == "use":
        ok |= rec.states == INFERRED
    return ok & np.isfinite(rec.positions).all(axis=2)


def sample_gaps(time_s: np.ndarray, knots: np.ndarray) -> np.ndarray:
    """Time since the previous valid sample of the same joint, at each valid sample.

    Parameters
    ----------
    time_s : ndarray, shape (T,), seconds
    knots : ndarray, shape (T, J), bool

    Returns
    -------
    ndarray, shape (T, J), seconds
        NaN at invalid samples and at each joint's first valid sample.
    """
    n = time_s.shape[0]
    idx = np.where(knots, np.arange(n)[:, None], -1)
    last = np.maximum.accumulate(idx, axis=0)
    prev = np.vstack([np.full((1, knots.shape[1]), -1), last[:-1]])
    gaps = time_s[:, None] - time_s[np.maximum(prev, 0)]
    return np.where(knots & (prev >= 0), gaps, np.nan)


def joints_by_mask(knots: np.ndarray, joints: np.ndarray) -> list[np.ndarray]:
    """Group joints whose valid-sample masks are identical (they share spline knots).

    Parameters
    ----------
    knots : ndarray, shape (T, J), bool
    joints : ndarray of int
        The joint indices to group.

    Returns
    -------
    list of ndarray of int
        One array of joint indices per distinct mask, in order of first appearance.
    """
    packed = np.packbits(knots[:, joints], axis=0)  # (ceil(T/8), len(joints))
    groups: dict[bytes, list[int]] = {}
    for col, j in enumerate(joints):
        groups.setdefault(packed[:, col].tobytes(), []).append(int(j))
    return [np.array(g, dtype=np.int64) for g in groups.values()]


def uniform_grid(t0: float, t1: float, sample_rate_hz: float) -> np.ndarray:
    """``t0 + k / rate`` for ``k = 0 … floor((t1 − t0)·rate)``, seconds."""
    n = int(np.floor((t1 - t0) * sample_rate_hz + 1e-6)) + 1
    return t0 + np.arange(n) / sample_rate_hz


def _checked_frames(rec: Recording, knots: np.ndarray) -> np.ndarray:
    """Frames holding at least one knot, shape (n_raw,) bool, after the recording's checks.

    Raises
    ------
    InputFileError
        ``non_increasing_time`` or ``no_valid_samples``.
    """
    t = rec.time_s
    if t.shape[0] > 1 and not np.all(np.diff(t) > 0):
        raise InputFileError(
            rec.source_path, "timestamps are not strictly increasing", "non_increasing_time"
        )
    frame_any = knots.any(axis=1)
    if not frame_any.any():
        raise InputFileError(
            rec.source_path, "no tracked joint sample in the recording", "no_valid_samples"
        )
    return frame_any


def _gap_summary(t: np.ndarray, knots: np.ndarray, max_gap_s: float) -> dict[str, Any]:
    """Return the longest gap between valid samples and the count of long ones.

    Parameters
    ----------
    t : numpy.ndarray, shape (n_raw,)
        Sample times, seconds.
    knots : numpy.ndarray, shape (n_raw, 25), bool
    max_gap_s : float
        A gap longer than this is long, seconds.

    Returns
    -------
    dict
        ``max_gap_s`` (seconds, 0 if none), ``max_gap_joint`` ("" if none),
        ``n_long_gaps`` (over all joints).
    """
    gaps = sample_gaps(t, knots)
    finite = np.isfinite(gaps)
    if finite.any():
        flat = int(np.argmax(np.where(finite, gaps, -np.inf)))
        max_gap = float(gaps.flat[flat])
        max_gap_joint = KINECT_V2_JOINTS[flat % len(KINECT_V2_JOINTS)]
    else:
        max_gap, max_gap_joint = 0.0, ""
    return {
        "max_gap_s": max_gap,
        "max_gap_joint": max_gap_joint,
        "n_long_gaps": int(np.sum(gaps[finite] > max_gap_s)),
    }


def _spline_joints(
    t: np.ndarray,
    raw_positions: np.ndarray,
    knots: np.ndarray,
    grid: np.ndarray,
    missing_threshold_s: float,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Cubic-spline every joint with ≥ 2 knots onto ``grid`` (joints sharing a mask at once).

    Parameters
    ----------
    t : numpy.ndarray, shape (n_raw,)
        Sample times, seconds (strictly increasing).
    raw_positions : numpy.ndarray, shape (n_raw, 25, 3)
        Joint positions, metres.
    knots : numpy.ndarray, shape (n_raw, 25), bool
        Samples used as spline knots.
    grid : numpy.ndarray, shape (n,)
        Output times, seconds.
    missing_threshold_s : float
        A knot interval longer than this bridges missing samples, seconds.

    Returns
    -------
    positions : numpy.ndarray, shape (n, 25, 3)
        Metres; NaN outside a joint's knot span.
    valid : numpy.ndarray, shape (n, 25), bool
        Inside the joint's knot span.
    bridged : numpy.ndarray, shape (n, 25), bool
        Interpolated across missing samples.
    """
    n, n_joints = grid.shape[0], knots.shape[1]
    positions = np.full((n, n_joints, 3), np.nan)
    valid = np.zeros((n, n_joints), dtype=bool)
    bridged = np.zeros((n, n_joints), dtype=bool)
    usable = np.flatnonzero(knots.sum(axis=0) >= 2)
    for joints in joints_by_mask(knots, usable):
        pattern = knots[:, joints[0]]
        x = t[pattern]
        inside = np.flatnonzero((grid >= x[0] - _EPS_S) & (grid <= x[-1] + _EPS_S))
        if inside.size == 0:
            continue
        y = raw_positions[pattern][:, joints, :].reshape(x.shape[0], -1)
        values = cubic_spline(x, y, grid[inside])
        positions[np.ix_(inside, joints)] = values.reshape(inside.size, joints.size, 3)
        valid[np.ix_(inside, joints)] = True
        right = np.clip(np.searchsorted(x, grid[inside]), 1, x.shape[0] - 1)
        spans = x[right] - x[right - 1]
        bridged[np.ix_(inside, joints)] = (spans > missing_threshold_s)[:, None]
    return positions, valid, bridged


def resample_recording(
    rec: Recording,
    sample_rate_hz: float = 30.0,
    inferred: str = "use",
    max_gap_s: float = 0.25,
) -> tuple[Resampled, dict[str, Any]]:
    """Resample every joint coordinate with a cubic spline onto a uniform grid.

    Parameters
    ----------
    rec : Recording
        Canonical recording (timestamps strictly increasing, positions in metres).
    sample_rate_hz : float
        Grid rate, Hz (paper: 30).
    inferred : {"use", "drop"}
        Whether inferred (state 1) samples are spline knots.
    max_gap_s : float
        Gaps between valid samples longer than this are counted as long gaps, s.

    Returns
    -------
    resampled : Resampled
    quality : dict
        ``n_frames_raw``, ``n_frames`` (grid), ``duration_s`` (grid span),
        ``sample_rate_hz``, ``max_gap_s`` (longest time between consecutive valid
        samples of any joint), ``max_gap_joint``, ``n_long_gaps`` (gaps > ``max_gap_s``,
        over all joints), ``frames_interpolated`` (grid frames where some joint is
        bridged across missing samples), ``n_inferred_knots``, ``joints_untracked``
        (joints with < 2 valid samples), ``frames_partial`` (grid frames where a
        tracked joint is outside its valid span).

    Raises
    ------
    InputFileError
        No valid sample at all (``no_valid_samples``) or timestamps not strictly
        increasing (``non_increasing_time``).
    """
    if sample_rate_hz <= 0:
        raise ValueError(f"sample_rate_hz must be > 0, got {sample_rate_hz}")
    t, knots = rec.time_s, knot_mask(rec, inferred)
    first, last = np.flatnonzero(_checked_frames(rec, knots))[[0, -1]]
    grid = uniform_grid(t[first], t[last], sample_rate_hz)
    n = grid.shape[0]
    dt_median = float(np.median(np.diff(t))) if t.shape[0] > 1 else 1.0 / sample_rate_hz
    positions, valid, bridged = _spline_joints(
        t, rec.positions, knots, grid, MISSING_SAMPLE_FACTOR * dt_median
    )
    tracked = knots.sum(axis=0) >= 2
    quality: dict[str, Any] = {
        "n_frames_raw": int(t.shape[0]),
        "n_frames": int(n),
        "duration_s": float(grid[-1] - grid[0]),
        "sample_rate_hz": float(sample_rate_hz),
        **_gap_summary(t, knots, max_gap_s),
        "frames_interpolated": int(bridged.any(axis=1).sum()),
        "n_inferred_knots": int(np.sum(knots & (rec.states == INFERRED))),
        "joints_untracked": [KINECT_V2_JOINTS[j] for j in np.flatnonzero(~tracked)],
        "frames_partial": int(np.sum(~valid[:, tracked].all(axis=1))) if tracked.any() else int(n),
    }
    return Resampled(grid, positions, valid), quality
