"""The paper's planar models (eqs. 3-18): signs checked against the full FK geometry."""

from __future__ import annotations

import numpy as np
from numpy.testing import assert_allclose

from pipeline.joints import NAO_JOINTS
from pipeline.robot import com_in_sole_frame, robot_model, whole_body_com
from pipeline.robot.planar import (
    ankle_pitch_for_balance,
    ankle_roll_for_balance,
    frontal_com_offset,
    frontal_model,
    hip_pitch_for_balance,
    hip_roll_for_balance,
    knee_pitch_for_balance,
    sagittal_com_offset,
    sagittal_model,
    solve_sinusoid,
)

J = {n: i for i, n in enumerate(NAO_JOINTS)}
MODEL = robot_model()


def _leg_pose(rng, n, side="L", upright=False):
    q = np.zeros((n, 24))
    q[:, J[f"{side}HipPitch"]] = rng.uniform(-1.2, 0.4, n)
    q[:, J[f"{side}KneePitch"]] = rng.uniform(0.0, 2.0, n)
    q[:, J[f"{side}AnklePitch"]] = rng.uniform(-1.1, 0.9, n)
    if upright:  # torso upright in pitch: α + k + h = 0
        q[:, J[f"{side}HipPitch"]] = -(q[:, J[f"{side}AnklePitch"]] + q[:, J[f"{side}KneePitch"]])
    # arms and the other leg anywhere (they only move the CoM)
    for name in (
        "LShoulderPitch",
        "RShoulderRoll",
        "HeadYaw",
        "RHipPitch" if side == "L" else "LHipPitch",
    ):
        q[:, J[name]] = rng.uniform(-0.5, 0.5, n)
    return q


def test_realz_is_the_forward_com_offset_from_the_stance_ankle() -> None:
    """Eq. (7) with the Fig. 2 signs = x of the FK CoM in the stance sole frame (pure pitch)."""
    rng = np.random.default_rng(0)
    for side, foot in (("L", "left"), ("R", "right")):
        q = _leg_pose(rng, 200, side)
        sag = sagittal_model(whole_body_com(q), MODEL)
        x = sagittal_com_offset(q[:, J[f"{side}AnklePitch"]], q[:, J[f"{side}KneePitch"]],
                                q[:, J[f"{side}HipPitch"]], sag)  # fmt: skip
        assert_allclose(x, com_in_sole_frame(q, foot)[:, 0], atol=1e-12)


def test_realy_is_the_lateral_com_offset_from_the_stance_ankle() -> None:
    """Eq. (15) as resolved = y of the FK CoM in the stance sole frame (torso upright in pitch)."""
    rng = np.random.default_rng(1)
    for side, foot in (("L", "left"), ("R", "right")):
        q = _leg_pose(rng, 200, side, upright=True)
        q[:, J[f"{side}AnkleRoll"]] = rng.uniform(-0.3, 0.3, 200)
        q[:, J[f"{side}HipRoll"]] = rng.uniform(-0.3, 0.3, 200)
        fr = frontal_model(
            whole_body_com(q),
            side,
            q[:, J[f"{side}AnklePitch"]],
            q[:, J[f"{side}KneePitch"]],
            MODEL,
        )
        y = frontal_com_offset(q[:, J[f"{side}AnkleRoll"]], q[:, J[f"{side}HipRoll"]], fr)
        assert_allclose(y, com_in_sole_frame(q, foot)[:, 1], atol=1e-12)


def test_pitch_solutions_zero_realz() -> None:
    rng = np.random.default_rng(2)
    n = 500
    com = np.column_stack([rng.uniform(-0.03, 0.05, n), np.zeros(n), rng.uniform(-0.06, 0.0, n)])
    sag = sagittal_model(com, MODEL)
    h, k = rng.uniform(-1.2, 0.3, n), rng.uniform(0, 2, n)
    a = ankle_pitch_for_balance(h, k, sag)
    assert_allclose(sagittal_com_offset(a, k, h, sag), 0, atol=1e-12)
    # the CoM is above the ankle (Img(ACoM) > 0), not below it (the other root of tan)
    height = (sag.l1 * np.cos(a) + sag.l2 * np.cos(a + k) + sag.l3 * np.cos(a + k + h)
              + sag.l4 * np.cos(a + k + h + sag.t_p))  # fmt: skip
    assert (height > 0).all()
    lo, hi = -0.09, 2.11
    k2 = knee_pitch_for_balance(a + 0.05, h, k, lo, hi, sag)
    ok = np.abs(sagittal_com_offset(a + 0.05, k2, h, sag)) < 1e-9
    assert ok.mean() > 0.5 and ((k2 >= lo) & (k2 <= hi)).all()
    hlo, hhi = -1.535889, 0.484090
    h2 = hip_pitch_for_balance(a + 0.05, k, h, hlo, hhi, sag)
    ok = np.abs(sagittal_com_offset(a + 0.05, k, h2, sag)) < 1e-9
    assert ok.mean() > 0.5 and ((h2 >= hlo) & (h2 <= hhi)).all()


def test_roll_solutions_zero_realy() -> None:
    rng = np.random.default_rng(3)
    n = 500
    com = np.column_stack(
        [rng.uniform(-0.01, 0.04, n), rng.uniform(-0.02, 0.02, n), rng.uniform(-0.06, 0.0, n)]
    )
    for side in "LR":
        fr = frontal_model(com, side, rng.uniform(-0.6, 0.3, n), rng.uniform(0, 1.2, n), MODEL)
        h = rng.uniform(-0.3, 0.3, n)
        a = ankle_roll_for_balance(h, fr)
        assert_allclose(frontal_com_offset(a, h, fr), 0, atol=1e-12)
        # standing on the left foot the body leans left (positive ankle roll), and mirrored
        assert (np.sign(a) == (1 if side == "L" else -1))[np.abs(h) < 0.05].all()
        h2 = hip_roll_for_balance(a * 0.7, h, -0.79, 0.79, fr)
        ok = np.abs(frontal_com_offset(a * 0.7, h2, fr)) < 1e-9
        assert ok.mean() > 0.9 and (np.abs(h2) <= 0.79).all()


def test_solve_sinusoid_roots_limits_and_degenerate_cases() -> None:
    rng = np.random.default_rng(4)
    A, B = rng.normal(size=1000), rng.normal(size=1000)
    x_true = rng.uniform(-1, 1, 1000)
    C = A * np.sin(x_true) + B * np.cos(x_true)
    x = solve_sinusoid(A, B, C, x_true + rng.uniform(-0.1, 0.1, 1000), -1.0, 1.0)
    assert_allclose(A * np.sin(x) + B * np.cos(x), C, atol=1e-9)
    assert ((x >= -1) & (x <= 1)).all()
    # no exact root: the extremum (clipped to the limits); R = 0: finite
    x = solve_sinusoid(np.array([1.0, 0.0]), np.array([0.0, 0.0]), np.array([2.0, 1.0]),
                       np.array([0.0, 0.3]), np.array([-3.0, -1.0]), np.array([3.0, 1.0]))  # fmt: skip
    assert_allclose(x[0], np.pi / 2)
    assert np.isfinite(x).all() and -1 <= x[1] <= 1
