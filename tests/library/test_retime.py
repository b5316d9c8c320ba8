"""Retiming: StandInit first, position / velocity / acceleration bounds, time stretching."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from pipeline.config import RetimeSettings, Settings
from pipeline.errors import DataContractError
from pipeline.joints import NAO_JOINTS, NAO_V5_LIMITS, NAO_V5_VELOCITY_LIMITS
from pipeline.library.retime import RETIME_COLUMNS, playable_trajectory, retime_table, smooth_jumps
from pipeline.robot import STAND_INIT, balance_trajectory, robot_model, stand_init_vector
from pipeline.robot.model import ankle_roll_limits

VMAX = np.array([NAO_V5_VELOCITY_LIMITS[j] for j in NAO_JOINTS])
J = {j: i for i, j in enumerate(NAO_JOINTS)}


def frames(n: int = 60, rate: float = 30.0, **waves: tuple[float, float]) -> pd.DataFrame:
    """StandInit-based frames with joints oscillating: name=(amplitude rad, frequency Hz)."""
    t = np.arange(n) / rate
    q = np.tile(stand_init_vector(), (n, 1))
    for name, (amp, freq) in waves.items():
        q[:, J[name]] += amp * np.sin(2 * np.pi * freq * t)
    df = pd.DataFrame(q, columns=list(NAO_JOINTS))
    df.insert(0, "time_s", t + 3.0)  # not starting at 0: the retimed one does
    return df


def check_bounds(traj: pd.DataFrame, settings: RetimeSettings) -> None:
    t = traj["time_s"].to_numpy()
    q = traj[list(NAO_JOINTS)].to_numpy()
    assert t[0] == 0.0 and np.all(np.diff(t) > 0)
    np.testing.assert_array_equal(q[0], stand_init_vector())  # exactly StandInit at t = 0
    for j, (lo, hi) in NAO_V5_LIMITS.items():
        assert np.all(q[:, J[j]] >= lo - 1e-9) and np.all(q[:, J[j]] <= hi + 1e-9), j
    model = robot_model()
    for side in "LR":
        lo, hi = ankle_roll_limits(q[:, J[f"{side}AnklePitch"]], side, model)
        r = q[:, J[f"{side}AnkleRoll"]]
        assert np.all(r >= lo - 1e-6) and np.all(r <= hi + 1e-6)
    dt = np.diff(t)
    v = np.diff(q, axis=0) / dt[:, None]
    assert np.all(np.abs(v) <= settings.velocity_safety * VMAX + 1e-6)
    # the per-frame check: no angle step above the velocity limit x frame time
    assert np.all(np.abs(np.diff(q, axis=0)) <= VMAX * dt[:, None] + 1e-9)
    a = np.diff(v, axis=0) / ((dt[1:] + dt[:-1]) / 2)[:, None]
    from pipeline.library.retime import accel_bounds, retime_settings

    amax = accel_bounds(retime_settings(settings))
    assert np.all(np.abs(a) <= amax + 1e-6)
    legs = [J[j] for j in J if j[1:4] in ("Hip", "Kne", "Ank")]
    assert np.all(np.abs(a[:, legs]) <= settings.accel_limit_rad_s2 + 1e-6)  # legs: the stated bound
    assert (q[:, J["LHipYawPitch"]] == q[:, J["RHipYawPitch"]]).all()


def test_slow_motion_keeps_its_timing() -> None:
    s = RetimeSettings()
    traj, info = playable_trajectory(frames(90, LShoulderPitch=(0.3, 0.5)), s)
    check_bounds(traj, s)
    assert info.stretch_factor == pytest.approx(1.0, abs=0.02)
    assert info.lead_in_s >= s.min_lead_in_s and info.n_jumps_smoothed == 0
    assert info.duration_s == pytest.approx(traj["time_s"].iloc[-1])
    np.testing.assert_allclose(traj[list(NAO_JOINTS)].iloc[-1], stand_init_vector(), atol=1e-9)  # return


def test_fast_motion_is_stretched_within_the_bounds() -> None:
    s = RetimeSettings()
    raw = frames(60, RShoulderPitch=(1.0, 3.0), LKneePitch=(0.3, 2.0))  # ~19 rad/s: 2.3x too fast
    traj, info = playable_trajectory(raw, s)
    check_bounds(traj, s)
    assert info.peak_velocity_ratio_before > 2.0
    assert info.stretch_factor > 2.0 and info.peak_velocity_ratio <= s.velocity_safety + 1e-9
    assert not info.uniform_fallback


def test_a_jump_in_the_path_is_smoothed_first() -> None:
    s = RetimeSettings()
    raw = frames(60)
    raw.loc[30:, "RElbowYaw"] += 1.5  # a branch flip of the mapping
    traj, info = playable_trajectory(raw, s)
    check_bounds(traj, s)
    assert info.n_jumps_smoothed == 1
    q = np.zeros((10, 24))
    q[5:, 0] = 1.0
    out, n = smooth_jumps(q, np.full(9, 1 / 30), VMAX, 2.0, 2)
    assert n == 1 and np.all(np.diff(out[:, 0]) >= 0) and np.abs(np.diff(out[:, 0])).max() < 0.5


def test_settings_hold_end_and_whole_settings_object() -> None:
    s = RetimeSettings(end_pose="hold", end_hold_s=0.2, rate_hz=50.0, velocity_safety=0.5)
    raw = frames(40, HeadYaw=(0.5, 1.0))
    traj, info = playable_trajectory(raw, s)
    check_bounds(traj, s)
    assert info.return_s == 0.0 and info.hold_s == pytest.approx(0.2)
    np.testing.assert_allclose(np.diff(traj["time_s"])[:-1], 1 / 50, atol=1e-9)
    last = raw[list(NAO_JOINTS)].iloc[-1].to_numpy()
    np.testing.assert_allclose(traj[list(NAO_JOINTS)].iloc[-1], last, atol=0.01)  # arms low-passed
    _, info2 = playable_trajectory(raw, Settings(retime=s))
    assert info2.duration_s == pytest.approx(info.duration_s)


def test_arm_jitter_is_low_passed_not_stretched() -> None:
    """Frame-to-frame jitter of an arm joint (the mapping's ElbowYaw) does not slow the motion."""
    s = RetimeSettings()
    raw = frames(90, LShoulderPitch=(0.3, 0.5))
    raw["LElbowYaw"] += np.where(np.arange(90) % 2, 0.03, -0.03)  # 54 rad/s² of jitter
    traj, info = playable_trajectory(raw, s)
    check_bounds(traj, s)
    assert info.stretch_factor < 1.3
    _, raw_info = playable_trajectory(raw, RetimeSettings(smooth_s=0.0))
    assert raw_info.stretch_factor > info.stretch_factor


def test_rejects_bad_input() -> None:
    with pytest.raises(DataContractError):
        playable_trajectory(frames(5).drop(columns=["HeadYaw"]))
    bad = frames(5)
    bad["time_s"] = 1.0
    with pytest.raises(DataContractError):
        playable_trajectory(bad)


def test_planned_balance_output_is_playable_and_keeps_the_stance() -> None:
    """The lead-in and return of a planned trajectory keep both feet in the nominal stance."""
    from pipeline.robot.com_plan import nominal_stance
    from pipeline.robot.kinematics import sole_transforms_matrix
    from pipeline.robot.support import relative_transform
    from tests.robot.conftest import synthetic_frames

    s = RetimeSettings()
    raw = synthetic_frames("right_leg_side")
    balanced, _ = balance_trajectory(raw)
    traj, info = playable_trajectory(balanced, s)
    check_bounds(traj, s)
    n_lead = int(round(info.lead_in_s * s.rate_hz))
    soles = sole_transforms_matrix(traj[list(NAO_JOINTS)].to_numpy()[: n_lead - 1], robot_model())
    rel = relative_transform(soles[:, 0], soles[:, 1])[:, :3, 3]
    assert np.abs(rel - [0.0, -nominal_stance(robot_model()).width_m, 0.0]).max() < 2e-3
    table = retime_table(balanced.assign(recording_id=raw["recording_id"]), s)
    assert list(table.columns) == ["recording_id", *RETIME_COLUMNS] and len(table) == 1
    assert STAND_INIT["LKneePitch"] == pytest.approx(0.70)
