"""The scale-out path: the same preprocess flow on prefect-dask's DaskTaskRunner."""

from __future__ import annotations

from pathlib import Path

import pytest

from tests.flows.conftest import tiny_settings


def test_preprocess_flow_on_a_local_dask_cluster(tmp_path, prefect_harness):
    pytest.importorskip("prefect_dask")
    from flows.preprocess import run_preprocess
    from pipeline.config import load_settings
    from pipeline.ingest.ledger import read_ledger
    from pipeline.synth import write_corpus_from_settings

    base = tiny_settings(tmp_path)
    settings = load_settings(overrides=[
        *(f'paths.{k}="{getattr(base.paths, k)}"' for k in ("raw_dir", "processed_dir", "models_dir", "reports_dir")),
        'flows.task_runner="dask"', "flows.max_workers=2", "preprocess.batch_size=5",
        "synth.subjects=2", "synth.repetitions=1",
    ])  # fmt: skip
    raw = tmp_path / "raw" / "synthetic"
    write_corpus_from_settings(settings.synth, raw)
    summary = run_preprocess(settings, str(raw), "canonical")
    ledger = read_ledger(Path(summary["processed_dir"]) / "recordings.parquet")
    assert summary["n_batches"] == 4
    assert len(ledger) == 20 and (ledger["status"] == "processed").all()
    assert summary["tensors"]["shape"] == [20, 120, 14]
