"""The robot envelope: how far a balanced pose may bow or crouch (issue 10).

A fall is "the torso below 60 % of its standing height or tilted more than 45° from
vertical". A deep human bow or a touch-the-toes, mapped and balanced, *commands* a pose
that meets that criterion by itself (KG-10 touch_toes: 49° of torso tilt, 69 % of
StandInit's torso height), and a compliant robot sags and overshoots beyond the command.
So the planned balance keeps every commanded pose inside an envelope with a margin to
the fall criterion: torso tilt from vertical ≤ ``max_tilt_deg`` and torso height ≥
``min_height_ratio`` × StandInit's, both computed kinematically from the pose with the
reference sole flat on the floor.

Where a frame is outside, the **leg** joints of the human's pose are blended towards
StandInit, ``q = stand + α · (q_human − stand)`` with one scale α ∈ (0, 1] per frame
(arms and head are kept), and the balance is planned again on the blended pose; α is
the running minimum over ``window_s`` then Gaussian-smoothed, so the reduction is as
smooth as the motion. The report keeps ``envelope_scale`` (α) per frame.
"""

from __future__ import annotations

import numpy as np
from scipy.ndimage import minimum_filter1d

from pipeline.joints import NAO_JOINTS
from pipeline.robot.com_plan import smooth_in_time
from pipeline.robot.kinematics import sole_transforms_matrix
from pipeline.robot.model import RobotModel
from pipeline.robot.posture import stand_init_vector
from pipeline.robot.support import RIGHT

#: Joints the envelope scales (the legs: they set the torso's tilt and height).
LEG_JOINTS: tuple[str, ...] = tuple(j for j in NAO_JOINTS if j[1:4] in ("Hip", "Kne", "Ank"))
_LEG = np.array([j in LEG_JOINTS for j in NAO_JOINTS])


def torso_pose(
    q: np.ndarray, phase: np.ndarray, model: RobotModel
) -> tuple[np.ndarray, np.ndarray]:
    """Torso tilt from vertical (deg) and torso-origin height (m) with the reference sole flat.

    Parameters
    ----------
    q : ndarray, shape (n, 24), radians
    phase : ndarray of int, shape (n,)
        Reference sole per frame: the right sole where ``phase == RIGHT``, else the left.
    model : RobotModel

    Returns
    -------
    tilt_deg, height_m : ndarray, shape (n,)
    """
    soles = sole_transforms_matrix(q, model)
    ref = soles[np.arange(len(q)), (np.asarray(phase) == RIGHT).astype(int)]
    normal = ref[:, :3, 2]  # the floor's normal (sole z) in the torso frame
    tilt = np.degrees(np.arccos(np.clip(normal[:, 2], -1.0, 1.0)))
    height = -np.einsum("ni,ni->n", normal, ref[:, :3, 3])
    return tilt, height


def stand_height(model: RobotModel) -> float:
    """StandInit's torso-origin height above the sole plane, metres."""
    q = stand_init_vector()[None]
    return float(torso_pose(q, np.zeros(1, dtype=int), model)[1][0])


def envelope_scale(
    tilt_deg: np.ndarray, height_m: np.ndarray, stand_height_m: float, time_s: np.ndarray,
    groups: np.ndarray, max_tilt_deg: float, min_height_ratio: float, window_s: float,
) -> np.ndarray:
    """Compute the per-frame leg scale α ∈ (0, 1] that brings a pose inside the envelope.

    Tilt and height loss are taken as proportional to the legs' deviation from StandInit
    (first order), so α = min(max_tilt / tilt, (1 − min_ratio) / (1 − ratio)); then the
    running minimum over ``window_s`` (centred) and a Gaussian of ``window_s / 6``.

    Returns
    -------
    ndarray, shape (n,)
    """
    ratio = height_m / stand_height_m
    a_tilt = np.where(tilt_deg > max_tilt_deg, max_tilt_deg / np.maximum(tilt_deg, 1e-9), 1.0)
    loss = np.maximum(1.0 - ratio, 1e-9)
    a_h = np.where(ratio < min_height_ratio, (1.0 - min_height_ratio) / loss, 1.0)
    alpha = np.minimum(a_tilt, a_h)
    if np.all(alpha >= 1.0):
        return np.ones_like(alpha)
    t = np.asarray(time_s, dtype=np.float64)
    out = alpha.copy()
    starts = np.flatnonzero(np.concatenate([[True], groups[1:] != groups[:-1]]))
    for a, b in zip(starts, np.append(starts[1:], len(t)), strict=True):
        dt = float(np.median(np.diff(t[a:b]))) if b - a > 1 else 1.0
        size = max(1, int(round(window_s / max(dt, 1e-6))) | 1)
        out[a:b] = minimum_filter1d(alpha[a:b], size, mode="nearest")
    sm = smooth_in_time(out[:, None], t, groups, window_s / 6)[:, 0]
    return np.clip(sm, 1e-3, 1.0)


def scale_legs(q: np.ndarray, alpha: np.ndarray) -> np.ndarray:
    """Blend the legs of ``q`` (n, 24) towards StandInit by ``alpha`` (n,); arms kept.

    Parameters
    ----------
    q : ndarray, shape (n, 24)
        Joint angles in ``NAO_JOINTS`` order, radians.
    alpha : ndarray, shape (n,)
        Leg scale per frame in (0, 1]: 1 keeps the legs, 0 gives StandInit's legs.

    Returns
    -------
    ndarray, shape (n, 24)
        A copy of ``q`` with the leg joints scaled towards StandInit, radians.
    """
    stand = stand_init_vector()
    out = q.copy()
    out[:, _LEG] = stand[_LEG] + alpha[:, None] * (q[:, _LEG] - stand[_LEG])
    return out


__all__ = ["LEG_JOINTS", "envelope_scale", "scale_legs", "stand_height", "torso_pose"]
