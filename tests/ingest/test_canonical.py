"""Canonical CSV + manifest: round trip, state handling, nested manifests."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from numpy.testing import assert_allclose, assert_array_equal

from pipeline.errors import InputFileError
from pipeline.ingest.canonical import (
    MANIFEST_COLUMNS,
    canonical_columns,
    read_canonical_csv,
    read_manifest,
    write_canonical_csv,
    write_recordings,
)
from pipeline.ingest.sources import discover, ingest_directory, read_recording_file
from pipeline.joints import JOINT_INDEX
from pipeline.recording import sha256_file
from tests.ingest.skeletons import standing_recording


def test_round_trip_keeps_values_states_and_nan(tmp_path, good_recording):
    path = write_canonical_csv(good_recording, tmp_path / "r.csv")
    rec = read_canonical_csv(path, recording_id="r", dataset="d", motion="m", repetition=3)
    assert rec.recording_id == "r" and rec.dataset == "d" and rec.repetition == 3
    assert rec.kinect_version == 2 and rec.source == "canonical"
    assert_array_equal(rec.states, good_recording.states)
    assert_allclose(rec.time_s, good_recording.time_s, atol=1e-5)
    used = good_recording.states != 0
    assert_allclose(rec.positions[used], good_recording.positions[used], atol=1e-5)
    assert np.isnan(rec.positions[~used]).all()
    assert rec.source_sha256 == sha256_file(path)
    assert rec.extra["n_frames_raw"] == 60


def test_state_zero_with_zero_coordinates_becomes_nan(tmp_path):
    rec = standing_recording(n_frames=20)
    frame = pd.read_csv(write_canonical_csv(rec, tmp_path / "a.csv"))
    frame.loc[3:5, ["Head_x", "Head_y", "Head_z"]] = 0.0  # how the SDK reports a lost joint
    frame.loc[3:5, "Head_state"] = 0
    frame.to_csv(tmp_path / "b.csv", index=False)
    back = read_canonical_csv(tmp_path / "b.csv")
    head = JOINT_INDEX["Head"]
    assert np.isnan(back.positions[3:6, head]).all()
    assert np.isfinite(back.positions[6:, head]).all()
    assert_array_equal(back.states[3:6, head], [0, 0, 0])


def test_columns_in_any_order_are_accepted(tmp_path):
    rec = standing_recording(n_frames=20)
    frame = pd.read_csv(write_canonical_csv(rec, tmp_path / "a.csv"))
    frame[frame.columns[::-1]].to_csv(tmp_path / "rev.csv", index=False)
    back = read_canonical_csv(tmp_path / "rev.csv")
    assert_allclose(back.positions, rec.positions, atol=1e-5)


def test_read_manifest_resolves_paths_relative_to_manifest(canonical_dir):
    table = read_manifest(canonical_dir / "manifest.csv")
    assert list(table.columns[: len(MANIFEST_COLUMNS)]) == list(MANIFEST_COLUMNS)
    assert table["repetition"].dtype == np.int64
    assert table.loc[0, "resolved_path"] == str((canonical_dir / "rec001.csv").resolve())


def test_manifest_without_columns_is_refused(tmp_path):
    (tmp_path / "manifest.csv").write_text("recording_id,path\na,a.csv\n")
    with pytest.raises(InputFileError) as info:
        read_manifest(tmp_path / "manifest.csv")
    assert info.value.code == "manifest_invalid"
    assert "dataset" in info.value.reason


def test_manifest_with_bad_repetition_is_refused(tmp_path):
    (tmp_path / "manifest.csv").write_text(
        ",".join(MANIFEST_COLUMNS) + "\na,a.csv,d,s,m,two,synthetic\n"
    )
    with pytest.raises(InputFileError, match="repetition 'two' is not an integer"):
        read_manifest(tmp_path / "manifest.csv")


def test_nested_manifests_are_found(tmp_path):
    a = [standing_recording(recording_id=f"a{i}", seed=i) for i in range(2)]
    b = [standing_recording(recording_id="b0", seed=5)]
    write_recordings(a, tmp_path / "raw" / "synthetic", subdir="csv")
    write_recordings(b, tmp_path / "raw" / "other")
    items, rows = discover("canonical", tmp_path / "raw", _settings())
    assert sorted(i.item_id for i in items) == ["a0", "a1", "b0"]
    assert rows == []
    recs, ledger = ingest_directory("canonical", tmp_path / "raw", _settings())
    assert len(recs) == 3 and (ledger["status"] == "processed").all()
    assert set(ledger["source"]) == {"canonical"}


def test_no_manifest_is_one_clear_error(tmp_path):
    write_canonical_csv(standing_recording(), tmp_path / "x.csv")
    with pytest.raises(InputFileError, match="no manifest.csv in this folder or below"):
        discover("canonical", tmp_path, _settings())


def test_read_recording_file_detects_canonical(canonical_dir):
    rec = read_recording_file(canonical_dir / "rec001.csv")
    assert rec.recording_id == "rec001" and rec.n_frames == 60


def test_canonical_header_is_the_writer_header(tmp_path):
    path = write_canonical_csv(standing_recording(n_frames=5), tmp_path / "h.csv")
    assert Path(path).read_text().splitlines()[0].split(",") == canonical_columns()


def _settings():
    from pipeline.config import IngestSettings

    return IngestSettings()
