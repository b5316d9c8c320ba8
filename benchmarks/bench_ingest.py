"""Ingest speed beside ``pyarrow.csv`` parse-only of the same files, same run, one core.

The project's ingest (read + parse + column checks + plausibility validation:
``pipeline.ingest.sources.ingest_items``) against the floor a user would compare
with: ``pyarrow.csv.read_csv`` of the same bytes (single-threaded, types inferred,
nothing validated). Ratio = pyarrow time / ingest time (1.0 = as fast as parsing
alone). Corpora: the synthetic canonical CSVs (1,000 recordings) and, when present,
Kinder-Gator KG-10 (1,159 real files).

Run: ``python -m benchmarks.bench_ingest [--limit N]``.
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path
from typing import Any

from benchmarks.common import DATASETS_DIR, Figure, synthetic_corpus


def _pyarrow_seconds(paths: list[Path]) -> float:
    import pyarrow as pa
    import pyarrow.csv as pc

    ro = pc.ReadOptions(use_threads=False)
    t0 = time.perf_counter()
    for p in paths:
        pc.read_csv(pa.BufferReader(p.read_bytes()), read_options=ro)
    return time.perf_counter() - t0


def _ingest_seconds(items: list, settings: Any) -> tuple[float, int]:
    from pipeline.ingest.sources import ingest_items

    t0 = time.perf_counter()
    recs, _ = ingest_items(items, settings.ingest)
    return time.perf_counter() - t0, len(recs)


def measure(source: str, raw_dir: Path, label_set: str | None, limit: int | None, repeats: int = 2) -> dict[str, Any]:
    """Best-of-``repeats`` ingest and pyarrow times over the same files."""
    from pipeline.config import Settings
    from pipeline.ingest.sources import discover

    settings = Settings()
    items, _ = discover(source, str(raw_dir), settings.ingest, label_set=label_set)
    items = items[:limit] if limit else items
    paths = [Path(it.path) for it in items]
    _pyarrow_seconds(paths[:20])  # warm the page cache and pyarrow
    ingest, arrow, n_ok = float("inf"), float("inf"), 0
    for _ in range(repeats):
        arrow = min(arrow, _pyarrow_seconds(paths))
        seconds, n_ok = _ingest_seconds(items, settings)
        ingest = min(ingest, seconds)
    return {"source": source, "files": len(paths), "ingested": n_ok, "ingest_s": ingest, "pyarrow_s": arrow}


def figures(result: dict[str, Any]) -> list[Figure]:
    out = []
    for key, m in result["corpora"].items():
        out.append(Figure(
            name=f"ingest_vs_pyarrow_{key}",
            what=f"ingest (parse + checks + validation) of {m['files']} {key} files",
            value=m["files"] / m["ingest_s"], unit="files/s",
            anchor="pyarrow.csv.read_csv parse-only, same files, 1 thread",
            anchor_value=m["files"] / m["pyarrow_s"], anchor_unit="files/s",
            ratio=m["pyarrow_s"] / m["ingest_s"],
            ratio_meaning="pyarrow time / ingest time (1 = as fast as bare parsing)",
        ))  # fmt: skip
    return out


def run(limit: int | None = None) -> dict[str, Any]:
    corpora = {"synthetic": measure("canonical", synthetic_corpus(1000), None, limit)}
    kg = DATASETS_DIR / "kinder_gator"
    if kg.is_dir():
        corpora["kg10"] = measure("kinder-gator", kg, "kg10", limit)
    return {"benchmark": "ingest", "corpora": corpora}


def main(argv: list[str] | None = None) -> dict[str, Any]:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--limit", type=int, default=None)
    args = parser.parse_args(argv)
    result = run(args.limit)
    print(json.dumps(result, indent=2))
    return result


if __name__ == "__main__":
    main()
