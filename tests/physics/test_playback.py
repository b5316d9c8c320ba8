"""Playback on the simulated NAO: standing holds, a forward lean falls, a lifted foot unloads."""

from __future__ import annotations

import numpy as np
import pytest

from pipeline.config import PhysicsSettings
from pipeline.errors import DataContractError
from pipeline.physics import check_trajectory, metrics, simulate_playback
from tests.physics.conftest import lift_right_foot, stand_trajectory


@pytest.mark.parametrize("stiffness", [50.0, 100.0])
def test_standing_still_five_seconds_does_not_fall(stiffness):
    r = simulate_playback(stand_trajectory(150), stiffness)  # 5 s + 1 s hold
    assert not r.fell and np.isnan(r.fall_time_s)
    assert r.min_height_ratio > 0.95 and r.max_tilt_deg < 5.0
    assert r.slip_mm < 2.0
    assert np.isnan(r.lift_unloaded_fraction) and r.n_lifted == 0
    assert r.time_s[-1] == pytest.approx(150 / 30 - 1 / 30 + 1.0, abs=0.02)
    # both feet carry the weight, the centre of pressure sits under the CoM
    assert r.force_n[-1].sum() == pytest.approx(5.30535 * 9.81, rel=0.02)
    np.testing.assert_allclose(r.cop_xy[-1], r.com_xy[-1], atol=0.005)
    assert r.realtime_factor > 1.0


def test_forward_lean_with_straight_knees_falls():
    df = stand_trajectory(90)
    t = df["time_s"].to_numpy()
    for s in "LR":
        df[f"{s}HipPitch"] = 0.0
        df[f"{s}KneePitch"] = 0.0
        df[f"{s}AnklePitch"] = np.minimum(t / 1.0, 1.0) * 0.75  # ankles pitch the body forward
    r = simulate_playback(df, 100.0)
    assert r.fell and 0.0 < r.fall_time_s < 3.0
    verdict = check_trajectory(df)
    assert not verdict.passed and verdict.reason.startswith("fell at 50")


def test_lifting_a_foot_over_the_stance_foot_unloads_it():
    verdict = check_trajectory(lift_right_foot(0.32))
    assert verdict.passed, verdict.reason
    for r in verdict.runs:
        assert r.n_lifted > 0 and r.lift_unloaded_fraction >= 0.9
    table = verdict.table()
    assert list(table["stiffness_nm_per_rad"]) == [50.0, 100.0, 40.0]  # robust: 0.8 x 50
    assert list(table["variant"]) == ["nominal", "nominal", "robust"]


def test_lifting_a_foot_without_shifting_the_weight_fails():
    verdict = check_trajectory(lift_right_foot(0.0), PhysicsSettings(robust_variant=False))
    assert not verdict.passed


def test_plan_contacts_define_the_lifted_frames():
    df = stand_trajectory(60)
    df["contact_left"] = True
    df["contact_right"] = np.arange(60) < 30  # the plan says: right foot up, but it never lifts
    r = simulate_playback(df, 100.0)
    assert r.n_lifted > 0 and r.lift_unloaded_fraction == pytest.approx(0.0)


def test_bad_time_column_is_refused():
    df = stand_trajectory(10)
    df.loc[5, "time_s"] = 0.0
    with pytest.raises(DataContractError):
        simulate_playback(df, 50.0)


def test_slip_and_lift_metrics_on_hand_made_signals():
    xy = np.zeros((10, 2))
    xy[5:, 0] = np.linspace(0.0, 0.03, 5)
    loaded = np.ones(10, dtype=bool)
    assert metrics.stance_slip_m(xy, loaded) == pytest.approx(0.03)
    loaded[5] = False  # the foot leaves and lands again: displacement counts from touch-down
    assert metrics.stance_slip_m(xy, loaded) == pytest.approx(0.03 - 0.0075)
    lifted = np.zeros((4, 2), dtype=bool)
    lifted[:, 1] = True
    force = np.array([[50.0, 0.0], [50, 0.5], [40, 10], [50, 0]])
    frac, n = metrics.lift_unloaded_fraction(lifted, force, 1.0)
    assert n == 4 and frac == pytest.approx(0.75)
    cop = metrics.centre_of_pressure(
        np.array([[10.0, 30.0], [0.0, 0.0]]),
        np.array([[[0, 0], [1, 1]], [[0, 0], [0, 0]]], float),
        1.0,
    )
    np.testing.assert_allclose(cop[0], [0.75, 0.75])
    assert np.isnan(cop[1]).all()


def test_short_lifts_are_artefacts_not_steps():
    from pipeline.physics.commands import lifted_feet
    from pipeline.robot.model import robot_model

    df = stand_trajectory(60)
    df["contact_left"] = True
    df["contact_right"] = True
    df.loc[10:13, "contact_right"] = False  # 4 frames = 0.13 s
    df.loc[30:44, "contact_right"] = False  # 15 frames = 0.5 s
    t = df["time_s"].to_numpy()
    lifted = lifted_feet(df, np.zeros((60, 24)), robot_model(), 0.02, 0.2, t)
    assert not lifted[:, 0].any()
    assert list(np.flatnonzero(lifted[:, 1])) == list(range(30, 45))


def test_literal_fall_signals_use_the_vertical_and_the_settled_height():
    """The issue's literal criterion: tilt from vertical, height over the settled stand."""
    from pipeline.physics.playback import _OFFSETS, _literal

    width = max(s.stop for s in _OFFSETS.values())
    sens = np.zeros((4, width))
    t_rec = np.array([-0.02, -0.01, 0.5, 1.0])
    sens[:, _OFFSETS["torso_pos"]] = [[0, 0, 0.33], [0, 0, 0.32], [0, 0, 0.25], [0, 0, 0.16]]
    half = np.radians(50.0) / 2  # frame 3: 50 deg about y
    sens[:, _OFFSETS["torso_quat"]] = [[1, 0, 0, 0]] * 3 + [[np.cos(half), 0, np.sin(half), 0]]
    ratio, tilt = _literal(sens, t_rec)
    assert np.allclose(ratio, [0.33 / 0.32, 1.0, 0.25 / 0.32, 0.5])
    assert np.allclose(tilt, [0, 0, 0, 50.0], atol=1e-9)
