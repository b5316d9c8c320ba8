"""The scale-out path: the same preprocess flow on prefect-dask's DaskTaskRunner.

A 2-worker LocalCluster run gives exactly the thread runner's outputs (ledger,
angle store, tensors), and is as quiet as a normal run: distributed's INFO lines
go to the run log, not the console.
"""

from __future__ import annotations

import logging
import re
from pathlib import Path

import numpy as np
import pytest

from tests.flows.conftest import tiny_settings


def _settings(base, processed: Path, runner: str):
    from pipeline.config import load_settings

    paths = {k: getattr(base.paths, k) for k in ("raw_dir", "models_dir", "reports_dir")}
    paths["processed_dir"] = str(processed)
    return load_settings(overrides=[
        *(f'paths.{k}="{v}"' for k, v in paths.items()),
        f'flows.task_runner="{runner}"', "flows.max_workers=2", "preprocess.batch_size=5",
        "synth.subjects=2", "synth.repetitions=1",
    ])  # fmt: skip


def _outputs(summary: dict):
    from pipeline.ingest.ledger import read_ledger
    from pipeline.preprocess.store import read_angles
    from pipeline.preprocess.tensors import load_tensors

    out = Path(summary["processed_dir"])
    ledger = read_ledger(out / "recordings.parquet").sort_values("recording_id").reset_index(drop=True)
    angles = read_angles(out / "angles").sort_values(["recording_id", "frame"]).reset_index(drop=True)
    return ledger, angles, load_tensors(out / "tensors.npz")


def test_dask_runner_gives_the_thread_runners_outputs_quietly(tmp_path, prefect_harness, capfd, monkeypatch):
    pytest.importorskip("prefect_dask")
    from flows.preprocess import run_preprocess
    from pipeline.synth import write_corpus_from_settings

    log = tmp_path / "run.log"
    monkeypatch.setenv("KINECT_NAO_LOG", str(log))
    monkeypatch.delenv("DASK_LOGGING", raising=False)
    # as the CLI runs (flows.runtime.configure_environment): Prefect's own loggers at WARNING
    monkeypatch.setenv("PREFECT_LOGGING_LEVEL", "WARNING")
    for name in ("prefect", "prefect.task_runner.dask", "prefect.task_runs", "prefect.flow_runs"):
        monkeypatch.setattr(logging.getLogger(name), "level", logging.WARNING)
    base = tiny_settings(tmp_path)
    raw = tmp_path / "raw" / "synthetic"
    write_corpus_from_settings(_settings(base, tmp_path / "p", "thread").synth, raw)
    thread = run_preprocess(_settings(base, tmp_path / "thread", "thread"), str(raw), "canonical")
    capfd.readouterr()
    dask = run_preprocess(_settings(base, tmp_path / "dask", "dask"), str(raw), "canonical")
    console = capfd.readouterr()

    assert dask["n_batches"] == thread["n_batches"] == 4
    assert dask["counts"] == thread["counts"] and dask["counts"]["processed"] == 20
    (l_t, a_t, t_t), (l_d, a_d, t_d) = _outputs(thread), _outputs(dask)
    cols = [c for c in l_t.columns if c != "source_path"]
    assert l_t[cols].equals(l_d[cols])
    assert a_t.equals(a_d)
    assert t_t.X.shape == (20, 120, 14)
    np.testing.assert_array_equal(t_t.X, t_d.X)
    np.testing.assert_array_equal(t_t.recording_ids, t_d.recording_ids)
    # quiet: no distributed INFO line on the console; they are in the run log
    dask_info = re.compile(r"distributed\.\S+ - INFO - ")
    assert not dask_info.search(console.out + console.err)
    assert dask_info.search(log.read_text()) or "distributed" in log.read_text()
