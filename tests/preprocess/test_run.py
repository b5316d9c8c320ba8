"""preprocess_recording: resample → map → fill → smooth → clamp."""

from __future__ import annotations

import numpy as np
import pytest
from numpy.testing import assert_allclose

from pipeline.config import PreprocessSettings
from pipeline.errors import InputFileError
from pipeline.joints import JOINT_INDEX, NAO_JOINTS, NAO_V5_LIMITS
from pipeline.preprocess.run import (
    FRAME_COLUMNS,
    float32_limits,
    preprocess_recording,
    smooth_angles,
)
from pipeline.recording import Recording
from tests.preprocess.skeletons import skeleton_b, to_kinect


def moving_recording(n: int = 90, rate: float = 31.0, seed: int = 0) -> tuple[Recording, dict]:
    """Left arm swinging forward/up (SP from +1.4 to −1.9 rad), slightly irregular times."""
    rng = np.random.default_rng(seed)
    t = 5.0 + np.arange(n) / rate + rng.uniform(-0.002, 0.002, n)
    sp = np.linspace(1.4, -1.9, n)
    u = np.c_[np.cos(sp), np.zeros(n), -np.sin(sp)]
    # tilted slightly so the shoulder roll is nonzero; right arm lateral (SR past its limit)
    u[:, 1] = 0.2
    pos = to_kinect(skeleton_b(n, upper_arm_L=u, forearm_L=u, upper_arm_R=(0, -1, 0.05),
                               forearm_R=(0, -1, 0.05)), 0.2)  # fmt: skip
    states = np.full((n, 25), 2, dtype=np.int8)
    rec = Recording("kg-1", t, pos, states, dataset="kg", motion="m", source_path="/raw/kg-1.csv")
    return rec, {"sp": sp, "t": t}


def test_columns_types_and_limits() -> None:
    rec, truth = moving_recording()
    df, q = preprocess_recording(rec, PreprocessSettings())
    assert list(df.columns) == list(FRAME_COLUMNS)
    assert df["frame"].dtype == np.int32 and df["time_s"].dtype == np.float32
    assert all(df[j].dtype == np.float32 for j in NAO_JOINTS)
    assert (df["recording_id"] == "kg-1").all()
    assert_allclose(df["frame"], np.arange(len(df)))
    assert_allclose(df["time_s"], np.arange(len(df)) / 30.0, atol=1e-5)
    assert q["n_frames"] == len(df)
    for j in NAO_JOINTS:
        lo, hi = NAO_V5_LIMITS[j]
        v = df[j].to_numpy(dtype=np.float64)
        assert (v >= lo).all() and (v <= hi).all(), j
    # The right arm is past its roll limit: clamped onto it (after smoothing).
    assert_allclose(df["RShoulderRoll"], np.float32(-1.3265), atol=1e-6)
    assert q["n_clamped"] > 0 and q["savgol_window"] == 13 and q["smoothing"] == "savgol"
    assert q["frames_filled"] == 0 and q["mirrored_fraction"] == 0.0
    # The left-arm pitch follows the (linear) truth, resampled onto the 30 Hz grid.
    expected = np.interp(rec.time_s[0] + df["time_s"].to_numpy(np.float64), truth["t"], truth["sp"])
    assert_allclose(df["LShoulderPitch"], expected, atol=0.02)


def test_float32_limits_stay_inside() -> None:
    lo, hi = float32_limits()
    for i, j in enumerate(NAO_JOINTS):
        assert float(lo[i]) >= NAO_V5_LIMITS[j][0] and float(hi[i]) <= NAO_V5_LIMITS[j][1]
        assert float(hi[i]) - NAO_V5_LIMITS[j][1] > -1e-6


def test_invalid_stretch_is_filled_from_nearest_frame_and_reported() -> None:
    rec, _ = moving_recording(60)
    j = JOINT_INDEX["HipLeft"]
    rec.states[:10, j] = 0  # HipLeft appears late: no extrapolation → leg angles back-filled
    rec.positions[:10, j] = np.nan
    df, q = preprocess_recording(rec, PreprocessSettings(savgol_window=5, savgol_order=2))
    assert q["frames_filled"] > 0 and 0 < q["filled_fraction"] < 0.5
    assert "LHipRoll" in q["filled_joints"] and "LShoulderPitch" not in q["filled_joints"]
    assert np.isfinite(df[list(NAO_JOINTS)].to_numpy()).all()
    first_valid = q["frames_filled"]
    assert_allclose(
        df["LHipPitch"].iloc[:first_valid], df["LHipPitch"].iloc[first_valid], atol=2e-3
    )


def test_short_recording_shrinks_the_window() -> None:
    rec, _ = moving_recording(9, rate=30.0)
    rec.time_s = np.arange(9) / 30.0
    df, q = preprocess_recording(rec)
    assert len(df) == 9 and q["savgol_window"] == 9 and q["smoothing"] == "savgol_shrunk"
    df, q = preprocess_recording(rec, PreprocessSettings(short_rule="skip"))
    assert q["savgol_window"] == 0 and q["smoothing"] == "none"


@pytest.mark.parametrize(
    ("edit", "code"),
    [
        ("never_knee", "joint_never_valid"),
        ("one_frame", "too_short"),
        ("disjoint_arm", "joint_never_valid"),
        ("disjoint_body", "too_few_valid_frames"),
    ],
)
def test_unmappable_recordings_raise_input_file_error(edit: str, code: str) -> None:
    rec, _ = moving_recording(30)
    if edit == "never_knee":
        rec.states[:, JOINT_INDEX["KneeRight"]] = 0
    elif edit == "one_frame":
        rec = Recording(
            "x", rec.time_s[:1], rec.positions[:1], rec.states[:1], source_path="/raw/kg-1.csv"
        )
    elif edit == "disjoint_arm":  # the wrist is only tracked where the elbow is not
        rec.states[:15, JOINT_INDEX["WristLeft"]] = 0
        rec.states[15:, JOINT_INDEX["ElbowLeft"]] = 0
    else:  # every angle is valid somewhere, but never all at once
        rec.states[:15, JOINT_INDEX["WristLeft"]] = 0
        rec.states[15:, JOINT_INDEX["KneeRight"]] = 0
    with pytest.raises(InputFileError) as exc:
        preprocess_recording(rec)
    assert exc.value.code == code and exc.value.path == "/raw/kg-1.csv"
    if edit == "never_knee":
        assert "KneeRight" in exc.value.reason and "RKneePitch" in exc.value.reason
    if edit == "disjoint_arm":
        assert "LElbowYaw" in exc.value.reason and "together" in exc.value.reason


def test_smoothing_happens_before_clamping() -> None:
    # A square-ish knee signal that touches the upper limit: clamp-then-smooth would ring
    # past it; smooth-then-clamp never leaves the limits.
    n = 60
    t = np.arange(n) / 30.0
    kp = np.where((np.arange(n) // 10) % 2 == 1, 2.3, 0.2)
    thigh = np.array([1.0, 0, -1.0])
    shank = np.c_[-np.sin(kp - np.pi / 4), np.zeros(n), -np.cos(kp - np.pi / 4)]
    pos = to_kinect(skeleton_b(n, thigh_L=thigh, shank_L=shank))
    rec = Recording("sq", t, pos, np.full((n, 25), 2, dtype=np.int8))
    df, _ = preprocess_recording(rec)
    v = df["LKneePitch"].to_numpy(np.float64)
    assert v.max() <= NAO_V5_LIMITS["LKneePitch"][1]
    assert (v > NAO_V5_LIMITS["LKneePitch"][1] - 1e-6).sum() >= 10  # the plateaus sit on the limit


def test_kinect_v1_recordings_use_the_whole_trunk_for_the_pelvis_frame() -> None:
    # Kinect v1 geometry: "Spine" (→ SpineMid) only 7 cm above HipCenter and 35° behind the trunk.
    n = 20
    pose = skeleton_b(n)
    pose[:, JOINT_INDEX["SpineMid"]] = 0.075 * np.array([-np.sin(0.61), 0.0, np.cos(0.61)])
    rec = Recording("v1", np.arange(n) / 30.0, to_kinect(pose), np.full((n, 25), 2, dtype=np.int8),
                    kinect_version=1)  # fmt: skip
    df, q = preprocess_recording(rec)
    assert q["pelvis_up"] == "SpineShoulder"
    assert_allclose(df[["LHipPitch", "RHipPitch", "LHipRoll"]], 0.0, atol=1e-6)
    rec.kinect_version = 2
    df2, q2 = preprocess_recording(rec)
    assert q2["pelvis_up"] == "SpineMid"
    assert_allclose(df2["LHipPitch"], NAO_V5_LIMITS["LHipPitch"][1], atol=1e-6)  # 0.61 rad, clamped


def test_smoothing_unwraps_angles_that_cross_pi() -> None:
    n = 40
    angles = np.zeros((n, len(NAO_JOINTS)))
    sp = 2.6 + np.linspace(0, 1.2, n)  # the arm passes behind-up through ±π
    j = NAO_JOINTS.index("LShoulderPitch")
    angles[:, j] = np.arctan2(np.sin(sp), np.cos(sp))
    got = smooth_angles(angles, PreprocessSettings())
    assert_allclose(np.cos(got[:, j] - sp), 1.0, atol=1e-9)  # a linear ramp survives the filter
    assert np.all(np.abs(got[:, j]) <= np.pi)


def test_optional_modes_through_the_settings() -> None:
    rec, _ = moving_recording(40)
    thumbs = [JOINT_INDEX["ThumbLeft"], JOINT_INDEX["ThumbRight"]]
    rec.states[:, thumbs] = 0  # as in every Kinect v1 source
    rec.positions[:, thumbs] = np.nan
    s = PreprocessSettings(wrist_yaw=True, hip_yaw_pitch="estimate", ankle_mode="foot")
    df, q = preprocess_recording(rec, s)
    assert_allclose(df[["LWristYaw", "RWristYaw"]], 0.0)  # never-tracked thumbs hold 0
    assert_allclose(df["LHipYawPitch"], df["RHipYawPitch"])  # one motor
    assert_allclose(df[["LAnklePitch", "RAnklePitch"]], 0.0, atol=1e-5)  # standing = calibration
    assert q["frames_filled"] == 0
