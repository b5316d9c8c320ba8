"""Joint vocabularies: Kinect v2 / v1 skeleton joints and NAO robot joints.

Kinect joints use the Kinect for Windows SDK 2.0 names (``ShoulderLeft``); NAO
joints use NAOqi's names (``LShoulderPitch``). Orders defined here are the fixed,
documented orders of every array and Parquet file in the project.
"""

from __future__ import annotations

import math

#: The 25 Kinect v2 joints in SDK ``JointType`` order (index = enum value).
KINECT_V2_JOINTS: tuple[str, ...] = (
    "SpineBase", "SpineMid", "Neck", "Head",
    "ShoulderLeft", "ElbowLeft", "WristLeft", "HandLeft",
    "ShoulderRight", "ElbowRight", "WristRight", "HandRight",
    "HipLeft", "KneeLeft", "AnkleLeft", "FootLeft",
    "HipRight", "KneeRight", "AnkleRight", "FootRight",
    "SpineShoulder", "HandTipLeft", "ThumbLeft", "HandTipRight", "ThumbRight",
)  # fmt: skip

#: Joint name → index into the 25-joint axis of ``Recording.positions``.
JOINT_INDEX: dict[str, int] = {name: i for i, name in enumerate(KINECT_V2_JOINTS)}

#: The 20 Kinect v1 joints in the order Kinder-Gator and UTKinect store them.
KINECT_V1_JOINTS: tuple[str, ...] = (
    "HipCenter", "Spine", "ShoulderCenter", "Head",
    "ShoulderLeft", "ElbowLeft", "WristLeft", "HandLeft",
    "ShoulderRight", "ElbowRight", "WristRight", "HandRight",
    "HipLeft", "KneeLeft", "AnkleLeft", "FootLeft",
    "HipRight", "KneeRight", "AnkleRight", "FootRight",
)  # fmt: skip

#: Kinect v1 → v2 joint correspondence (datasets README). v1 has no Neck: the
#: v2 ``Neck`` is filled from ``ShoulderCenter`` as well (see ``V1_NECK_SOURCE``).
V1_TO_V2: dict[str, str] = {
    "HipCenter": "SpineBase",
    "Spine": "SpineMid",
    "ShoulderCenter": "SpineShoulder",
    **{j: j for j in KINECT_V1_JOINTS[3:]},
}
V1_NECK_SOURCE = "ShoulderCenter"
#: v2 joints a v1 source cannot provide (marked not tracked, state 0).
V2_JOINTS_MISSING_IN_V1: tuple[str, ...] = ("HandTipLeft", "ThumbLeft", "HandTipRight", "ThumbRight")

#: Tracking states (Kinect SDK ``TrackingState``).
NOT_TRACKED, INFERRED, TRACKED = 0, 1, 2

#: NAO joints the pipeline produces (hands excluded), in the fixed column order of
#: ``data/processed/angles``. L/RHipYawPitch are one motor on the robot.
NAO_JOINTS: tuple[str, ...] = (
    "HeadYaw", "HeadPitch",
    "LShoulderPitch", "LShoulderRoll", "LElbowYaw", "LElbowRoll", "LWristYaw",
    "RShoulderPitch", "RShoulderRoll", "RElbowYaw", "RElbowRoll", "RWristYaw",
    "LHipYawPitch", "LHipRoll", "LHipPitch", "LKneePitch", "LAnklePitch", "LAnkleRoll",
    "RHipYawPitch", "RHipRoll", "RHipPitch", "RKneePitch", "RAnklePitch", "RAnkleRoll",
)  # fmt: skip

#: Named feature sets for the recogniser (DESIGN.md "Tensors"). ``paper14`` is the
#: paper's 14 angles; ankles are computed by the balance stage, not learned.
FEATURE_SETS: dict[str, tuple[str, ...]] = {
    "paper14": (
        "LShoulderPitch", "LShoulderRoll", "LElbowYaw", "LElbowRoll",
        "RShoulderPitch", "RShoulderRoll", "RElbowYaw", "RElbowRoll",
        "LHipRoll", "LHipPitch", "LKneePitch",
        "RHipRoll", "RHipPitch", "RKneePitch",
    ),
}  # fmt: skip

#: NAO V5 joint limits in radians, (min, max) (reference/nao.md, from B-Human
#: jointLimits.cfg / Aldebaran docs; the paper's Tables III–IV in degrees agree).
NAO_V5_LIMITS: dict[str, tuple[float, float]] = {
    "HeadYaw": (-2.0857, 2.0857),
    "HeadPitch": (-0.6720, 0.5149),
    "LShoulderPitch": (-2.0857, 2.0857),
    "RShoulderPitch": (-2.0857, 2.0857),
    "LShoulderRoll": (-0.3142, 1.3265),
    "RShoulderRoll": (-1.3265, 0.3142),
    "LElbowYaw": (-2.0857, 2.0857),
    "RElbowYaw": (-2.0857, 2.0857),
    "LElbowRoll": (-1.5446, -0.0349),
    "RElbowRoll": (0.0349, 1.5446),
    "LWristYaw": (-1.8238, 1.8238),
    "RWristYaw": (-1.8238, 1.8238),
    "LHipYawPitch": (-1.145303, 0.740810),
    "RHipYawPitch": (-1.145303, 0.740810),
    "LHipRoll": (-0.379472, 0.790477),
    "RHipRoll": (-0.790477, 0.379472),
    "LHipPitch": (-1.535889, 0.484090),
    "RHipPitch": (-1.535889, 0.484090),
    "LKneePitch": (-0.092346, 2.112528),
    "RKneePitch": (-0.103083, 2.120198),
    "LAnklePitch": (-1.189516, 0.922747),
    "RAnklePitch": (-1.186448, 0.932056),
    "LAnkleRoll": (-0.397880, 0.769001),
    "RAnkleRoll": (-0.768992, 0.397935),
}

assert set(NAO_V5_LIMITS) == set(NAO_JOINTS)

#: Degrees → radians helper for readability in tables.
DEG = math.pi / 180.0
