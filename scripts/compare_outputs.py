"""Compare two output trees of ``make run`` file by file (before/after a refactor).

Usage::

    python scripts/compare_outputs.py OLD_ROOT NEW_ROOT [--dirs data/processed models reports]

Each root holds the run's output folders (default ``data/processed``, ``models`` and
``reports``). Files are compared by content, ignoring what legitimately changes
between two runs of the same code on the same data:

* Parquet / CSV: the same columns and values (NaN equals NaN); timing columns
  (``fit_seconds``, ``latency_ms``, ...) are dropped first, and absolute paths in text
  cells compare by file name (two checkouts in two folders).
* JSON: the same structure and values after removing timing / timestamp / run-id keys
  and normalising paths (the tree's root becomes ``<ROOT>``, any other absolute path
  its file name) and ISO timestamps.
* HTML / Markdown / text: the same text after the same normalisation of timestamps,
  "Generated ..." lines, paths and SHA-256 digests (the report prints those of files
  with timings in them; the files are compared themselves).
* ``.npz``: the same arrays; anything else: the same bytes.

Prints one line per difference and exits 0 when the trees are identical, 1 otherwise
(2 for a usage error).
"""

from __future__ import annotations

import argparse
import io
import json
import math
import re
import sys
import zipfile
from collections.abc import Iterable
from pathlib import Path
from typing import Any

DEFAULT_DIRS = ("data/processed", "models", "reports")
#: Columns / JSON keys that hold wall-clock measurements, not results.
TIMING_KEYS = frozenset({
    "fit_seconds", "latency_ms", "elapsed_s", "wall_s", "seconds", "duration_wall_s",
    "generated", "generated_utc", "created", "created_at", "timestamp", "time_utc",
    "run_id", "flow_run_id", "task_run_id", "started", "finished", "hostname", "pid",
})  # fmt: skip
#: Files never compared (logs, locks, caches).
IGNORED_SUFFIXES = (".log", ".lock", ".pyc", ".db", ".sqlite")
_TIMESTAMP = re.compile(r"\d{4}-\d{2}-\d{2}[ T]\d{2}:\d{2}(:\d{2}(\.\d+)?)?( ?UTC|Z|[+-]\d{2}:?\d{2})?")
_GENERATED = re.compile(r"Generated [^<\n]*?\.")
_UUID = re.compile(r"\b[0-9a-f]{8}-[0-9a-f]{4}-[0-9a-f]{4}-[0-9a-f]{4}-[0-9a-f]{12}\b")
#: A SHA-256 digest the report prints of another output file (runs.csv holds fit times,
#: library.json its creation time): that file itself is compared, without its timings.
_SHA256 = re.compile(r"\bsha256 [0-9a-f]{12,64}\b|\b[0-9a-f]{64}\b")
_ABS_PATH = re.compile(r"(?<![\w.])/(?:[\w.@+-]+/)+([\w.@+-]+)")
TEXT_SUFFIXES = (".html", ".htm", ".md", ".txt", ".motion", ".xml", ".yaml", ".yml", ".toml")


def _PATH_NAME(m: re.Match) -> str:  # noqa: N802 - a substitution, used like a constant
    return "<PATH>/" + m.group(1)


def normalise_text(text: str, root: Path) -> str:
    """Text with the root, other absolute paths, timestamps, UUIDs and "Generated ..." normalised."""
    text = text.replace(str(root.resolve()), "<ROOT>").replace(str(root), "<ROOT>")
    text = _GENERATED.sub("Generated <TIME>.", text)
    text = _TIMESTAMP.sub("<TIME>", text)
    text = _UUID.sub("<UUID>", text)
    text = _SHA256.sub("sha256 <SHA256>", text)
    return _ABS_PATH.sub(_PATH_NAME, text)


def normalise_json(obj: Any, root: Path) -> Any:
    """JSON value with timing keys removed and every string normalised like text."""
    if isinstance(obj, dict):
        return {k: normalise_json(v, root) for k, v in obj.items() if k not in TIMING_KEYS}
    if isinstance(obj, list):
        return [normalise_json(v, root) for v in obj]
    if isinstance(obj, str):
        return normalise_text(obj, root)
    if isinstance(obj, float) and math.isnan(obj):
        return "NaN"
    return obj


def _frames_differ(a: Any, b: Any) -> str | None:
    """Why two DataFrames differ (columns, length, first differing column), or None."""
    a = a.drop(columns=[c for c in a.columns if c in TIMING_KEYS])
    b = b.drop(columns=[c for c in b.columns if c in TIMING_KEYS])
    if list(a.columns) != list(b.columns):
        return f"columns {list(a.columns)} != {list(b.columns)}"
    if len(a) != len(b):
        return f"{len(a)} rows != {len(b)} rows"
    for col in a.columns:
        x, y = a[col].reset_index(drop=True), b[col].reset_index(drop=True)
        if str(x.dtype) != str(y.dtype):
            return f"column {col!r}: dtype {x.dtype} != {y.dtype}"
        if x.dtype.kind in "OTU" and not x.equals(y):  # paths of two checkouts: by file name
            x, y = (v.map(lambda c: _ABS_PATH.sub(_PATH_NAME, c) if isinstance(c, str) else c) for v in (x, y))
        if not x.equals(y):
            same = (x == y) | (x.isna() & y.isna())
            first = int((~same).to_numpy().argmax())
            return f"column {col!r} differs first at row {first}: {x.iloc[first]!r} != {y.iloc[first]!r}"
    return None


def _npz_differ(a: bytes, b: bytes) -> str | None:
    import numpy as np

    with np.load(io.BytesIO(a), allow_pickle=False) as za, np.load(io.BytesIO(b), allow_pickle=False) as zb:
        if sorted(za.files) != sorted(zb.files):
            return f"arrays {sorted(za.files)} != {sorted(zb.files)}"
        for key in za.files:
            if not np.array_equal(za[key], zb[key], equal_nan=za[key].dtype.kind in "fc"):
                return f"array {key!r} differs"
    return None


def _torch_differ(a: bytes, b: bytes) -> str | None:
    """Compare two torch checkpoints by their tensors (zip member timestamps may differ)."""
    try:
        import torch
    except ImportError:  # pragma: no cover - depends on the install
        return "bytes differ"
    sa = torch.load(io.BytesIO(a), map_location="cpu", weights_only=True)
    sb = torch.load(io.BytesIO(b), map_location="cpu", weights_only=True)
    return None if _nested_equal(sa, sb, torch) else "tensors differ"


def _nested_equal(x: Any, y: Any, torch: Any) -> bool:
    if isinstance(x, dict) and isinstance(y, dict):
        return x.keys() == y.keys() and all(_nested_equal(x[k], y[k], torch) for k in x)
    if isinstance(x, list | tuple) and isinstance(y, list | tuple):
        return len(x) == len(y) and all(_nested_equal(p, q, torch) for p, q in zip(x, y, strict=True))
    if isinstance(x, torch.Tensor) and isinstance(y, torch.Tensor):
        return x.shape == y.shape and bool(torch.equal(x, y))
    return x == y


def file_difference(a: Path, b: Path, root_a: Path, root_b: Path) -> str | None:
    """Why two files differ after normalisation, or None when they are the same."""
    import pandas as pd

    suffix = a.suffix.lower()
    raw_a, raw_b = a.read_bytes(), b.read_bytes()
    if raw_a == raw_b:
        return None
    if suffix == ".parquet":
        return _frames_differ(pd.read_parquet(a), pd.read_parquet(b))
    if suffix == ".csv":
        return _frames_differ(pd.read_csv(a, dtype=str), pd.read_csv(b, dtype=str))
    if suffix == ".json":
        ja = normalise_json(json.loads(raw_a), root_a)
        jb = normalise_json(json.loads(raw_b), root_b)
        return None if ja == jb else "JSON content differs"
    if suffix == ".npz":
        return _npz_differ(raw_a, raw_b)
    if suffix == ".pt" and zipfile.is_zipfile(io.BytesIO(raw_a)):
        return _torch_differ(raw_a, raw_b)
    if suffix in TEXT_SUFFIXES:
        ta = normalise_text(raw_a.decode("utf-8", "replace"), root_a)
        tb = normalise_text(raw_b.decode("utf-8", "replace"), root_b)
        if ta == tb:
            return None
        line = next(i for i, (p, q) in enumerate(zip(ta.splitlines() + [""], tb.splitlines() + [""], strict=False)) if p != q)
        return f"text differs first at line {line + 1}"
    return "bytes differ"


def _files(root: Path, dirs: Iterable[str]) -> set[str]:
    out: set[str] = set()
    for d in dirs:
        base = root / d
        if base.is_dir():
            out.update(
                str(p.relative_to(root)) for p in base.rglob("*")
                if p.is_file() and not p.name.endswith(IGNORED_SUFFIXES)
            )  # fmt: skip
    return out


def compare_trees(root_a: str | Path, root_b: str | Path, dirs: Iterable[str] = DEFAULT_DIRS) -> list[str]:
    """Differences between two output trees, one line each (empty = identical).

    Parameters
    ----------
    root_a, root_b : str or Path
        Folders that hold the output folders (e.g. two checkouts after ``make run``).
    dirs : iterable of str
        Output folders relative to each root.

    Returns
    -------
    list of str
        ``only in A: <path>``, ``only in B: <path>`` and ``differs: <path>: <why>`` lines.
    """
    root_a, root_b = Path(root_a), Path(root_b)
    dirs = list(dirs)
    fa, fb = _files(root_a, dirs), _files(root_b, dirs)
    lines = [f"only in A: {p}" for p in sorted(fa - fb)] + [f"only in B: {p}" for p in sorted(fb - fa)]
    for rel in sorted(fa & fb):
        try:
            why = file_difference(root_a / rel, root_b / rel, root_a, root_b)
        except Exception as exc:  # an unreadable file is a difference, not a crash
            why = f"cannot compare ({type(exc).__name__}: {exc})"
        if why:
            lines.append(f"differs: {rel}: {why}")
    return lines


def main(argv: list[str] | None = None) -> int:
    """Command line: print the differences; 0 when identical, 1 when not, 2 on bad roots."""
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("root_a", type=Path)
    parser.add_argument("root_b", type=Path)
    parser.add_argument("--dirs", nargs="+", default=list(DEFAULT_DIRS), help="output folders under each root")
    args = parser.parse_args(argv)
    for root in (args.root_a, args.root_b):
        if not root.is_dir():
            print(f"compare_outputs: not a folder: {root}", file=sys.stderr)
            return 2
    lines = compare_trees(args.root_a, args.root_b, args.dirs)
    for line in lines:
        print(line)
    n = len(_files(args.root_a, args.dirs) | _files(args.root_b, args.dirs))
    print(f"{len(lines)} difference(s) in {n} file(s)" if lines else f"identical ({n} files)")
    return 1 if lines else 0


if __name__ == "__main__":
    sys.exit(main())
