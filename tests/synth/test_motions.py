"""Each motion's defining property, on noise-free output in the world frame (x fwd, y left, z up)."""

from __future__ import annotations

import numpy as np
import pytest

from pipeline.synth.motions import MOTION_NAMES
from tests.synth.helpers import clean, joint, peak_frame, typical_cases


def _arm_length(sim) -> float:
    d = sim.subject.dims
    return d.upper_arm + d.forearm


@pytest.mark.parametrize("case", range(6))
def test_arms_side_raise_wrists_reach_shoulder_height_out_to_the_side(case: int) -> None:
    sim = typical_cases("arms_side_raise")[case]
    f = peak_frame(sim)
    for side, sign in (("Left", 1.0), ("Right", -1.0)):
        wrist, shoulder = joint(sim, f"Wrist{side}")[f], joint(sim, f"Shoulder{side}")[f]
        assert abs(wrist[2] - shoulder[2]) < 0.5 * _arm_length(sim)
        assert sign * (wrist[1] - shoulder[1]) > 0.6 * _arm_length(sim)
        assert sign * (joint(sim, f"Wrist{side}")[0, 1] - joint(sim, f"Shoulder{side}")[0, 1]) < 0.3
        assert joint(sim, f"Wrist{side}")[0, 2] < shoulder[2] - 0.6 * _arm_length(
            sim
        )  # hanging at rest


@pytest.mark.parametrize(
    "motion", ["arms_side_raise", "arms_front_raise", "arms_side_left_leg_side"]
)
def test_arm_raises_are_horizontal_on_average(motion: str) -> None:
    drops = []
    for sim in typical_cases(motion, 12):
        f = peak_frame(sim)
        for side in ("Left", "Right"):
            drops.append(
                (joint(sim, f"Wrist{side}")[f, 2] - joint(sim, f"Shoulder{side}")[f, 2])
                / _arm_length(sim)
            )
    assert abs(np.median(drops)) < 0.15


@pytest.mark.parametrize("case", range(6))
def test_arms_front_raise_wrists_forward_at_shoulder_height(case: int) -> None:
    sim = typical_cases("arms_front_raise")[case]
    f = peak_frame(sim)
    for side in ("Left", "Right"):
        wrist, shoulder = joint(sim, f"Wrist{side}")[f], joint(sim, f"Shoulder{side}")[f]
        assert abs(wrist[2] - shoulder[2]) < 0.5 * _arm_length(sim)
        assert wrist[0] - shoulder[0] > 0.6 * _arm_length(sim)


@pytest.mark.parametrize("case", range(6))
def test_arms_overhead_wrists_above_the_head(case: int) -> None:
    sim = typical_cases("arms_overhead")[case]
    f = peak_frame(sim)
    head = joint(sim, "Head")[f]
    for side in ("Left", "Right"):
        assert joint(sim, f"Wrist{side}")[f, 2] > head[2] + 0.1
        assert joint(sim, f"HandTip{side}")[f, 2] > joint(sim, f"Wrist{side}")[f, 2]


@pytest.mark.parametrize("case", range(6))
def test_right_hand_wave_raises_and_swings_the_right_hand_only(case: int) -> None:
    sim = typical_cases("right_hand_wave")[case]
    hand, shoulder = joint(sim, "HandRight"), joint(sim, "ShoulderRight")
    up = hand[:, 2] > shoulder[:, 2]
    assert up.sum() > 20
    # the hand swings to and fro while up: its velocity changes sign at least 3 times
    lateral = hand[up][:, :2]
    v = np.diff(lateral - lateral.mean(axis=0), axis=0)
    main = np.linalg.svd(v, full_matrices=False)[2][0]
    s = np.sign(v @ main)
    assert np.count_nonzero(np.diff(s[s != 0])) >= 3
    assert (joint(sim, "WristLeft")[:, 2] < joint(sim, "ShoulderLeft")[:, 2] - 0.2).all()


@pytest.mark.parametrize("case", range(6))
def test_squat_lowers_the_pelvis_with_feet_planted(case: int) -> None:
    sim = typical_cases("squat")[case]
    base = joint(sim, "SpineBase")[:, 2]
    assert base[0] - base.min() > 0.15 * sim.subject.dims.leg_length
    for name in ("AnkleLeft", "AnkleRight", "FootLeft", "FootRight"):
        p = joint(sim, name)
        assert np.linalg.norm(p - p[0], axis=1).max() < 0.01
    f = int(np.argmin(base))
    knee_l, hip_l, ankle_l = (
        joint(sim, "KneeLeft")[f],
        joint(sim, "HipLeft")[f],
        joint(sim, "AnkleLeft")[f],
    )
    thigh, shank = hip_l - knee_l, ankle_l - knee_l
    inner = np.degrees(np.arccos(thigh @ shank / np.linalg.norm(thigh) / np.linalg.norm(shank)))
    assert inner < 130  # knee flexed by more than 50°
    assert (
        joint(sim, "KneeLeft")[f, 0] > joint(sim, "AnkleLeft")[f, 0]
    )  # knees forward over the feet
    assert joint(sim, "SpineBase")[f, 0] < joint(sim, "AnkleLeft")[f, 0]  # hips back


@pytest.mark.parametrize("case", range(6))
def test_bow_tilts_the_trunk_forward_from_the_hips(case: int) -> None:
    sim = typical_cases("bow")[case]
    trunk = joint(sim, "SpineShoulder") - joint(sim, "SpineBase")
    tilt = np.degrees(np.arctan2(trunk[:, 0], trunk[:, 2]))
    assert tilt.max() - tilt[0] > 25
    base = joint(sim, "SpineBase")[:, 2]
    assert base[0] - base.min() < 0.1
    f = int(np.argmax(tilt))
    assert joint(sim, "Head")[f, 0] > joint(sim, "FootLeft")[f, 0] - 0.05
    assert joint(sim, "SpineBase")[f, 0] < joint(sim, "SpineBase")[0, 0]  # hips move back


@pytest.mark.parametrize(("motion", "swing", "stance"), [
    ("left_leg_side", "Left", "Right"),
    ("right_leg_side", "Right", "Left"),
    ("arms_side_left_leg_side", "Left", "Right"),
])  # fmt: skip
@pytest.mark.parametrize("case", range(6))
def test_leg_side_raises_the_ankle_out_while_the_stance_foot_stays(
    motion, swing, stance, case
) -> None:
    sim = typical_cases(motion)[case]
    out = 1.0 if swing == "Left" else -1.0
    ankle, hip = joint(sim, f"Ankle{swing}"), joint(sim, f"Hip{swing}")
    abduction = np.degrees(np.arctan2(out * (ankle[:, 1] - hip[:, 1]), hip[:, 2] - ankle[:, 2]))
    f = int(np.argmax(abduction))
    assert abduction[f] - abduction[0] > 12.0
    assert ankle[f, 2] - ankle[0, 2] > 0.03  # the ankle rises ...
    assert out * (ankle[f, 1] - ankle[0, 1]) > 0.03  # ... and moves out
    assert np.linalg.norm(ankle[-1] - ankle[0]) < 0.01  # and lands where it stood
    for name in (f"Ankle{stance}", f"Foot{stance}"):
        p = joint(sim, name)
        assert np.linalg.norm(p - p[0], axis=1).max() < 0.01
    # the pelvis shifts at least half-way over the stance foot
    base = joint(sim, "SpineBase")
    half_width = 0.5 * abs(ankle[0, 1] - joint(sim, f"Ankle{stance}")[0, 1])
    assert out * (base[0, 1] - base[f, 1]) > 0.5 * half_width


@pytest.mark.parametrize("case", range(6))
def test_left_knee_raise_lifts_the_left_knee_in_front(case: int) -> None:
    sim = typical_cases("left_knee_raise")[case]
    knee, hip = joint(sim, "KneeLeft"), joint(sim, "HipLeft")
    f = int(np.argmax(knee[:, 2]))
    thigh = knee[f] - hip[f]
    assert np.degrees(np.arctan2(thigh[0], -thigh[2])) > 35.0  # thigh raised in front
    assert knee[f, 2] - knee[0, 2] > 0.08
    assert knee[f, 0] - knee[0, 0] > 0.15
    assert joint(sim, "AnkleLeft")[f, 2] - joint(sim, "AnkleLeft")[0, 2] > 0.1
    for name in ("AnkleRight", "FootRight"):
        p = joint(sim, name)
        assert np.linalg.norm(p - p[0], axis=1).max() < 0.01


def test_arms_side_left_leg_side_combines_arms_out_and_leg_out() -> None:
    sim = clean("arms_side_left_leg_side", 2, 1)
    f = int(np.argmax(joint(sim, "AnkleLeft")[:, 1]))
    arm = _arm_length(sim)
    assert joint(sim, "WristLeft")[f, 1] - joint(sim, "ShoulderLeft")[f, 1] > 0.6 * arm
    assert joint(sim, "ShoulderRight")[f, 1] - joint(sim, "WristRight")[f, 1] > 0.6 * arm


@pytest.mark.parametrize("motion", MOTION_NAMES)
def test_feet_never_below_the_floor_and_bones_rigid(motion: str) -> None:
    for subject in (1, 2, 3):
        sim = clean(motion, subject, 1)
        assert sim.body.positions[..., 2].min() > 0.0
        assert sim.body.heels[..., 2].min() > -1e-3
        lengths = np.linalg.norm(joint(sim, "KneeLeft") - joint(sim, "AnkleLeft"), axis=1)
        np.testing.assert_allclose(lengths, sim.subject.dims.shank, atol=1e-9)
        lengths = np.linalg.norm(joint(sim, "ElbowRight") - joint(sim, "WristRight"), axis=1)
        np.testing.assert_allclose(lengths, sim.subject.dims.forearm, atol=1e-9)


def _support_box(sim, feet: tuple[str, ...], frame: int) -> tuple[np.ndarray, np.ndarray]:
    """Axis-aligned box around the planted feet (heel, ankle, forefoot), world x/y."""
    pts = []
    for side in feet:
        k = 0 if side == "Left" else 1
        pts += [
            joint(sim, f"Ankle{side}")[frame],
            joint(sim, f"Foot{side}")[frame],
            sim.body.heels[frame, k],
        ]
    pts = np.array(pts)[:, :2]
    half_width = 0.5 * sim.subject.dims.foot_breadth
    return pts.min(axis=0) - half_width, pts.max(axis=0) + half_width


@pytest.mark.parametrize("motion", MOTION_NAMES)
def test_centre_of_mass_stays_over_the_support(motion: str) -> None:
    for subject in (1, 2, 3):
        sim = clean(motion, subject, 2)
        com = sim.body.com[:, :2]
        single = sim.plan.planted != (True, True)
        stance = ("Right",) if sim.plan.planted == (False, True) else ("Left",)
        for f in range(0, com.shape[0], 3):
            lo, hi = _support_box(sim, ("Left", "Right"), f)
            assert np.all(com[f] > lo) and np.all(com[f] < hi), (motion, f)
        if single:
            swing = "Left" if stance == ("Right",) else "Right"
            lifted = joint(sim, f"Ankle{swing}")[:, 2] - joint(sim, f"Ankle{swing}")[0, 2] > 0.02
            for f in np.flatnonzero(lifted):
                lo, hi = _support_box(sim, stance, f)
                assert np.all(com[f] > lo - 0.01) and np.all(com[f] < hi + 0.01), (motion, f)
