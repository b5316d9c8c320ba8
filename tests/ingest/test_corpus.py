"""The bad-input corpus (tests/ingest/corpus.py): every class ends as its expected ledger row."""

from __future__ import annotations

from pathlib import Path

import pytest

from pipeline.config import IngestSettings
from pipeline.ingest.ledger import PROCESSED, QUARANTINED
from pipeline.ingest.sources import ingest_directory
from tests.ingest.corpus import NEW_CASES, Case, all_cases, write_case


def _ingest(case: Case, tmp_path: Path):
    raw = write_case(case, tmp_path / "raw")
    recs, ledger = ingest_directory("canonical", raw, IngestSettings(**case.settings))
    listed = ledger[ledger["recording_id"] == "rec001"]
    assert len(listed) == 1, "every manifest row ends in exactly one ledger row"
    return recs, listed.iloc[0]


def test_corpus_has_at_least_thirty_classes():
    cases = all_cases()
    assert len(cases) >= 30
    assert len({c.name for c in cases}) == len(cases)
    assert all(c.status in (PROCESSED, QUARANTINED) and c.why for c in cases)


@pytest.mark.parametrize("case", NEW_CASES, ids=[c.name for c in NEW_CASES])
def test_corpus_case_ends_as_expected(case: Case, tmp_path: Path):
    recs, row = _ingest(case, tmp_path)
    assert row["status"] == case.status, row["reason"]
    assert row["reason_code"] == case.code, row["reason"]
    assert case.text in row["reason"]
    assert "\n" not in row["reason"] and len(row["reason"]) < 400, "one short line"
    for key, value in case.check.items():
        assert row[key] == value, key
    assert len(recs) == (1 if case.status == PROCESSED else 0)


def test_semicolon_reason_is_exactly_one_line(tmp_path: Path):
    case = next(c for c in NEW_CASES if c.name == "semicolon_delimited")
    _, row = _ingest(case, tmp_path)
    assert row["reason"] == "semicolon-delimited; this format is comma-separated"


def test_kinect_v1_canonical_file_gets_the_v1_pelvis_frame(tmp_path: Path):
    from pipeline.config import PreprocessSettings
    from pipeline.preprocess.run import pelvis_up_for

    case = next(c for c in NEW_CASES if c.name == "kinect_v1_detected")
    recs, _ = _ingest(case, tmp_path)
    (rec,) = recs
    settings = PreprocessSettings()
    assert pelvis_up_for(rec, settings) == settings.v1_pelvis_up
    # Neck is filled from SpineShoulder (v1 ShoulderCenter), as the v1 adapters do.
    from pipeline.joints import JOINT_INDEX

    neck, top = JOINT_INDEX["Neck"], JOINT_INDEX["SpineShoulder"]
    assert (rec.positions[:, neck] == rec.positions[:, top]).all()


def test_v2_file_declared_v2_stays_v2_even_without_thumbs(tmp_path: Path):
    from tests.ingest.corpus import V2_ONLY, never_tracked, recording_edit, set_manifest

    case = Case("declared_v2", QUARANTINED, "joint_never_tracked", "Neck", "",
                recording_edit(never_tracked(V2_ONLY)), manifest=set_manifest(sensor="kinect_v2"))  # fmt: skip
    _, row = _ingest(case, tmp_path)
    assert (row["status"], row["reason_code"], row["sensor"]) == (
        QUARANTINED,
        "joint_never_tracked",
        "kinect_v2",
    )
