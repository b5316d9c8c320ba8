"""Every reader on the real datasets (skipped cleanly when ../shared/datasets is absent).

Expected numbers were measured on the datasets as published (see docs/INGEST.md);
the independent checks re-read raw files with plain numpy / text counting.
"""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from numpy.testing import assert_allclose

from pipeline.config import IngestSettings
from pipeline.ingest.label_sets import LABEL_SETS
from pipeline.ingest.ledger import ledger_counts
from pipeline.ingest.sources import discover, ingest_directory, ingest_items
from pipeline.joints import JOINT_INDEX

pytestmark = pytest.mark.datasets


@pytest.fixture(scope="module")
def kinder_gator(kinder_gator_dir):
    """All 1,159 Kinder-Gator trials ingested once with the KG-10 label set (~8 s)."""
    return ingest_directory("kinder-gator", kinder_gator_dir, IngestSettings(), "kg10")


@pytest.fixture(scope="module")
def utk(utkinect_dir):
    return ingest_directory("utkinect", utkinect_dir, IngestSettings())


@pytest.fixture(scope="module")
def irds_data(irds_dir):
    return ingest_directory("irds", irds_dir, IngestSettings())


# ----------------------------------------------------------------------------- Kinder-Gator


def test_kinder_gator_every_file_accounted_for(kinder_gator, kinder_gator_dir):
    recs, ledger = kinder_gator
    files = sorted(str(p) for p in Path(kinder_gator_dir).rglob("*.csv"))
    assert len(files) == 1159
    assert sorted(ledger["source_path"]) == files  # one row per file, no file twice
    counts = ledger_counts(ledger)
    assert counts["processed"] + counts["quarantined"] == 1159
    assert (counts["processed"], counts["quarantined"]) == (1158, 1)
    assert len(recs) == 1158
    assert ledger["subject"].nunique() == 20
    assert (ledger["kinect_version"] == 1).all()
    assert ledger["source_sha256"].str.fullmatch(r"[0-9a-f]{64}").all()
    assert (ledger["sensor"] == "kinect_v1").all()
    assert ledger.loc[ledger["status"] == "processed", "n_partial_rows_dropped"].sum() == 0


def test_kinder_gator_quarantine_is_the_one_collapsed_skeleton(kinder_gator):
    _, ledger = kinder_gator
    bad = ledger[ledger["status"] == "quarantined"]
    assert list(bad["recording_id"]) == ["kg_p934_37"]  # Make-the-letter-C, adult 934
    assert list(bad["reason_code"]) == ["bone_unstable"]
    assert "SpineShoulder–ShoulderLeft 0.95" in bad["reason"].iloc[0]


def test_kg10_yields_280_recordings(kinder_gator):
    _, ledger = kinder_gator
    kg10 = ledger[ledger["label"] != ""]
    assert len(kg10) == 280 and (kg10["status"] == "processed").all()
    # 20 trials per motion name: 40 for the four merged one-side/other-side classes, 20 otherwise.
    names_per_class = pd.Series(LABEL_SETS["kg10"]).value_counts()
    assert kg10["label"].value_counts().to_dict() == (20 * names_per_class).to_dict()
    assert sorted(names_per_class[names_per_class == 2].index) == [
        "arm_side_raise", "hand_raise", "knee_raise", "leg_side_lift",
    ]  # fmt: skip
    assert kg10["subject"].nunique() == 20
    assert set(kg10["motion"]) == set(LABEL_SETS["kg10"])


def test_kinder_gator_repeated_timestamps_dropped(kinder_gator):
    _, ledger = kinder_gator
    # 55 files repeat a timestamp (with different joint values); the first frame is kept.
    assert ledger["n_duplicates_dropped"].sum() == 88
    assert (ledger["n_duplicates_dropped"] > 0).sum() == 55
    assert (ledger["n_frames_raw"].between(50, 525)).all()
    assert ledger["n_frames_raw"].median() == 155


def test_kinder_gator_values_match_the_raw_text(kinder_gator, kinder_gator_dir):
    recs, _ = kinder_gator
    rec = next(r for r in recs if r.recording_id == "kg_p565_01")
    path = next(Path(kinder_gator_dir).rglob("POSE-p565_01-*.csv"))
    first = path.read_text().splitlines()[1].split(",")
    stamps = [float(line.split(",")[0]) for line in path.read_text().splitlines()[1:3]]
    assert_allclose(rec.positions[0, JOINT_INDEX["SpineBase"]], [float(v) for v in first[1:4]])
    assert_allclose(rec.positions[0, JOINT_INDEX["Head"]], [float(v) for v in first[10:13]])
    assert_allclose(rec.time_s[1], (stamps[1] - stamps[0]) / 1000.0)
    assert (rec.subject, rec.motion, rec.extra["group"]) == ("565", "Raise-your-hand", "Adults")


def test_kinder_gator_subset_fast(kinder_gator_dir):
    """One participant's 58 trials, read + validated on their own (a quick smoke check)."""
    items, rows = discover(
        "kinder-gator", Path(kinder_gator_dir) / "Children", IngestSettings(), "kg10"
    )
    items = [i for i in items if i.metadata["subject"] == "106"]
    recs, ledger = ingest_items(items, IngestSettings())
    assert rows == [] and len(items) == 58 and len(recs) == 58
    assert sum(1 for r in ledger if r["label"]) == 14


# ----------------------------------------------------------------------------- UTKinect


def test_utkinect_199_segments_and_the_nan_carry(utk):
    recs, ledger = utk
    assert len(ledger) == 200
    counts = ledger_counts(ledger)
    assert (counts["processed"], counts["quarantined"]) == (199, 1)
    bad = ledger[ledger["status"] == "quarantined"].iloc[0]
    assert (bad["recording_id"], bad["reason_code"]) == ("utk_s10_e02_carry", "segment_nan")
    assert "NaN in actionLabel.txt" in bad["reason"]
    assert ledger["subject"].nunique() == 10 and ledger["label"].nunique() == 10
    assert len({r.recording_id for r in recs}) == 199


def test_utkinect_segment_matches_raw_frames(utk, utkinect_dir):
    recs, _ = utk
    walk = next(r for r in recs if r.recording_id == "utk_s01_e01_walk")  # walk: 252 390
    raw = np.loadtxt(Path(utkinect_dir) / "joints" / "joints_s01_e01.txt")
    inside = raw[(raw[:, 0] >= 252) & (raw[:, 0] <= 390)]
    ids, first = np.unique(inside[:, 0], return_index=True)
    assert_allclose(walk.time_s, ids / 30.0)
    assert walk.extra["n_frames_raw"] == len(inside)
    assert walk.extra["n_duplicates_dropped"] == len(inside) - len(ids)
    assert_allclose(walk.positions[:, JOINT_INDEX["SpineBase"]], inside[first, 1:4])
    assert_allclose(walk.positions[:, JOINT_INDEX["Neck"]], inside[first, 7:10])  # ShoulderCenter


def test_utkinect_repeated_frame_ids_inside_segments(utk):
    _, ledger = utk
    assert ledger["n_duplicates_dropped"].sum() == 169  # of the 542 repeats in the files


def test_utkinect_modified_labels(utkinect_dir):
    settings = IngestSettings(utkinect_labels="modified")
    recs, ledger = ingest_directory("utkinect", utkinect_dir, settings)
    assert (ledger["status"] == "processed").sum() == 199
    walk = next(r for r in recs if r.recording_id == "utk_s01_e02_walk")  # 154 192 → 154 270
    assert walk.extra["segment_end_frame"] == 270.0


# ----------------------------------------------------------------------------- IRDS


def test_irds_188_recordings_with_states(irds_data, irds_dir):
    recs, ledger = irds_data
    assert len(ledger) == 188 and (ledger["status"] == "processed").all()
    assert set(ledger["subject"]) == {"215", "216", "217"}
    assert (ledger["kinect_version"] == 2).all()
    # Tracking states preserved: the raw text holds 5,904 "Inferred" samples and no NotTracked.
    assert ledger["n_inferred_samples"].sum() == 5904
    assert sum(int((r.states == 0).sum()) for r in recs) == 0
    assert ledger["motion"].nunique() == 9


def test_irds_inferred_counts_match_the_text(irds_data, irds_dir):
    recs, ledger = irds_data
    by_id = dict(zip(ledger["recording_id"], ledger["n_inferred_samples"], strict=True))
    files = sorted((Path(irds_dir) / "RawDataCopy").glob("*.txt"))
    for path in files[::20]:
        expected = len(re.findall(r",Inferred,", path.read_text()))
        assert by_id[f"irds_{path.stem}"] == expected


def test_irds_values_match_the_raw_text(irds_data, irds_dir):
    recs, _ = irds_data
    rec = next(r for r in recs if r.recording_id == "irds_215_18_0_1_1_stand")
    line = (Path(irds_dir) / "RawDataCopy" / "215_18_0_1_1_stand.txt").read_text().splitlines()[1]
    fields = line.replace("(", "").replace(")", "").split(",")
    head = 3 + 7 * JOINT_INDEX["Head"]
    assert fields[head] == "Head"
    assert_allclose(
        rec.positions[0, JOINT_INDEX["Head"]], [float(v) for v in fields[head + 2 : head + 5]]
    )
    assert rec.extra["time_origin_ms"] == float(fields[2])


def test_irds_positions_and_wheelchair(irds_data):
    _, ledger = irds_data
    frame = pd.DataFrame({"id": ledger["recording_id"]})
    assert frame["id"].str.endswith("_wheelchair").sum() == 61
    assert frame["id"].str.endswith("_stand").sum() == 127


def test_ledger_rows_reload_the_same_recordings(utk, kinder_gator):
    from pipeline.ingest.sources import load_ledger_recording

    for recs, ledger, rid in [(*utk, "utk_s05_e02_pickUp"), (*kinder_gator, "kg_p106_13")]:
        rec = next(r for r in recs if r.recording_id == rid)
        row = ledger[ledger["recording_id"] == rid].iloc[0]
        back = load_ledger_recording(row)
        assert_allclose(back.positions, rec.positions, equal_nan=True)
        assert back.extra["label"] == row["label"]


def test_every_real_dataset_passes_the_accounting(
    kinder_gator, kinder_gator_dir, utk, utkinect_dir, irds_data, irds_dir
):
    from pipeline.ingest.accounting import check_accounting

    assert check_accounting("kinder-gator", kinder_gator_dir, kinder_gator[1])["raw_files"] == 1159
    assert check_accounting("utkinect", utkinect_dir, utk[1])["raw_files"] > 0
    assert check_accounting("irds", irds_dir, irds_data[1])["raw_files"] == 188
    assert (irds_data[1]["sensor"] == "kinect_v2").all() and (utk[1]["sensor"] == "kinect_v1").all()


def test_new_plausibility_rules_quarantine_no_real_recording(kinder_gator, utk, irds_data):
    new = {
        "frozen",
        "teleport",
        "mostly_inferred",
        "too_long",
        "mirrored",
        "wrong_delimiter",
        "unsafe_name",
    }
    for _, ledger in (kinder_gator, utk, irds_data):
        assert not set(ledger["reason_code"]) & new
