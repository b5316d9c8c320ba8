"""Acceptance cases T1–T8, T11 and the mirror check of reference/mapping.md §7."""

from __future__ import annotations

import numpy as np
import pytest
from numpy.testing import assert_allclose

from pipeline.joints import NAO_JOINTS
from pipeline.preprocess.frames import is_mirrored
from pipeline.preprocess.mapping import nao_angles_from_positions
from tests.preprocess.skeletons import rot_y, skeleton_b, to_kinect

TOL = 1e-6
PI = np.pi
DEG = PI / 180

#: The limits table of mapping.md §3.3 (its clamped expectations use these values).
MAPPING_MD_LIMITS = {
    "HeadYaw": (-2.08567, 2.08567), "HeadPitch": (-0.671952, 0.514872),
    "LShoulderPitch": (-2.08567, 2.08567), "RShoulderPitch": (-2.08567, 2.08567),
    "LShoulderRoll": (-0.314159, 1.32645), "RShoulderRoll": (-1.32645, 0.314159),
    "LElbowYaw": (-2.08567, 2.08567), "RElbowYaw": (-2.08567, 2.08567),
    "LElbowRoll": (-1.54462, -0.0349066), "RElbowRoll": (0.0349066, 1.54462),
    "LWristYaw": (-1.82387, 1.82387), "RWristYaw": (-1.82387, 1.82387),
    "LHipYawPitch": (-1.14529, 0.740718), "RHipYawPitch": (-1.14529, 0.740718),
    "LHipRoll": (-0.379435, 0.79046), "RHipRoll": (-0.79046, 0.379435),
    "LHipPitch": (-1.53589, 0.48398), "RHipPitch": (-1.53589, 0.48398),
    "LKneePitch": (-0.0923279, 2.11255), "RKneePitch": (-0.0923279, 2.11255),
    "LAnklePitch": (-1.18944, 0.922581), "RAnklePitch": (-1.1863, 0.932006),
    "LAnkleRoll": (-0.397761, 0.768992), "RAnkleRoll": (-0.768992, 0.397761),
}  # fmt: skip

LEG_JOINTS = [j for j in NAO_JOINTS if j[1:] in ("HipYawPitch", "HipRoll", "HipPitch",
                                                  "KneePitch", "AnklePitch", "AnkleRoll")]  # fmt: skip


def angles(p_b: np.ndarray, psi: float = 0.0, clamp: bool = False, **kw):
    """Map a pose given in B (first frame of the result as a Series)."""
    k = to_kinect(p_b, psi)
    limits = kw.pop("limits", MAPPING_MD_LIMITS)
    return nao_angles_from_positions(k, clamp=clamp, limits=limits, **kw).iloc[0]


def check(row, expected: dict[str, float]) -> None:
    got = np.array([row[k] for k in expected])
    assert_allclose(got, np.array(list(expected.values())), atol=TOL, err_msg=str(list(expected)))


@pytest.mark.parametrize("psi", [0.0, 30 * DEG, -45 * DEG])
def test_t1_t_pose(psi: float) -> None:
    pose = skeleton_b(upper_arm_L=(0, 1, 0), forearm_L=(0, 1, 0),
                      upper_arm_R=(0, -1, 0), forearm_R=(0, -1, 0))  # fmt: skip
    raw = angles(pose, psi)
    check(raw, {"LShoulderPitch": 0.0, "RShoulderPitch": 0.0, "LShoulderRoll": PI / 2,
                "RShoulderRoll": -PI / 2, "LElbowRoll": 0.0, "RElbowRoll": 0.0})  # fmt: skip
    clamped = angles(pose, psi, clamp=True)
    check(clamped, {"LShoulderRoll": 1.32645, "RShoulderRoll": -1.32645,
                    "LElbowRoll": -0.0349066, "RElbowRoll": 0.0349066})  # fmt: skip


@pytest.mark.parametrize("psi", [0.0, 30 * DEG])
def test_t2_neutral_standing(psi: float) -> None:
    row = angles(skeleton_b(), psi)
    expected = {"LShoulderPitch": PI / 2, "RShoulderPitch": PI / 2, "LShoulderRoll": 0.0,
                "RShoulderRoll": 0.0, "HeadPitch": 0.0, "HeadYaw": 0.0}  # fmt: skip
    expected |= dict.fromkeys(LEG_JOINTS, 0.0)
    check(row, expected)


def test_t3_arm_forward_and_up() -> None:
    row = angles(skeleton_b(upper_arm_L=(1, 0, 0), forearm_L=(1, 0, 0),
                            upper_arm_R=(0, 0, 1), forearm_R=(0, 0, 1)))  # fmt: skip
    check(row, {"LShoulderPitch": 0.0, "LShoulderRoll": 0.0,
                "RShoulderPitch": -PI / 2, "RShoulderRoll": 0.0})  # fmt: skip


@pytest.mark.parametrize("psi", [0.0, 30 * DEG])
def test_t4_tray_pose(psi: float) -> None:
    pose = skeleton_b(forearm_L=(1, 0, 0), forearm_R=(1, 0, 0))
    raw = angles(pose, psi)
    check(raw, {"LShoulderPitch": PI / 2, "RShoulderPitch": PI / 2, "LShoulderRoll": 0.0,
                "RShoulderRoll": 0.0, "LElbowYaw": -PI / 2, "RElbowYaw": PI / 2,
                "LElbowRoll": -PI / 2, "RElbowRoll": PI / 2})  # fmt: skip
    check(angles(pose, psi, clamp=True), {"LElbowRoll": -1.54462, "RElbowRoll": 1.54462})


def test_t5_hug_pose() -> None:
    row = angles(skeleton_b(upper_arm_L=(1, 0, 0), forearm_L=(1, -1, 0),
                            upper_arm_R=(1, 0, 0), forearm_R=(1, 1, 0)))  # fmt: skip
    check(row, {"LElbowYaw": 0.0, "RElbowYaw": 0.0, "LElbowRoll": -PI / 4, "RElbowRoll": PI / 4})


def test_t6_deep_squat() -> None:
    thigh = rot_y(-70 * DEG) @ np.array([0, 0, -1.0])
    shank = rot_y(50 * DEG) @ np.array([0, 0, -1.0])
    pose = skeleton_b(thigh_L=thigh, shank_L=shank, thigh_R=thigh, shank_R=shank)
    raw = angles(pose)
    clamped = angles(pose, clamp=True)
    for s in "LR":
        exp = {f"{s}HipPitch": -1.22173, f"{s}KneePitch": 2.09440, f"{s}AnklePitch": -0.87266,
               f"{s}HipRoll": 0.0, f"{s}AnkleRoll": 0.0}  # fmt: skip
        assert_allclose([raw[k] for k in exp], [-70 * DEG, 120 * DEG, -50 * DEG, 0, 0], atol=TOL)
        assert_allclose([raw[k] for k in exp], list(exp.values()), atol=1e-5)  # table's rounding
        assert_allclose([clamped[k] for k in exp], [raw[k] for k in exp], atol=0)  # within limits


def test_t7_bow() -> None:
    pose = skeleton_b(trunk_rotation=rot_y(30 * DEG))  # limbs default to vertical in the world
    row = angles(pose)
    for s in "LR":
        check(row, {f"{s}HipPitch": -PI / 6, f"{s}KneePitch": 0.0, f"{s}AnklePitch": PI / 6,
                    f"{s}ShoulderPitch": PI / 3})  # fmt: skip


def test_t8_leg_abduction_leg_raise_head_tilt() -> None:
    left = (0, 0.5, -np.sqrt(3) / 2)
    right = (1, 0, -1)
    pose = skeleton_b(thigh_L=left, shank_L=left, thigh_R=right, shank_R=right,
                      head=(np.sin(20 * DEG), 0, np.cos(20 * DEG)))  # fmt: skip
    raw = angles(pose)
    check(raw, {"LHipRoll": PI / 6, "LHipPitch": 0.0, "LAnkleRoll": -PI / 6,
                "RHipPitch": -PI / 4, "RHipRoll": 0.0, "RAnklePitch": PI / 4,
                "HeadPitch": 0.349066})  # fmt: skip
    check(angles(pose, clamp=True), {"LAnkleRoll": -0.397761, "LHipRoll": PI / 6})


class TestT11WristYaw:
    forward = {"upper_arm_L": (1, 0, 0), "forearm_L": (1, 0, 0),
               "upper_arm_R": (1, 0, 0), "forearm_R": (1, 0, 0)}  # fmt: skip

    def test_left_palm_down_is_zero(self) -> None:
        row = angles(skeleton_b(**self.forward, thumb_L=(0, -1, 0)), wrist_yaw=True)
        check(row, {"LWristYaw": 0.0})

    def test_thumbs_up(self) -> None:
        row = angles(
            skeleton_b(**self.forward, thumb_L=(0, 0, 1), thumb_R=(0, 0, 1)), wrist_yaw=True
        )
        check(row, {"LWristYaw": -PI / 2, "RWristYaw": PI / 2})

    def test_right_palm_down_is_zero(self) -> None:
        row = angles(skeleton_b(**self.forward, thumb_R=(0, 1, 0)), wrist_yaw=True)
        check(row, {"RWristYaw": 0.0})

    def test_mode_off_gives_zero(self) -> None:
        row = angles(skeleton_b(**self.forward, thumb_L=(0, 0, 1), thumb_R=(0, 0, 1)))
        check(row, {"LWristYaw": 0.0, "RWristYaw": 0.0})

    def test_untracked_thumb_holds_previous_value(self) -> None:
        pose = np.concatenate([skeleton_b(**self.forward, thumb_L=(0, 0, 1))] * 3)
        k = to_kinect(pose)
        valid = np.ones((3, 25), dtype=bool)
        valid[1:, 22] = False  # ThumbLeft lost after the first frame
        k[1:, 22] = np.nan
        got = nao_angles_from_positions(k, valid, wrist_yaw=True, clamp=False)["LWristYaw"]
        assert_allclose(got, [-PI / 2] * 3, atol=TOL)


class TestMirrorCheck:
    def test_neutral_facing_sensor_is_not_mirrored(self) -> None:
        k = to_kinect(skeleton_b(), 20 * DEG)
        assert not is_mirrored(k).any()

    def test_negated_x_is_mirrored(self) -> None:
        k = to_kinect(skeleton_b(), 20 * DEG)
        k[..., 0] *= -1
        assert is_mirrored(k).all()

    def test_swapped_labels_are_mirrored(self) -> None:
        from pipeline.joints import JOINT_INDEX as J

        k = to_kinect(skeleton_b())
        a, b = J["ShoulderLeft"], J["ShoulderRight"]
        k[:, [a, b]] = k[:, [b, a]]
        assert is_mirrored(k).all()
