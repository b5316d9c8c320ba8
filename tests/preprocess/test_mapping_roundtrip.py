"""Round trips T9 (arms), T10 (legs, HipYawPitch "estimate"), a WristYaw round trip,
foot-mode ankles, singular holds and validity (reference/mapping.md §2, §3, §7).

Link directions are synthesised with ``scipy.spatial.transform.Rotation`` (independent
of the project's own forward kinematics) under a random user yaw.
"""

from __future__ import annotations

import numpy as np
import pytest
from numpy.testing import assert_allclose
from scipy.spatial.transform import Rotation

from pipeline.joints import JOINT_INDEX, NAO_JOINTS
from pipeline.preprocess.mapping import (
    input_joints,
    nao_angle_array,
    nao_angles_from_positions,
)
from tests.preprocess.skeletons import FOOT_DIR, skeleton_b, to_kinect

TOL = 1e-6
EX, EZ = np.array([1.0, 0, 0]), np.array([0, 0, 1.0])
N_AXIS = {"L": np.array([0, 1, -1]) / np.sqrt(2), "R": np.array([0, 1, 1]) / np.sqrt(2)}


def chain(axes: str, angles: np.ndarray) -> Rotation:
    """Product of elementary (intrinsic) rotations, e.g. ``Ry(a)·Rz(b)·Rx(c)`` for "yzx"."""
    rot = Rotation.identity(angles.shape[0])
    for i, axis in enumerate(axes):
        rot = rot * Rotation.from_euler(axis, angles[:, i : i + 1])
    return rot


def random_arm_angles(rng: np.random.Generator, n: int) -> dict[str, np.ndarray]:
    """T9 sampling: SP ∈ [−2, 2], SR ∈ [−1.3, 1.3] with cos SR ≥ 0.15, EY ∈ [−2, 2],
    LER ∈ [−1.5, −0.15]; the right arm mirrors SR, EY and ER."""
    sp = rng.uniform(-2, 2, n)
    sr = rng.uniform(-1.3, 1.3, n)
    assert np.all(np.cos(sr) >= 0.15)
    ey = rng.uniform(-2, 2, n)
    er = rng.uniform(-1.5, -0.15, n)
    sp_r = rng.uniform(-2, 2, n)
    return {"LShoulderPitch": sp, "LShoulderRoll": sr, "LElbowYaw": ey, "LElbowRoll": er,
            "RShoulderPitch": sp_r, "RShoulderRoll": -sr[::-1], "RElbowYaw": -ey[::-1],
            "RElbowRoll": -er[::-1]}  # fmt: skip


def arm_directions(a: dict[str, np.ndarray], s: str) -> tuple[np.ndarray, np.ndarray]:
    sp, sr, ey, er = (
        a[f"{s}{j}"] for j in ("ShoulderPitch", "ShoulderRoll", "ElbowYaw", "ElbowRoll")
    )
    u = chain("yz", np.c_[sp, sr]).apply(EX)
    f = chain("yzxz", np.c_[sp, sr, ey, er]).apply(EX)
    return u, f


def test_t9_arm_round_trip_500_cases() -> None:
    rng = np.random.default_rng(0)
    n = 500
    a = random_arm_angles(rng, n)
    (u_l, f_l), (u_r, f_r) = arm_directions(a, "L"), arm_directions(a, "R")
    pose = skeleton_b(n, upper_arm_L=u_l, forearm_L=f_l, upper_arm_R=u_r, forearm_R=f_r)
    psi = rng.uniform(-np.pi, np.pi, n)
    got = nao_angles_from_positions(to_kinect(pose, psi), clamp=False)
    for name, expected in a.items():
        assert_allclose(got[name].to_numpy(), expected, atol=TOL, err_msg=name)


def leg_directions(gamma, hr, hp, kp, s: str, ap=None) -> tuple[np.ndarray, ...]:
    r_n = Rotation.from_rotvec(gamma[:, None] * N_AXIS[s])
    thigh = (r_n * chain("xy", np.c_[hr, hp])).apply(-EZ)
    shank = (r_n * chain("xy", np.c_[hr, hp + kp])).apply(-EZ)
    ap = np.zeros_like(hp) if ap is None else ap
    foot = (r_n * chain("xy", np.c_[hr, hp + kp + ap])).apply(FOOT_DIR)
    return thigh, shank, foot


def test_t10_leg_round_trip_estimate_mode_300_cases() -> None:
    rng = np.random.default_rng(1)
    n = 300
    gamma = rng.uniform(-0.6, 0.6, n)
    expected = {}
    dirs = {}
    for s, sign in (("L", 1.0), ("R", -1.0)):
        hr = sign * rng.uniform(-0.3, 0.6, n)
        hp = rng.uniform(-1.4, 0.4, n)
        kp = rng.uniform(0.4, 2.0, n)
        expected |= {f"{s}HipYawPitch": gamma, f"{s}HipRoll": hr, f"{s}HipPitch": hp,
                     f"{s}KneePitch": kp}  # fmt: skip
        dirs |= dict(zip((f"thigh_{s}", f"shank_{s}", f"foot_{s}"),
                         leg_directions(gamma, hr, hp, kp, s), strict=True))  # fmt: skip
    pose = skeleton_b(n, **dirs)
    k = to_kinect(pose, rng.uniform(-np.pi, np.pi, n))
    got = nao_angles_from_positions(k, hip_yaw_pitch="estimate", clamp=False)
    for name, exp in expected.items():
        assert_allclose(got[name].to_numpy(), exp, atol=TOL, err_msg=name)
    # "zero" mode on the same data keeps HipYawPitch at 0 and still reproduces the thigh.
    zero = nao_angles_from_positions(k, clamp=False)
    assert_allclose(zero["LHipYawPitch"], 0.0, atol=0)
    assert not np.allclose(zero["LHipRoll"], expected["LHipRoll"], atol=1e-3)


def test_hip_yaw_pitch_straight_knee_uses_the_foot() -> None:
    n = 4
    gamma = np.full(n, 0.3)
    hr, hp, kp = np.zeros(n), np.linspace(-0.4, 0.2, n), np.zeros(n)
    dirs = {}
    for s in "LR":
        dirs |= dict(zip((f"thigh_{s}", f"shank_{s}", f"foot_{s}"),
                         leg_directions(gamma, hr, hp, kp, s), strict=True))  # fmt: skip
    got = nao_angles_from_positions(to_kinect(skeleton_b(n, **dirs)), hip_yaw_pitch="estimate",
                                    clamp=False)  # fmt: skip
    assert_allclose(got["LHipYawPitch"], gamma, atol=TOL)
    assert_allclose(got["RHipPitch"], hp, atol=TOL)


def test_wrist_yaw_round_trip() -> None:
    rng = np.random.default_rng(2)
    n = 200
    a = random_arm_angles(rng, n)
    wy = {"L": rng.uniform(-1.8, 1.8, n), "R": rng.uniform(-1.8, 1.8, n)}
    dirs = {}
    for s, medial in (("L", (0, -1.0, 0)), ("R", (0, 1.0, 0))):
        u, f = arm_directions(a, s)
        joints = ("ShoulderPitch", "ShoulderRoll", "ElbowYaw", "ElbowRoll")
        angles = np.column_stack([a[f"{s}{j}"] for j in joints])
        thumb = chain("yzxzx", np.c_[angles, wy[s]]).apply(np.array(medial))
        dirs |= {f"upper_arm_{s}": u, f"forearm_{s}": f, f"thumb_{s}": thumb}
    got = nao_angles_from_positions(
        to_kinect(skeleton_b(n, **dirs), 0.4), wrist_yaw=True, clamp=False
    )
    assert_allclose(got["LWristYaw"], wy["L"], atol=TOL)
    assert_allclose(got["RWristYaw"], wy["R"], atol=TOL)


def test_foot_mode_ankle_pitch_relative_to_first_frames() -> None:
    n = 14
    ap = np.r_[np.zeros(10), 0.3, -0.2, 0.1, 0.25]
    zeros = np.zeros(n)
    hp = np.r_[np.zeros(10), -0.3, 0.1, -0.5, 0.0]
    kp = np.r_[np.zeros(10), 0.6, 0.2, 0.9, 0.4]
    dirs = {}
    for s in "LR":
        dirs |= dict(zip((f"thigh_{s}", f"shank_{s}", f"foot_{s}"),
                         leg_directions(zeros, zeros, hp, kp, s, ap), strict=True))  # fmt: skip
    k = to_kinect(skeleton_b(n, **dirs))
    got = nao_angles_from_positions(k, ankle_mode="foot", clamp=False)
    assert_allclose(got["LAnklePitch"], ap, atol=TOL)
    assert_allclose(got["RAnklePitch"], ap, atol=TOL)
    flat = nao_angles_from_positions(k, clamp=False)
    assert_allclose(flat["LAnklePitch"], -(hp + kp), atol=TOL)
    # An explicit AP0 of 0 gives the raw angle: the Kinect foot vector points ~22° down.
    raw = nao_angles_from_positions(
        k, ankle_mode="foot", clamp=False, ankle_pitch_offset=(0.0, 0.0)
    )
    assert_allclose(raw["LAnklePitch"], ap + np.arctan2(0.38, 0.92), atol=TOL)


def test_singular_shoulder_pitch_and_elbow_yaw_hold_the_previous_frame() -> None:
    # frame 0 lateral (hold → 0), frame 1 bent forward arm, frames 2–3 lateral straight arm.
    up = np.array([[0, 1, 0], [np.cos(0.5), 0, -np.sin(0.5)], [0, 1, 0], [0.02, 1, 0.03]])
    fore = np.array([[0, 1, 0], [0, 0, -1.0], [0, 1, 0], [0.02, 1, 0.03]])
    k = to_kinect(skeleton_b(4, upper_arm_L=up, forearm_L=fore))
    got = nao_angles_from_positions(k, clamp=False)
    sp1 = 0.5
    assert_allclose(got["LShoulderPitch"], [0.0, sp1, sp1, sp1], atol=TOL)
    ey = got["LElbowYaw"].to_numpy()
    assert ey[0] == 0.0
    assert abs(ey[1]) > 0.1
    assert_allclose(ey[2:], ey[1], atol=TOL)


def test_invalid_joints_give_nan_for_the_angles_that_need_them() -> None:
    n = 5
    k = to_kinect(skeleton_b(n))
    valid = np.ones((n, 25), dtype=bool)
    valid[2, JOINT_INDEX["WristRight"]] = False
    valid[3, JOINT_INDEX["HipLeft"]] = False
    arr = nao_angle_array(k, valid)
    missing = {NAO_JOINTS[j] for j in np.flatnonzero(np.isnan(arr[2]))}
    assert missing == {"RElbowYaw", "RElbowRoll"}
    missing = {NAO_JOINTS[j] for j in np.flatnonzero(np.isnan(arr[3]))}
    needs_hip_left = {j for j, need in input_joints().items() if "HipLeft" in need}
    assert missing == needs_hip_left
    assert "LHipRoll" in missing and "RHipRoll" in missing  # the pelvis frame needs both hips
    assert np.isfinite(arr[[0, 1, 4]]).all()


def test_kinect_v1_neck_equal_to_spine_shoulder_still_gives_head_pitch() -> None:
    pose = skeleton_b(head=(np.sin(0.2), 0, np.cos(0.2)))
    pose[:, JOINT_INDEX["Neck"]] = pose[:, JOINT_INDEX["SpineShoulder"]]
    got = nao_angles_from_positions(to_kinect(pose), clamp=False)
    head = pose[0, JOINT_INDEX["Head"]] - pose[0, JOINT_INDEX["Neck"]]
    assert_allclose(got["HeadPitch"], np.arctan2(head[0], head[2]), atol=TOL)


def test_clamp_flag_and_limits() -> None:
    pose = skeleton_b(upper_arm_L=(0, 1, 0), forearm_L=(0, 1, 0))
    k = to_kinect(pose)
    raw = nao_angles_from_positions(k, clamp=False)
    clamped = nao_angles_from_positions(k)
    assert raw["LShoulderRoll"].iloc[0] == pytest.approx(np.pi / 2, abs=TOL)
    assert clamped["LShoulderRoll"].iloc[0] == pytest.approx(1.3265, abs=1e-12)  # NAO_V5_LIMITS
    assert list(clamped.columns) == list(NAO_JOINTS)


def test_bad_mode_is_rejected() -> None:
    with pytest.raises(ValueError, match="hip_yaw_pitch"):
        nao_angle_array(np.zeros((1, 25, 3)), hip_yaw_pitch="guess")


def test_pelvis_up_auto_detects_kinect_v1_input() -> None:
    from pipeline.preprocess.frames import detect_pelvis_up
    from pipeline.preprocess.similarity import imitation_scores

    pose = skeleton_b(3)
    assert detect_pelvis_up(to_kinect(pose)) == "SpineMid"
    # Kinect v1 after ingest: Neck ≡ SpineShoulder; Spine (→ SpineMid) low and behind the trunk.
    pose[:, JOINT_INDEX["Neck"]] = pose[:, JOINT_INDEX["SpineShoulder"]]
    pose[:, JOINT_INDEX["SpineMid"]] = 0.075 * np.array([-np.sin(0.61), 0.0, np.cos(0.61)])
    k = to_kinect(pose, 0.3)
    assert detect_pelvis_up(k) == "SpineShoulder"
    auto = nao_angles_from_positions(k, clamp=False)
    assert_allclose(auto[["LHipPitch", "RHipPitch"]], 0.0, atol=TOL)
    spine_mid = nao_angles_from_positions(k, clamp=False, pelvis_up="SpineMid")
    assert_allclose(spine_mid["LHipPitch"], 0.61, atol=TOL)
    assert_allclose(imitation_scores(k, auto)["wbf"], 1.0, atol=1e-7)
