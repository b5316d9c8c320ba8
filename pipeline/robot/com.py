"""Whole-body centre of mass (paper §3.1, eqs. 1-2, Table II) and its ground projection.

``TotalCoM = (1/M) Σ_i m_i · (J(I, i) · A(x_i, y_i, z_i))``: every link's local CoM
(Table II, corrected, URDF link frame) carried into the torso frame by the forward
kinematics of Table I (:mod:`pipeline.robot.kinematics`, which applies the fixed DH → link
rotation the paper's equation (1) is silent about), weighted by mass.
"""

from __future__ import annotations

import numpy as np

from pipeline.robot.angles import AnglesLike, joint_matrix
from pipeline.robot.kinematics import com_matrix, sole_transforms_matrix
from pipeline.robot.model import RobotModel, robot_model
from pipeline.robot.support import points_in_frame

_FOOT_INDEX = {"left": 0, "right": 1}


def whole_body_com(angles: AnglesLike, model: RobotModel | None = None) -> np.ndarray:
    """Whole-body CoM of NAO in the torso frame.

    Parameters
    ----------
    angles : DataFrame, mapping or array
        A DataFrame whose columns are NAO joint names (absent joints are 0; other columns
        such as ``recording_id`` / ``time_s`` are ignored), a mapping joint name → array
        of shape (n,), or an array (n, 24) in ``NAO_JOINTS`` order; radians. Angles are
        used as given (no limits applied).
    model : RobotModel, optional
        Default: V5 (:func:`~pipeline.robot.model.robot_model`).

    Returns
    -------
    ndarray, shape (n, 3), float64, metres
        x forward, y left, z up, torso frame.
    """
    return com_matrix(joint_matrix(angles), model or robot_model())


def com_in_sole_frame(
    angles: AnglesLike, foot: str = "left", model: RobotModel | None = None
) -> np.ndarray:
    """Whole-body CoM in a sole frame (origin under the ankle on the sole, z along the foot).

    Parameters
    ----------
    angles : DataFrame, mapping or array (see :func:`whole_body_com`)
    foot : {"left", "right"}
        The sole (quasi-static: the stance sole is flat on the ground, so its frame is
        the world frame).
    model : RobotModel, optional

    Returns
    -------
    ndarray, shape (n, 3), metres
        z is the CoM height above the sole.
    """
    if foot not in _FOOT_INDEX:
        raise ValueError(f"foot must be 'left' or 'right', got {foot!r}")
    model = model or robot_model()
    q = joint_matrix(angles)
    sole = sole_transforms_matrix(q, model)[:, _FOOT_INDEX[foot]]
    return points_in_frame(sole, com_matrix(q, model))


def com_ground_projection(
    angles: AnglesLike, foot: str = "left", model: RobotModel | None = None
) -> np.ndarray:
    """Ground projection of the CoM in a stance sole frame, shape (n, 2), metres (x, y).

    See :func:`com_in_sole_frame`; the projection is along the sole's z (gravity, with the
    stance sole flat on level ground).
    """
    return com_in_sole_frame(angles, foot, model)[:, :2]
