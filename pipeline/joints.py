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

#: NAO V5 joint velocity limits, rad/s (the ``velocity`` attribute of the V5 URDF
#: ``reference/nao_v50.urdf``, from Aldebaran's "H25 joints" motor tables). Every exported
#: trajectory stays under these (issue 10; ``pipeline.library`` retiming).
NAO_V5_VELOCITY_LIMITS: dict[str, float] = {
    "HeadYaw": 8.26797, "HeadPitch": 7.19407,
    "LShoulderPitch": 8.26797, "LShoulderRoll": 7.19407, "LElbowYaw": 8.26797,
    "LElbowRoll": 7.19407, "LWristYaw": 24.6229,
    "RShoulderPitch": 8.26797, "RShoulderRoll": 7.19407, "RElbowYaw": 8.26797,
    "RElbowRoll": 7.19407, "RWristYaw": 24.6229,
    "LHipYawPitch": 4.16174, "LHipRoll": 4.16174, "LHipPitch": 6.40239,
    "LKneePitch": 6.40239, "LAnklePitch": 6.40239, "LAnkleRoll": 4.16174,
    "RHipYawPitch": 4.16174, "RHipRoll": 4.16174, "RHipPitch": 6.40239,
    "RKneePitch": 6.40239, "RAnklePitch": 6.40239, "RAnkleRoll": 4.16174,
}  # fmt: skip

#: NAO V5 joint torque limits, N·m (the ``effort`` attribute of the V5 URDF).
NAO_V5_EFFORT_LIMITS: dict[str, float] = {
    "HeadYaw": 1.547, "HeadPitch": 1.532,
    "LShoulderPitch": 1.329, "LShoulderRoll": 1.7835, "LElbowYaw": 1.547,
    "LElbowRoll": 1.532, "LWristYaw": 0.4075,
    "RShoulderPitch": 1.329, "RShoulderRoll": 1.783, "RElbowYaw": 1.547,
    "RElbowRoll": 1.532, "RWristYaw": 0.4075,
    "LHipYawPitch": 3.348, "LHipRoll": 3.348, "LHipPitch": 3.023,
    "LKneePitch": 3.023, "LAnklePitch": 3.023, "LAnkleRoll": 3.348,
    "RHipYawPitch": 3.348, "RHipRoll": 3.348, "RHipPitch": 3.0226,
    "RKneePitch": 3.0226, "RAnklePitch": 3.0226, "RAnkleRoll": 3.348,
}  # fmt: skip

assert set(NAO_V5_VELOCITY_LIMITS) == set(NAO_JOINTS) == set(NAO_V5_EFFORT_LIMITS)

#: Degrees → radians helper for readability in tables.
DEG = math.pi / 180.0
