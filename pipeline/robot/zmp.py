"""Static and dynamic (cart-table ZMP) stability of a NAO trajectory against its true support.

The **true support polygon** of a frame comes from the support phase that the feet really
have (the human's contacts, flight counted as double support; for the planned output,
its plan): in single support the stance sole, in double support the convex hull of both
soles (the right one projected onto the left sole's ground plane,
:func:`~pipeline.robot.support.support_polygons`).

World frame: the reference sole frame (stance sole; left sole in double support) moved to
its place in the nominal stance (:func:`~pipeline.robot.com_plan.nominal_stance`), so the
CoM track is continuous when the reference sole changes. For the planned balance this is
exact (the stance foot does sit there); for other trajectories it is the quasi-static
reading of their poses.

Cart-table model (Kajita et al. 2003): ``zmp = c_xy − (c_z / g) · c̈_xy`` with the CoM
``c`` in the world frame, ``c̈`` by central differences over ``time_s`` within each
recording (one-sided at the ends).
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from pipeline.robot.com_plan import Stance
from pipeline.robot.kinematics import com_matrix, sole_transforms_matrix
from pipeline.robot.model import RobotModel
from pipeline.robot.support import (
    points_in_frame,
    reference_soles,
    signed_distance_to_polygon,
    support_polygons,
)

#: Gravity, m/s².
GRAVITY = 9.81


class StabilityTrack(NamedTuple):
    """Per-frame stability of a trajectory against a given support phase.

    Attributes
    ----------
    com_world : ndarray, shape (n, 3), metres
        CoM in the world (stance) frame; z is its height above the reference sole.
    zmp : ndarray, shape (n, 2), metres
        Cart-table ZMP, world frame.
    margin : ndarray, shape (n,), metres
        Signed distance of the CoM's ground projection to the polygon edge (+ inside).
    zmp_margin : ndarray, shape (n,), metres
        The same for the ZMP.
    soles : ndarray, shape (n, 2, 4, 4)
        Sole frames in the torso frame.
    """

    com_world: np.ndarray
    zmp: np.ndarray
    margin: np.ndarray
    zmp_margin: np.ndarray
    soles: np.ndarray


def second_derivative(x: np.ndarray, time_s: np.ndarray, groups: np.ndarray) -> np.ndarray:
    """d²x/dt² along axis 0 within each group (rows contiguous, time order), shape of x.

    Groups with fewer than three frames get zeros.
    """
    out = np.zeros_like(x, dtype=np.float64)
    t = np.asarray(time_s, dtype=np.float64)
    bounds = np.flatnonzero(np.concatenate([[True], groups[1:] != groups[:-1], [True]]))
    for a, b in zip(bounds[:-1], bounds[1:], strict=True):
        if b - a >= 3:
            v = np.gradient(x[a:b], t[a:b], axis=0)
            out[a:b] = np.gradient(v, t[a:b], axis=0)
    return out


def cart_table_zmp(com_world: np.ndarray, time_s: np.ndarray, groups: np.ndarray) -> np.ndarray:
    """Cart-table ZMP (n, 2), metres, of a world-frame CoM track (n, 3)."""
    acc = second_derivative(com_world[:, :2], time_s, groups)
    return com_world[:, :2] - (com_world[:, 2:3] / GRAVITY) * acc


def stability_track(
    q: np.ndarray,
    phase: np.ndarray,
    time_s: np.ndarray,
    groups: np.ndarray,
    stance: Stance,
    model: RobotModel,
) -> StabilityTrack:
    """Compute static CoM and ZMP margins of angle frames against the support polygon of ``phase``.

    Parameters
    ----------
    q : ndarray, shape (n, 24), radians
    phase : ndarray of int, shape (n,)
        The true support phase (DOUBLE / LEFT / RIGHT).
    time_s : ndarray, shape (n,), seconds
    groups : ndarray, shape (n,)
        Recording per row (contiguous, in time order).
    stance : Stance
    model : RobotModel
    """
    com = com_matrix(q, model)
    soles = sole_transforms_matrix(q, model)
    ref = reference_soles(soles, phase)
    local = points_in_frame(ref, com)
    offset = stance.sole_offset[phase]
    world = local + np.column_stack([offset, np.zeros(len(q))])
    zmp = cart_table_zmp(world, time_s, groups)
    poly = support_polygons(soles, phase)
    return StabilityTrack(
        com_world=world,
        zmp=zmp,
        margin=signed_distance_to_polygon(local[:, :2], poly),
        zmp_margin=signed_distance_to_polygon(zmp - offset, poly),
        soles=soles,
    )
