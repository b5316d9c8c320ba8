"""Prefect's share of the preprocess flow's wall time at 1,000 recordings.

Same run, same 1,000 synthetic recordings, same batches, same ``flows.max_workers``
threads:

* **flow**: ``flows.preprocess.run_preprocess`` on the project's local Prefect server
  (server started before the clock starts; its start-up is reported separately);
* **direct**: the same pure batch work (``preprocess_batch.fn``: ingest, validate,
  preprocess, Parquet writes) in a plain ``ThreadPoolExecutor``, plus the same
  tensor build, without Prefect.

Overhead share = (flow − direct) / flow: the part of the flow's wall time not spent
in the pure functions (target ≤ 10 %). Both start from an empty output folder and
the flow's cache is refreshed, so nothing is served from a previous run.

Run: ``python -m benchmarks.bench_flow_overhead [--recordings N]``.
"""

from __future__ import annotations

import argparse
import json
import tempfile
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path
from typing import Any

from benchmarks.common import Figure, synthetic_corpus

TARGET_SHARE = 0.10


def _settings(out: Path) -> Any:
    from pipeline.config import load_settings

    return load_settings(overrides=[f'paths.processed_dir="{out}"'])


def direct_seconds(raw: Path, out: Path) -> float:
    """The flow's pure work without Prefect (same batches, same thread count), seconds."""
    from flows.common import batched
    from flows.preprocess import preprocess_batch
    from pipeline import layout
    from pipeline.ingest.ledger import write_ledger
    from pipeline.ingest.sources import discover
    from pipeline.preprocess.batch import write_tensor_file

    settings = _settings(out)
    t0 = time.perf_counter()
    items, early = discover("canonical", str(raw), settings.ingest)
    dest = out / "direct"
    angles = layout.ProcessedLayout(dest).angles
    batches = list(batched(items, settings.preprocess.batch_size))
    with ThreadPoolExecutor(settings.flows.max_workers) as pool:
        results = list(pool.map(lambda b: preprocess_batch.fn(b, settings, str(angles)), batches))
    rows = list(early) + [r for res in results for r in res["rows"]]
    write_ledger(rows, layout.ProcessedLayout(dest).ledger)
    write_tensor_file(dest, settings)
    return time.perf_counter() - t0


def flow_seconds(raw: Path, out: Path) -> tuple[float, float, int]:
    """(flow wall s, server start s, batches) of the Prefect flow on a fresh output folder."""
    from flows.preprocess import run_preprocess
    from flows.runtime import prefect_session

    settings = _settings(out)
    t0 = time.perf_counter()
    with prefect_session():
        started = time.perf_counter() - t0
        t1 = time.perf_counter()
        summary = run_preprocess(settings, str(raw), "canonical", processed_dir=str(out / "flow"))
        wall = time.perf_counter() - t1
    return wall, started, int(summary["n_batches"])


def run(recordings: int = 1000) -> dict[str, Any]:
    from flows.runtime import configure_environment

    configure_environment()  # before prefect is imported
    raw = synthetic_corpus(recordings)
    with tempfile.TemporaryDirectory(prefix="bench-overhead-") as tmp:
        out = Path(tmp)
        direct = direct_seconds(raw, out)
        flow, server, n_batches = flow_seconds(raw, out)
    return {
        "benchmark": "flow_overhead",
        "recordings": recordings,
        "batches": n_batches,
        "flow_s": flow,
        "direct_s": direct,
        "server_start_s": server,
        "overhead_share": (flow - direct) / flow,
    }


def figures(result: dict[str, Any]) -> list[Figure]:
    share = result["overhead_share"]
    return [Figure(
        name="prefect_overhead_share_1000",
        what=f"preprocess flow, {result['recordings']:,} recordings, {result['batches']} batch tasks",
        value=result["flow_s"], unit="s",
        anchor="the same pure batch work in a ThreadPoolExecutor, no Prefect", anchor_value=result["direct_s"],
        ratio=share, ratio_meaning="(flow − direct) / flow: Prefect's share of the wall time",
        target=f"<= {TARGET_SHARE:.0%}", met=share <= TARGET_SHARE,
        note=f"local Prefect server start {result['server_start_s']:.1f} s, not in the flow time",
    )]  # fmt: skip


def main(argv: list[str] | None = None) -> dict[str, Any]:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--recordings", type=int, default=1000)
    args = parser.parse_args(argv)
    result = run(args.recordings)
    print(json.dumps(result, indent=2))
    return result


if __name__ == "__main__":
    main()
