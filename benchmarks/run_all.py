"""``make bench``: every figure beside its anchor, one run; writes results.json and results.md.

Each benchmark module has ``run(...) -> dict`` and ``figures(result) -> list[Figure]``.
``results.json`` holds the machine, every figure (value, anchor, ratio, target,
met, note), a ``ratios`` object (one number per figure) and the raw results;
``results.md`` is the table the README's Performance section shows.

``--scale`` (``make bench-scale``) adds the 10,000-recording end-to-end run and the
Dask comparison; without it the last saved 10,000-recording result is carried over
(its date stated) or, when there is none, the 1,000-recording run is extrapolated
linearly and the table says so.

Run: ``python -m benchmarks.run_all [--scale] [--only NAME ...]``.
"""

from __future__ import annotations

import os

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")  # torch gets its threads explicitly (recognition: 2)

import argparse  # noqa: E402
import importlib  # noqa: E402
import json  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402
import traceback  # noqa: E402
from datetime import UTC, datetime  # noqa: E402
from pathlib import Path  # noqa: E402
from typing import Any  # noqa: E402

from benchmarks.common import RESULTS_DIR, Figure, machine  # noqa: E402
from benchmarks.table import figure_from_dict, render_markdown  # noqa: E402
from pipeline.layout import BENCH_RESULTS_FILE, BENCH_RESULTS_MARKDOWN_FILE, BENCH_SCALE_FILE  # noqa: E402

HERE = Path(__file__).resolve().parent
RESULTS_JSON = HERE / BENCH_RESULTS_FILE
RESULTS_MD = HERE / BENCH_RESULTS_MARKDOWN_FILE
SCALE_JSON = RESULTS_DIR / BENCH_SCALE_FILE

#: (name, module, kwargs for run()) in ``make bench`` order.
BENCHMARKS: tuple[tuple[str, str, dict[str, Any]], ...] = (
    ("ingest", "benchmarks.bench_ingest", {}),
    ("preprocess", "benchmarks.bench_preprocess", {"limit": 300, "repeats": 2}),
    ("robot", "benchmarks.bench_robot", {"frames": 30_000, "repeats": 2, "max_loop_s": 20.0, "abtn": False}),
    ("physics", "benchmarks.bench_physics", {}),
    ("recognition", "benchmarks.bench_recognition", {"quick": True, "threads": 2}),
    ("flow_overhead", "benchmarks.bench_flow_overhead", {"recordings": 1000}),
    ("scale_1000", "benchmarks.bench_scale", {"recordings": 1000}),
    ("predict", "benchmarks.bench_predict", {"repeats": 3}),
)
SCALE_BENCHMARKS: tuple[tuple[str, str, dict[str, Any]], ...] = (
    ("scale_10000", "benchmarks.bench_scale", {"recordings": 10_000}),
    ("dask", "benchmarks.bench_dask", {}),
)


def _one(name: str, module_name: str, kwargs: dict[str, Any]) -> tuple[dict[str, Any] | None, list[Figure], str]:
    print(f"== {name} ==", flush=True)
    t0 = time.perf_counter()
    try:
        module = importlib.import_module(module_name)
        result = module.run(**kwargs)
        figs = module.figures(result)
    except Exception as exc:  # report and go on with the others
        traceback.print_exc()
        return None, [], f"{type(exc).__name__}: {exc}"
    result["seconds"] = time.perf_counter() - t0
    for f in figs:
        print(f"   {f.name}: {f.value:.4g} {f.unit}; ratio {f.ratio:.3g}", flush=True)
    return result, figs, ""


def _scale_10000(results: dict[str, Any]) -> list[Figure]:
    """The 10,000-recording figures: this run's, the last saved, or extrapolated from 1,000."""
    from benchmarks import bench_scale

    if "scale_10000" in results:
        SCALE_JSON.parent.mkdir(parents=True, exist_ok=True)
        SCALE_JSON.write_text(json.dumps(results["scale_10000"], indent=2) + "\n")
        return []
    if SCALE_JSON.is_file():
        saved = json.loads(SCALE_JSON.read_text())
        saved["note"] = f"from `make bench-scale` at {saved.get('created_utc', '?')}, not this run"
        return bench_scale.figures(saved)
    small = results.get("scale_1000")
    if not small:
        return []
    est = dict(small, recordings=10_000, wall_s=small["wall_s"] * 10, recordings_per_s=small["recordings_per_s"],
               note="EXTRAPOLATED ×10 from this run's 1,000 (run `make bench-scale` to measure); RSS not extrapolated")  # fmt: skip
    return bench_scale.figures(est)[:1]


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scale", action="store_true", help="also the 10,000-recording run and Dask")
    parser.add_argument("--only", nargs="*", default=None, help="run only these benchmarks")
    args = parser.parse_args(argv)
    t0 = time.perf_counter()
    plan = BENCHMARKS + (SCALE_BENCHMARKS if args.scale else ())
    if args.only:
        plan = tuple(b for b in plan if b[0] in args.only)
    results: dict[str, Any] = {}
    figures: list[Figure] = []
    failed: dict[str, str] = {}
    info = machine()
    for name, module_name, kwargs in plan:
        result, figs, error = _one(name, module_name, kwargs)
        if error:
            failed[name] = error
            continue
        result["created_utc"] = datetime.now(UTC).isoformat(timespec="seconds")
        results[name] = result
        figures.extend(figs)
    figures.extend(_scale_10000(results))
    total = time.perf_counter() - t0
    created, reruns = datetime.now(UTC).isoformat(timespec="seconds"), []
    if args.only and RESULTS_JSON.is_file():  # keep the other figures of the last full run
        previous = json.loads(RESULTS_JSON.read_text())
        mine = {f.name for f in figures}
        figures = [figure_from_dict(d) for d in previous.get("figures", []) if d["name"] not in mine] + figures
        reruns = [*previous.get("partial_reruns", []), {"only": args.only, "at": created, "seconds": round(total)}]
        created, total, info = previous["created_utc"], previous["total_seconds"], previous["machine"]
        results = {**previous.get("results", {}), **results}
    payload = {
        "created_utc": created,
        "partial_reruns": reruns,
        "machine": info,
        "total_seconds": total,
        "ratios": {f.name: f.ratio for f in figures},
        "figures": [f.as_dict() for f in figures],
        "failed": failed,
        "results": results,
    }
    RESULTS_JSON.write_text(json.dumps(payload, indent=2, default=str) + "\n")
    extra = [f"- rows of `{' '.join(r['only'])}` re-measured at {r['at']} ({r['seconds']} s, `--only`); "
             "the others are from the full run above" for r in reruns]  # fmt: skip
    table = render_markdown(figures, info, payload["created_utc"], total, failed, extra)
    RESULTS_MD.write_text(table)
    print(table)
    print(f"written {RESULTS_JSON} and {RESULTS_MD} ({total:.0f} s)")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
