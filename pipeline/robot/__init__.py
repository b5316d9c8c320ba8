"""NAO robot stage: whole-body CoM by forward kinematics and ABTN balance control.

Public API (shapes and units in each docstring):

* model: :func:`robot_model` ("V5" default, "V4"), :class:`RobotModel`;
* kinematics (paper Table I): :func:`link_transforms`, :func:`sole_transforms`;
* CoM (paper eq. 1-2, Table II): :func:`whole_body_com`, :func:`com_in_sole_frame`,
  :func:`com_ground_projection`;
* support: :func:`support_phase`, :func:`stability_margin`, :func:`sole_outline`;
* ABTN (paper §3.2, Algorithms 1-2): :func:`balance_trajectory`, :func:`stability_summary`;
* figures: :func:`~pipeline.robot.plots.plot_hip_ankle_roll`,
  :func:`~pipeline.robot.plots.plot_com_track` (import ``pipeline.robot.plots``).
"""

from pipeline.robot.abtn import REPORT_COLUMNS, balance_trajectory, stability_summary
from pipeline.robot.com import com_ground_projection, com_in_sole_frame, whole_body_com
from pipeline.robot.kinematics import link_transforms, sole_transforms
from pipeline.robot.model import RobotModel, robot_model
from pipeline.robot.support import (
    DOUBLE,
    LEFT,
    PHASE_NAMES,
    RIGHT,
    sole_outline,
    stability_margin,
    support_phase,
)

__all__ = [
    "DOUBLE",
    "LEFT",
    "PHASE_NAMES",
    "REPORT_COLUMNS",
    "RIGHT",
    "RobotModel",
    "balance_trajectory",
    "com_ground_projection",
    "com_in_sole_frame",
    "link_transforms",
    "robot_model",
    "sole_outline",
    "sole_transforms",
    "stability_margin",
    "stability_summary",
    "support_phase",
    "whole_body_com",
]
