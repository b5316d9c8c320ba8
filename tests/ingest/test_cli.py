"""``kinect-nao ingest``: outputs, summary, one-line errors, never a traceback."""

from __future__ import annotations

import json

import pytest

from flows.cli import main
from pipeline.ingest.canonical import manifest_row, write_canonical_csv, write_manifest
from pipeline.ingest.ledger import read_ledger
from tests.ingest.skeletons import standing_recording, with_partial_tracking
from tests.ingest.test_bad_inputs import BAD_INPUTS


@pytest.fixture
def mixed_dir(tmp_path):
    """One good canonical file plus one file per bad-input class, all in one manifest."""
    raw = tmp_path / "raw"
    rows = []
    for name, mutate, _, _ in [("good", lambda p: None, "", ""), *BAD_INPUTS]:
        rec = with_partial_tracking(standing_recording(recording_id=name))
        path = write_canonical_csv(rec, raw / f"{name}.csv")
        mutate(path)
        rows.append(manifest_row(rec, f"{name}.csv"))
    rows.append({**rows[0], "recording_id": "ghost", "path": "ghost.csv"})
    write_manifest(rows, raw / "manifest.csv")
    return raw


def test_cli_ingests_mixed_folder_without_traceback(mixed_dir, tmp_path, capsys):
    out = tmp_path / "processed"
    rc = main(["ingest", "--source", "canonical", "--raw", str(mixed_dir), "--out", str(out)])
    captured = capsys.readouterr()
    assert rc == 0
    assert "Traceback" not in captured.out + captured.err
    n_files = len(BAD_INPUTS) + 2
    assert (
        f"{n_files} recordings: 1 processed (1 labelled), {n_files - 1} quarantined" in captured.out
    )
    assert "quarantined mirrored: 2" in captured.out
    ledger = read_ledger(out / "recordings.parquet")
    assert len(ledger) == n_files
    expected = {name: code for name, _, code, _ in BAD_INPUTS} | {
        "good": "",
        "ghost": "file_missing",
    }
    assert dict(zip(ledger["recording_id"], ledger["reason_code"], strict=True)) == expected
    assert all(ledger.loc[ledger["status"] == "quarantined", "reason"].str.len() > 0)
    config = json.loads((out / "ingest_config.json").read_text())
    assert config["ingest"]["source"] == "canonical"


def test_cli_overrides_reach_validation(mixed_dir, tmp_path, capsys):
    out = tmp_path / "p"
    rc = main(["ingest", "--source", "canonical", "--raw", str(mixed_dir), "--out", str(out),
               "--set", "ingest.min_frames=100"])  # fmt: skip
    assert rc == 0
    ledger = read_ledger(out / "recordings.parquet")
    good = ledger[ledger["recording_id"] == "good"].iloc[0]
    assert (good["status"], good["reason_code"]) == ("quarantined", "too_few_frames")
    assert json.loads((out / "ingest_config.json").read_text())["ingest"]["min_frames"] == 100


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--source", "irds", "--raw", "/no/such/folder"], "raw folder not found: /no/such/folder"),
        (["--source", "canonical", "--raw", "{empty}"], "no manifest.csv in this folder or below"),
        (
            ["--source", "irds", "--raw", "{empty}", "--label-set", "kg10"],
            "is for source 'kinder-gator'",
        ),
        (["--source", "irds", "--raw", "{empty}"], "no irds files (*.txt) under"),
        (
            ["--source", "utkinect", "--raw", "{empty}"],
            "action label file unusable: file not found",
        ),
        (
            ["--source", "irds", "--raw", "{empty}", "--set", "ingest.z_min_m=9"],
            "z_min_m must be < ",
        ),
    ],
)
def test_cli_user_errors_are_one_line(tmp_path, capsys, args, message):
    empty = tmp_path / "empty"
    empty.mkdir()
    args = [a.replace("{empty}", str(empty)) for a in args]
    rc = main(["ingest", *args, "--out", str(tmp_path / "out")])
    captured = capsys.readouterr()
    assert rc == 2
    assert "Traceback" not in captured.out + captured.err
    lines = captured.err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("kinect-nao ingest: error: ")
    assert message in lines[0]
    assert not (tmp_path / "out" / "recordings.parquet").exists()


def test_cli_rejects_unknown_source(capsys):
    with pytest.raises(SystemExit) as info:
        main(["ingest", "--source", "kinect-v3", "--raw", "x"])
    assert info.value.code == 2
    assert "invalid choice" in capsys.readouterr().err


@pytest.mark.datasets
def test_cli_on_real_utkinect(utkinect_dir, tmp_path, capsys):
    out = tmp_path / "utk"
    rc = main(["ingest", "--source", "utkinect", "--raw", str(utkinect_dir), "--out", str(out)])
    captured = capsys.readouterr()
    assert rc == 0 and "Traceback" not in captured.out + captured.err
    assert "200 recordings: 199 processed (199 labelled), 1 quarantined" in captured.out
    assert "quarantined segment_nan: 1" in captured.out
    assert "ingest: 199/199 items" in captured.err  # progress line
    assert len(read_ledger(out / "recordings.parquet")) == 200
