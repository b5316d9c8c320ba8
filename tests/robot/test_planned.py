"""Planned balance: CoM plan, leg IK, ZMP, and the one balance entry point (contract C2)."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from pipeline.config import BalanceSettings
from pipeline.errors import ConfigError
from pipeline.joints import NAO_JOINTS, NAO_V5_LIMITS, NAO_V5_VELOCITY_LIMITS
from pipeline.robot import REPORT_CORE_COLUMNS, balance_trajectory, robot_model, stability_summary
from pipeline.robot.com_plan import (
    clamp_into_polygon,
    inset_polygon,
    min_jerk,
    nominal_stance,
    phases_from_contacts,
    planned_phases,
    transfer_weights,
)
from pipeline.robot.kinematics import sole_transforms_matrix
from pipeline.robot.support import (
    DOUBLE,
    LEFT,
    RIGHT,
    relative_transform,
    signed_distance_to_polygon,
)
from pipeline.robot.zmp import cart_table_zmp
from tests.robot.conftest import motion, synthetic_frames

MODEL = robot_model()
VMAX = np.array([NAO_V5_VELOCITY_LIMITS[j] for j in NAO_JOINTS])
SINGLE = ("left_leg_side", "right_leg_side", "left_knee_raise", "arms_side_left_leg_side")
DOUBLE_MOTIONS = ("squat", "bow", "arms_front_raise")


@pytest.fixture(scope="module")
def corpus() -> pd.DataFrame:
    """Clean synthetic recordings (2 subjects) with ground-truth contacts, all in one table."""
    frames = [
        synthetic_frames(m, subject=s)
        for m in SINGLE + DOUBLE_MOTIONS
        for s in (1, 2)
    ]  # fmt: skip
    return pd.concat(frames, ignore_index=True)


@pytest.fixture(scope="module")
def planned(corpus):
    return balance_trajectory(corpus)


def test_min_jerk_and_polygon_helpers() -> None:
    x = np.linspace(-0.5, 1.5, 41)
    s = min_jerk(x)
    assert s[0] == 0 and s[-1] == 1 and np.all(np.diff(s) >= 0)
    square = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]])
    inner = inset_polygon(square, 0.1)
    assert np.allclose(np.sort(inner[:, 0]), [0.1, 0.1, 0.9, 0.9])
    pts = clamp_into_polygon(np.array([[0.5, 0.5], [2.0, 0.5], [-1.0, -1.0]]), square)
    assert np.allclose(pts, [[0.5, 0.5], [1.0, 0.5], [0.0, 0.0]])
    assert len(inset_polygon(square, 0.6)) == 0


def test_phases_from_contacts_and_planning_rules() -> None:
    left = np.array([1, 1, 1, 0, 0, 1, 1, 1, 1, 1], dtype=bool)
    right = np.array([1, 0, 0, 0, 1, 1, 1, 1, 0, 1], dtype=bool)
    phase, flight = phases_from_contacts(left, right)
    assert phase.tolist() == [0, 1, 1, 0, 2, 0, 0, 0, 1, 0]
    assert flight.tolist() == [False, False, False, True] + [False] * 6
    t = np.arange(10) / 10.0
    groups = np.zeros(10, dtype=int)
    out = planned_phases(phase, t, groups, min_single_s=0.15, min_lead_s=0.0, min_switch_s=0.0)
    assert out.tolist() == [0, 1, 1, 0, 0, 0, 0, 0, 0, 0]  # one-frame lifts keep the foot down
    out = planned_phases(phase, t, groups, min_single_s=0.0, min_lead_s=0.25, min_switch_s=0.0)
    assert out[:3].tolist() == [0, 0, 0] and out[8] == 0


def test_transfer_weights_reach_the_stance_foot_before_lift_off() -> None:
    t = np.arange(60) / 30.0
    phase = np.zeros(60, dtype=np.int8)
    phase[25:40] = LEFT
    w, side = transfer_weights(phase, t, np.zeros(60, dtype=int), transfer_s=0.5)
    assert np.all(w[25:40] == 1) and np.all(side[25:40] == LEFT)
    assert w[24] > 0.99 and w[10] == 0 and w[55] == 0
    assert np.all(np.diff(w[:26]) >= -1e-12) and np.all(np.diff(w[39:]) <= 1e-12)
    assert np.max(np.abs(np.diff(w))) < 0.15  # smooth: no jump


def test_cart_table_zmp_of_a_constant_acceleration() -> None:
    t = np.arange(31) / 30.0
    com = np.column_stack([0.5 * 2.0 * t**2, np.zeros(31), np.full(31, 0.3)])
    zmp = cart_table_zmp(com, t, np.zeros(31, dtype=int))
    assert np.allclose(zmp[2:-2, 0], com[2:-2, 0] - 0.3 / 9.81 * 2.0)


def _per_recording(corpus, report):
    for rid, g in report.groupby(corpus["recording_id"].to_numpy(), sort=False):
        yield rid, corpus.loc[g.index], g


def test_static_com_and_zmp_inside_the_true_polygon(corpus, planned) -> None:
    """Single- and double-support motions: every frame inside, static and dynamic; raw ones are not."""
    _, report = planned
    assert list(report.columns[: len(REPORT_CORE_COLUMNS)]) == list(REPORT_CORE_COLUMNS)
    assert (report["margin_after"] >= 0).all()
    assert (report["zmp_margin_after"] >= 0).all()
    assert report["feasible"].all()
    motions = corpus["motion"].to_numpy()
    for m in SINGLE:
        rep = report[motions == m]
        assert (rep["support"] != "double").mean() > 0.2, m  # the foot is really lifted
        assert (rep["margin_before"] < 0).any(), m  # the raw motion is not balanced
    s = stability_summary(report)
    assert s.fraction_inside_after == 1.0 > s.fraction_inside_before
    assert s.fraction_zmp_inside_after == 1.0


def test_output_is_continuous_and_inside_the_limits(corpus, planned) -> None:
    balanced, _ = planned
    q = balanced[list(NAO_JOINTS)].to_numpy()
    q_in = corpus[list(NAO_JOINTS)].to_numpy(dtype=np.float64)
    rid = corpus["recording_id"].to_numpy()
    same = rid[1:] == rid[:-1]
    dt = np.diff(corpus["time_s"].to_numpy(dtype=np.float64))[same]
    legs = [NAO_JOINTS.index(j) for j in NAO_JOINTS if j[1:4] in ("Hip", "Kne", "Ank")]
    ratio = np.abs(np.diff(q, axis=0))[same][:, legs] / (VMAX[legs] * dt[:, None])
    ratio_in = np.abs(np.diff(q_in, axis=0))[same][:, legs] / (VMAX[legs] * dt[:, None])
    # no step above velocity limit x frame time, except where the human's own motion is
    # faster (the retiming stretches those: tests/library/test_retime.py)
    assert np.all((ratio < 1.0) | (ratio < 1.1 * ratio_in + 0.05))
    assert ratio.max() < max(1.0, 1.1 * ratio_in.max())
    for j, (lo, hi) in NAO_V5_LIMITS.items():
        assert balanced[j].between(lo - 1e-9, hi + 1e-9).all(), j
    assert (balanced["LHipYawPitch"] == balanced["RHipYawPitch"]).all()


def test_feet_stay_put_in_double_support(planned) -> None:
    balanced, report = planned
    dbl = (report["support"] == "double").to_numpy()
    soles = sole_transforms_matrix(balanced[list(NAO_JOINTS)].to_numpy()[dbl], MODEL)
    rel = relative_transform(soles[:, 0], soles[:, 1])
    width = nominal_stance(MODEL).width_m
    assert np.abs(rel[:, :3, 3] - [0.0, -width, 0.0]).max() < 5e-4  # metres
    assert np.abs(rel[:, :3, :3] - np.eye(3)).max() < 5e-3  # both soles flat and parallel
    assert (report.loc[dbl, "feet_error_m"] < 1e-3).all()


def test_swing_foot_stays_above_the_floor(planned) -> None:
    _, report = planned
    single = report["support"] != "double"
    assert (report.loc[single, "swing_clearance_m"] > -0.003).all()  # raised where it would dip


def test_flight_is_planned_as_double_support() -> None:
    df = motion(60, LShoulderRoll=0.8, RShoulderRoll=-0.8)
    df["contact_left"] = True
    df["contact_right"] = True
    df.loc[25:35, ["contact_left", "contact_right"]] = False  # a jump
    balanced, report = balance_trajectory(df)
    assert report.loc[25:35, "flight"].all() and (report["support"] == "double").all()
    assert (report["margin_after"] >= 0).all() and (report["zmp_margin_after"] >= 0).all()


def test_methods_share_the_entry_point_and_the_truth(corpus) -> None:
    one = corpus[corpus["recording_id"] == corpus["recording_id"].iloc[0]]
    _, abtn = balance_trajectory(one, BalanceSettings(method="abtn"))
    _, plan = balance_trajectory(one, BalanceSettings(method="planned"))
    assert set(REPORT_CORE_COLUMNS) <= set(abtn.columns) and set(REPORT_CORE_COLUMNS) <= set(plan.columns)
    assert {"pitch_stage", "abtn_margin_after"} <= set(abtn.columns)
    np.testing.assert_allclose(abtn["margin_before"], plan["margin_before"])  # same truth
    with pytest.raises((ConfigError, ValueError)):
        balance_trajectory(one, BalanceSettings.model_construct(method="magic"))


def test_without_contact_columns_the_feet_rule_is_used() -> None:
    df = motion(40, LHipPitch=-0.3, RHipPitch=-0.3)
    with pytest.warns(UserWarning, match="contact"):
        _, report = balance_trajectory(df)
    assert (report["support"] == "double").all() and (report["margin_after"] >= 0).all()


def test_hip_roll_rule_stays_available(corpus) -> None:
    one = corpus[corpus["motion"] == "left_leg_side"].head(62)
    _, report = balance_trajectory(one, BalanceSettings(support_rule="hip_roll"))
    assert (report["margin_after"] >= 0).all()
    codes = {DOUBLE: "double", LEFT: "left", RIGHT: "right"}
    assert set(report["support"]) <= set(codes.values())
    assert np.isfinite(signed_distance_to_polygon(np.zeros((1, 2)), nominal_stance(MODEL).hull)).all()


def test_a_direct_switch_between_feet_gets_two_transfers_of_double_support() -> None:
    """A lunge/step (left stance straight to right stance) is widened so the CoM crosses
    with both feet down; the ZMP stays inside."""
    t = np.arange(120) / 30.0
    phase = np.zeros(120, dtype=np.int8)
    phase[20:60], phase[60:100] = LEFT, RIGHT
    out = planned_phases(phase, t, np.zeros(120, dtype=int), 0.2, 0.5, 1.2)
    assert (out[42:78] == DOUBLE).all() and (out[25:40] == LEFT).all() and (out[80:95] == RIGHT).all()
    df = motion(120, LShoulderPitch=0.5)
    df["contact_left"] = ~np.isin(np.arange(120), range(60, 100))
    df["contact_right"] = ~np.isin(np.arange(120), range(20, 60))
    _, report = balance_trajectory(df)
    assert (report["zmp_margin_after"] >= 0).all() and (report["margin_after"] >= 0).all()
    assert {"left", "right"} <= set(report["support"])


def test_planned_output_contacts_are_the_plan(corpus, planned) -> None:
    balanced, report = planned
    assert (balanced["contact_left"] == (report["support"] != "right")).all()
    assert (balanced["contact_right"] == (report["support"] != "left")).all()
    assert (balanced["contact_left"] | balanced["contact_right"]).all()  # never flight
