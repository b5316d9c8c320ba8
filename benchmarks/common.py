"""Shared pieces of the benchmarks: figures, timing, the machine, cached synthetic corpora.

Every figure of ``make bench`` is a :class:`Figure`: a measured value next to its
anchor measured in the same run, and their ratio (``ratio_meaning`` says which way
is better). ``benchmarks/run_all.py`` collects them into ``results.json`` (with a
``ratios`` object, one number per figure) and ``results.md``.
"""

from __future__ import annotations

import hashlib
import json
import os
import platform
import time
from collections.abc import Callable
from dataclasses import asdict, dataclass
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

from pipeline.layout import BENCH_RESULTS_DIR, MANIFEST_FILE

ROOT = Path(__file__).resolve().parent.parent
#: Each benchmark's own JSON results (``<kind>-<UTC time>.json``; git-ignored).
RESULTS_DIR = ROOT / "benchmarks" / BENCH_RESULTS_DIR
#: Generated corpora are cached here between runs (git-ignored, safe to delete).
CACHE_DIR = RESULTS_DIR / "corpora"
DATASETS_DIR = Path(os.environ.get("KINECT_NAO_DATASETS", ROOT.parent / "shared" / "datasets"))


@dataclass
class Figure:
    """One benchmark figure measured beside its anchor.

    Attributes
    ----------
    name : str
        Key in ``results.json``'s ``ratios``.
    what : str
        What was measured (one line).
    value, unit : float, str
        The measurement.
    anchor : str
        What it is compared with (measured in the same run).
    anchor_value : float or None
        The anchor's measurement (same unit unless ``anchor_unit`` says otherwise).
    ratio : float
        The figure's ratio (``ratio_meaning`` says how it is formed).
    ratio_meaning : str
        E.g. "anchor time / our time (> 1: faster than the anchor)".
    target : str
        The target, "" when none.
    met : bool or None
        Whether the target holds (None when there is none).
    note : str
        Why a target is missed, how a number was obtained (extrapolated, ...).
    """

    name: str
    what: str
    value: float
    unit: str
    anchor: str
    anchor_value: float | None
    ratio: float
    ratio_meaning: str
    target: str = ""
    met: bool | None = None
    note: str = ""
    anchor_unit: str = ""

    def as_dict(self) -> dict[str, Any]:
        return asdict(self)


def best_of(fn: Callable[[], Any], repeats: int) -> float:
    """Smallest wall time of ``repeats`` calls, seconds."""
    best = float("inf")
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t0)
    return best


def result_path(kind: str) -> Path:
    """``benchmarks/results/<kind>-<UTC time>.json``: where one run of a benchmark goes."""
    return RESULTS_DIR / f"{kind}-{datetime.now(UTC).strftime('%Y%m%dT%H%M%S')}.json"


def save_result(kind: str, result: dict[str, Any]) -> Path:
    """Write ``result`` to :func:`result_path` (atomic), print it and where it went."""
    from pipeline.atomic import write_json_atomic

    out = write_json_atomic(result_path(kind), result)
    print(json.dumps(result, indent=2))
    print(f"written: {out}")
    return out


def machine() -> dict[str, Any]:
    """The machine the figures were measured on (CPU model, cores, load, versions)."""
    import numpy as np

    cpu = platform.processor() or platform.machine()
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    info: dict[str, Any] = {
        "cpu": cpu,
        "cores": os.cpu_count(),
        "load_average_1m_at_start": round(os.getloadavg()[0], 2) if hasattr(os, "getloadavg") else None,
        "platform": platform.platform(),
        "python": platform.python_version(),
        "numpy": np.__version__,
    }
    try:
        import psutil

        info["memory_gb"] = round(psutil.virtual_memory().total / 2**30, 1)
    except ImportError:  # pragma: no cover
        pass
    return info


def _synth_fingerprint() -> str:
    h = hashlib.sha256()
    for path in sorted((ROOT / "pipeline" / "synth").rglob("*.py")):
        h.update(path.read_bytes())
    return h.hexdigest()[:10]


def synthetic_corpus(n_recordings: int, seed: int = 0) -> Path:
    """A cached synthetic corpus of ``n_recordings`` (10 motions × subjects × repetitions).

    Parameters
    ----------
    n_recordings : int
        A multiple of 10 (≤ 1,000: n/10 subjects × 1 repetition; above: 100 subjects
        × n/1,000 repetitions).
    seed : int

    Returns
    -------
    Path
        The corpus folder (``manifest.csv`` + CSVs), regenerated when the synth code changes.
    """
    from pipeline.synth import write_corpus

    subjects, reps = (n_recordings // 10, 1) if n_recordings <= 1000 else (100, n_recordings // 1000)
    out = CACHE_DIR / f"synthetic-{n_recordings}-seed{seed}-{_synth_fingerprint()}"
    if not (out / MANIFEST_FILE).is_file():
        write_corpus(out, subjects=subjects, repetitions=reps, seed=seed)
    return out
