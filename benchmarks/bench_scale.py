"""End-to-end preprocessing at scale: wall time and peak RSS of ``kinect-nao preprocess``.

A fresh ``kinect-nao preprocess`` process (CLI start, local Prefect server, ingest,
preprocess, Parquet, tensors) on N synthetic recordings (cached corpora, generated
once), timed from launch to exit. Peak RSS: the CLI process's own maximum resident
set (``wait4``) and the peak of the process tree's summed RSS (CLI + Prefect server
+ any Dask workers, sampled every 0.2 s). Anchor: the same run's recordings per
second against the 10,000-in-2-minutes target rate (83.3 recordings/s).

``make bench`` runs N = 1,000; ``make bench-scale`` runs 10,000 (about 3 minutes to
generate the corpus the first time, then the run itself).

Run: ``python -m benchmarks.bench_scale [--recordings N] [--set KEY=VALUE ...]``.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

from benchmarks.common import ROOT, Figure, synthetic_corpus

TARGET_RATE = 10_000 / 120.0
TARGET_RSS_GB = 2.0


def _tree_rss(pid: int) -> int:
    import psutil

    try:
        proc = psutil.Process(pid)
        procs = [proc, *proc.children(recursive=True)]
    except psutil.Error:
        return 0
    total = 0
    for p in procs:
        try:
            total += p.memory_info().rss
        except psutil.Error:
            pass
    return total


def run(recordings: int = 1000, overrides: list[str] | None = None) -> dict[str, Any]:
    raw = synthetic_corpus(recordings)
    exe = Path(sys.executable).with_name("kinect-nao")
    with tempfile.TemporaryDirectory(prefix="bench-scale-") as tmp:
        cmd = [str(exe), "preprocess", "--raw", str(raw), "--source", "canonical",
               "--set", f'paths.processed_dir="{tmp}"']  # fmt: skip
        for o in overrides or []:
            cmd += ["--set", o]
        env = dict(os.environ, PREFECT_HOME=str(Path(tmp) / ".prefect"))
        log = Path(tmp) / "out.log"
        with log.open("w") as sink:
            t0 = time.perf_counter()
            proc = subprocess.Popen(cmd, cwd=ROOT, env=env, stdout=sink, stderr=subprocess.STDOUT)
            peak_tree = 0
            while True:
                pid, status, usage = os.wait4(proc.pid, os.WNOHANG)
                if pid:
                    break
                peak_tree = max(peak_tree, _tree_rss(proc.pid))
                time.sleep(0.2)
            wall = time.perf_counter() - t0
        output = log.read_text()
    code = os.waitstatus_to_exitcode(status)
    if code:
        raise RuntimeError(f"kinect-nao preprocess failed ({code}): {output[-2000:]}")
    self_peak = usage.ru_maxrss * 1024
    return {
        "benchmark": "scale",
        "recordings": recordings,
        "overrides": overrides or [],
        "wall_s": wall,
        "recordings_per_s": recordings / wall,
        "peak_rss_cli_gb": self_peak / 2**30,
        "peak_rss_tree_gb": peak_tree / 2**30,
        "last_lines": output.strip().splitlines()[-4:],
    }


def figures(result: dict[str, Any], extrapolated_from: dict[str, Any] | None = None) -> list[Figure]:
    n = result["recordings"]
    rate_ok = result["recordings_per_s"] >= TARGET_RATE
    # the tree is sampled every 0.2 s and can miss a short peak: report the larger figure
    peak = max(result["peak_rss_tree_gb"], result["peak_rss_cli_gb"])
    rss_ok = peak <= TARGET_RSS_GB
    note = result.get("note", "")
    wall_target = f"<= {n / TARGET_RATE:.0f} s (10,000 in 2 min on 2 cores)"
    return [
        Figure(
            name=f"preprocess_{n}_wall",
            what=f"kinect-nao preprocess, {n:,} synthetic recordings, fresh process (server start included)",
            value=result["wall_s"], unit="s",
            anchor="the target rate: 10,000 recordings in 120 s", anchor_value=n / TARGET_RATE,
            ratio=(n / TARGET_RATE) / result["wall_s"], ratio_meaning="target time / measured time (>= 1 meets it)",
            target=wall_target, met=rate_ok, note=note,
        ),
        Figure(
            name=f"preprocess_{n}_peak_rss",
            what=f"peak RSS of that run: max(CLI alone {result['peak_rss_cli_gb']:.2f}, sampled process tree "
                 f"{result['peak_rss_tree_gb']:.2f}) GB",
            value=peak, unit="GB",
            anchor="the 2 GB target", anchor_value=TARGET_RSS_GB,
            ratio=peak / TARGET_RSS_GB, ratio_meaning="peak RSS / 2 GB (<= 1 meets it)",
            target="<= 2 GB", met=rss_ok, note=note,
        ),
    ]


def main(argv: list[str] | None = None) -> dict[str, Any]:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--recordings", type=int, default=1000)
    parser.add_argument("--set", dest="overrides", action="append", default=[])
    args = parser.parse_args(argv)
    result = run(args.recordings, args.overrides)
    print(json.dumps(result, indent=2))
    return result


if __name__ == "__main__":
    main()
