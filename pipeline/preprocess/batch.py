"""The work behind the preprocess flow's tasks (``flows/preprocess.py`` only wires them).

Each function can be called without Prefect, e.g. from a notebook::

    items, early_rows = discover("canonical", raw_dir, settings.ingest)
    where = layout.processed(settings, "synthetic")
    result = preprocess_items(items, settings, where.angles)   # one batch
    write_tensor_file(where.root, settings)
"""

from __future__ import annotations

import hashlib
import json
from collections import defaultdict
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import pandas as pd

from pipeline import layout
from pipeline.config import Settings
from pipeline.errors import InputFileError, PipelineError


def part_name(items: Sequence[Any]) -> str:
    """Stable name of a batch's partition files: hash of its sorted item ids (16 hex chars)."""
    blob = json.dumps([sorted(it.item_id for it in items)], sort_keys=True).encode()
    return hashlib.sha256(blob).hexdigest()[:16]


def preprocess_items(items: Sequence[Any], settings: Settings, angles_dir: str | Path) -> dict[str, Any]:
    """Ingest, validate and preprocess one batch; write its angle and skeleton partitions.

    Parameters
    ----------
    items : sequence of RawItem
        From :func:`pipeline.ingest.sources.discover`.
    settings : Settings
        ``ingest``, ``preprocess`` and ``contacts`` sections.
    angles_dir : str or Path
        The angle store (``<processed>/angles``); the skeleton store is its sibling.

    Returns
    -------
    dict
        ``rows``: ledger rows (one per item, processed or quarantined with reason);
        ``parts``: the Parquet files written (angles and ``../skeleton``);
        ``floors``: one ``floors.parquet`` row per processed recording.
    """
    from pipeline.ingest.sources import ingest_items
    from pipeline.preprocess.run import preprocess_outputs

    recordings, rows = ingest_items(items, settings.ingest)
    row_by_id = {row["recording_id"]: row for row in rows}
    angles: dict[tuple[str, str], list[pd.DataFrame]] = defaultdict(list)
    skeletons: dict[tuple[str, str], list[pd.DataFrame]] = defaultdict(list)
    floors: list[dict] = []
    for rec in recordings:
        row = row_by_id[rec.recording_id]
        try:
            out = preprocess_outputs(rec, settings.preprocess, settings.contacts)
        except InputFileError as exc:
            row.update(status="quarantined", reason_code=exc.code, reason=exc.reason)
            continue
        row.update({k: out.quality[k] for k in ("n_frames", "duration_s", "max_gap_s", "n_long_gaps") if k in out.quality})
        angles[(rec.dataset, rec.motion)].append(out.angles)
        skeletons[(rec.dataset, rec.motion)].append(out.skeleton)
        floors.append(out.floor)
    parts = _write_partitions(angles, skeletons, Path(angles_dir), part_name(items))
    return {"rows": rows, "parts": parts, "floors": floors}


def _write_partitions(
    angles: dict[tuple[str, str], list[pd.DataFrame]],
    skeletons: dict[tuple[str, str], list[pd.DataFrame]],
    angles_dir: Path,
    part: str,
) -> list[str]:
    """Write one angle and one skeleton partition per (dataset, motion); returns the paths."""
    from pipeline.preprocess.store import write_angles, write_skeleton

    parts = []
    for (dataset, motion), frames in sorted(angles.items()):
        parts.append(str(write_angles(pd.concat(frames, ignore_index=True), angles_dir, dataset, motion, part)))
    skeleton_dir = angles_dir.parent / layout.SKELETON_DIR
    for (dataset, motion), frames in sorted(skeletons.items()):
        parts.append(str(write_skeleton(pd.concat(frames, ignore_index=True), skeleton_dir, dataset, motion, part)))
    return parts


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
    from pipeline.preprocess.store import read_angles, read_skeleton
    from pipeline.preprocess.tensors import (
        build_tensors,
        labels_and_groups_from_ledger,
        save_tensors,
    )

    where = layout.ProcessedLayout(Path(processed_dir))
    labels, groups = labels_and_groups_from_ledger(read_ledger(where.ledger))
    if not labels:
        raise PipelineError(
            f"no processed, labelled recordings in {where.root} to build tensors from"
        )
    frames = read_angles(where.angles, recording_ids=list(labels))
    # the resampled positions are kept beside the angles, so that any feature set
    # (``positions``, ``+vel``) is built from the tensors without a re-ingest
    skeleton = read_skeleton(where.skeleton, recording_ids=list(labels)) if where.skeleton.exists() else None
    ds = build_tensors(frames, labels, groups, settings.tensors, skeleton_df=skeleton)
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
