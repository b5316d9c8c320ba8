"""Static joint torques of a pose and the servo-sag compensation of exported trajectories.

A position servo holds a joint at ``q = q_cmd − τ / k`` when the joint carries a torque
``τ`` (stiffness ``k``, N·m/rad). Standing on one leg, NAO's stance hip roll carries
the upper body and the swing leg (about 3 N·m in a knee raise): at 40–50 N·m/rad it
sags 3–4°, the upper body falls towards the swing side, the CoM leaves the stance sole
and the robot tips over (docs/LIBRARY.md, "Servo sag"). Commanding ``q + τ̂ / k̂`` with
``τ̂`` the pose's static torques from the project's own mass table and ``k̂`` an assumed
stiffness cancels most of that sag at any stiffness near ``k̂`` and leaves a small bias
where the servo is stiffer.

Static torques, by virtual work: with one foot carrying the whole weight, the joints
hold the potential energy ``V(q) = M g h(q)``, ``h`` the CoM height above that sole's
plane, so the torque a joint must exert is ``∂V/∂q``. With the weight shared, the
reactions are split by the lever rule of the CoM between the sole centres (``w`` per
foot) and the torques superpose: ``τ = M g Σ_f w_f ∂h_f/∂q``. That is what the legs
carry in parallel (the sagittal joints, bending over both feet) and what the arms and
head carry whatever the support. Both feet down, the frontal-plane joints (hip and
ankle roll, HipYawPitch) form a closed chain that carries part of the lateral load as
internal force, so their compensation there is scaled by ``|w_left − w_right|``:
nothing in a centred stance, all of it once the weight is on one foot (continuous
through lift-off, where the planned CoM is over the stance sole).
"""

from __future__ import annotations

import numpy as np

from pipeline.joints import NAO_JOINTS
from pipeline.robot.kinematics import com_matrix, sole_transforms_matrix
from pipeline.robot.model import RobotModel, robot_model
from pipeline.robot.support import foot_lift_heights, points_in_frame

#: Standard gravity, m/s².
GRAVITY_MPS2 = 9.81
#: HipYawPitch is one motor shared by both legs: one coupled degree of freedom.
_HYP = (NAO_JOINTS.index("LHipYawPitch"), NAO_JOINTS.index("RHipYawPitch"))
#: Each degree of freedom as the angle columns it moves together.
_DOFS: tuple[tuple[int, ...], ...] = tuple(
    (i,) for i in range(len(NAO_JOINTS)) if i not in _HYP
) + (_HYP,)
_FD = 1e-5  # rad, finite-difference step
#: The closed-chain (frontal-plane) joints of a double stance.
_CHAIN = np.array([j.endswith(("HipRoll", "AnkleRoll", "HipYawPitch")) for j in NAO_JOINTS])


def _com_heights(q: np.ndarray, model: RobotModel) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """CoM height above each sole's plane (n, 2), the CoM (n, 3) and the soles (n, 2, 4, 4)."""
    com = com_matrix(q, model)
    soles = sole_transforms_matrix(q, model)
    h = np.stack([points_in_frame(soles[:, k], com)[:, 2] for k in (0, 1)], axis=1)
    return h, com, soles


def support_weights(
    q: np.ndarray, model: RobotModel | None = None, lift_m: float = 0.005
) -> np.ndarray:
    """Share of the weight on each foot, shape (n, 2) (left, right), rows summing to 1.

    A foot whose lowest sole point is more than ``lift_m`` above the other sole's plane
    carries nothing; with both feet down, the lever rule of the CoM's position along the
    line between the sole centres (clipped to [0, 1]).

    Parameters
    ----------
    q : ndarray, shape (n, 24), radians (``NAO_JOINTS`` order)
    model : RobotModel, optional
        Default V5.
    lift_m : float
        Lift threshold, metres.
    """
    model = model or robot_model()
    _, com, soles = _com_heights(q, model)
    left, right = soles[:, 0, :3, 3], soles[:, 1, :3, 3]
    axis = right - left
    s = np.einsum("ni,ni->n", com - left, axis) / np.maximum(np.einsum("ni,ni->n", axis, axis), 1e-12)
    s = np.clip(s, 0.0, 1.0)
    lifted = foot_lift_heights(soles) > lift_m
    s = np.where(lifted[:, 0] & ~lifted[:, 1], 1.0, np.where(lifted[:, 1] & ~lifted[:, 0], 0.0, s))
    return np.column_stack([1.0 - s, s])


def static_torques(q: np.ndarray, weights: np.ndarray, model: RobotModel | None = None) -> np.ndarray:
    """Joint torques that hold each pose still, shape (n, 24), N·m.

    The two HipYawPitch columns both hold the torque of their one shared motor.

    Parameters
    ----------
    q : ndarray, shape (n, 24), radians
    weights : ndarray, shape (n, 2)
        Share of the weight on the left and right foot (:func:`support_weights`).
    model : RobotModel, optional
        Default V5.

    Returns
    -------
    ndarray, shape (n, 24)
        ``M g Σ_f w_f ∂h_f/∂q_j``, the torque a servo exerts to hold the pose
        (positive: towards larger angles, against gravity pulling it back).
    """
    model = model or robot_model()
    q = np.asarray(q, dtype=np.float64)
    h0 = _com_heights(q, model)[0]
    tau = np.zeros_like(q)
    mg = model.total_mass * GRAVITY_MPS2
    for cols in _DOFS:
        qp = q.copy()
        qp[:, cols] += _FD
        dh = (_com_heights(qp, model)[0] - h0) / _FD
        tau[:, cols] = (mg * np.einsum("nf,nf->n", weights, dh))[:, None]
    return tau


def sag_compensated(
    q: np.ndarray, stiffness_nm_per_rad: float, model: RobotModel | None = None
) -> np.ndarray:
    """Commands that a servo of the given stiffness sags onto ``q``, shape (n, 24), radians.

    ``q + s τ / k``, with ``τ`` :func:`static_torques` and ``s`` 1, except for the hip
    and ankle rolls and HipYawPitch with both feet down: ``|w_left − w_right|`` (module
    docstring). ``stiffness_nm_per_rad``
    0 returns ``q`` unchanged. Joint limits are not applied here (the caller's next
    step enforces them).
    """
    q = np.asarray(q, dtype=np.float64)
    if stiffness_nm_per_rad <= 0 or len(q) == 0:
        return q.copy()
    model = model or robot_model()
    w = support_weights(q, model)
    scale = np.where(_CHAIN[None, :], np.abs(w[:, 0] - w[:, 1])[:, None], 1.0)
    return q + scale * static_torques(q, w, model) / float(stiffness_nm_per_rad)
