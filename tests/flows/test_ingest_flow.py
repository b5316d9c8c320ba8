"""The Prefect ingest flow: every raw file ends in exactly one ledger row."""

from __future__ import annotations

from pathlib import Path

from tests.flows.conftest import tiny_settings


def test_ingest_flow_on_kinder_gator_subset(tmp_path, prefect_harness, kinder_gator_dir):
    import shutil

    from flows.ingest import run_ingest
    from pipeline.ingest.ledger import read_ledger

    raw = tmp_path / "kg" / "Adults"
    raw.mkdir(parents=True)
    files = sorted((kinder_gator_dir / "Adults").glob("*.csv"))[:12]
    for f in files:
        shutil.copy(f, raw / f.name)
    (raw / "POSE-p999_01-Bow-1.csv").write_text("Timestamp,HipCenterX\nabc,def\n")
    settings = tiny_settings(tmp_path)
    result = run_ingest(settings, str(tmp_path / "kg"), "kinder-gator", str(tmp_path / "out"), "kg10")
    ledger = read_ledger(Path(result["ledger"]))
    assert len(ledger) == len(files) + 1
    assert result["counts"]["processed"] + result["counts"]["quarantined"] == len(files) + 1
    bad = ledger[ledger["source_path"].str.endswith("p999_01-Bow-1.csv")]
    assert (bad["status"] == "quarantined").all() and bad["reason"].str.len().gt(0).all()
    assert (tmp_path / "out" / "ingest_config.json").is_file()
