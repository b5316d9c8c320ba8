"""NAO's StandInit posture (NAOqi ``ALRobotPosture.goToPosture("StandInit", ...)``).

Every library export starts from this posture (issue 10, contract C2). Values in radians,
as NAOqi's predefined StandInit posture sets them for NAO H25 (legs: knees bent 40°, the
torso leaning slightly forward; arms hanging with the elbows bent). The leg values are
NAOqi's (HipPitch −0.45, KneePitch 0.70, AnklePitch −0.35); the arm values are rounded
(±0.01 rad). Both legs are mirror images with zero rolls, so both soles are flat, parallel
and ``2 · HipOffsetY`` = 100 mm apart: the nominal double-support stance of
:mod:`pipeline.robot.com_plan`.
"""

from __future__ import annotations

from types import MappingProxyType

import numpy as np

from pipeline.joints import NAO_JOINTS

_STAND_INIT: dict[str, float] = {
    "HeadYaw": 0.0, "HeadPitch": 0.0,
    "LShoulderPitch": 1.40, "LShoulderRoll": 0.30, "LElbowYaw": -1.39,
    "LElbowRoll": -1.00, "LWristYaw": 0.0,
    "RShoulderPitch": 1.40, "RShoulderRoll": -0.30, "RElbowYaw": 1.39,
    "RElbowRoll": 1.00, "RWristYaw": 0.0,
    "LHipYawPitch": 0.0, "LHipRoll": 0.0, "LHipPitch": -0.45, "LKneePitch": 0.70,
    "LAnklePitch": -0.35, "LAnkleRoll": 0.0,
    "RHipYawPitch": 0.0, "RHipRoll": 0.0, "RHipPitch": -0.45, "RKneePitch": 0.70,
    "RAnklePitch": -0.35, "RAnkleRoll": 0.0,
}  # fmt: skip

#: NAOqi's StandInit posture, joint name → radians (read-only).
STAND_INIT: MappingProxyType = MappingProxyType(_STAND_INIT)

assert set(STAND_INIT) == set(NAO_JOINTS)


def stand_init_vector() -> np.ndarray:
    """:data:`STAND_INIT` as an array of shape (24,) in ``NAO_JOINTS`` order, radians."""
    return np.array([STAND_INIT[j] for j in NAO_JOINTS], dtype=np.float64)
