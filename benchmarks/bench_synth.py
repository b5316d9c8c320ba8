"""Synthetic corpus speed: time to generate 1,000 recordings on one core (target < 20 s).

Generation (body model, balance, camera, sensor artefacts: ``generate_corpus``) is
timed separately from writing the canonical CSVs (``write_corpus``, which includes
generation). 1,000 recordings = 10 subjects × 10 motions × 10 repetitions. Best of
``--repeats`` runs, process pinned to one CPU, BLAS/OpenMP threads = 1.

Run: ``python -m benchmarks.bench_synth [--recordings N] [--repeats R] [--no-write]``.
Writes ``benchmarks/results/synth-<time>.json`` (git-ignored) and prints it.
"""

from __future__ import annotations

import os

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import argparse  # noqa: E402
import platform  # noqa: E402
import tempfile  # noqa: E402
import time  # noqa: E402
from pathlib import Path  # noqa: E402
from typing import Any  # noqa: E402

import numpy as np  # noqa: E402

from benchmarks.anchor import with_anchor  # noqa: E402
from benchmarks.common import save_result  # noqa: E402
from pipeline.synth import GENERATOR_VERSION, MOTION_NAMES, generate_corpus, write_corpus  # noqa: E402

TARGET_S = 20.0


def _pin_to_one_core() -> None:
    if hasattr(os, "sched_setaffinity"):
        os.sched_setaffinity(0, {min(os.sched_getaffinity(0))})


def run(n_recordings: int = 1000, repeats: int = 3, write: bool = True) -> dict[str, Any]:
    """Time generation (and writing) of ``n_recordings`` recordings.

    Parameters
    ----------
    n_recordings : int
        Rounded up to a multiple of 100 (10 subjects × 10 motions × repetitions).
    repeats : int
        Runs per measurement; the best is reported.
    write : bool
        Also time ``write_corpus`` into a temporary folder.

    Returns
    -------
    dict
        Timings, throughput, the target and the environment.
    """
    _pin_to_one_core()
    repetitions = max(1, -(-n_recordings // (10 * len(MOTION_NAMES))))
    generate_corpus(1, 1, 0)  # warm-up (imports, caches)
    gen_times, frames = [], 0
    for k in range(repeats):
        start = time.perf_counter()
        recs = generate_corpus(10, repetitions, seed=k)
        gen_times.append(time.perf_counter() - start)
        frames = sum(r.n_frames for r in recs)
    n = len(recs)
    result: dict[str, Any] = {
        "benchmark": "synth",
        "generator_version": GENERATOR_VERSION,
        "n_recordings": n,
        "n_frames": frames,
        "generate_s_best": round(min(gen_times), 3),
        "generate_s_all": [round(t, 3) for t in gen_times],
        "recordings_per_s": round(n / min(gen_times), 1),
        "frames_per_s": round(frames / min(gen_times), 0),
        "target_s": TARGET_S,
        "meets_target": bool(min(gen_times) < TARGET_S * n / 1000),
    }
    if write:
        write_times = []
        for k in range(max(1, repeats - 1)):
            with tempfile.TemporaryDirectory() as tmp:
                start = time.perf_counter()
                write_corpus(tmp, 10, repetitions, seed=k)
                write_times.append(time.perf_counter() - start)
                size = sum(p.stat().st_size for p in Path(tmp).iterdir())
        result["write_corpus_s_best"] = round(min(write_times), 3)
        result["written_mb"] = round(size / 1e6, 1)
    result["environment"] = {
        "python": platform.python_version(),
        "numpy": np.__version__,
        "machine": platform.machine(),
        "processor": platform.processor() or platform.machine(),
        "cpus_used": len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else None,
        "load_average": list(os.getloadavg()) if hasattr(os, "getloadavg") else None,
    }
    return result


def main(argv: list[str] | None = None) -> dict[str, Any]:
    """Command-line entry: run, write the JSON result, print it."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--recordings", type=int, default=1000)
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--no-write", action="store_true", help="time generation only")
    args = parser.parse_args(argv)
    result = run(args.recordings, args.repeats, not args.no_write)
    rates = {k: v for k, v in result.items() if k.endswith("_per_s") and isinstance(v, int | float)}
    with_anchor(result, rates)
    save_result("synth", result)
    return result


if __name__ == "__main__":
    main()
