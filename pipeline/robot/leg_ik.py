"""Whole-body leg inverse kinematics for the planned balance, vectorised over frames.

Unknowns per frame: the five leg joints below HipYawPitch of the stance leg(s) —
HipRoll, HipPitch, KneePitch, AnklePitch, AnkleRoll (HipYawPitch, arms and head stay as
given). Constraints, with the full-body CoM (:func:`~pipeline.robot.kinematics.com_matrix`)
and sole frames (:func:`~pipeline.robot.kinematics.sole_transforms_matrix`):

* the CoM's ground projection, in the reference sole frame (the stance sole; the left
  one in double support), equals a target (2 equations);
* in double support the right sole's pose relative to the left sole equals the nominal
  stance (same orientation, ``(0, −w, 0)``; 6 equations), so both soles are flat on the
  floor and do not move relative to each other. The stance sole defines the floor, so
  in single support it is flat by construction;
* in single support, optionally, the swing sole's lowest point stays at least a given
  height above the stance sole's plane (one-sided; it moves the swing leg only, while the
  CoM rows move the stance leg only).

Damped Gauss-Newton (Levenberg-Marquardt) on the weighted residuals plus a Tikhonov term
``λ ||q − q_ref||²`` that keeps the solution near the reference (the human's angles, or
a blended reference near phase changes): with the residuals weighted per millimetre and
``λ`` = 1 rad⁻², the constraints are met to well under a millimetre and the reference
only chooses within the remaining freedom. The Jacobian is by forward differences over
the (up to) ten unknowns; joint limits (and the pitch-dependent ankle-roll table) are
enforced after every step.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from pipeline.joints import NAO_JOINTS
from pipeline.robot.abtn import enforce_limits
from pipeline.robot.angles import J
from pipeline.robot.kinematics import com_matrix, sole_transforms_matrix
from pipeline.robot.model import RobotModel, ankle_roll_limits
from pipeline.robot.support import (
    DOUBLE,
    LEFT,
    RIGHT,
    foot_lift_heights,
    points_in_frame,
    reference_soles,
    relative_transform,
)

_LEG = ("HipRoll", "HipPitch", "KneePitch", "AnklePitch", "AnkleRoll")
#: Columns of the unknowns in the (n, 24) angle matrix: left leg then right leg.
IK_COLUMNS: np.ndarray = np.array([J[f"{s}{j}"] for s in "LR" for j in _LEG])
_FD = 1e-5  # rad, finite-difference step
_MAX_STEP = 0.25  # rad, largest joint change per iteration
_W_COM = 1000.0  # 1 / m: a residual of 1 mm weighs 1
_W_POS = 1000.0  # 1 / m
_W_ROT = 50.0  # 1 / rad: 1° of sole tilt weighs like 0.9 mm


class IkResult(NamedTuple):
    """Solved angles and what remains of the constraints.

    Attributes
    ----------
    q : ndarray, shape (n, 24), radians
    com_error_m : ndarray, shape (n,)
        Distance of the CoM's ground projection from its target, metres.
    feet_error_m : ndarray, shape (n,)
        Double support: position error of the right sole relative to the left (metres)
        plus 0.05 m per radian of relative rotation; NaN in single support.
    """

    q: np.ndarray
    com_error_m: np.ndarray
    feet_error_m: np.ndarray


def _residuals(
    q: np.ndarray, phase: np.ndarray, target_ref: np.ndarray, width: float, model: RobotModel
) -> np.ndarray:
    """Return the weighted residuals (n, 9).

    They are CoM xy, relative sole position (3), rotation (3) and swing clearance
    shortfall (1).

    ``target_ref`` (n, 3): CoM target x, y in the reference sole frame and the swing sole's
    least height above the stance sole's plane (NaN: no clearance constraint).
    """
    com = com_matrix(q, model)
    soles = sole_transforms_matrix(q, model)
    c = points_in_frame(reference_soles(soles, phase), com)[:, :2] - target_ref[:, :2]
    rel = relative_transform(soles[:, 0], soles[:, 1])
    dp = rel[:, :3, 3] - np.array([0.0, -width, 0.0])
    R = rel[:, :3, :3]
    rot = 0.5 * np.stack([R[:, 2, 1] - R[:, 1, 2], R[:, 0, 2] - R[:, 2, 0], R[:, 1, 0] - R[:, 0, 1]], 1)
    dbl = (phase == DOUBLE)[:, None]
    lift = foot_lift_heights(soles)
    swing_h = np.where(phase == LEFT, lift[:, 1], lift[:, 0])
    short = np.where(np.isfinite(target_ref[:, 2]) & ~dbl[:, 0],
                     np.minimum(swing_h - np.nan_to_num(target_ref[:, 2]), 0.0), 0.0)  # fmt: skip
    return np.concatenate([_W_COM * c, np.where(dbl, _W_POS * dp, 0.0), np.where(dbl, _W_ROT * rot, 0.0),
                           _W_POS * short[:, None]], 1)  # fmt: skip


def _active(phase: np.ndarray, clearance: np.ndarray) -> np.ndarray:
    """Return the unknowns in play per frame, (n, 10) bool.

    Both legs in double support, else the stance leg, and the swing leg too where a
    clearance is required.
    """
    left = np.isin(phase, (DOUBLE, LEFT)) | ((phase == RIGHT) & clearance)
    right = np.isin(phase, (DOUBLE, RIGHT)) | ((phase == LEFT) & clearance)
    return np.concatenate([np.repeat(left[:, None], 5, 1), np.repeat(right[:, None], 5, 1)], 1)


def _row_mask(phase: np.ndarray) -> np.ndarray:
    """Return the (n, 9, 10) Jacobian mask of single support.

    The CoM rows move the stance leg only, the clearance row the swing leg only (the
    swing leg follows the human unless it would touch the floor).
    """
    mask = np.ones((len(phase), 9, len(IK_COLUMNS)))
    for code, stance, swing in ((LEFT, slice(0, 5), slice(5, 10)), (RIGHT, slice(5, 10), slice(0, 5))):
        m = phase == code
        mask[m, 0:2, swing] = 0.0
        mask[m, 8, stance] = 0.0
    return mask


def _jacobian(
    q: np.ndarray, phase: np.ndarray, target_ref: np.ndarray, width: float, model: RobotModel,
    r0: np.ndarray,
) -> np.ndarray:
    """Forward-difference Jacobian of :func:`_residuals` w.r.t. the ten unknowns, (n, 9, 10)."""
    n, k = len(q), len(IK_COLUMNS)
    qp = np.repeat(q[:, None, :], k, axis=1)
    qp[:, np.arange(k), IK_COLUMNS] += _FD
    rp = _residuals(qp.reshape(n * k, -1), np.repeat(phase, k), np.repeat(target_ref, k, 0), width, model)
    return (rp.reshape(n, k, -1) - r0[:, None, :]).transpose(0, 2, 1) / _FD


def _bounds(q: np.ndarray, model: RobotModel) -> tuple[np.ndarray, np.ndarray]:
    """Lower and upper limits (n, 10) of the unknowns at ``q`` (ankle roll: the pitch table)."""
    lo = np.tile([model.limits[NAO_JOINTS[c]][0] for c in IK_COLUMNS], (len(q), 1))
    hi = np.tile([model.limits[NAO_JOINTS[c]][1] for c in IK_COLUMNS], (len(q), 1))
    for k, side in enumerate("LR"):
        rlo, rhi = ankle_roll_limits(q[:, J[f"{side}AnklePitch"]], side, model)
        lo[:, 5 * k + 4], hi[:, 5 * k + 4] = np.maximum(lo[:, 5 * k + 4], rlo), np.minimum(hi[:, 5 * k + 4], rhi)
    return lo, hi


def _solve(
    jac: np.ndarray, r: np.ndarray, q_cols: np.ndarray, ref: np.ndarray, act: np.ndarray,
    regularisation: float,
) -> np.ndarray:
    """Damped, Tikhonov-regularised normal equations on the unknowns in play, step (n, 10)."""
    jac = jac * act[:, None, :]
    jt = np.swapaxes(jac, 1, 2)
    lhs = jt @ jac + (regularisation + 1.0) * np.eye(len(IK_COLUMNS))
    rhs = -(jt @ r[:, :, None])[:, :, 0] - regularisation * (q_cols - ref)
    return np.linalg.solve(lhs, (rhs * act)[:, :, None])[:, :, 0]


def _gauss_newton_step(
    q: np.ndarray, phase: np.ndarray, target_ref: np.ndarray, ref: np.ndarray,
    model: RobotModel, width: float, regularisation: float,
) -> np.ndarray:
    """One damped Gauss-Newton step (n, 10) on the unknowns in play, clipped to ±_MAX_STEP.

    Unknowns sitting on a limit that the step would push further out are frozen and the
    step is solved again without them (an active-set pass), so the free joints compensate
    instead of the iteration stalling against the limit.
    """
    act = _active(phase, np.isfinite(target_ref[:, 2]))
    r = _residuals(q, phase, target_ref, width, model)
    jac = _jacobian(q, phase, target_ref, width, model, r) * _row_mask(phase)
    step = _solve(jac, r, q[:, IK_COLUMNS], ref, act, regularisation)
    lo, hi = _bounds(q, model)
    x = q[:, IK_COLUMNS]
    blocked = ((x <= lo + 1e-9) & (step < 0)) | ((x >= hi - 1e-9) & (step > 0))
    if blocked.any():
        step = _solve(jac, r, x, ref, act & ~blocked, regularisation)
    return np.clip(step, -_MAX_STEP, _MAX_STEP)


def solve_legs(
    q_ref: np.ndarray,
    phase: np.ndarray,
    target_ref: np.ndarray,
    model: RobotModel,
    width: float,
    *,
    iterations: int = 40,
    regularisation: float = 1.0,
    tolerance_rad: float = 1e-4,
    clearance_m: np.ndarray | None = None,
) -> IkResult:
    """Leg angles that put the CoM on target and, in double support, the feet in stance.

    Parameters
    ----------
    q_ref : ndarray, shape (n, 24), radians
        Reference angles (start point and Tikhonov target); the non-leg joints, HipYawPitch
        and the swing leg in single support are returned as given (limits applied; the
        swing leg raised where ``clearance_m`` requires).
    phase : ndarray of int, shape (n,)
        DOUBLE / LEFT / RIGHT.
    target_ref : ndarray, shape (n, 2), metres
        CoM ground-projection target in the reference sole frame (stance sole; left sole
        in double support).
    model : RobotModel
    width : float
        Nominal distance between the sole origins, metres.
    iterations : int
        Most Gauss-Newton iterations; a frame stops once its step is below ``tolerance_rad``.
    regularisation : float
        λ of the Tikhonov term, per rad² (the residuals are per mm).
    tolerance_rad : float
        Convergence threshold on the largest joint step.
    clearance_m : ndarray, shape (n,), optional
        Single support: the least height of the swing sole's lowest point above the
        stance sole's plane, metres (NaN or absent: none). Where the reference would put
        the swing foot lower, its leg is raised just enough (a one-sided constraint on
        the swing leg's joints only).

    Returns
    -------
    IkResult
    """
    q = enforce_limits(np.asarray(q_ref, dtype=np.float64), model)
    ref = q[:, IK_COLUMNS].copy()
    h = np.full(len(q), np.nan) if clearance_m is None else np.asarray(clearance_m, dtype=np.float64)
    target_ref = np.column_stack([np.asarray(target_ref, dtype=np.float64)[:, :2], h])
    todo = np.arange(len(q))
    for _ in range(iterations):
        if todo.size == 0:
            break
        step = _gauss_newton_step(q[todo], phase[todo], target_ref[todo], ref[todo], model, width, regularisation)
        q[todo[:, None], IK_COLUMNS] += step
        q[todo] = enforce_limits(q[todo], model)
        todo = todo[np.abs(step).max(axis=1) > tolerance_rad]
    r = _residuals(q, phase, target_ref, width, model)
    com_err = np.hypot(r[:, 0], r[:, 1]) / _W_COM
    feet = np.linalg.norm(r[:, 2:5], axis=1) / _W_POS + 0.05 * np.linalg.norm(r[:, 5:8], axis=1) / _W_ROT
    return IkResult(q, com_err, np.where(phase == DOUBLE, feet, np.nan))
