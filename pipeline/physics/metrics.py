"""Fall, slip, lift and centre-of-pressure figures from recorded simulation signals.

Pure, vectorised numpy over the recorded frames (no simulator needed), so the criteria
are testable on hand-made signals.
"""

from __future__ import annotations

import numpy as np


def tilt_error_deg(torso_quat: np.ndarray, up_ref: np.ndarray) -> np.ndarray:
    """Angle between world up and the pose's expected up, both in the torso frame, degrees.

    Parameters
    ----------
    torso_quat : ndarray, shape (n, 4)
        Simulated torso orientation, quaternions (w, x, y, z), world frame.
    up_ref : ndarray, shape (n, 3)
        The commanded pose's up axis in the torso frame (its lower sole's z axis): a
        bow tilts the torso on purpose, so the tilt is judged against the pose, not the
        vertical.
    """
    w, x, y, z = np.moveaxis(np.asarray(torso_quat, dtype=np.float64), -1, 0)
    # world z expressed in the torso frame = third row of R(q)
    up_sim = np.stack([2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)], axis=-1)
    ref = up_ref / np.linalg.norm(up_ref, axis=-1, keepdims=True)
    cos = np.einsum("nj,nj->n", up_sim, ref)
    return np.degrees(np.arccos(np.clip(cos, -1.0, 1.0)))


def fall_index(
    height_ratio: np.ndarray, tilt_deg: np.ndarray, ratio_min: float, tilt_max: float
) -> int:
    """First recorded frame where the robot has fallen, or -1.

    A fall: the torso below ``ratio_min`` of its pose's standing height, or tilted more
    than ``tilt_max`` degrees from the pose's upright.
    """
    bad = (height_ratio < ratio_min) | (tilt_deg > tilt_max)
    hit = np.flatnonzero(bad)
    return int(hit[0]) if hit.size else -1


def contact_runs(loaded: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Start index and length of each run of True in a bool array (n,)."""
    x = np.concatenate([[False], np.asarray(loaded, dtype=bool), [False]])
    d = np.diff(x.astype(np.int8))
    starts, ends = np.flatnonzero(d == 1), np.flatnonzero(d == -1)
    return starts, ends - starts


def stance_slip_m(xy: np.ndarray, loaded: np.ndarray) -> float:
    """Largest horizontal displacement of a foot within any of its contact runs, metres.

    Parameters
    ----------
    xy : ndarray, shape (n, 2)
        The foot's sole-frame origin, world x/y, metres.
    loaded : ndarray of bool, shape (n,)
        The foot bears load.

    Returns
    -------
    float
        ``max over runs, frames of |xy(t) − xy(run start)|``; 0 without contact.
    """
    starts, lengths = contact_runs(loaded)
    if starts.size == 0:
        return 0.0
    idx = np.flatnonzero(loaded)
    anchor = np.repeat(xy[starts], lengths, axis=0)
    return float(np.max(np.hypot(*(xy[idx] - anchor).T)))


def lift_unloaded_fraction(
    lifted: np.ndarray, force_n: np.ndarray, threshold_n: float
) -> tuple[float, int]:
    """Share of (frame, foot) pairs the trajectory lifts in which that foot carries no load.

    Parameters
    ----------
    lifted : ndarray of bool, shape (n, 2)
    force_n : ndarray, shape (n, 2), contact force magnitude, newtons
    threshold_n : float
        At or below this a foot is unloaded.

    Returns
    -------
    fraction : float
        NaN when nothing is lifted.
    n_lifted : int
        Number of lifted (frame, foot) pairs.
    """
    n = int(lifted.sum())
    if n == 0:
        return float("nan"), 0
    return float(np.sum(lifted & (force_n <= threshold_n)) / n), n


def centre_of_pressure(
    force_n: np.ndarray, foot_cop_xy: np.ndarray, threshold_n: float
) -> np.ndarray:
    """Whole-body centre of pressure from the two feet's net contacts, shape (n, 2).

    Parameters
    ----------
    force_n : ndarray, shape (n, 2), contact force magnitude per foot, newtons
    foot_cop_xy : ndarray, shape (n, 2, 2)
        Each foot's force-weighted contact centroid (its own CoP), world x/y, metres.
    threshold_n : float
        Frames whose total load is at or below this get NaN.
    """
    total = force_n.sum(axis=1)
    w = np.divide(force_n, total[:, None], out=np.zeros_like(force_n), where=total[:, None] > 0)
    cop = np.einsum("nk,nkj->nj", w, foot_cop_xy)
    cop[total <= threshold_n] = np.nan
    return cop
