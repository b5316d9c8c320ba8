"""Kinder-Gator, UTKinect and IRDS adapters on small generated files (no datasets needed)."""

from __future__ import annotations

import numpy as np
import pytest
from numpy.testing import assert_allclose, assert_array_equal

from pipeline.config import IngestSettings
from pipeline.errors import ConfigError, InputFileError
from pipeline.ingest import irds, kinder_gator
from pipeline.ingest.label_sets import LABEL_SETS, label_set_classes
from pipeline.ingest.sources import detect_format, discover, ingest_directory, read_recording_file
from pipeline.joints import JOINT_INDEX, KINECT_V1_JOINTS, V1_TO_V2
from tests.ingest.skeletons import (
    standing_recording,
    with_partial_tracking,
    write_irds_txt,
    write_kinder_gator_csv,
    write_utkinect_joints,
)

KG_NAME = "POSE-p565_01-Raise-your-hand-1469182402284.csv"


# ----------------------------------------------------------------------------- Kinder-Gator


def test_kinder_gator_maps_v1_onto_v2(tmp_path):
    src = standing_recording()
    path = write_kinder_gator_csv(src, tmp_path / "Adults" / KG_NAME)
    rec = kinder_gator.read_kinder_gator_csv(path)
    assert (rec.recording_id, rec.subject, rec.motion, rec.repetition) == (
        "kg_p565_01", "565", "Raise-your-hand", 1,
    )  # fmt: skip
    assert (rec.kinect_version, rec.dataset, rec.extra["group"]) == (1, "kinder-gator", "Adults")
    assert rec.extra["unix_ms"] == 1469182402284 and rec.extra["user_id"] == "565"
    assert_allclose(rec.time_s, src.time_s, atol=1e-6)  # ms → s, from the first frame
    assert rec.extra["time_origin_ms"] == pytest.approx(36794471.6016)
    for v1 in KINECT_V1_JOINTS:
        j = JOINT_INDEX[V1_TO_V2[v1]]
        assert_allclose(rec.positions[:, j], src.positions[:, j], atol=1e-6)
    assert_allclose(
        rec.positions[:, JOINT_INDEX["Neck"]],
        src.positions[:, JOINT_INDEX["SpineShoulder"]],
        atol=1e-6,
    )
    for j in ("HandTipLeft", "ThumbLeft", "HandTipRight", "ThumbRight"):
        assert (rec.states[:, JOINT_INDEX[j]] == 0).all()
        assert np.isnan(rec.positions[:, JOINT_INDEX[j]]).all()
    assert (np.delete(rec.states, [21, 22, 23, 24], axis=1) == 2).all()


def test_kinder_gator_zero_or_missing_joint_is_not_tracked(tmp_path):
    path = write_kinder_gator_csv(standing_recording(), tmp_path / KG_NAME)
    lines = path.read_text().splitlines()
    head = 1 + 3 * KINECT_V1_JOINTS.index("Head")
    knee = 1 + 3 * KINECT_V1_JOINTS.index("KneeLeft")
    for i in (3, 4):  # data rows 3 and 4: Head exactly 0, KneeLeft empty
        cells = lines[i].split(",")
        cells[head : head + 3] = ["0", "0", "0"]
        cells[knee : knee + 3] = ["", "", ""]
        lines[i] = ",".join(cells)
    path.write_text("\n".join(lines) + "\n")
    rec = read_recording_file(path)
    for joint in ("Head", "KneeLeft"):
        assert_array_equal(np.flatnonzero(rec.states[:, JOINT_INDEX[joint]] == 0), [2, 3])
        assert np.isnan(rec.positions[2:4, JOINT_INDEX[joint]]).all()


def test_kinder_gator_head_always_zero_is_quarantined(tmp_path):
    path = write_kinder_gator_csv(standing_recording(), tmp_path / "Adults" / KG_NAME)
    lines = path.read_text().splitlines()
    head = 1 + 3 * KINECT_V1_JOINTS.index("Head")
    for i in range(1, len(lines)):
        cells = lines[i].split(",")
        cells[head : head + 3] = ["0", "0", "0"]
        lines[i] = ",".join(cells)
    path.write_text("\n".join(lines) + "\n")
    _, ledger = ingest_directory("kinder-gator", tmp_path, IngestSettings())
    assert list(ledger["reason_code"]) == ["joint_never_tracked"]
    assert "Neck, Head" not in ledger.loc[0, "reason"] and "Head" in ledger.loc[0, "reason"]


@pytest.mark.parametrize(
    ("edit", "code", "text"),
    [
        (lambda t: t.replace("HeadX", "HeadQ", 1), "bad_columns", "missing columns: HeadX"),
        (lambda t: t.replace("0.", "x.", 1).replace("Timestamp,", "Timestamp,", 1), "non_numeric",
         "non-numeric value"),
        (lambda t: t.splitlines()[0], "header_only", "header only"),
    ],
)  # fmt: skip
def test_kinder_gator_bad_files(tmp_path, edit, code, text):
    path = write_kinder_gator_csv(standing_recording(), tmp_path / KG_NAME)
    path.write_text(edit(path.read_text()))
    with pytest.raises(InputFileError) as info:
        kinder_gator.read_kinder_gator_csv(path)
    assert info.value.code == code and text in info.value.reason


def test_kinder_gator_bad_file_name_is_a_ledger_row(tmp_path):
    write_kinder_gator_csv(standing_recording(), tmp_path / "Adults" / KG_NAME)
    write_kinder_gator_csv(standing_recording(), tmp_path / "Adults" / "trial-7.csv")
    recs, ledger = ingest_directory("kinder-gator", tmp_path, IngestSettings(), "kg10")
    assert [r.recording_id for r in recs] == ["kg_p565_01"]
    bad = ledger[ledger["status"] == "quarantined"].iloc[0]
    assert (bad["recording_id"], bad["reason_code"]) == ("kg_trial-7", "bad_filename")
    assert bad["source_sha256"] != ""


def test_kinder_gator_name_parsing_drops_the_stray_hyphen():
    meta = kinder_gator.parse_kinder_gator_name(
        "Children/POSE-p921_53-Throw-a-ball--1455619789555.csv"
    )
    assert (meta["recording_id"], meta["motion"], meta["extra"]["file_motion"]) == (
        "kg_p921_53", "Throw-a-ball", "Throw-a-ball-",
    )  # fmt: skip
    assert meta["extra"]["group"] == "Children" and meta["extra"]["trial"] == 53


def test_kg10_label_set():
    kg10 = LABEL_SETS["kg10"]
    assert len(kg10) == 14 and len(label_set_classes("kg10")) == 10
    assert (
        kg10["Raise-your-arm-to-one-side"]
        == kg10["Raise-your-arm-to-the-other-side"]
        == "arm_side_raise"
    )
    assert kg10["Make-the-letter-T"] == "letter_t"
    assert "Wave-your-hand" not in kg10


def test_label_set_goes_into_label_not_motion(tmp_path):
    write_kinder_gator_csv(standing_recording(), tmp_path / KG_NAME)
    other = KG_NAME.replace("_01-Raise-your-hand", "_03-Wave-your-hand")
    write_kinder_gator_csv(standing_recording(seed=2), tmp_path / other)
    recs, ledger = ingest_directory("kinder-gator", tmp_path, IngestSettings(), "kg10")
    assert dict(zip(ledger["motion"], ledger["label"], strict=True)) == {
        "Raise-your-hand": "hand_raise", "Wave-your-hand": "",
    }  # fmt: skip
    assert (ledger["status"] == "processed").all()
    _, plain = ingest_directory("kinder-gator", tmp_path, IngestSettings())
    assert list(plain["label"]) == list(plain["motion"])


def test_label_set_errors_are_config_errors(tmp_path):
    write_kinder_gator_csv(standing_recording(), tmp_path / KG_NAME)
    with pytest.raises(ConfigError, match="unknown label set 'kg99'"):
        discover("kinder-gator", tmp_path, IngestSettings(), "kg99")
    with pytest.raises(ConfigError, match="is for source 'kinder-gator', not 'irds'"):
        discover("irds", tmp_path, IngestSettings(), "kg10")


# ----------------------------------------------------------------------------- UTKinect


def _utk_dir(tmp_path, labels: str, frame_ids=None):
    rec = standing_recording(n_frames=40)
    write_utkinect_joints(rec, tmp_path / "joints" / "joints_s01_e01.txt", frame_ids)
    (tmp_path / "joints" / "actionLabel.txt").write_text(labels)
    return rec


def test_utkinect_segments_with_repeated_frame_ids(tmp_path):
    ids = 100 + 2 * np.arange(40)
    ids[11] = ids[10]  # a repeated frame id, as in the real files
    rec = _utk_dir(tmp_path, "s01_e01\nwalk: 100 130\nsitDown: 140 170 \ncarry:  NaN NaN\n", ids)
    recs, ledger = ingest_directory("utkinect", tmp_path, IngestSettings())
    assert [r.recording_id for r in recs] == ["utk_s01_e01_walk", "utk_s01_e01_sitDown"]
    walk = recs[0]
    inside = (ids >= 100) & (ids <= 130)
    assert walk.extra["n_frames_raw"] == inside.sum() == 16
    assert walk.extra["n_duplicates_dropped"] == 1 and walk.n_frames == 15
    assert_allclose(walk.time_s, np.unique(ids[inside]) / 30.0)
    assert_allclose(walk.positions[:, 0], rec.positions[np.r_[0:11, 12:16], 0], atol=1e-6)
    assert (walk.subject, walk.motion, walk.repetition, walk.kinect_version) == (
        "s01",
        "walk",
        1,
        1,
    )
    carry = ledger[ledger["recording_id"] == "utk_s01_e01_carry"].iloc[0]
    assert (carry["status"], carry["reason_code"]) == ("quarantined", "segment_nan")
    assert "line 4" in carry["reason"] and carry["label"] == "carry"
    assert len(ledger) == 3


def test_utkinect_short_segments_use_their_own_minimum(tmp_path):
    _utk_dir(tmp_path, "s01_e01\nthrow: 100 108\npush: 110 114\n")
    _, ledger = ingest_directory("utkinect", tmp_path, IngestSettings())
    assert dict(zip(ledger["recording_id"], ledger["status"], strict=True)) == {
        "utk_s01_e01_throw": "processed", "utk_s01_e01_push": "quarantined",
    }  # fmt: skip
    assert "only 3 frames, at least 5 needed" in ledger.loc[1, "reason"]


def test_utkinect_modified_labels_option(tmp_path):
    _utk_dir(tmp_path, "s01_e01\nwalk: 100 130\n")
    (tmp_path / "joints" / "actionLabel_modified.txt").write_text("s01_e01\nwalk: 100 150\n")
    settings = IngestSettings(utkinect_labels="modified")
    recs, _ = ingest_directory("utkinect", tmp_path, settings)
    assert recs[0].n_frames == 26 and recs[0].extra["label_file"] == "actionLabel_modified.txt"


def test_utkinect_unlabelled_file_and_missing_file_are_ledger_rows(tmp_path):
    _utk_dir(tmp_path, "s01_e01\nwalk: 100 130\ns02_e01\nwalk: 100 130\n")
    write_utkinect_joints(standing_recording(), tmp_path / "joints" / "joints_s03_e01.txt")
    _, ledger = ingest_directory("utkinect", tmp_path, IngestSettings())
    codes = dict(zip(ledger["recording_id"], ledger["reason_code"], strict=True))
    assert codes == {
        "utk_s01_e01_walk": "",
        "utk_s02_e01_walk": "file_missing",
        "utk_s03_e01": "unlabelled",
    }


@pytest.mark.parametrize(
    ("labels", "text"),
    [
        ("walk: 1 2\n", "before any s<SS>_e<EE> line"),
        ("s01_e01\nwalk 1 2\n", "not 'action: start end'"),
        ("s01_e01\nwalk: one two\n", "bounds are not numbers"),
    ],
)
def test_utkinect_bad_label_file_is_one_clear_error(tmp_path, labels, text):
    _utk_dir(tmp_path, labels)
    with pytest.raises(InputFileError) as info:
        discover("utkinect", tmp_path, IngestSettings())
    assert info.value.code == "bad_label_file" and text in info.value.reason


@pytest.mark.parametrize(
    ("edit", "code", "text"),
    [
        (lambda t: t.replace("\n", " 1.0\n", 1), "bad_columns", "more than 61 values"),
        (lambda t: t.split("\n", 1)[0].rsplit(None, 1)[0] + "\n" + t.split("\n", 1)[1], "bad_columns",
         "data line 1 has 60 values, expected 61"),
        (lambda t: t.replace("0.", "o.", 1), "non_numeric", "non-numeric value"),
    ],
)  # fmt: skip
def test_utkinect_bad_joints_file(tmp_path, edit, code, text):
    _utk_dir(tmp_path, "s01_e01\nwalk: 100 130\n")
    path = tmp_path / "joints" / "joints_s01_e01.txt"
    path.write_text(edit(path.read_text()))
    _, ledger = ingest_directory("utkinect", tmp_path, IngestSettings())
    assert ledger.loc[0, "reason_code"] == code and text in ledger.loc[0, "reason"]


# ----------------------------------------------------------------------------- IRDS

IRDS_NAME = "215_18_4_3_2_wheelchair.txt"


def test_irds_keeps_tracking_states(tmp_path):
    src = with_partial_tracking(standing_recording())
    path = write_irds_txt(src, tmp_path / "RawDataCopy" / IRDS_NAME)
    rec = irds.read_irds_raw(path)
    assert_array_equal(rec.states, src.states)
    used = src.states != 0
    assert_allclose(rec.positions[used], src.positions[used], atol=1e-6)
    assert np.isnan(rec.positions[~used]).all()  # NotTracked written as 0 → NaN
    assert_allclose(rec.time_s, (np.floor(18432 + 1000 * src.time_s) - 18432) / 1000, atol=1e-9)
    assert (rec.subject, rec.motion, rec.repetition) == ("215", "shoulder_abduction_left", 3)
    assert rec.extra["correctness"] == "incorrect" and rec.extra["position"] == "wheelchair"
    assert rec.extra["body_ids"] == [5] and rec.kinect_version == 2
    _, ledger = ingest_directory("irds", tmp_path, IngestSettings())
    assert ledger.loc[0, "n_inferred_samples"] == 20 and ledger.loc[0, "status"] == "processed"


@pytest.mark.parametrize(
    ("edit", "code", "text"),
    [
        (lambda t: t.replace("Inferred", "Guessed", 1), "bad_state", "tracking state 'Guessed' of WristLeft"),
        (lambda t: t.replace("(Head,", "(Nose,", 1), "bad_columns", "joint 4 is 'Nose', expected 'Head'"),
        (lambda t: t.replace(",250.0,200.0)", ")", 1), "bad_columns", "frame line 1 has 176 fields"),
        (lambda t: t.replace(",Tracked,", ",Tracked,abc", 1), "non_numeric", "non-numeric value 'abc"),
        (lambda t: "Version0.1\r\n", "header_only", "header only"),
    ],
)  # fmt: skip
def test_irds_bad_files(tmp_path, edit, code, text):
    path = write_irds_txt(with_partial_tracking(standing_recording()), tmp_path / IRDS_NAME)
    path.write_text(edit(path.read_text()))
    with pytest.raises(InputFileError) as info:
        irds.read_irds_raw(path)
    assert info.value.code == code and text in info.value.reason


def test_irds_bad_name():
    with pytest.raises(InputFileError, match="does not match"):
        irds.parse_irds_name("x/215_18_stand.txt")
    with pytest.raises(InputFileError, match="unknown gesture label 9"):
        irds.parse_irds_name("x/215_18_9_1_1_stand.txt")


# ----------------------------------------------------------------------------- detection


def test_detect_format_of_every_source(tmp_path, canonical_dir):
    rec = with_partial_tracking(standing_recording())
    assert detect_format(canonical_dir / "rec001.csv") == "canonical"
    assert detect_format(write_kinder_gator_csv(rec, tmp_path / KG_NAME)) == "kinder-gator"
    assert detect_format(write_irds_txt(rec, tmp_path / IRDS_NAME)) == "irds"
    assert detect_format(write_utkinect_joints(rec, tmp_path / "joints_s01_e01.txt")) == "utkinect"
    (tmp_path / "other.csv").write_text("a,b\n1,2\n")
    with pytest.raises(InputFileError) as info:
        detect_format(tmp_path / "other.csv")
    assert info.value.code == "unknown_format"


def test_read_recording_file_without_standard_name(tmp_path):
    path = write_kinder_gator_csv(standing_recording(), tmp_path / "my_take.csv")
    rec = read_recording_file(path)
    assert rec.recording_id == "my_take" and rec.kinect_version == 1


# ----------------------------------------------------------------------------- from the ledger


def test_load_ledger_recording_for_every_source(tmp_path, canonical_dir, monkeypatch):
    from pipeline.ingest.sources import load_ledger_recording

    write_kinder_gator_csv(standing_recording(), tmp_path / "kg" / "Adults" / KG_NAME)
    write_irds_txt(with_partial_tracking(standing_recording()), tmp_path / "irds" / IRDS_NAME)
    _utk_dir(tmp_path / "utk", "s01_e01\nwalk: 100 130\n")
    monkeypatch.chdir(tmp_path)  # relative raw folders: ledger paths must still be absolute
    cases = [
        ("canonical", canonical_dir, None),
        ("kinder-gator", "kg", "kg10"),
        ("irds", "irds", None),
        ("utkinect", "utk", None),
    ]
    for source, raw, label_set in cases:
        recs, ledger = ingest_directory(source, raw, IngestSettings(), label_set)
        row = ledger.set_index("recording_id").iloc[0]
        monkeypatch.chdir("/")
        back = load_ledger_recording(row, ledger.loc[0, "recording_id"], IngestSettings())
        monkeypatch.chdir(tmp_path)
        assert back.recording_id == recs[0].recording_id
        assert_allclose(back.time_s, recs[0].time_s)
        assert_array_equal(back.states, recs[0].states)
        assert (back.subject, back.motion, back.extra["label"]) == (
            recs[0].subject, recs[0].motion, ledger.loc[0, "label"],
        )  # fmt: skip


def test_load_ledger_recording_refuses_a_changed_file(canonical_dir):
    from pipeline.errors import DataContractError
    from pipeline.ingest.sources import load_ledger_recording

    _, ledger = ingest_directory("canonical", canonical_dir, IngestSettings())
    path = canonical_dir / "rec001.csv"
    path.write_text(path.read_text().replace("\n", "\n", 1) + "\n")
    with pytest.raises(DataContractError, match="raw file changed since ingest"):
        load_ledger_recording(ledger.iloc[0])
