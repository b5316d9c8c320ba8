"""Minimum-jerk keyframe trajectories and slow postural sway.

A human point-to-point movement follows, to a good approximation, the
minimum-jerk profile of Flash & Hogan (1985): ``s(τ) = 10τ³ − 15τ⁴ + 6τ⁵``,
zero velocity and acceleration at both ends. Keyframes are joined by it.
"""

from __future__ import annotations

import numpy as np


def minimum_jerk(tau: np.ndarray) -> np.ndarray:
    """Minimum-jerk progress ``s(τ)`` for ``τ`` clipped to [0, 1].

    Parameters
    ----------
    tau : array-like, any shape
        Normalised time.

    Returns
    -------
    ndarray, same shape, in [0, 1]
    """
    t = np.clip(np.asarray(tau, dtype=np.float64), 0.0, 1.0)
    return t * t * t * (10.0 + t * (-15.0 + 6.0 * t))


def keyframe_trajectory(
    key_times: np.ndarray,
    key_values: np.ndarray,
    t: np.ndarray,
    delays: np.ndarray | None = None,
) -> np.ndarray:
    """Channel values at times ``t``: keyframes joined by minimum-jerk segments.

    Parameters
    ----------
    key_times : array-like, shape (k,), seconds
        Strictly increasing keyframe times (k ≥ 2).
    key_values : array-like, shape (k, c)
        Channel values at the keyframes. Before the first keyframe the first value
        holds, after the last the last.
    t : array-like, shape (n,), seconds
        Evaluation times.
    delays : array-like, shape (c,), seconds, optional
        Per-channel time shift: channel ``j`` is evaluated at ``t − delays[j]``.

    Returns
    -------
    ndarray, shape (n, c)
    """
    kt = np.asarray(key_times, dtype=np.float64)
    kv = np.asarray(key_values, dtype=np.float64)
    tt = np.asarray(t, dtype=np.float64)[:, None]
    if delays is not None:
        tt = tt - np.asarray(delays, dtype=np.float64)[None, :]
    else:
        tt = np.broadcast_to(tt, (tt.shape[0], kv.shape[1]))
    seg = np.clip(np.searchsorted(kt, tt, side="right") - 1, 0, kt.size - 2)
    t0, t1 = kt[seg], kt[seg + 1]
    s = minimum_jerk((tt - t0) / (t1 - t0))
    cols = np.arange(kv.shape[1])[None, :]
    v0, v1 = kv[seg, cols], kv[seg + 1, cols]
    return v0 + (v1 - v0) * s


def postural_sway(
    t: np.ndarray, amplitude: np.ndarray, frequency: np.ndarray, phase: np.ndarray
) -> np.ndarray:
    """Slow quasi-periodic sway: a sum of sinusoids per channel.

    Parameters
    ----------
    t : array-like, shape (n,), seconds
    amplitude, frequency, phase : array-like, shape (c, m)
        Amplitude (channel units), frequency (Hz) and phase (rad) of ``m`` components.

    Returns
    -------
    ndarray, shape (n, c)
    """
    tt = np.asarray(t, dtype=np.float64)[:, None, None]
    return np.sum(amplitude * np.sin(2.0 * np.pi * frequency * tt + phase), axis=-1)
