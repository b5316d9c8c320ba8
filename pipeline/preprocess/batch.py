"""The dataset-level work behind the preprocess flow's tasks (``flows/preprocess.py`` wires them).

Each function can be called without Prefect, e.g. from a notebook::

    write_tensor_file(layout.processed(settings, "synthetic").root, settings)
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from pipeline import layout
from pipeline.config import Settings
from pipeline.errors import PipelineError


def write_tensor_file(processed_dir: str | Path, settings: Settings) -> dict[str, Any]:
    """Zero-padded tensors of a processed dataset from its angle store and ledger.

    Writes ``<processed>/tensors.npz`` (+ JSON sidecar).

    Returns
    -------
    dict
        ``n``, ``shape`` (N, pad_length, F), ``classes``, ``n_long``, ``long_rule``.

    Raises
    ------
    PipelineError
        No processed, labelled recording in the ledger.
    """
    from pipeline.ingest.ledger import read_ledger
    from pipeline.preprocess.store import read_angles
    from pipeline.preprocess.tensors import (
        build_tensors,
        labels_and_groups_from_ledger,
        save_tensors,
    )

    where = layout.ProcessedLayout(Path(processed_dir))
    labels, groups = labels_and_groups_from_ledger(read_ledger(where.ledger))
    if not labels:
        raise PipelineError(f"no processed, labelled recordings in {where.root} to build tensors from")
    frames = read_angles(where.angles, recording_ids=list(labels))
    ds = build_tensors(frames, labels, groups, settings.tensors)
    save_tensors(ds, where.tensors)
    return {
        "n": int(ds.X.shape[0]),
        "shape": list(ds.X.shape),
        "classes": list(ds.classes),
        "n_long": int(ds.n_long),
        "long_rule": ds.long_rule,
    }


def remove_stale_parts(angles_dir: str | Path, keep: set[str]) -> int:
    """Delete angle partitions not written by this run (``keep``: paths as str); returns how many."""
    root = Path(angles_dir)
    if not root.exists():
        return 0
    removed = 0
    for path in root.rglob("*.parquet"):
        if str(path) not in keep:
            path.unlink()
            removed += 1
    return removed
