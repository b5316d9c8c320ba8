"""ABTN (paper Algorithms 1 and 2): outcomes on designed motions, checked independently."""

from __future__ import annotations

from dataclasses import replace
from types import MappingProxyType

import numpy as np
import pandas as pd
import pytest
from matplotlib.path import Path as MplPath
from numpy.testing import assert_allclose

from pipeline.config import BalanceSettings
from pipeline.errors import DataContractError
from pipeline.joints import NAO_JOINTS, NAO_V5_LIMITS
from pipeline.robot import (
    REPORT_COLUMNS,
    abtn_balance,
    com_in_sole_frame,
    robot_model,
    sole_outline,
    stability_summary,
)
from pipeline.robot.model import ankle_roll_limits
from tests.robot.conftest import LIMITS_HI, LIMITS_LO, motion, random_angles

MODEL = robot_model()
MOTIONS = {
    "squat": dict(LHipPitch=-0.9, RHipPitch=-0.9, LKneePitch=1.8, RKneePitch=1.8),
    "bow": dict(LHipPitch=-1.2, RHipPitch=-1.2, LKneePitch=0.4, RKneePitch=0.4),
    "abduct_right": dict(RHipRoll=-0.5, LShoulderRoll=1.0, RShoulderRoll=-1.0),
    "abduct_left": dict(LHipRoll=0.5),
    "knee_raise_left": dict(LHipPitch=-1.0, LKneePitch=1.5),
    "knee_raise_right": dict(RHipPitch=-1.0, RKneePitch=1.5, LShoulderPitch=-1.2),
    "pistol_left": dict(LHipPitch=-0.9, LKneePitch=1.8, RHipPitch=-1.3, RKneePitch=0.5),
}
SINGLE = {"abduct_right": "left", "abduct_left": "right", "knee_raise_left": "right",
          "knee_raise_right": "left", "pistol_left": "left"}  # fmt: skip


def _joints(df: pd.DataFrame) -> np.ndarray:
    return df[list(NAO_JOINTS)].to_numpy(dtype=np.float64)


def assert_within_limits(balanced: pd.DataFrame) -> None:
    q = _joints(balanced)
    assert np.isfinite(q).all()
    assert ((q >= LIMITS_LO - 1e-12) & (q <= LIMITS_HI + 1e-12)).all()
    assert_allclose(balanced["LHipYawPitch"], balanced["RHipYawPitch"], atol=0)
    for side in "LR":
        lo, hi = ankle_roll_limits(balanced[f"{side}AnklePitch"].to_numpy(), side, MODEL)
        roll = balanced[f"{side}AnkleRoll"].to_numpy()
        assert ((roll >= lo - 1e-12) & (roll <= hi + 1e-12)).all()


def _inside_by_pinocchio(pinocchio_nao, balanced: pd.DataFrame, foot: str) -> np.ndarray:
    """Independent outcome check: Pinocchio's CoM and sole frame, matplotlib's point-in-polygon."""
    q = _joints(balanced)
    com = pinocchio_nao.com(q)
    sole = "l_sole" if foot == "left" else "r_sole"
    poly = MplPath(sole_outline(foot))
    inside = []
    for qi, ci in zip(q, com, strict=True):
        T = pinocchio_nao.frame(qi, sole)
        local = T[:3, :3].T @ (ci - T[:3, 3])
        inside.append(poly.contains_point(local[:2]))
    return np.array(inside)


@pytest.mark.parametrize("name", sorted(MOTIONS))
def test_designed_motions_end_inside_the_support_polygon(name: str) -> None:
    raw = motion(61, recording_id=name, **MOTIONS[name])
    balanced, report = abtn_balance(raw)
    assert list(report.columns) == list(REPORT_COLUMNS)
    assert list(balanced.columns) == ["recording_id", "frame", "time_s", *NAO_JOINTS]
    assert (balanced.index == raw.index).all() and (report.index == raw.index).all()
    assert (
        (balanced[["recording_id", "frame", "time_s"]] == raw[["recording_id", "frame", "time_s"]])
        .all()
        .all()
    )
    assert_within_limits(balanced)
    # no unflagged frame outside the polygon; few infeasible frames for these motions
    assert not (report["feasible"] & (report["margin_after"] < 0)).any()
    assert (~report["feasible"]).mean() <= 0.05
    assert (report["margin_after"] >= 0).all()
    if name in SINGLE:
        stance = SINGLE[name]
        single = report["support"] == stance
        assert single.sum() >= 10 and set(report["support"]) <= {"double", stance}
        assert (report.loc[single, "margin_before"] < 0).any()  # the raw pose would fall
        assert (report.loc[single, "roll_stage"] != "none").all()
    if name == "bow":
        assert (report["margin_before"] < 0).any() and (report["support"] == "double").all()


@pytest.mark.parametrize("name", ["abduct_right", "knee_raise_left", "pistol_left"])
def test_single_support_outcome_by_pinocchio(pinocchio_nao, name: str) -> None:
    raw = motion(31, **MOTIONS[name])
    balanced, report = abtn_balance(raw)
    stance = SINGLE[name]
    m = (report["support"] == stance).to_numpy()
    assert _inside_by_pinocchio(pinocchio_nao, balanced[m], stance).all()
    assert not _inside_by_pinocchio(pinocchio_nao, raw[m], stance).all()


def test_roll_control_leans_over_the_stance_foot_and_leaves_the_swing_leg_alone() -> None:
    raw = motion(41, **MOTIONS["knee_raise_left"])
    balanced, report = abtn_balance(raw)
    single = (report["support"] == "right").to_numpy()
    # standing on the right foot: the body leans right, RAnkleRoll < 0 (mirror of eq. 17)
    assert (balanced.loc[single, "RAnkleRoll"] < -0.1).all()
    for joint in ("LHipRoll", "LHipPitch", "LKneePitch", "LAnklePitch", "LAnkleRoll"):
        assert_allclose(
            balanced.loc[single, joint], raw.loc[single, joint], atol=1e-12, err_msg=joint
        )
        assert_allclose(report.loc[single, f"delta_{joint}"], 0, atol=1e-12)
    assert report.loc[single, "changed"].str.contains("RAnkleRoll").all()
    # the lifted foot stays off the ground
    assert (report.loc[single, "swing_clearance_m"] > 0.01).all()


def test_double_support_keeps_both_soles_parallel() -> None:
    raw = motion(31, **MOTIONS["bow"])
    balanced, report = abtn_balance(raw)
    from pipeline.robot import sole_transforms

    soles = sole_transforms(balanced)
    assert_allclose(soles[:, 0, :3, :3], soles[:, 1, :3, :3], atol=1e-9)
    assert_allclose(report["delta_LAnklePitch"], report["delta_RAnklePitch"], atol=1e-12)
    assert (report["pitch_stage"] == "ankle").all()


def test_knee_and_hip_stages_when_the_ankle_cannot_balance() -> None:
    """Algorithm 1: with the ankle pitch limited, the knee (eq. 11), then the hip (eq. 13)."""
    lim = dict(NAO_V5_LIMITS)
    for side in "LR":
        lim[f"{side}AnklePitch"] = (-0.05, 0.05)
    raw = motion(31, **MOTIONS["squat"])
    _, report = abtn_balance(raw, model=replace(MODEL, limits=MappingProxyType(lim)))
    assert set(report["pitch_stage"]) == {"ankle", "knee"}
    assert (report["margin_after"] >= 0).all()
    for side in "LR":
        lim[f"{side}KneePitch"] = (1.2, 2.11)
    tight = replace(MODEL, limits=MappingProxyType(lim))
    raw = motion(31, **MOTIONS["bow"])
    balanced, report = abtn_balance(raw, model=tight)
    assert {"knee", "hip"} <= set(report["pitch_stage"])
    assert (report["margin_after"] >= 0).all() and report["feasible"].all()
    # the stage that "succeeded" really has RealZ = CoM x over the ankles in [-3, 9] cm
    x = com_in_sole_frame(balanced, "left", tight)[:, 0]
    ok = report["pitch_stage"].isin(["knee", "hip"]).to_numpy()
    assert ((x[ok] > -0.03 - 0.005) & (x[ok] < 0.09 + 0.005)).all()


def test_infeasible_frames_hold_the_last_balanced_pose_within_a_recording() -> None:
    # a margin no single-support pose can reach: the one-leg frames are infeasible
    settings = BalanceSettings(margin_m=0.046)
    a = motion(41, recording_id="a", **MOTIONS["knee_raise_left"])
    b = motion(21, recording_id="b", RHipRoll=-0.5)
    b = b.iloc[5:16].copy()  # starts and ends in single support: no feasible frame
    df = pd.concat([a, b], ignore_index=True)
    balanced, report = abtn_balance(df, settings)
    ra, rb = report[df["recording_id"] == "a"], report[df["recording_id"] == "b"]
    assert (~ra["feasible"]).any() and ra["feasible"].iloc[0]
    assert (ra["held"] == ~ra["feasible"]).all()
    q = _joints(balanced)
    for i in np.flatnonzero((df["recording_id"] == "a") & report["held"]):
        src = report["held_from"].iloc[i]
        assert 0 <= src < i and report["feasible"].iloc[src]
        assert df["recording_id"].iloc[src] == "a"
        assert not report["feasible"].iloc[src + 1 : i + 1].any()
        assert_allclose(q[i], q[src])
    # recording b has no feasible frame: the balanced zero pose, never a pose of "a"
    assert rb["held"].all() and (rb["held_from"] == -1).all()
    zero, _ = abtn_balance(
        pd.DataFrame(np.zeros((1, 24)), columns=list(NAO_JOINTS)), settings
    )
    assert_allclose(q[df["recording_id"] == "b"], np.repeat(_joints(zero), len(rb), axis=0))
    assert (report["margin_after"] >= settings.margin_m).all()
    assert stability_summary(report).n_infeasible == int((~report["feasible"]).sum())


def test_random_configurations_never_fail() -> None:
    rng = np.random.default_rng(0)
    q = random_angles(rng, 3000).astype(np.float32)
    df = pd.DataFrame(q, columns=list(NAO_JOINTS))
    df.insert(0, "recording_id", np.repeat(["x", "y", "z"], 1000))
    balanced, report = abtn_balance(df)
    assert_within_limits(balanced)
    assert not (report["feasible"] & (report["margin_after"] < 0)).any()
    assert (~report["feasible"]).mean() < 0.01
    assert np.isfinite(report.select_dtypes("number").to_numpy(dtype=np.float64)[:, :]).sum() > 0
    numeric = (
        report.drop(columns=["swing_clearance_m"]).select_dtypes("number").to_numpy(np.float64)
    )
    assert np.isfinite(numeric).all()


def test_settings_choices() -> None:
    raw = motion(31, **MOTIONS["knee_raise_left"])
    _, paper = abtn_balance(raw, BalanceSettings(support_rule="hip_roll"))
    assert (paper["support"] == "double").all()  # the paper's rule misses a knee raise
    _, v4 = abtn_balance(raw, BalanceSettings(robot_version="V4"))
    _, v5 = abtn_balance(raw)
    assert not np.allclose(v4["com_z"], v5["com_z"])
    assert (v4["margin_after"] >= 0).all()


def test_empty_and_bad_inputs() -> None:
    empty = motion(5).iloc[:0]
    balanced, report = abtn_balance(empty)
    assert len(balanced) == 0 and list(report.columns) == list(REPORT_COLUMNS)
    assert list(balanced.columns) == ["recording_id", "frame", "time_s", *NAO_JOINTS]
    bad = motion(5)
    bad.loc[2, "LKneePitch"] = np.nan
    with pytest.raises(DataContractError, match="NaN"):
        abtn_balance(bad)


def test_stability_summary() -> None:
    report = pd.DataFrame({
        "margin_before": [-0.01, 0.02, 0.03, -0.02], "margin_after": [0.01, 0.02, 0.03, 0.005],
        "feasible": [True, True, False, True], "support": ["left", "double", "double", "right"],
        "corrected": [False, True, False, False],
    })  # fmt: skip
    s = stability_summary(report).as_dict()
    zmp = {k: s.pop(k) for k in list(s) if "zmp" in k}
    assert s == {
        "n_frames": 4, "min_margin_before_m": -0.02, "min_margin_after_m": 0.005,
        "fraction_inside_before": 0.5, "fraction_inside_after": 1.0, "n_infeasible": 1,
        "fraction_single_support": 0.5, "n_corrected": 1,
    }  # fmt: skip
    assert all(np.isnan(v) for v in zmp.values())  # no ZMP columns in this report


def test_phase_debounce_reduces_flicker_from_noisy_hip_rolls() -> None:
    raw = motion(90, LShoulderPitch=-1.0)
    rng = np.random.default_rng(0)
    raw["LHipRoll"] = np.clip(rng.normal(0, np.radians(2.0), 90), 0, None)  # noisy mapping
    raw["LAnkleRoll"] = -raw["LHipRoll"]

    def switches(report: pd.DataFrame) -> int:
        return int((report["support"] != report["support"].shift()).iloc[1:].sum())

    _, paper = abtn_balance(raw, BalanceSettings(min_phase_frames=1))
    _, calm = abtn_balance(raw, BalanceSettings(min_phase_frames=5))
    assert switches(calm) < switches(paper)
    assert (calm["margin_after"] >= 0).all() and calm["feasible"].all()
