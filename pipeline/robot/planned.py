"""Planned balance: a CoM trajectory from the feet's support, tracked by leg IK.

Steps (vectorised over frames; rows of several recordings, each contiguous and in time
order):

1. The true support phase (from the human's contacts; flight = double support) is made
   plannable (:func:`~pipeline.robot.com_plan.planned_phases`).
2. The CoM ground-projection target (:func:`~pipeline.robot.com_plan.plan_com`): the
   motion's own CoM inside the two-sole hull in double support, minimum-jerk transfers
   over the stance sole before each lift and back after each touch-down.
3. **Double-support frames**: both legs solved (:func:`~pipeline.robot.leg_ik.solve_legs`)
   so the CoM is on target and the feet are in the nominal stance, close to the human's
   angles.
4. **Single-support frames**: the reference is the human's angles plus the double-support
   correction of the neighbouring frames, faded out after lift-off and in before
   touch-down with a minimum-jerk blend (``transfer_s``, at most half the run); the swing
   leg follows this reference, the stance leg is solved for the CoM target from it. The
   output therefore has no step at a phase change: at lift-off the reference equals the
   last double-support solution, at touch-down the next one.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
import pandas as pd

from pipeline.robot.abtn import enforce_limits
from pipeline.robot.com_plan import (
    ComPlan,
    Stance,
    min_jerk,
    nominal_stance,
    plan_com,
    planned_phases,
    smooth_in_time,
)
from pipeline.robot.envelope import envelope_scale, scale_legs, stand_height, torso_pose
from pipeline.robot.kinematics import com_matrix, sole_transforms_matrix
from pipeline.robot.leg_ik import IK_COLUMNS, IkResult, solve_legs
from pipeline.robot.model import RobotModel
from pipeline.robot.support import DOUBLE, points_in_frame, relative_transform


class PlannedOptions(NamedTuple):
    """Settings of the planned balance (``[balance]`` in pipeline.toml)."""

    transfer_s: float = 1.0
    com_margin_m: float = 0.035
    min_single_s: float = 0.2
    min_lead_s: float = 0.5
    smooth_s: float = 0.1
    ik_iterations: int = 40
    temporal_passes: int = 2
    swing_clearance_m: float = 0.01
    swing_rise_s: float = 0.15
    single_target_x_m: float | None = None
    envelope: bool = True
    envelope_max_tilt_deg: float = 30.0
    envelope_min_height_ratio: float = 0.72
    envelope_window_s: float = 1.0

    @classmethod
    def from_settings(cls, settings: object) -> PlannedOptions:
        """Read the fields present on a settings object (others keep their defaults)."""
        return cls(**{f: getattr(settings, f) for f in cls._fields if hasattr(settings, f)})


class PlannedBalance(NamedTuple):
    """Output of :func:`plan_balance`.

    Attributes
    ----------
    q : ndarray, shape (n, 24), radians
    phase : ndarray of int8, shape (n,)
        The planned support phase (the robot's true support in the output).
    plan : ComPlan
        World-frame CoM targets.
    com_error_m, feet_error_m : ndarray, shape (n,)
        What the IK left of its constraints (feet: NaN in single support).
    stance : Stance
    """

    q: np.ndarray
    phase: np.ndarray
    plan: ComPlan
    com_error_m: np.ndarray
    feet_error_m: np.ndarray
    stance: Stance
    envelope_scale: np.ndarray | None = None


def motion_com_world(q: np.ndarray, model: RobotModel) -> np.ndarray:
    """Return the motion's CoM ground projection in the world frame, shape (n, 2), metres.

    Measured in the left sole frame relative to the midpoint of the two mapped soles, so
    the midpoint between the human's feet maps to the world origin.
    """
    soles = sole_transforms_matrix(q, model)
    com_l = points_in_frame(soles[:, 0], com_matrix(q, model))[:, :2]
    right_in_left = relative_transform(soles[:, 0], soles[:, 1])[:, :2, 3]
    return com_l - right_in_left / 2


def blended_reference(
    q_ref: np.ndarray, q_double: np.ndarray, double: np.ndarray, time_s: np.ndarray,
    groups: np.ndarray, blend_s: float,
) -> np.ndarray:
    """Build references for single-support frames: ``q_ref`` plus the faded neighbouring corrections.

    Parameters
    ----------
    q_ref : ndarray, shape (n, 24)
        The motion's angles.
    q_double : ndarray, shape (n, 24)
        Solved angles (used on the double-support rows).
    double : ndarray of bool, shape (n,)
    time_s, groups : ndarray, shape (n,)
    blend_s : float
        Fade duration, seconds (at most half of each single-support run).

    Returns
    -------
    ndarray, shape (n, 24): equal to ``q_double`` on double rows.
    """
    t = np.asarray(time_s, dtype=np.float64)
    delta = np.where(double[:, None], q_double - q_ref, np.nan)
    frame = pd.DataFrame(delta).assign(t=np.where(double, t, np.nan))
    grp = frame.groupby(groups)
    prev, nxt = grp.ffill().to_numpy(), grp.bfill().to_numpy()
    d_prev, t_prev = np.nan_to_num(prev[:, :-1]), prev[:, -1]
    d_next, t_next = np.nan_to_num(nxt[:, :-1]), nxt[:, -1]
    run = np.where(np.isfinite(t_prev) & np.isfinite(t_next), t_next - t_prev, np.inf)
    ramp = np.maximum(np.minimum(blend_s, run / 2), 1e-9)
    w_prev = np.where(np.isfinite(t_prev), 1.0 - min_jerk((t - t_prev) / ramp), 0.0)
    w_next = np.where(np.isfinite(t_next), min_jerk(1.0 - (t_next - t) / ramp), 0.0)
    out = q_ref + w_prev[:, None] * d_prev + w_next[:, None] * d_next
    return np.where(double[:, None], q_double, out)


def swing_clearance_profile(
    double: np.ndarray, time_s: np.ndarray, groups: np.ndarray, clearance_m: float, rise_s: float
) -> np.ndarray:
    """Least swing-sole height per frame, metres (NaN in double support).

    0 at lift-off and touch-down, ``clearance_m`` in between, minimum-jerk ramps of
    ``rise_s`` (at most half the run) so the constraint never makes a step.
    """
    t = np.asarray(time_s, dtype=np.float64)
    frame = pd.DataFrame({"t": np.where(double, t, np.nan)})
    grp = frame.groupby(groups)
    t_prev, t_next = grp.ffill()["t"].to_numpy(), grp.bfill()["t"].to_numpy()
    run = np.where(np.isfinite(t_prev) & np.isfinite(t_next), t_next - t_prev, np.inf)
    ramp = np.maximum(np.minimum(rise_s, run / 2), 1e-9)
    up = np.where(np.isfinite(t_prev), min_jerk((t - t_prev) / ramp), 1.0)
    down = np.where(np.isfinite(t_next), min_jerk((t_next - t) / ramp), 1.0)
    return np.where(double, np.nan, clearance_m * np.minimum(up, down))


def solve_temporal(
    q_ref: np.ndarray, phase: np.ndarray, target_ref: np.ndarray, time_s: np.ndarray,
    runs: np.ndarray, model: RobotModel, width: float, o: PlannedOptions,
    clearance_m: np.ndarray | None = None,
) -> IkResult:
    """Solve the leg IK with temporal consistency.

    Independent per-frame solves come first, then ``temporal_passes`` re-solves whose
    reference is the human's angles plus the **time-smoothed** correction (Gaussian,
    ``smooth_s``, within each phase run).

    Near joint limits the per-frame problem can have two minima (e.g. a deep bow: knee
    straight and ankle pitched, or knee bent); independent solves may flip between them.
    Each pass pulls every frame towards its neighbours' correction, so one branch wins.
    """
    r = solve_legs(q_ref, phase, target_ref, model, width, iterations=o.ik_iterations,
                   clearance_m=clearance_m)  # fmt: skip
    for _ in range(o.temporal_passes):
        delta = smooth_in_time(r.q - q_ref, time_s, runs, o.smooth_s)
        r = solve_legs(q_ref + delta, phase, target_ref, model, width,
                       iterations=min(o.ik_iterations, 12), clearance_m=clearance_m)  # fmt: skip
    return r


def plan_balance(
    q_in: np.ndarray,
    phase_true: np.ndarray,
    time_s: np.ndarray,
    groups: np.ndarray,
    model: RobotModel,
    options: PlannedOptions | None = None,
) -> PlannedBalance:
    """Planned balance inside the robot envelope (:mod:`pipeline.robot.envelope`).

    Plans once (:func:`plan_once`); with ``options.envelope``, where a commanded pose
    tilts the torso more than ``envelope_max_tilt_deg`` from vertical or lowers it below
    ``envelope_min_height_ratio`` of StandInit's, the human's legs are scaled towards
    StandInit (per-frame α, smooth in time) and the balance is planned again.
    ``envelope_scale`` is α (1 = unchanged).
    """
    o = options or PlannedOptions()
    res = plan_once(q_in, phase_true, time_s, groups, model, o)
    if not o.envelope:
        return res._replace(envelope_scale=np.ones(len(q_in)))
    q0, alpha = enforce_limits(q_in, model), np.ones(len(q_in))
    for _ in range(3):  # the tilt/height model is first order: at most three refinements
        tilt, height = torso_pose(res.q, res.phase, model)
        step = envelope_scale(tilt, height, stand_height(model), time_s, groups,
                              o.envelope_max_tilt_deg, o.envelope_min_height_ratio, o.envelope_window_s)
        if np.all(step >= 0.995):
            break
        alpha = alpha * step
        res = plan_once(scale_legs(q0, alpha), phase_true, time_s, groups, model, o)
    return res._replace(envelope_scale=alpha)


def plan_once(
    q_in: np.ndarray,
    phase_true: np.ndarray,
    time_s: np.ndarray,
    groups: np.ndarray,
    model: RobotModel,
    options: PlannedOptions | None = None,
) -> PlannedBalance:
    """Planned balance of an angle matrix, one pass (module docstring).

    Parameters
    ----------
    q_in : ndarray, shape (n, 24), radians
    phase_true : ndarray of int, shape (n,)
        True support phase per frame (flight already counted as double support).
    time_s : ndarray, shape (n,), seconds
    groups : ndarray, shape (n,)
        Recording per row (contiguous, in time order).
    model : RobotModel
    options : PlannedOptions, optional

    Returns
    -------
    PlannedBalance
    """
    o = options or PlannedOptions()
    stance = nominal_stance(model, o.single_target_x_m)
    q0 = enforce_limits(q_in, model)
    phase = planned_phases(phase_true, time_s, groups, o.min_single_s, o.min_lead_s, 2 * o.transfer_s)
    plan = plan_com(motion_com_world(q0, model), phase, time_s, groups, stance,
                    transfer_s=o.transfer_s, com_margin_m=o.com_margin_m, smooth_s=o.smooth_s)
    target_ref = plan.target - stance.sole_offset[phase]
    q = q0.copy()
    com_err, feet_err = np.zeros(len(q)), np.full(len(q), np.nan)
    dbl = phase == DOUBLE
    runs = np.cumsum(np.concatenate([[0], (phase[1:] != phase[:-1]) | (groups[1:] != groups[:-1])]))
    t = np.asarray(time_s, dtype=np.float64)

    clearance = swing_clearance_profile(dbl, t, groups, o.swing_clearance_m, o.swing_rise_s)

    def solve(rows: np.ndarray, ref: np.ndarray) -> IkResult:
        return solve_temporal(ref[rows], phase[rows], target_ref[rows], t[rows], runs[rows],
                              model, stance.width_m, o, clearance[rows])  # fmt: skip

    if dbl.any():
        r = solve(dbl, q0)
        q[dbl], com_err[dbl], feet_err[dbl] = r.q, r.com_error_m, r.feet_error_m
    if (~dbl).any():
        r = solve(~dbl, blended_reference(q0, q, dbl, time_s, groups, o.transfer_s))
        q[~dbl], com_err[~dbl] = r.q, r.com_error_m
    return PlannedBalance(q, phase, plan, com_err, feet_err, stance)


__all__ = ["IK_COLUMNS", "PlannedBalance", "PlannedOptions", "blended_reference", "motion_com_world", "plan_balance", "plan_once"]
