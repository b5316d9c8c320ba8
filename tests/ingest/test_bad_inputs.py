"""One fixture per bad-input class: each ends as exactly one quarantined ledger row.

Every fixture starts from a good canonical recording (which passes: see
``test_good_file_with_partial_tracking_passes``) and breaks one thing.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from pipeline.config import IngestSettings
from pipeline.errors import InputFileError
from pipeline.ingest.canonical import manifest_row, write_canonical_csv, write_manifest
from pipeline.ingest.sources import ingest_directory, read_recording_file
from pipeline.joints import JOINT_INDEX
from pipeline.recording import Recording
from tests.ingest.skeletons import standing_recording, with_partial_tracking

Mutation = Callable[[Path], None]


def _frame_edit(edit: Callable[[pd.DataFrame], pd.DataFrame | None]) -> Mutation:
    def mutate(path: Path) -> None:
        frame = pd.read_csv(path)
        out = edit(frame)
        (frame if out is None else out).to_csv(path, index=False)

    return mutate


def _text_edit(edit: Callable[[str], str]) -> Mutation:
    def mutate(path: Path) -> None:
        path.write_text(edit(path.read_text()))

    return mutate


def _bytes(data: bytes) -> Mutation:
    return lambda path: path.write_bytes(data)


def _recording_edit(edit: Callable[[Recording], Recording]) -> Mutation:
    def mutate(path: Path) -> None:
        write_canonical_csv(edit(with_partial_tracking(standing_recording())), path)

    return mutate


def _set(frame: pd.DataFrame, rows, col: str, value) -> None:
    frame[col] = frame[col].astype(object)
    frame.loc[rows, col] = value


def _scaled(rec: Recording, factor: float) -> Recording:
    return dataclasses.replace(rec, positions=rec.positions * factor)


def _mirrored(rec: Recording) -> Recording:
    pos = rec.positions.copy()
    pos[..., 0] *= -1.0  # x flipped
    return dataclasses.replace(rec, positions=pos)


def _left_right_swapped(rec: Recording) -> Recording:
    from pipeline.joints import KINECT_V2_JOINTS

    order = [
        JOINT_INDEX[j.replace("Left", "#").replace("Right", "Left").replace("#", "Right")]
        for j in KINECT_V2_JOINTS
    ]
    return dataclasses.replace(rec, positions=rec.positions[:, order], states=rec.states[:, order])


def _never_tracked(joint: str) -> Callable[[Recording], Recording]:
    def edit(rec: Recording) -> Recording:
        states = rec.states.copy()
        states[:, JOINT_INDEX[joint]] = 0
        return dataclasses.replace(rec, states=states)

    return edit


def _wild_wrist(rec: Recording) -> Recording:
    rng = np.random.default_rng(0)
    pos = rec.positions.copy()
    w, e = JOINT_INDEX["WristRight"], JOINT_INDEX["ElbowRight"]
    # Forearm "length" all over the place (median 0.25 m, robust CV ≈ 1.0).
    lengths = np.clip(0.25 * np.exp(rng.normal(0.0, 1.5, rec.n_frames)), 0.03, 0.85)
    direction = np.array([0.0, -1.0, 0.0])
    pos[:, w] = pos[:, e] + lengths[:, None] * direction
    return dataclasses.replace(rec, positions=pos)


# (fixture id, mutation, expected reason_code, text the reason must contain)
BAD_INPUTS: list[tuple[str, Mutation, str, str]] = [
    (
        "binary",
        _bytes(b"\x89PNG\r\n\x1a\n\x00\x00\x00\rIHDR" + bytes(range(256))),
        "binary",
        "binary file",
    ),
    ("not_utf8", _bytes("time_s,x\n1,é\n".encode("latin-1")), "binary", "not UTF-8"),
    ("empty", _bytes(b""), "empty", "file is empty"),
    ("whitespace_only", _bytes(b"\n\n  \n"), "empty", "file is empty"),
    ("header_only", _text_edit(lambda t: t.splitlines()[0] + "\n"), "header_only", "header only"),
    (
        "short_row",
        _text_edit(lambda t: t.replace("\n", "\n0.0,1,2\n", 1)),
        "malformed",
        "malformed CSV: data row 1 has 3 fields, the header has 101",
    ),
    (
        "long_row",
        _text_edit(lambda t: t.rstrip("\n") + ",7,7\n"),
        "malformed",
        "malformed CSV: data row 60 has 103 fields, the header has 101",
    ),
    (
        "missing_column",
        _frame_edit(lambda f: f.drop(columns=["Head_x"])),
        "bad_columns",
        "missing columns: Head_x",
    ),
    (
        "unexpected_column",
        _frame_edit(
            lambda f: pd.concat([f, pd.DataFrame({"Pelvis_x": 0.0}, index=f.index)], axis=1)
        ),
        "bad_columns",
        "unexpected columns: Pelvis_x",
    ),
    (
        "non_numeric",
        _frame_edit(lambda f: _set(f, 7, "ElbowLeft_y", "abc")),
        "non_numeric",
        "non-numeric value 'abc' in column ElbowLeft_y, data row 8",
    ),
    (
        "non_numeric_time",
        _frame_edit(lambda f: _set(f, 0, "time_s", "00:00:01")),
        "non_numeric",
        "column time_s, data row 1",
    ),
    (
        "bad_state",
        _frame_edit(lambda f: _set(f, 4, "Head_state", 3)),
        "bad_state",
        "tracking state 3 in column Head_state, data row 5",
    ),
    (
        "missing_state",
        _frame_edit(lambda f: _set(f, 4, "Head_state", np.nan)),
        "bad_state",
        "tracking state missing",
    ),
    (
        "nan_in_tracked",
        _frame_edit(lambda f: _set(f, 10, "KneeLeft_z", np.nan)),
        "nan_tracked",
        "NaN/inf coordinates in a tracked joint (KneeLeft)",
    ),
    (
        "inf_in_tracked",
        _frame_edit(lambda f: _set(f, 10, "HandLeft_x", np.inf)),
        "nan_tracked",
        "HandLeft",
    ),
    (
        "time_decreasing",
        _frame_edit(lambda f: _set(f, 30, "time_s", 0.5)),
        "time_not_increasing",
        "timestamps decrease at frame 31: 0.5 s after 0.96667 s",
    ),
    (
        "time_nan",
        _frame_edit(lambda f: _set(f, 30, "time_s", np.nan)),
        "bad_time",
        "timestamp of frame 31 is not a number",
    ),
    (
        "too_few_frames",
        _frame_edit(lambda f: f.iloc[:10]),
        "too_few_frames",
        "only 10 frames, at least 15 needed",
    ),
    (
        "out_of_volume",
        _frame_edit(lambda f: _set(f, 12, "FootLeft_z", 12.5)),
        "out_of_volume",
        "first FootLeft at frame 13",
    ),
    (
        "behind_sensor",
        _recording_edit(lambda r: dataclasses.replace(r, positions=r.positions - [0, 0, 2.45])),
        "out_of_volume",
        "outside the camera volume",
    ),
    (
        "millimetres",
        _recording_edit(lambda r: _scaled(r, 1000.0)),
        "millimetres",
        "values look like millimetres (median depth 2499) — convert to metres",
    ),
    (
        "never_tracked_head",
        _recording_edit(_never_tracked("Head")),
        "joint_never_tracked",
        "never tracked but needed by the mapping: Head",
    ),
    (
        "never_tracked_knee",
        _recording_edit(_never_tracked("KneeRight")),
        "joint_never_tracked",
        "KneeRight",
    ),
    (
        "bones_too_long",
        _recording_edit(lambda r: _scaled(r, 2.5)),
        "bone_length",
        "implausible bone length",
    ),
    ("bones_unstable", _recording_edit(_wild_wrist), "bone_unstable", "ElbowRight–WristRight"),
    (
        "mirrored_x",
        _recording_edit(_mirrored),
        "mirrored",
        "mirrored skeleton (left/right swapped or x flipped)",
    ),
    (
        "left_right_swapped",
        _recording_edit(_left_right_swapped),
        "mirrored",
        "faces away from the sensor in 100% of frames",
    ),
]


def _ingest_one(
    tmp_path: Path, mutate: Mutation, settings: IngestSettings | None = None
) -> pd.Series:
    rec = with_partial_tracking(standing_recording())
    raw = tmp_path / "raw"
    path = write_canonical_csv(rec, raw / "rec001.csv")
    mutate(path)
    write_manifest([manifest_row(rec, "rec001.csv")], raw / "manifest.csv")
    recs, ledger = ingest_directory("canonical", raw, settings or IngestSettings())
    assert len(ledger) == 1, "every raw file ends in exactly one ledger row"
    return ledger.iloc[0]


def test_good_file_with_partial_tracking_passes(tmp_path):
    row = _ingest_one(tmp_path, lambda p: None)
    assert row["status"] == "processed", row["reason"]
    assert row["n_inferred_samples"] == 20
    assert row["reason_code"] == "" and row["reason"] == ""


@pytest.mark.parametrize(
    ("mutate", "code", "text"),
    [pytest.param(m, c, t, id=i) for i, m, c, t in BAD_INPUTS],
)
def test_bad_input_is_quarantined_with_reason(tmp_path, mutate, code, text):
    row = _ingest_one(tmp_path, mutate)
    assert row["status"] == "quarantined"
    assert row["reason_code"] == code, row["reason"]
    assert text in row["reason"]
    assert row["recording_id"] == "rec001"
    assert row["source_path"].endswith("rec001.csv")


@pytest.mark.parametrize(
    ("mutate", "code"),
    [pytest.param(m, c, id=i) for i, m, c, _ in BAD_INPUTS],
)
def test_bad_input_raises_input_file_error_when_read_directly(tmp_path, mutate, code):
    rec = with_partial_tracking(standing_recording())
    path = write_canonical_csv(rec, tmp_path / "rec001.csv")
    mutate(path)
    with pytest.raises(InputFileError) as info:
        read_recording_file(path, source="canonical")
    assert info.value.code == code
    assert info.value.path == str(path)


def test_file_over_size_limit_is_quarantined(tmp_path):
    settings = IngestSettings(max_file_mb=0.01)  # the good file is ~60 KB
    row = _ingest_one(tmp_path, lambda p: None, settings)
    assert row["reason_code"] == "too_large"
    assert "over the 0.01 MiB limit" in row["reason"]
    assert row["source_sha256"] != ""


def test_unreadable_file_is_quarantined(tmp_path, monkeypatch):
    original = Path.read_bytes

    def denied(self):
        if self.name == "rec001.csv":
            raise PermissionError(13, "Permission denied")
        return original(self)

    monkeypatch.setattr(Path, "read_bytes", denied)
    row = _ingest_one(tmp_path, lambda p: None)
    assert row["reason_code"] == "unreadable"
    assert "cannot read file: Permission denied" in row["reason"]


def test_a_folder_in_place_of_a_file_is_unreadable(tmp_path):
    def make_folder(path: Path) -> None:
        path.unlink()
        path.mkdir()

    row = _ingest_one(tmp_path, make_folder)
    assert (row["reason_code"], row["reason"]) == ("unreadable", "not a regular file")


def test_exact_duplicate_rows_are_dropped_and_counted(tmp_path):
    def duplicate(path: Path) -> None:
        lines = path.read_text().splitlines()
        lines[11:11] = [lines[10], lines[10]]  # frame 10 three times
        path.write_text("\n".join(lines) + "\n")

    row = _ingest_one(tmp_path, duplicate)
    assert row["status"] == "processed"
    assert (row["n_frames_raw"], row["n_duplicates_dropped"]) == (62, 2)


def test_repeated_timestamp_with_other_values_keeps_the_first(tmp_path):
    rec = with_partial_tracking(standing_recording())
    t = rec.time_s.copy()
    t[21] = t[20]
    path = write_canonical_csv(dataclasses.replace(rec, time_s=t), tmp_path / "r.csv")
    back = read_recording_file(path)
    assert back.n_frames == 59 and back.extra["n_duplicates_dropped"] == 1
    np.testing.assert_allclose(back.positions[20, 0], rec.positions[20, 0], atol=1e-5)
    np.testing.assert_allclose(back.positions[21, 0], rec.positions[22, 0], atol=1e-5)


def test_mirror_check_can_be_switched_off(tmp_path):
    row = _ingest_one(tmp_path, _recording_edit(_mirrored), IngestSettings(mirror_check=False))
    assert row["status"] == "processed"


def test_manifest_problems_become_ledger_rows(tmp_path):
    raw = tmp_path / "raw"
    good = standing_recording(recording_id="good")
    write_canonical_csv(good, raw / "good.csv")
    write_canonical_csv(standing_recording(recording_id="stray"), raw / "stray.csv")
    write_manifest(
        [
            manifest_row(good, "good.csv"),
            manifest_row(good, "good.csv"),  # repeats the id
            {**manifest_row(good, "gone.csv"), "recording_id": "gone"},  # file missing
        ],
        raw / "manifest.csv",
    )
    recs, ledger = ingest_directory("canonical", raw, IngestSettings())
    by_code = dict(zip(ledger["reason_code"], ledger["recording_id"], strict=True))
    assert [r.recording_id for r in recs] == ["good"]
    assert by_code == {
        "": "good",
        "duplicate_id": "good",
        "file_missing": "gone",
        "not_in_manifest": "stray",
    }
    assert len(ledger) == 4
    reasons = dict(zip(ledger["reason_code"], ledger["reason"], strict=True))
    assert "manifest.csv row 2" in reasons["duplicate_id"]
    assert "points at a missing file: gone.csv" in reasons["file_missing"]


def test_unreadable_manifest_is_a_ledger_row_not_a_crash(tmp_path):
    raw = tmp_path / "raw"
    (raw / "a").mkdir(parents=True)
    (raw / "a" / "manifest.csv").write_bytes(b"\x00\x01\x02")
    ok = standing_recording(recording_id="ok")
    write_canonical_csv(ok, raw / "b" / "ok.csv")
    write_manifest([manifest_row(ok, "ok.csv")], raw / "b" / "manifest.csv")
    recs, ledger = ingest_directory("canonical", raw, IngestSettings())
    assert [r.recording_id for r in recs] == ["ok"]
    bad = ledger[ledger["status"] == "quarantined"].iloc[0]
    assert bad["reason_code"] == "manifest_invalid"
    assert "binary" in bad["reason"]


def test_unexpected_reader_exception_is_quarantined_not_raised(tmp_path, monkeypatch):
    import pipeline.ingest.canonical as canonical

    def explode(raw, **metadata):
        raise IndexError("index 7 is out of bounds")

    monkeypatch.setattr(canonical, "recording_from_text", explode)
    row = _ingest_one(tmp_path, lambda p: None)
    assert (row["status"], row["reason_code"]) == ("quarantined", "reader_error")
    assert row["reason"] == "unexpected IndexError while reading: index 7 is out of bounds"


def test_quarantined_canonical_rows_keep_the_manifest_source(tmp_path):
    row = _ingest_one(tmp_path, _bytes(b""))
    assert row["source"] == "canonical"
    raw = tmp_path / "raw2"
    rec = standing_recording()
    write_canonical_csv(rec, raw / "a.csv").write_bytes(b"")
    write_manifest([{**manifest_row(rec, "a.csv"), "source": "synthetic"}], raw / "manifest.csv")
    _, ledger = ingest_directory("canonical", raw, IngestSettings())
    assert (ledger.loc[0, "source"], ledger.loc[0, "reason_code"]) == ("synthetic", "empty")
