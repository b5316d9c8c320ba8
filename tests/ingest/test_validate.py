"""The validation rules against independently computed values."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from numpy.testing import assert_allclose, assert_array_equal

from pipeline.config import IngestSettings
from pipeline.errors import InputFileError
from pipeline.ingest import validate as V
from pipeline.joints import JOINT_INDEX
from tests.ingest.skeletons import standing_recording, with_partial_tracking


def _yawed(rec, degrees: float):
    """The recording turned about the vertical axis through SpineBase (user turning)."""
    a = np.deg2rad(degrees)
    rot = np.array([[np.cos(a), 0, np.sin(a)], [0, 1, 0], [-np.sin(a), 0, np.cos(a)]])
    centre = rec.positions[:, [JOINT_INDEX["SpineBase"]]]
    return dataclasses.replace(rec, positions=(rec.positions - centre) @ rot.T + centre)


def test_torso_forward_z_faces_the_sensor():
    fz = V.torso_forward_z(standing_recording())
    assert_allclose(fz, -1.0, atol=0.02)


@pytest.mark.parametrize("degrees", [30.0, 60.0, 120.0])
def test_torso_forward_z_follows_the_yaw(degrees):
    rec = standing_recording(seed=1)
    fz = V.torso_forward_z(_yawed(rec, degrees))
    # forward (0, 0, -1) turned by the yaw: z component -cos(yaw)
    assert_allclose(np.median(fz), -np.cos(np.deg2rad(degrees)), atol=0.03)


def test_user_turned_away_counts_as_mirrored():
    rec = _yawed(standing_recording(), 180.0)
    with pytest.raises(InputFileError) as info:
        V.check_mirrored(rec, IngestSettings())
    assert info.value.code == "mirrored"


def test_torso_forward_z_is_nan_where_a_torso_joint_is_lost():
    rec = with_partial_tracking(standing_recording())
    states = rec.states.copy()
    states[4:6, JOINT_INDEX["ShoulderLeft"]] = 0
    fz = V.torso_forward_z(dataclasses.replace(rec, states=states))
    assert np.isnan(fz[4:6]).all() and np.isfinite(np.delete(fz, [4, 5])).all()


def test_bone_length_stats_match_direct_computation():
    rec = standing_recording(n_frames=40, seed=3)
    median, cv, n = V.bone_length_stats(rec)
    i = V.CHECKED_BONES.index(("ShoulderLeft", "ElbowLeft"))
    a, b = JOINT_INDEX["ShoulderLeft"], JOINT_INDEX["ElbowLeft"]
    lengths = np.sqrt(((rec.positions[:, a] - rec.positions[:, b]) ** 2).sum(axis=1))
    expected_median = np.median(lengths)
    expected_cv = 1.4826 * np.median(np.abs(lengths - expected_median)) / expected_median
    assert_allclose(median[i], expected_median)
    assert_allclose(cv[i], expected_cv)
    assert n[i] == 40
    # the skeleton's upper arm: (0.02, 0.27) m in the frontal plane
    assert_allclose(median[i], np.hypot(0.02, 0.27), atol=0.005)


def test_bone_length_stats_ignore_inferred_ends():
    rec = standing_recording(n_frames=20)
    states = rec.states.copy()
    states[:18, JOINT_INDEX["WristLeft"]] = 1  # only 2 tracked frames remain: too few
    median, cv, n = V.bone_length_stats(dataclasses.replace(rec, states=states))
    i = V.CHECKED_BONES.index(("ElbowLeft", "WristLeft"))
    assert n[i] == 2 and np.isnan(median[i]) and np.isnan(cv[i])


def test_drop_repeated_timestamps_keeps_first_and_counts():
    rec = standing_recording(n_frames=6)
    t = np.array([0.0, 0.1, 0.1, 0.2, 0.2, 0.2])
    out = V.drop_repeated_timestamps(dataclasses.replace(rec, time_s=t))
    assert_array_equal(out.time_s, [0.0, 0.1, 0.2])
    assert_array_equal(out.positions[:, 0], rec.positions[[0, 1, 3], 0])
    assert (out.extra["n_duplicates_dropped"], out.extra["n_frames_raw"]) == (3, 6)


def test_partial_tracking_passes_every_rule():
    rec = with_partial_tracking(standing_recording())
    out = V.validate_recording(rec, IngestSettings())
    assert out.n_frames == 60 and out.extra["n_duplicates_dropped"] == 0


def test_a_lost_needed_joint_passes_while_seen_in_some_frames():
    rec = standing_recording()
    states = rec.states.copy()
    states[:-3, JOINT_INDEX["Head"]] = 0
    V.check_mapping_joints(dataclasses.replace(rec, states=states), IngestSettings())
    states[-3:, JOINT_INDEX["Head"]] = 0
    with pytest.raises(InputFileError, match="needed by the mapping: Head"):
        V.check_mapping_joints(dataclasses.replace(rec, states=states), IngestSettings())


def test_unneeded_joints_may_never_be_tracked():
    rec = standing_recording()
    states = rec.states.copy()
    for j in ("HandTipLeft", "ThumbLeft", "HandTipRight", "ThumbRight", "HandLeft", "HandRight"):
        states[:, JOINT_INDEX[j]] = 0
    V.validate_recording(dataclasses.replace(rec, states=states), IngestSettings())


def test_millimetres_is_reported_before_the_volume():
    rec = dataclasses.replace(standing_recording(), positions=standing_recording().positions * 1000)
    with pytest.raises(InputFileError) as info:
        V.validate_recording(rec, IngestSettings())
    assert info.value.code == "millimetres"


def test_volume_limits_come_from_settings():
    rec = standing_recording(depth_m=6.0)
    V.check_volume(rec, IngestSettings())
    with pytest.raises(InputFileError, match="outside the camera volume"):
        V.check_volume(rec, IngestSettings(z_max_m=5.0))


def test_bone_thresholds_come_from_settings():
    rec = standing_recording()
    V.check_bones(rec, IngestSettings())
    with pytest.raises(InputFileError) as info:
        V.check_bones(rec, IngestSettings(max_bone_length_m=0.3))
    assert info.value.code == "bone_length"
    assert "HipLeft–KneeLeft" in info.value.reason


def test_min_frames_from_settings():
    rec = standing_recording(n_frames=20)
    V.check_frame_count(rec, IngestSettings())
    with pytest.raises(InputFileError, match="only 20 frames, at least 21 needed"):
        V.check_frame_count(rec, IngestSettings(min_frames=21))
