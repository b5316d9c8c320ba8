"""A machine-speed anchor measured in the same run as each benchmark.

Absolute rates (frames/s) depend on the machine and on what else it is doing; the
anchor makes them comparable: ``rate × anchor_seconds`` is the work done in the
time this machine needs for a fixed numpy/scipy workload (a cubic spline through
200,000 points and a Savitzky-Golay filter over them, plus a 256 × 256 float64
matmul chain), the primitives the pipeline itself is made of.
"""

from __future__ import annotations

import time
from typing import Any

import numpy as np


def anchor_seconds(repeats: int = 5) -> float:
    """Best-of-``repeats`` time of the fixed reference workload, seconds."""
    from scipy.interpolate import CubicSpline
    from scipy.signal import savgol_filter

    rng = np.random.default_rng(0)
    x = np.cumsum(rng.uniform(0.5, 1.5, 200_000))
    y = rng.normal(size=(200_000, 3))
    a = rng.normal(size=(256, 256))
    best = float("inf")
    for _ in range(repeats):
        t0 = time.perf_counter()
        CubicSpline(x, y)(x[:-1] + 0.5)
        savgol_filter(y, 13, 5, axis=0)
        m = a
        for _ in range(8):
            m = (m @ a) / 256.0
        best = min(best, time.perf_counter() - t0)
    return best


def with_anchor(result: dict[str, Any], rates: dict[str, float]) -> dict[str, Any]:
    """Add the anchor and each rate normalised by it (``<name>_per_anchor``) to ``result``."""
    anchor = anchor_seconds()
    result["anchor_seconds"] = anchor
    result["normalised_by_anchor"] = {f"{k}_per_anchor": v * anchor for k, v in rates.items()}
    return result
