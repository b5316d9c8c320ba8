"""Prefect's per-task overhead next to the work of one preprocessing batch.

Measures, in one run on the same machine:

* the anchor: ingest + preprocess of one batch (``preprocess.batch_size`` synthetic
  recordings) called directly, without Prefect;
* a flow of ``--tasks`` empty tasks against the project's local Prefect server
  (``flows.runtime.prefect_session``): per-task overhead = (flow time) / tasks.

The ratio overhead / batch time says how small the batch could be before Prefect
dominates (the flows use one task per batch for that reason). Result JSON in
``benchmarks/results/``. Run: ``python -m benchmarks.bench_flow_overhead``.
"""

from __future__ import annotations

import argparse
import json
import tempfile
import time
from pathlib import Path
from typing import Any

RESULTS = Path(__file__).resolve().parent / "results"


def batch_seconds(n: int, repeats: int = 3) -> tuple[float, int]:
    """Best-of time (s) to ingest-validate and preprocess ``n`` synthetic recordings; frames."""
    from pipeline.config import Settings
    from pipeline.ingest.sources import discover, ingest_items
    from pipeline.preprocess.run import preprocess_recording
    from pipeline.synth import write_corpus

    settings = Settings()
    with tempfile.TemporaryDirectory() as tmp:
        write_corpus(tmp, subjects=max(1, n // 10), repetitions=1, seed=0)
        items, _ = discover("canonical", tmp, settings.ingest)
        items = items[:n]
        best, frames = float("inf"), 0
        for _ in range(repeats):
            t0 = time.perf_counter()
            recs, _ = ingest_items(items, settings.ingest)
            frames = sum(len(preprocess_recording(r, settings.preprocess)[0]) for r in recs)
            best = min(best, time.perf_counter() - t0)
    return best, frames


def task_overhead_seconds(n_tasks: int) -> float:
    """Per-task overhead (s) of a flow of ``n_tasks`` empty tasks on the local server."""
    from flows.runtime import configure_environment, prefect_session

    configure_environment(tempfile.mkdtemp(prefix="bench-prefect-"))
    from prefect import flow, task

    @task
    def nothing(i: int) -> int:
        return i

    @flow
    def many(n: int) -> int:
        return sum(f.result() for f in [nothing.submit(i) for i in range(n)])

    with prefect_session():
        many(2)  # warm-up: first flow run registers the flow
        t0 = time.perf_counter()
        many(n_tasks)
        return (time.perf_counter() - t0) / n_tasks


def main(argv: list[str] | None = None) -> dict[str, Any]:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--batch", type=int, default=64, help="recordings per batch (preprocess.batch_size)")
    parser.add_argument("--tasks", type=int, default=40, help="empty tasks in the overhead flow")
    args = parser.parse_args(argv)
    batch_s, frames = batch_seconds(args.batch)
    per_task = task_overhead_seconds(args.tasks)
    result = {
        "benchmark": "flow_overhead",
        "batch_recordings": args.batch,
        "batch_frames": frames,
        "batch_seconds": round(batch_s, 4),
        "prefect_seconds_per_task": round(per_task, 4),
        "overhead_fraction_of_batch": round(per_task / batch_s, 4),
        "recordings_per_task_for_10pct_overhead": int(round(10 * per_task / (batch_s / args.batch))),
    }
    RESULTS.mkdir(exist_ok=True)
    out = RESULTS / f"flow_overhead-{time.strftime('%Y%m%dT%H%M%S')}.json"
    out.write_text(json.dumps(result, indent=2) + "\n")
    print(json.dumps(result, indent=2))
    return result


if __name__ == "__main__":
    main()
