"""Savitzky-Golay smoothing and its short-sequence rule."""

from __future__ import annotations

import numpy as np
import pytest
from numpy.testing import assert_allclose

from pipeline.preprocess.smoothing import savgol_smooth, savgol_window_used


def lsq_centre_weights(window: int, order: int) -> np.ndarray:
    """Independent SG weights: least-squares polynomial fit evaluated at the centre."""
    half = window // 2
    v = np.vander(np.arange(-half, half + 1), order + 1, increasing=True)
    return np.linalg.pinv(v)[0]


def test_interior_matches_least_squares_weights() -> None:
    rng = np.random.default_rng(0)
    x = rng.normal(size=(80, 3))
    got = savgol_smooth(x, 13, 5)
    w = lsq_centre_weights(13, 5)
    expected = np.stack([np.convolve(x[:, c], w[::-1], mode="valid") for c in range(3)], axis=1)
    assert_allclose(got[6:-6], expected, atol=1e-12)
    assert got.std() < x.std()


def test_quintic_is_preserved_including_the_edges() -> None:
    t = np.linspace(-1, 1, 40)
    y = np.c_[1 + t - 2 * t**3 + 0.5 * t**5, t**4]
    assert_allclose(savgol_smooth(y), y, atol=1e-10)


@pytest.mark.parametrize(
    ("n", "rule", "expected"),
    [(13, "shrink", 13), (40, "skip", 13), (10, "shrink", 9), (7, "shrink", 7),
     (6, "shrink", 0), (3, "shrink", 0), (10, "skip", 0)],
)  # fmt: skip
def test_short_rule_window(n: int, rule: str, expected: int) -> None:
    assert savgol_window_used(n, 13, 5, rule) == expected


def test_short_sequences() -> None:
    rng = np.random.default_rng(1)
    x = rng.normal(size=(10, 2))
    shrunk = savgol_smooth(x, 13, 5, "shrink")
    w = lsq_centre_weights(9, 5)
    assert_allclose(shrunk[4:-4, 0], np.convolve(x[:, 0], w[::-1], mode="valid"), atol=1e-12)
    assert_allclose(savgol_smooth(x, 13, 5, "skip"), x, atol=0)
    assert_allclose(savgol_smooth(x[:5], 13, 5, "shrink"), x[:5], atol=0)


def test_bad_parameters() -> None:
    with pytest.raises(ValueError, match="odd"):
        savgol_smooth(np.zeros(20), 12, 5)
    with pytest.raises(ValueError, match="order"):
        savgol_smooth(np.zeros(20), 5, 5)
    with pytest.raises(ValueError, match="short_rule"):
        savgol_smooth(np.zeros(20), 13, 5, "cut")
