"""NAO robot stage: whole-body CoM by forward kinematics and balance.

Public API (shapes and units in each docstring):

* model: :func:`robot_model` ("V5" default, "V4"), :class:`RobotModel`;
  :data:`STAND_INIT` (NAOqi's StandInit posture, joint → rad);
* kinematics (paper Table I): :func:`link_transforms`, :func:`sole_transforms`;
* CoM (paper eq. 1-2, Table II): :func:`whole_body_com`, :func:`com_in_sole_frame`,
  :func:`com_ground_projection`;
* support: :class:`Phase`, :func:`support_phase`, :func:`stability_margin`, :func:`sole_outline`;
* balance (contract C2): :func:`balance_trajectory` (``balance.method`` "planned" — the
  CoM plan of :mod:`pipeline.robot.com_plan` tracked by :mod:`pipeline.robot.leg_ik` —
  or "abtn", the paper's Algorithms 1-2 in :mod:`pipeline.robot.abtn`);
  :func:`stability_summary`, :func:`balance_recordings`, :func:`summarise_by_motion`;
* figures: :func:`~pipeline.robot.plots.plot_hip_ankle_roll`,
  :func:`~pipeline.robot.plots.plot_com_track` (import ``pipeline.robot.plots``).
"""

from pipeline.robot.abtn import REPORT_COLUMNS, PitchStage, RollStage, abtn_balance
from pipeline.robot.balance import (
    BALANCE_METHODS,
    REPORT_CORE_COLUMNS,
    SUPPORT_RULES,
    balance_trajectory,
)
from pipeline.robot.com import com_ground_projection, com_in_sole_frame, whole_body_com
from pipeline.robot.kinematics import link_transforms, sole_transforms
from pipeline.robot.model import RobotModel, robot_model
from pipeline.robot.posture import STAND_INIT, stand_init_vector
from pipeline.robot.summary import (
    StabilitySummary,
    balance_recordings,
    stability_summary,
    summarise_by_motion,
)
from pipeline.robot.support import (
    DOUBLE,
    LEFT,
    PHASE_NAMES,
    RIGHT,
    Phase,
    sole_outline,
    stability_margin,
    support_phase,
)

__all__ = [
    "BALANCE_METHODS", "DOUBLE", "LEFT", "PHASE_NAMES", "REPORT_COLUMNS", "REPORT_CORE_COLUMNS",
    "RIGHT", "STAND_INIT", "SUPPORT_RULES", "Phase", "PitchStage", "RobotModel", "RollStage",
    "StabilitySummary", "abtn_balance", "balance_recordings", "balance_trajectory",
    "com_ground_projection", "com_in_sole_frame", "link_transforms", "robot_model",
    "sole_outline", "sole_transforms", "stability_margin", "stability_summary",
    "stand_init_vector", "summarise_by_motion", "support_phase", "whole_body_com",
]  # fmt: skip
