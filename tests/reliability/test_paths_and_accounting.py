"""Manifest path confinement, safe output names, and end-of-ingest accounting."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pandas as pd
import pytest

from pipeline.config import IngestSettings
from pipeline.ingest import accounting, sources
from pipeline.ingest.accounting import AccountingError, check_accounting
from pipeline.ingest.canonical import manifest_row, write_canonical_csv, write_manifest
from pipeline.ingest.sources import ingest_directory
from tests.ingest.skeletons import standing_recording, write_kinder_gator_csv

ENV = {**os.environ, "OMP_NUM_THREADS": "1"}


def kinder_gator_folder(root: Path) -> Path:
    for n in (1, 2):
        name = f"POSE-p565_0{n}-Raise-your-hand-146918240228{n}.csv"
        write_kinder_gator_csv(standing_recording(seed=n), root / "Adults" / name)
    return root


def _cli(*args: str, cwd: Path) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-m", "flows.cli", *args],
        cwd=cwd,
        env=ENV,
        capture_output=True,
        text=True,
        timeout=300,
    )


def test_etc_passwd_is_never_opened(tmp_path, monkeypatch):
    raw = tmp_path / "raw"
    rec = standing_recording()
    write_manifest(
        [{**manifest_row(rec, "/etc/passwd"), "recording_id": "pw"}], raw / "manifest.csv"
    )
    opened: list[str] = []
    original = Path.read_bytes
    monkeypatch.setattr(Path, "read_bytes", lambda self: opened.append(str(self)) or original(self))
    _, ledger = ingest_directory("canonical", raw, IngestSettings())
    assert ledger.loc[0, "reason_code"] == "path_outside_raw"
    assert "/etc/passwd" not in opened


def test_symlinked_file_outside_raw_is_quarantined_for_every_source(tmp_path):
    outside = tmp_path / "elsewhere"
    outside.mkdir()
    raw = kinder_gator_folder(tmp_path / "kg")
    victim = sorted(raw.rglob("*.csv"))[0]
    target = outside / victim.name
    victim.rename(target)
    victim.symlink_to(target)
    _, ledger = ingest_directory("kinder-gator", raw, IngestSettings())
    row = ledger[ledger["source_path"] == str(victim)].iloc[0]
    assert row["reason_code"] == "path_outside_raw" and "resolves to" in row["reason"]
    _, allowed = ingest_directory("kinder-gator", raw, IngestSettings(allow_outside_raw=True))
    assert (allowed["status"] == "processed").all()


@pytest.mark.parametrize("rid", ["../../escape", "a/b", "..", "x\x07"])
def test_ids_that_would_name_paths_are_quarantined(tmp_path, rid):
    raw = tmp_path / "raw"
    rec = standing_recording()
    write_canonical_csv(rec, raw / "r.csv")
    write_manifest([{**manifest_row(rec, "r.csv"), "recording_id": rid}], raw / "manifest.csv")
    _, ledger = ingest_directory("canonical", raw, IngestSettings())
    assert ledger.loc[0, "reason_code"] == "unsafe_name"


def test_allow_outside_raw_flag_is_documented_and_works(tmp_path):
    raw = tmp_path / "raw"
    rec = standing_recording()
    write_canonical_csv(rec, tmp_path / "data.csv")
    write_manifest([manifest_row(rec, "../data.csv")], raw / "manifest.csv")
    assert "--allow-outside-raw" in _cli("ingest", "--help", cwd=tmp_path).stdout
    refused = _cli("ingest", "--raw", str(raw), "--out", str(tmp_path / "o1"), cwd=tmp_path)
    assert refused.returncode == 0 and "quarantined path_outside_raw: 1" in refused.stdout
    allowed = _cli(
        "ingest",
        "--raw",
        str(raw),
        "--out",
        str(tmp_path / "o2"),
        "--allow-outside-raw",
        cwd=tmp_path,
    )
    assert allowed.returncode == 0 and "1 processed" in allowed.stdout


def test_dataset_name_cannot_escape_the_output_folders(tmp_path):
    result = _cli("report", "--dataset", "../../outside", cwd=tmp_path)
    assert result.returncode == 2 and "path separator" in result.stderr
    assert not (tmp_path.parent / "outside").exists()


def test_accounting_passes_on_a_complete_ledger(canonical_raw):
    _, ledger = ingest_directory("canonical", canonical_raw, IngestSettings())
    assert check_accounting("canonical", canonical_raw, ledger) == {
        "raw_files": 3, "rows": 3, "processed": 3, "quarantined": 0,
    }  # fmt: skip


def test_accounting_catches_a_lost_row(canonical_raw):
    _, ledger = ingest_directory("canonical", canonical_raw, IngestSettings())
    with pytest.raises(
        AccountingError, match="3 raw files seen but 1 of them are in no ledger row"
    ):
        check_accounting("canonical", canonical_raw, ledger.iloc[1:])
    bad = ledger.assign(status=["processed", "processed", "lost"])
    with pytest.raises(AccountingError, match="3 ledger rows but 2 processed"):
        check_accounting("canonical", canonical_raw, bad)


def test_ingest_command_fails_when_a_row_is_lost(tmp_path, canonical_raw, monkeypatch):
    from flows.commands import ingest as command

    real = sources.ingest_directory

    def lossy(*args, **kwargs):
        recs, ledger = real(*args, **kwargs)
        return recs, ledger.iloc[1:].reset_index(drop=True)

    monkeypatch.setattr(command, "ingest_directory", lossy)
    from flows import cli

    out = tmp_path / "out"
    assert cli.main(["ingest", "--raw", str(canonical_raw), "--out", str(out)]) == 2
    assert not (out / "recordings.parquet").exists()


def test_stray_csv_outside_any_manifest_folder_is_accounted_for(tmp_path):
    raw = tmp_path / "raw"
    rec = standing_recording()
    write_canonical_csv(rec, raw / "a" / "r.csv")
    write_manifest([manifest_row(rec, "r.csv")], raw / "a" / "manifest.csv")
    write_canonical_csv(rec, raw / "b" / "orphan.csv")
    _, ledger = ingest_directory("canonical", raw, IngestSettings())
    assert set(ledger["reason_code"]) == {"", "not_in_manifest"}
    check_accounting("canonical", raw, ledger)
    assert accounting.raw_files_on_disk("canonical", raw) == {
        str((raw / "a" / "r.csv").resolve()),
        str((raw / "b" / "orphan.csv").resolve()),
    }
    assert isinstance(ledger, pd.DataFrame)
