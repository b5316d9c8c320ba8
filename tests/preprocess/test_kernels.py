"""The numpy kernels (cubic spline, Savitzky-Golay) equal SciPy's to float64 rounding."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.interpolate import CubicSpline
from scipy.signal import savgol_filter as scipy_savgol

from pipeline.preprocess.cubic import cubic_spline
from pipeline.preprocess.savgol import savgol_filter


@pytest.mark.parametrize("n", [2, 3, 4, 5, 17, 200, 450])
def test_cubic_spline_matches_scipy_not_a_knot(n):
    rng = np.random.default_rng(n)
    x = np.cumsum(rng.uniform(0.02, 0.05, n))
    y = rng.normal(size=(n, 7, 3))
    xq = np.linspace(x[0], x[-1], 3 * n + 1)
    expected = CubicSpline(x, y, axis=0)(xq)
    got = cubic_spline(x, y, xq)
    assert got.shape == expected.shape
    np.testing.assert_allclose(got, expected, rtol=1e-9, atol=1e-9)
    np.testing.assert_allclose(cubic_spline(x, y, x), y, atol=1e-9)  # through the knots


def test_cubic_spline_refuses_bad_knots():
    with pytest.raises(ValueError):
        cubic_spline(np.array([0.0, 0.0, 1.0]), np.zeros((3, 2)), np.array([0.5]))
    with pytest.raises(ValueError):
        cubic_spline(np.array([0.0]), np.zeros((1, 2)), np.array([0.0]))


@pytest.mark.parametrize(("n", "window", "order"), [(13, 13, 5), (66, 13, 5), (400, 13, 5), (30, 7, 2), (9, 9, 0), (5, 1, 0)])
def test_savgol_matches_scipy_interp_mode(n, window, order):
    x = np.random.default_rng(n).normal(size=(n, 24)).cumsum(axis=0)
    expected = scipy_savgol(x, window, order, axis=0, mode="interp")
    np.testing.assert_allclose(savgol_filter(x, window, order), expected, rtol=1e-9, atol=1e-9)


def test_savgol_keeps_a_polynomial_of_its_order():
    t = np.linspace(-1, 1, 50)[:, None]
    poly = 1 + 2 * t - t**3 + 0.5 * t**5
    np.testing.assert_allclose(savgol_filter(poly, 13, 5), poly, atol=1e-9)
    assert not np.allclose(savgol_filter(poly, 13, 2), poly, atol=1e-6)


@pytest.mark.parametrize(("deriv", "delta", "axis"), [(1, 1 / 30, 0), (2, 0.05, 0), (1, 1.0, 1)])
def test_savgol_derivatives_and_axis_match_scipy(deriv, delta, axis):
    x = np.random.default_rng(deriv).normal(size=(40, 9)).cumsum(axis=0)
    x = x if axis == 0 else x.T.copy()
    expected = scipy_savgol(x, 11, 3, deriv=deriv, delta=delta, axis=axis, mode="interp")
    got = savgol_filter(x, 11, 3, deriv=deriv, delta=delta, axis=axis, mode="interp")
    np.testing.assert_allclose(got, expected, rtol=1e-8, atol=1e-8)
