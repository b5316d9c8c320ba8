"""The preprocess flow: every raw file accounted for, tensors written, reruns cached."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd

from tests.flows.conftest import tiny_settings


def _corpus(root: Path, settings) -> Path:
    from pipeline.synth import write_corpus_from_settings

    out = root / "raw" / "synthetic"
    write_corpus_from_settings(settings.synth, out)
    return out


def test_preprocess_flow_accounts_for_every_file_and_caches(tmp_path, prefect_harness):
    from flows.preprocess import run_preprocess
    from pipeline.ingest.ledger import read_ledger
    from pipeline.preprocess.tensors import load_tensors

    settings = tiny_settings(tmp_path)
    raw = _corpus(tmp_path, settings)
    # one bad file listed in the manifest: quarantined with a reason, not a crash
    (raw / "broken.csv").write_bytes(b"\x00\x01\x02 not a csv")
    manifest = pd.read_csv(raw / "manifest.csv")
    extra = manifest.iloc[[0]].assign(recording_id="syn_broken", path="broken.csv")
    pd.concat([manifest, extra]).to_csv(raw / "manifest.csv", index=False)

    first = run_preprocess(settings, str(raw), "canonical")
    ledger = read_ledger(Path(first["processed_dir"]) / "recordings.parquet")
    assert len(ledger) == len(manifest) + 1
    assert set(ledger["status"]) <= {"processed", "quarantined"}
    broken = ledger.set_index("recording_id").loc["syn_broken"]
    assert broken["status"] == "quarantined" and broken["reason"]
    assert (ledger["status"] == "processed").sum() == len(manifest)
    ds = load_tensors(Path(first["processed_dir"]) / "tensors.npz")
    assert ds.X.shape == (len(manifest), 120, 14) and ds.X.dtype == np.float32
    assert first["n_cached"] == 0

    parts = sorted(Path(first["processed_dir"]).rglob("angles/**/*.parquet"))
    mtimes = [p.stat().st_mtime_ns for p in parts]
    second = run_preprocess(settings, str(raw), "canonical")
    assert second["n_batches"] == first["n_batches"]
    assert second["n_cached"] == second["n_batches"], "a rerun on unchanged inputs must recompute nothing"
    assert [p.stat().st_mtime_ns for p in parts] == mtimes

    # changing one input file re-runs only its batch
    target = raw / manifest.iloc[0]["path"]
    target.write_text(target.read_text().replace("0.", "0.", 1) + "\n")
    third = run_preprocess(settings, str(raw), "canonical")
    assert third["n_cached"] == third["n_batches"] - 1


def test_preprocess_flow_recomputes_when_outputs_were_deleted(tmp_path, prefect_harness):
    import shutil

    from flows.preprocess import run_preprocess

    settings = tiny_settings(tmp_path, seeds="[0]")
    raw = _corpus(tmp_path, settings)
    first = run_preprocess(settings, str(raw), "canonical")
    shutil.rmtree(Path(first["processed_dir"]) / "angles")
    again = run_preprocess(settings, str(raw), "canonical")
    assert sorted(Path(again["processed_dir"]).rglob("angles/**/*.parquet")), "angle files restored"
