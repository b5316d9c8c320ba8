"""Rotations, minimum-jerk profiles, anthropometry and the body model."""

from __future__ import annotations

import numpy as np
import pytest
from numpy.testing import assert_allclose

from pipeline.joints import JOINT_INDEX as J
from pipeline.synth.anthropometry import DRILLIS_CONTINI, body_dimensions, sample_body_dimensions
from pipeline.synth.body_model import (
    COM_WEIGHTS,
    Stance,
    leg_positions,
    pelvis_rotation,
    skeleton_positions,
    standing_hip_height,
)
from pipeline.synth.channels import CH, N_CHANNELS
from pipeline.synth.profiles import keyframe_trajectory, minimum_jerk
from pipeline.synth.rotations import apply, matrix_from_axis_angle, rot_x, rot_y, rot_z
from tests.synth.helpers import clean, joint


def test_rotations_are_proper_and_match_rodrigues() -> None:
    rng = np.random.default_rng(0)
    a = rng.uniform(-3, 3, 50)
    for rot, axis in ((rot_x, [1, 0, 0]), (rot_y, [0, 1, 0]), (rot_z, [0, 0, 1])):
        r = rot(a)
        assert_allclose(r @ np.swapaxes(r, 1, 2), np.broadcast_to(np.eye(3), r.shape), atol=1e-12)
        assert_allclose(np.linalg.det(r), 1.0)
        assert_allclose(matrix_from_axis_angle(np.tile(axis, (50, 1)), a), r, atol=1e-12)
    assert_allclose(apply(rot_y(np.pi / 2), [0.0, 0.0, 1.0]), [1.0, 0.0, 0.0], atol=1e-12)
    assert_allclose(apply(rot_z(np.pi / 2), [1.0, 0.0, 0.0]), [0.0, 1.0, 0.0], atol=1e-12)


def test_minimum_jerk_profile() -> None:
    tau = np.linspace(0, 1, 1001)
    s = minimum_jerk(tau)
    assert s[0] == 0 and s[-1] == 1 and s[500] == pytest.approx(0.5)
    v = np.gradient(s, tau)
    assert abs(v[0]) < 1e-3 and abs(v[-1]) < 1e-3
    assert v.max() == pytest.approx(1.875, rel=1e-3)  # peak speed of the quintic
    assert np.all(np.diff(s) >= 0)


def test_keyframe_trajectory_hits_keyframes_and_respects_delays() -> None:
    times = np.array([0.0, 1.0, 3.0])
    values = np.array([[0.0, 10.0], [1.0, 10.0], [-1.0, 0.0]])
    t = np.array([-1.0, 0.0, 0.5, 1.0, 2.0, 3.0, 9.0])
    out = keyframe_trajectory(times, values, t)
    assert_allclose(out[:, 0], [0.0, 0.0, 0.5, 1.0, 0.0, -1.0, -1.0])
    assert_allclose(out[:, 1], [10, 10, 10, 10, 5, 0, 0])
    delayed = keyframe_trajectory(times, values, t + 0.25, delays=np.array([0.25, 0.0]))
    assert_allclose(delayed[:, 0], out[:, 0])


def test_segment_lengths_follow_drillis_contini() -> None:
    d = body_dimensions(1.80)
    assert d.thigh == pytest.approx((0.530 - 0.285) * 1.80)
    assert d.shank == pytest.approx((0.285 - 0.039) * 1.80)
    assert d.upper_arm == pytest.approx(DRILLIS_CONTINI["upper_arm"] * 1.80)
    assert d.forearm == pytest.approx(DRILLIS_CONTINI["forearm"] * 1.80)
    assert 0.30 < d.shoulder_spacing < 0.42 and 0.14 < d.hip_spacing < 0.22
    rng = np.random.default_rng(1)
    many = [sample_body_dimensions(rng) for _ in range(300)]
    statures = np.array([m.stature for m in many])
    assert statures.min() >= 1.50 and statures.max() <= 1.95 and statures.std() > 0.1
    ratio = np.array([m.upper_arm / m.stature for m in many]) / DRILLIS_CONTINI["upper_arm"]
    assert 0.02 < ratio.std() < 0.04


def _stance(d) -> Stance:
    half = 0.5 * d.hip_spacing + 0.02
    return Stance(
        np.array([0.0, half, d.ankle_height]), np.array([0.0, -half, d.ankle_height]),
        0.15, 0.1, np.deg2rad(4.0), 0.045,
    )  # fmt: skip


def test_rest_skeleton_heights_are_anatomical() -> None:
    d = body_dimensions(1.75)
    st = _stance(d)
    ch = np.zeros((1, N_CHANNELS))
    ch[0, CH["L_sh_plane"]] = ch[0, CH["R_sh_plane"]] = np.pi / 2
    pelvis = np.array([[0.0, 0.0, standing_hip_height(d, st)]])
    p, heels = skeleton_positions(d, st, ch, pelvis)
    h = 1.75
    assert p[0, J["ShoulderLeft"], 2] / h == pytest.approx(0.818, abs=0.01)
    assert p[0, J["Head"], 2] / h == pytest.approx(0.935, abs=0.01)
    assert p[0, J["KneeLeft"], 2] / h == pytest.approx(0.285, abs=0.01)
    assert p[0, J["HipLeft"], 2] / h == pytest.approx(0.530, abs=0.01)
    for side, s in (("Left", 1), ("Right", -1)):
        assert s * (p[0, J[f"Shoulder{side}"], 1]) > 0  # labels anatomical: left at +y
        foot, ankle = p[0, J[f"Foot{side}"]], p[0, J[f"Ankle{side}"]]
        assert (
            foot[0] > ankle[0] + 0.08 and 0 < foot[2] < ankle[2]
        )  # Foot in front of and below the ankle
        tip, hand, wrist = (p[0, J[f"{j}{side}"]] for j in ("HandTip", "Hand", "Wrist"))
        assert tip[2] < hand[2] < wrist[2]  # hanging hands
        assert np.linalg.norm(p[0, J[f"Thumb{side}"]] - hand) < 0.08
    assert heels[0, :, 2].min() >= 0
    assert COM_WEIGHTS.sum() == pytest.approx(1.0)


def test_planted_leg_inverse_kinematics_is_exact() -> None:
    """Zero leg changes keep the foot exactly on its spot; FK of the recovered angles agrees."""
    rng = np.random.default_rng(3)
    d = body_dimensions(1.7)
    st = _stance(d)
    n = 40
    ch = np.zeros((n, N_CHANNELS))
    ch[:, CH["pelvis_pitch"]] = rng.uniform(-0.2, 0.9, n)
    ch[:, CH["pelvis_roll"]] = rng.uniform(-0.15, 0.15, n)
    ch[:, CH["pelvis_yaw"]] = rng.uniform(-0.2, 0.2, n)
    r = pelvis_rotation(ch)
    pelvis = np.array([0.0, 0.0, 0.75]) + rng.uniform(-0.1, 0.1, (n, 3))
    for side, s in (("L", 1), ("R", -1)):
        hip = pelvis + s * 0.5 * d.hip_spacing * r[:, :, 1]
        knee, ankle, foot, heel = leg_positions(d, side, r, hip, st, np.zeros((n, 5)))
        assert_allclose(ankle, np.broadcast_to(st.ankle(side), ankle.shape), atol=1e-12)
        assert_allclose(np.linalg.norm(knee - hip, axis=1), d.thigh)
        tiny = leg_positions(d, side, r, hip, st, np.full((n, 5), 1e-13))
        for a, b in zip((knee, ankle, foot, heel), tiny, strict=True):
            assert_allclose(a, b, atol=1e-9)


def test_swing_leg_changes_move_the_foot_as_named() -> None:
    d = body_dimensions(1.7)
    st = _stance(d)
    r = pelvis_rotation(np.zeros((1, N_CHANNELS)))
    hip = np.array([[0.0, 0.5 * d.hip_spacing, standing_hip_height(d, st)]])
    base = leg_positions(d, "L", r, hip, st, np.zeros((1, 5)))[1][0]
    abducted = leg_positions(d, "L", r, hip, st, np.array([[0.0, 0.4, 0.0, 0.0, 0.0]]))[1][0]
    flexed = leg_positions(d, "L", r, hip, st, np.array([[0.6, 0.0, 0.0, 0.0, 0.0]]))[1][0]
    knee_bent = leg_positions(d, "L", r, hip, st, np.array([[0.0, 0.0, 0.0, 0.8, 0.0]]))[1][0]
    assert abducted[1] > base[1] + 0.2 and abducted[2] > base[2]
    assert flexed[0] > base[0] + 0.3 and flexed[2] > base[2]
    assert knee_bent[0] < base[0] - 0.2 and knee_bent[2] > base[2]
    right = leg_positions(d, "R", r, hip * [1, -1, 1], st, np.array([[0.0, 0.4, 0.0, 0.0, 0.0]]))[
        1
    ][0]
    assert right[1] < -0.5 * d.hip_spacing - 0.2


def test_joint_positions_are_continuous_in_time() -> None:
    sim = clean("left_knee_raise", 2, 1)
    step = np.linalg.norm(np.diff(sim.body.positions, axis=0), axis=-1)
    assert step.max() < 0.12  # < 3.6 m/s at 30 Hz
    assert joint(sim, "Head")[:, 2].min() > 0.8 * sim.subject.dims.stature
