"""Robot envelope of the planned balance: commanded torso tilt and height (issue 10)."""

from __future__ import annotations

import numpy as np

from pipeline.joints import NAO_JOINTS
from pipeline.robot import robot_model
from pipeline.robot.envelope import envelope_scale, scale_legs, stand_height, torso_pose
from pipeline.robot.planned import PlannedOptions, plan_balance
from pipeline.robot.posture import stand_init_vector
from pipeline.robot.support import DOUBLE
from tests.robot.conftest import motion

MODEL = robot_model()
J = {n: i for i, n in enumerate(NAO_JOINTS)}


def test_torso_pose_standinit_and_bow() -> None:
    stand = stand_init_vector()[None]
    tilt, h = torso_pose(stand, np.array([DOUBLE]), MODEL)
    assert tilt[0] < 7.0  # StandInit: hip + knee + ankle pitch = -0.1 rad, 5.7 deg forward
    assert abs(h[0] - stand_height(MODEL)) < 1e-12 and 0.25 < h[0] < 0.35
    bow = stand.copy()
    bow[0, [J["LHipPitch"], J["RHipPitch"]]] = -1.0  # hips bent, shanks as StandInit
    tilt_b, h_b = torso_pose(bow, np.array([DOUBLE]), MODEL)
    # pitch joints are parallel: the torso turns by the hip pitch change (0.55 rad)
    assert abs(tilt_b[0] - tilt[0] - np.degrees(1.0 - 0.45)) < 0.5 and h_b[0] < h[0]


def test_envelope_scale_is_one_inside_and_smooth_outside() -> None:
    t = np.arange(90) / 30.0
    g = np.zeros(90, dtype=int)
    ones = envelope_scale(np.full(90, 10.0), np.full(90, 0.3), 0.32, t, g, 30.0, 0.72, 1.0)
    assert np.all(ones == 1.0)
    tilt = 10.0 + 50.0 * np.sin(np.pi * t / t[-1]) ** 2  # peaks at 60 deg
    a = envelope_scale(tilt, np.full(90, 0.3), 0.32, t, g, 30.0, 0.72, 1.0)
    assert abs(a.min() - 0.5) < 1e-3 and a.max() <= 1.0  # 30 / 60 at the peak
    assert np.abs(np.diff(a)).max() < 0.05  # no step in the reduction


def test_scale_legs_keeps_arms() -> None:
    q = np.random.default_rng(0).uniform(-0.5, 0.5, (4, 24))
    out = scale_legs(q, np.zeros(4))
    stand = stand_init_vector()
    assert np.allclose(out[:, J["LHipPitch"]], stand[J["LHipPitch"]])
    assert np.allclose(out[:, J["LShoulderPitch"]], q[:, J["LShoulderPitch"]])


def test_planned_deep_bow_is_kept_inside_the_envelope() -> None:
    df = motion(60, LHipPitch=-1.4, RHipPitch=-1.4)  # a deep bow: torso ~ 70 deg forward
    q = df[list(NAO_JOINTS)].to_numpy()
    phase = np.zeros(60, dtype=np.int8)
    t, g = df["time_s"].to_numpy(), np.zeros(60, dtype=int)
    off = plan_balance(q, phase, t, g, MODEL, PlannedOptions(envelope=False))
    on = plan_balance(q, phase, t, g, MODEL, PlannedOptions(envelope_max_tilt_deg=30.0))
    tilt_off = torso_pose(off.q, off.phase, MODEL)[0].max()
    tilt_on, h_on = torso_pose(on.q, on.phase, MODEL)
    assert tilt_off > 40.0
    assert tilt_on.max() < 33.0  # within 3 deg of the envelope after the refinements
    assert h_on.min() > 0.6 * stand_height(MODEL)
    assert on.envelope_scale.min() < 1.0 and np.all(off.envelope_scale == 1.0)
    assert np.abs(on.com_error_m).max() < 2e-3  # the balance still holds on the scaled pose
