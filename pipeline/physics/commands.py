"""Joint commands and kinematic references of a trajectory, at the simulation rate.

Pure numpy: the commanded angles interpolated to the simulation step (HipYawPitch as one
motor), which frames lift which foot, and the pose's own standing reference (torso height
above the lower sole and the sole's up axis in the torso frame) against which the
simulated torso is judged.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from pipeline.errors import DataContractError
from pipeline.joints import NAO_JOINTS
from pipeline.robot.angles import J, joint_matrix
from pipeline.robot.kinematics import sole_transforms_matrix
from pipeline.robot.model import RobotModel
from pipeline.robot.support import foot_lift_heights

#: A sole this much higher above the other's plane than the other above its: lifted, m.
_STANCE_GAP_M = 0.005


def trajectory_arrays(traj_df: pd.DataFrame, model: RobotModel) -> tuple[np.ndarray, np.ndarray]:
    """Return the times from 0 and the limit-clipped angles of a trajectory.

    Parameters
    ----------
    traj_df : DataFrame
        ``time_s`` (seconds, strictly increasing) and the 24 ``NAO_JOINTS`` (radians).
    model : RobotModel

    Returns
    -------
    t : ndarray, shape (n,), seconds from the first row
    q : ndarray, shape (n, 24), radians, clipped to the joint limits; both HipYawPitch
        columns hold their mean (one motor).

    Raises
    ------
    DataContractError
        No ``time_s``, fewer than 1 row, or times not strictly increasing.
    """
    if "time_s" not in traj_df.columns or len(traj_df) < 1:
        raise DataContractError("a physics trajectory needs a time_s column and ≥ 1 row")
    t = traj_df["time_s"].to_numpy(dtype=np.float64)
    if len(t) > 1 and not (np.diff(t) > 0).all():
        raise DataContractError("trajectory time_s must be strictly increasing")
    q = joint_matrix(traj_df)
    lo = np.array([model.limits[j][0] for j in NAO_JOINTS])
    hi = np.array([model.limits[j][1] for j in NAO_JOINTS])
    q = np.clip(q, lo, hi)
    hyp = 0.5 * (q[:, J["LHipYawPitch"]] + q[:, J["RHipYawPitch"]])
    q[:, J["LHipYawPitch"]] = q[:, J["RHipYawPitch"]] = hyp
    return t - t[0], q


def interpolate_commands(t: np.ndarray, q: np.ndarray, t_sim: np.ndarray) -> np.ndarray:
    """Linear interpolation of every joint at the simulation times, shape (m, 24).

    Times before the first or after the last row hold the end poses.
    """
    if len(t) == 1:
        return np.repeat(q, len(t_sim), axis=0)
    idx = np.clip(np.searchsorted(t, t_sim, side="right") - 1, 0, len(t) - 2)
    w = np.clip((t_sim - t[idx]) / (t[idx + 1] - t[idx]), 0.0, 1.0)[:, None]
    return q[idx] * (1.0 - w) + q[idx + 1] * w


def lifted_feet(
    traj_df: pd.DataFrame,
    q: np.ndarray,
    model: RobotModel,
    lift_threshold_m: float,
    min_lift_s: float = 0.0,
    t: np.ndarray | None = None,
) -> np.ndarray:
    """Which frames of the trajectory lift each foot, shape (n, 2) bool (0 = left).

    From the plan's ``contact_left`` / ``contact_right`` columns where the trajectory has
    them (lifted = not in contact), else kinematically: the lowest point of a sole
    outline more than ``lift_threshold_m`` above the other sole's plane. Lifts shorter
    than ``min_lift_s`` (times ``t``, seconds) are dropped: a foot that leaves the other
    sole's plane for a few frames (a retiming or IK artefact) is not a planned step.
    """
    if {"contact_left", "contact_right"} <= set(traj_df.columns):
        lifted = ~traj_df[["contact_left", "contact_right"]].to_numpy(dtype=bool)
    else:
        lifted = foot_lift_heights(sole_transforms_matrix(q, model)) > lift_threshold_m
    if min_lift_s > 0 and t is not None and len(t) > 1:
        dt = float(np.median(np.diff(t)))
        for k in range(2):
            starts, lengths = _runs(lifted[:, k])
            ends = starts + lengths - 1
            short = (t[ends] - t[starts] + dt) < min_lift_s
            for s0, n in zip(starts[short], lengths[short], strict=True):
                lifted[s0 : s0 + n, k] = False
    return lifted


def _runs(mask: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Start index and length of each run of True in a bool array (n,)."""
    x = np.concatenate([[False], mask, [False]]).astype(np.int8)
    d = np.diff(x)
    starts = np.flatnonzero(d == 1)
    return starts, np.flatnonzero(d == -1) - starts


def pose_references(q: np.ndarray, model: RobotModel) -> dict[str, np.ndarray]:
    """Compute the standing reference of each pose, assuming its stance sole rests flat on the floor.

    The stance sole is the one the other sole is lifted above (by more than 5 mm), else
    the lower one.

    Parameters
    ----------
    q : ndarray, shape (n, 24), radians

    Returns
    -------
    dict
        ``height`` (n,): torso-origin height above the lower sole's plane, metres;
        ``up`` (n, 3): that sole's z axis in the torso frame (world up when it is flat);
        ``foot`` (n,): 0 = left, 1 = right sole is the lower one; ``soles`` (n, 2, 4, 4).
    """
    soles = sole_transforms_matrix(q, model)
    R, p = soles[:, :, :3, :3], soles[:, :, :3, 3]
    # torso origin in each sole frame: R^T (0 - p); its z is the height above that sole
    height = -np.einsum("nkj,nkj->nk", R[..., :, 2], p)
    # the stance sole: the other one is lifted above its plane; with neither lifted, the
    # lower one (a swing leg abducted 45° can put its tilted sole "lower" by that rule)
    lift = foot_lift_heights(soles)
    gap = lift[:, 1] - lift[:, 0]
    foot = np.where(gap > _STANCE_GAP_M, 0, np.where(gap < -_STANCE_GAP_M, 1, np.argmax(height, axis=1)))
    rows = np.arange(len(q))
    return {
        "height": height[rows, foot],
        "up": R[rows, foot, :, 2],
        "foot": foot,
        "soles": soles,
    }


def initial_placement(q0: np.ndarray, model: RobotModel) -> tuple[np.ndarray, np.ndarray]:
    """Torso position (3,) and quaternion (4,, wxyz) that put the lower sole flat at z = 0.

    The lower sole's frame is aligned with the world (its x axis forward along world x).
    """
    ref = pose_references(q0[None, :], model)
    T = ref["soles"][0, ref["foot"][0]]
    R_ts, p_ts = T[:3, :3], T[:3, 3]
    R_wt = R_ts.T  # world = sole frame
    pos = -R_wt @ p_ts
    return pos, _quat_from_matrix(R_wt)


def _quat_from_matrix(R: np.ndarray) -> np.ndarray:
    """Return the unit quaternion (w, x, y, z) of a rotation matrix (3, 3)."""
    import mujoco

    quat = np.zeros(4)
    mujoco.mju_mat2Quat(quat, np.ascontiguousarray(R, dtype=np.float64).ravel())
    return quat
