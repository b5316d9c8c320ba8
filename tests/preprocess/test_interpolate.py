"""Cubic-spline resampling onto the uniform grid."""

from __future__ import annotations

import numpy as np
import pytest
from numpy.testing import assert_allclose
from scipy.interpolate import CubicSpline

from pipeline.errors import InputFileError
from pipeline.joints import JOINT_INDEX
from pipeline.preprocess.interpolate import resample_recording, sample_gaps, uniform_grid
from pipeline.recording import Recording


def make_recording(
    t: np.ndarray, positions: np.ndarray, states: np.ndarray | None = None
) -> Recording:
    states = np.full(positions.shape[:2], 2, dtype=np.int8) if states is None else states
    return Recording("r1", t, positions, states, source_path="/raw/r1.csv")


def cubic_positions(t: np.ndarray, rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
    """Positions that are a cubic polynomial of time per coordinate (coeffs (4, 25, 3))."""
    coeffs = rng.normal(size=(4, 25, 3))
    return np.einsum("kjc,tk->tjc", coeffs, np.vander(t, 4, increasing=True)), coeffs


def test_irregular_samples_resample_a_cubic_exactly() -> None:
    rng = np.random.default_rng(0)
    t = np.cumsum(rng.uniform(0.025, 0.040, 60)) + 100.0
    pos, coeffs = cubic_positions(t, rng)
    res, q = resample_recording(make_recording(t, pos), 30.0)
    assert_allclose(np.diff(res.time_s), 1 / 30, atol=1e-9)
    assert res.time_s[0] == t[0] and res.time_s[-1] <= t[-1] + 1e-9
    assert t[-1] - res.time_s[-1] < 1 / 30
    expected = np.einsum("kjc,tk->tjc", coeffs, np.vander(res.time_s, 4, increasing=True))
    assert_allclose(
        res.positions, expected, rtol=1e-6, atol=1e-6
    )  # not-a-knot splines are exact on cubics
    assert res.valid.all()
    assert q["n_frames"] == res.n_frames and q["n_long_gaps"] == 0
    assert q["duration_s"] == pytest.approx(res.time_s[-1] - res.time_s[0])


def test_joint_with_gaps_matches_its_own_spline_and_is_not_extrapolated() -> None:
    rng = np.random.default_rng(1)
    t = np.arange(40) / 31.0
    pos = rng.normal(size=(40, 25, 3))
    states = np.full((40, 25), 2, dtype=np.int8)
    j = JOINT_INDEX["WristLeft"]
    states[:5, j] = 0  # starts late
    states[20:30, j] = 0  # a 11-interval gap (~0.35 s)
    pos[states == 0] = np.nan
    k = JOINT_INDEX["KneeRight"]
    states[10:12, k] = 1  # inferred samples
    res, q = resample_recording(
        make_recording(t, pos, states), 30.0, inferred="drop", max_gap_s=0.25
    )
    keep = states[:, j] == 2
    spline = CubicSpline(t[keep], pos[keep, j], axis=0)
    inside = res.time_s >= t[5] - 1e-12
    assert_allclose(res.positions[inside, j], spline(res.time_s[inside]), atol=1e-12)
    assert not res.valid[~inside, j].any() and np.isnan(res.positions[~inside, j]).all()
    assert res.valid[:, JOINT_INDEX["Head"]].all()
    assert q["max_gap_s"] == pytest.approx(t[30] - t[19])
    assert q["max_gap_joint"] == "WristLeft"
    assert q["n_long_gaps"] == 1
    assert q["n_inferred_knots"] == 0
    in_gap = (res.time_s > t[19]) & (res.time_s < t[30])
    assert q["frames_interpolated"] >= in_gap.sum()
    # inferred samples dropped: KneeRight spline skips them; "use" keeps them as knots.
    keep_k = states[:, k] == 2
    assert_allclose(
        res.positions[:, k], CubicSpline(t[keep_k], pos[keep_k, k], axis=0)(res.time_s), atol=1e-12
    )
    _, q_use = resample_recording(make_recording(t, pos, states), 30.0, inferred="use")
    assert q_use["n_inferred_knots"] == 2


def test_never_tracked_joints_are_invalid() -> None:
    t = np.arange(20) / 30.0
    pos = np.zeros((20, 25, 3)) + np.arange(20)[:, None, None] * 0.01
    states = np.full((20, 25), 2, dtype=np.int8)
    states[:, JOINT_INDEX["ThumbLeft"]] = 0
    res, q = resample_recording(make_recording(t, pos, states))
    assert not res.valid[:, JOINT_INDEX["ThumbLeft"]].any()
    assert q["joints_untracked"] == ["ThumbLeft"]


def test_errors_name_the_file() -> None:
    t = np.arange(5) / 30.0
    pos = np.zeros((5, 25, 3))
    with pytest.raises(InputFileError) as exc:
        resample_recording(make_recording(t, pos, np.zeros((5, 25), dtype=np.int8)))
    assert exc.value.code == "no_valid_samples" and exc.value.path == "/raw/r1.csv"
    with pytest.raises(InputFileError) as exc:
        resample_recording(make_recording(t[[0, 2, 1, 3, 4]], pos))
    assert exc.value.code == "non_increasing_time"


def test_sample_gaps_and_grid() -> None:
    t = np.array([0.0, 0.1, 0.2, 0.5])
    knots = np.array([[1, 1], [1, 0], [0, 0], [1, 1]], dtype=bool)
    gaps = sample_gaps(t, knots)
    assert_allclose(gaps, [[np.nan, np.nan], [0.1, np.nan], [np.nan, np.nan], [0.4, 0.5]])
    assert_allclose(uniform_grid(1.0, 1.1, 30.0), 1.0 + np.arange(4) / 30)
