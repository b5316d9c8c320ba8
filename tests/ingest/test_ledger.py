"""The ledger: schema, round trip, counts, atomic writes."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pyarrow as pa
import pyarrow.parquet as pq
import pytest

from pipeline.errors import DataContractError
from pipeline.ingest import ledger as L
from tests.ingest.skeletons import standing_recording, with_partial_tracking

CONTRACT_COLUMNS = (
    "recording_id dataset subject motion label repetition source source_path source_sha256 "
    "kinect_version status reason_code reason n_frames_raw n_duplicates_dropped "
    "n_inferred_samples inferred_fraction n_partial_rows_dropped sensor"
).split()


def _rows():
    good = L.ledger_row(with_partial_tracking(standing_recording(recording_id="a")))
    bad = L.quarantine_row(
        {"recording_id": "b", "source": "canonical", "source_path": "/x/b.csv"},
        "non_numeric", "non-numeric value 'abc' in column Head_x, data row 3",
    )  # fmt: skip
    return [good, bad]


def test_columns_are_the_documented_contract():
    assert list(L.LEDGER_COLUMNS) == CONTRACT_COLUMNS


def test_ledger_row_counts_inferred_samples():
    row = L.ledger_row(with_partial_tracking(standing_recording()))
    # 10 WristLeft + 10 FootLeft frames inferred; usable = 60*25 - 3 (AnkleRight) - 60 (ThumbRight)
    assert row["n_inferred_samples"] == 20
    assert row["inferred_fraction"] == pytest.approx(20 / (60 * 25 - 63))
    assert (row["status"], row["label"], row["kinect_version"]) == ("processed", "arm_raise", 2)


def test_round_trip_with_explicit_schema(tmp_path):
    path = L.write_ledger(_rows(), tmp_path / "recordings.parquet")
    schema = pq.read_schema(path)
    assert schema.names == CONTRACT_COLUMNS
    assert schema.field("repetition").type == pa.int64()
    assert schema.field("inferred_fraction").type == pa.float64()
    assert schema.field("reason").type == pa.string()
    back = L.read_ledger(path)
    assert list(back["recording_id"]) == ["a", "b"]
    assert list(back["status"]) == ["processed", "quarantined"]
    assert back.loc[1, "reason_code"] == "non_numeric"
    assert back.loc[1, "n_frames_raw"] == 0 and back.loc[0, "n_frames_raw"] == 60


def test_extra_columns_from_later_stages_are_kept(tmp_path):
    frame = L.ledger_frame(_rows())
    frame["n_frames"] = [55, 0]
    frame["duration_s"] = [1.9, np.nan]
    back = L.read_ledger(L.write_ledger(frame, tmp_path / "l.parquet"))
    assert list(back.columns[-2:]) == ["n_frames", "duration_s"]
    assert back.loc[0, "n_frames"] == 55


def test_empty_ledger_round_trips(tmp_path):
    back = L.read_ledger(L.write_ledger([], tmp_path / "l.parquet"))
    assert len(back) == 0 and list(back.columns) == CONTRACT_COLUMNS


def test_contract_violations_are_refused():
    rows = _rows()
    with pytest.raises(DataContractError, match="status"):
        L.ledger_frame([{**rows[0], "status": "ok"}])
    with pytest.raises(DataContractError, match="repeat"):
        L.ledger_frame([rows[0], rows[0]])
    with pytest.raises(DataContractError, match="lacks columns: label"):
        L.ledger_frame(pd.DataFrame(rows).drop(columns=["label"]))


def test_counts_for_the_summary():
    rows = _rows() + [L.quarantine_row({"recording_id": "c"}, "non_numeric", "x")]
    rows[0]["n_duplicates_dropped"] = 4
    counts = L.ledger_counts(L.ledger_frame(rows))
    assert counts == {
        "total": 3, "processed": 1, "quarantined": 2, "labelled": 1,
        "by_reason": {"non_numeric": 2}, "n_duplicates_dropped": 4,
    }  # fmt: skip
    text = L.format_counts(counts)
    assert "3 recordings: 1 processed (1 labelled), 2 quarantined" in text
    assert "quarantined non_numeric: 2" in text


def test_interrupted_write_leaves_the_old_ledger(tmp_path, monkeypatch):
    path = L.write_ledger(_rows(), tmp_path / "l.parquet")
    before = path.read_bytes()

    def broken(table, where):
        open(where, "wb").write(b"half")
        raise KeyboardInterrupt

    monkeypatch.setattr(pq, "write_table", broken)
    with pytest.raises(KeyboardInterrupt):
        L.write_ledger(_rows()[:1], path)
    assert path.read_bytes() == before
    assert [p.name for p in tmp_path.iterdir()] == ["l.parquet"]


def test_read_ledger_errors_are_contract_errors(tmp_path):
    with pytest.raises(DataContractError, match="run `kinect-nao ingest` first"):
        L.read_ledger(tmp_path / "missing.parquet")
    (tmp_path / "bad.parquet").write_bytes(b"not parquet")
    with pytest.raises(DataContractError, match="not a readable Parquet ledger"):
        L.read_ledger(tmp_path / "bad.parquet")
