"""Scale-out measured: a 2-worker Dask LocalCluster against the default thread runner.

Same run, same inputs, one after the other on the project's local Prefect server:

* **preprocess flow** on N synthetic recordings (``flows.preprocess.run_preprocess``)
  with ``flows.task_runner = "thread"`` then ``"dask"`` (2 single-threaded worker
  processes; cluster start-up is inside the Dask time, as a user would see it);
  outputs compared: ledger (minus paths), angle store, tensors;
* **evaluation grid** (seeds × splits × methods, contract C4's independent
  ``FitJob``s) as Prefect tasks (``flows.train.run_fit_jobs``), thread then Dask;
  outputs compared: every metric row (minus timings).

Ratio = thread wall time / Dask wall time (> 1: Dask is faster). On a 2-core machine
the thread runner is limited by the GIL on the Python-heavy preprocessing, so two
worker processes can beat it; the grid's torch fits already use both cores.

Run: ``python -m benchmarks.bench_dask [--recordings N]`` (``make bench-scale``).
"""

from __future__ import annotations

import argparse
import json
import tempfile
import time
from pathlib import Path
from typing import Any

import numpy as np

from benchmarks.common import Figure, synthetic_corpus
from pipeline import layout
from pipeline.options import TaskRunner, options_of

_TIMING_KEYS = ("fit_seconds", "latency_ms", "history")


def _settings(out: Path, runner: str, extra: list[str] | None = None) -> Any:
    from pipeline.config import load_settings

    return load_settings(overrides=[
        f'paths.processed_dir="{out}"', f'paths.reports_dir="{out / "reports"}"',
        f'flows.task_runner="{runner}"', "flows.max_workers=2", *(extra or []),
    ])  # fmt: skip


def _preprocess_outputs(summary: dict[str, Any]) -> tuple[Any, Any, Any]:
    from pipeline.ingest.ledger import read_ledger
    from pipeline.preprocess.store import read_angles
    from pipeline.preprocess.tensors import load_tensors

    out = layout.ProcessedLayout(Path(summary["processed_dir"]))
    ledger = read_ledger(out.ledger).sort_values("recording_id").reset_index(drop=True)
    angles = read_angles(out.angles).sort_values(["recording_id", "frame"]).reset_index(drop=True)
    return ledger.drop(columns=["source_path"]), angles, load_tensors(out.tensors).X


def preprocess(raw: Path, tmp: Path) -> dict[str, Any]:
    from flows.preprocess import run_preprocess

    out: dict[str, Any] = {}
    outputs = {}
    for runner in options_of(TaskRunner):
        t0 = time.perf_counter()
        summary = run_preprocess(_settings(tmp / runner, runner), str(raw), "canonical")
        out[f"{runner}_s"] = time.perf_counter() - t0
        outputs[runner] = _preprocess_outputs(summary)
        out[f"{runner}_dir"] = summary["processed_dir"]
    (lt, at, xt), (ld, ad, xd) = outputs["thread"], outputs["dask"]
    out["identical"] = bool(lt.equals(ld) and at.equals(ad) and np.array_equal(xt, xd))
    out["recordings"] = len(lt)
    return out


def grid(processed: Path, tmp: Path) -> dict[str, Any]:
    """The evaluation grid as Prefect tasks, thread runner vs Dask."""
    from prefect import flow

    from flows.common import log_only, task_runner_for
    from flows.train import run_fit_jobs
    from pipeline.preprocess.tensors import load_tensors
    from pipeline.recognition.grid import evaluation_jobs

    @flow(name="bench-grid", log_prints=False, validate_parameters=False)
    def grid_flow(jobs: list, stage: str) -> list[dict]:
        return run_fit_jobs(jobs, stage=stage)

    ds = load_tensors(layout.ProcessedLayout(processed).tensors)
    extra = ["training.epochs=3", "training.patience=0", "training.seeds=[0]",
             'training.splits=["random", "subject"]', "hmm.n_iter=5", "mlp.max_iter=50"]  # fmt: skip
    out: dict[str, Any] = {}
    rows = {}
    for runner in options_of(TaskRunner):
        settings = _settings(tmp / f"grid-{runner}", runner, extra)
        jobs = evaluation_jobs(ds, settings, "synthetic", progress=log_only)
        t0 = time.perf_counter()
        result = grid_flow.with_options(task_runner=task_runner_for(settings))(jobs, f"grid {runner}")
        out[f"{runner}_s"] = time.perf_counter() - t0
        rows[runner] = [{k: v for k, v in r.items() if k not in _TIMING_KEYS} for r in result]
        out["jobs"] = len(jobs)
    out["identical"] = rows["thread"] == rows["dask"]
    return out


def run(recordings: int = 1000) -> dict[str, Any]:
    from flows.runtime import configure_environment

    configure_environment()
    from flows.runtime import prefect_session

    raw = synthetic_corpus(recordings)
    result: dict[str, Any] = {"benchmark": "dask", "workers": 2}
    with tempfile.TemporaryDirectory(prefix="bench-dask-") as name, prefect_session():
        tmp = Path(name)
        result["preprocess"] = preprocess(raw, tmp)
        try:
            result["grid"] = grid(Path(result["preprocess"]["thread_dir"]), tmp)
        except ImportError as exc:  # the grid's job structure is not in this build
            result["grid"] = {"skipped": str(exc)}
    return result


def _speedup(name: str, what: str, part: dict[str, Any], anchor: str, target: str, met: bool) -> Figure:
    """Dask beside the thread runner on the same work (``part``'s ``dask_s`` / ``thread_s``)."""
    return Figure(
        name=name, what=what, value=part["dask_s"], unit="s", anchor=anchor,
        anchor_value=part["thread_s"], ratio=part["thread_s"] / part["dask_s"],
        ratio_meaning="thread time / Dask time (> 1: Dask faster)", target=target, met=met,
    )  # fmt: skip


def figures(result: dict[str, Any]) -> list[Figure]:
    p = result["preprocess"]
    out = [_speedup(
        "dask_preprocess_speedup",
        f"preprocess flow, {p['recordings']:,} recordings, 2-worker LocalCluster (start-up included)",
        p, "default thread runner (2 threads), same run", "identical outputs", p["identical"],
    )]  # fmt: skip
    g = result.get("grid", {})
    if "dask_s" in g:
        out.append(_speedup(
            "dask_grid_speedup", f"evaluation grid, {g['jobs']} fits as Prefect tasks, 2-worker LocalCluster",
            g, "default thread runner, same run", "identical metric rows", g["identical"],
        ))  # fmt: skip
    return out


def main(argv: list[str] | None = None) -> dict[str, Any]:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--recordings", type=int, default=1000)
    args = parser.parse_args(argv)
    result = run(args.recordings)
    print(json.dumps(result, indent=2, default=str))
    return result


if __name__ == "__main__":
    main()
