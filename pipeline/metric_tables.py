"""Merge the per-dataset metric tables into the cross-dataset tables the report reads.

The train flow writes each dataset's tables to ``reports/metrics/by_dataset/<dataset>/``
(names and columns: :mod:`pipeline.layout`); :func:`merge_metric_tables` concatenates
them into ``reports/metrics/``.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import pandas as pd

from pipeline import layout
from pipeline.atomic import write_json_atomic, write_with_atomic


def merge_metric_tables(metrics_dir: str | Path) -> list[Path]:
    """Concatenate ``by_dataset/*/<table>`` into ``metrics_dir/<table>`` (atomic).

    A merged table with no per-dataset input is removed; ``confusion.json`` files are
    merged key by key (one key per dataset).

    Parameters
    ----------
    metrics_dir : str or Path
        ``reports/metrics``.

    Returns
    -------
    list of Path
        The merged files written.
    """
    metrics_dir = Path(metrics_dir)
    written = []
    by_dataset = metrics_dir / layout.BY_DATASET_DIR
    per_dataset = sorted(p for p in by_dataset.glob("*") if p.is_dir())
    for table in layout.METRIC_TABLE_FILES:
        frames = [pd.read_csv(d / table) for d in per_dataset if (d / table).is_file()]
        target = metrics_dir / table
        if frames:
            merged = pd.concat(frames, ignore_index=True)
            written.append(write_with_atomic(target, lambda tmp, m=merged: m.to_csv(tmp, index=False), suffix=".csv"))
        elif target.exists():
            target.unlink()
    confusion: dict[str, Any] = {}
    for d in per_dataset:
        path = d / layout.CONFUSION_FILE
        if path.is_file():
            confusion.update(json.loads(path.read_text(encoding="utf-8")))
    if confusion:
        written.append(write_json_atomic(metrics_dir / layout.CONFUSION_FILE, confusion))
    return written
