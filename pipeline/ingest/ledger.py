"""The quarantine ledger: ``recordings.parquet``, one row per recording.

Every raw file ends in exactly one row (UTKinect: one per labelled segment, and
a file that yields nothing still gets one), with ``status`` ``"processed"`` or
``"quarantined"`` and, when quarantined, a stable ``reason_code`` and a
human-readable ``reason``. Later stages add columns (``n_frames``,
``duration_s``, ...); :func:`write_ledger` keeps them after the fixed ones.
"""

from __future__ import annotations

from collections import Counter
from collections.abc import Iterable, Mapping
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd
import pyarrow as pa
import pyarrow.parquet as pq

from pipeline.atomic import write_with_atomic
from pipeline.errors import DataContractError
from pipeline.joints import INFERRED, NOT_TRACKED
from pipeline.recording import Recording

PROCESSED, QUARANTINED = "processed", "quarantined"

#: The ledger's fixed columns and their Arrow types, in order.
LEDGER_SCHEMA = pa.schema(
    [
        ("recording_id", pa.string()),
        ("dataset", pa.string()),
        ("subject", pa.string()),
        ("motion", pa.string()),
        ("label", pa.string()),
        ("repetition", pa.int64()),
        ("source", pa.string()),
        ("source_path", pa.string()),
        ("source_sha256", pa.string()),
        ("kinect_version", pa.int64()),
        ("status", pa.string()),
        ("reason_code", pa.string()),
        ("reason", pa.string()),
        ("n_frames_raw", pa.int64()),
        ("n_duplicates_dropped", pa.int64()),
        ("n_inferred_samples", pa.int64()),
        ("inferred_fraction", pa.float64()),
        ("n_partial_rows_dropped", pa.int64()),
        ("sensor", pa.string()),
    ]
)
LEDGER_COLUMNS: tuple[str, ...] = tuple(LEDGER_SCHEMA.names)

_DEFAULTS: dict[str, Any] = {
    "recording_id": "", "dataset": "", "subject": "", "motion": "", "label": "",
    "repetition": 0, "source": "", "source_path": "", "source_sha256": "",
    "kinect_version": 0, "status": QUARANTINED, "reason_code": "", "reason": "",
    "n_frames_raw": 0, "n_duplicates_dropped": 0, "n_inferred_samples": 0,
    "inferred_fraction": 0.0, "n_partial_rows_dropped": 0, "sensor": "",
}  # fmt: skip
#: Fixed columns added after the first ledgers were written: filled with their
#: defaults when an older ledger lacks them.
OPTIONAL_COLUMNS: tuple[str, ...] = ("n_partial_rows_dropped", "sensor")


def sensor_name(kinect_version: int) -> str:
    """``"kinect_v1"``/``"kinect_v2"`` for a Kinect version (``""`` when unknown)."""
    return f"kinect_v{int(kinect_version)}" if int(kinect_version) in (1, 2) else ""


def inferred_counts(states: np.ndarray) -> tuple[int, float]:
    """Inferred samples and their share of the usable (tracked + inferred) samples.

    Parameters
    ----------
    states : ndarray, shape (n_frames, 25), int
        Tracking states.

    Returns
    -------
    n_inferred : int
    fraction : float
        ``n_inferred / n_usable`` (0 when nothing is usable).
    """
    n_inferred = int((states == INFERRED).sum())
    n_usable = int((states != NOT_TRACKED).sum())
    return n_inferred, (n_inferred / n_usable if n_usable else 0.0)


def ledger_row(
    rec: Recording,
    *,
    label: str | None = None,
    status: str = PROCESSED,
    reason_code: str = "",
    reason: str = "",
) -> dict[str, Any]:
    """Return the ledger row of a recording (processed, or read but failing validation).

    ``n_frames_raw`` and ``n_duplicates_dropped`` come from ``rec.extra``
    (set by the readers and by validation); ``label`` defaults to
    ``rec.extra["label"]``, then to ``rec.motion``.
    """
    n_inferred, fraction = inferred_counts(rec.states)
    return {
        **rec.metadata(),
        "label": label if label is not None else str(rec.extra.get("label", rec.motion)),
        "status": status,
        "reason_code": reason_code,
        "reason": reason,
        "n_frames_raw": int(rec.extra.get("n_frames_raw", rec.n_frames)),
        "n_duplicates_dropped": int(rec.extra.get("n_duplicates_dropped", 0)),
        "n_inferred_samples": n_inferred,
        "inferred_fraction": float(fraction),
        "n_partial_rows_dropped": int(rec.extra.get("n_partial_rows_dropped", 0)),
        "sensor": sensor_name(rec.kinect_version),
    }


def quarantine_row(metadata: Mapping[str, Any], reason_code: str, reason: str) -> dict[str, Any]:
    """Return a quarantined row for something that could not be read at all.

    Parameters
    ----------
    metadata : mapping
        Whatever is known (``recording_id``, ``dataset``, ``source_path``, ...);
        unknown fields get their defaults (counts 0).
    reason_code, reason : str
        Why.
    """
    row = {k: metadata.get(k, v) for k, v in _DEFAULTS.items()}
    row.update(status=QUARANTINED, reason_code=reason_code, reason=reason)
    if not row["sensor"]:
        row["sensor"] = sensor_name(row["kinect_version"] or 0)
    return row


def ledger_frame(rows_or_df: Iterable[Mapping[str, Any]] | pd.DataFrame) -> pd.DataFrame:
    """Rows (or a DataFrame) as a ledger DataFrame: fixed columns first, typed.

    Raises
    ------
    DataContractError
        A fixed column is missing, a status is not processed/quarantined, or a
        processed ``recording_id`` repeats.
    """
    if isinstance(rows_or_df, pd.DataFrame):
        frame = rows_or_df.copy()
    else:
        frame = pd.DataFrame(list(rows_or_df))
    if frame.empty and not len(frame.columns):
        frame = pd.DataFrame({c: pd.Series(dtype=object) for c in LEDGER_COLUMNS})
    for name in OPTIONAL_COLUMNS:
        if name not in frame.columns:
            frame[name] = _DEFAULTS[name]
    missing = [c for c in LEDGER_COLUMNS if c not in frame.columns]
    if missing:
        raise DataContractError(f"ledger lacks columns: {', '.join(missing)}")
    frame = frame[list(LEDGER_COLUMNS) + [c for c in frame.columns if c not in LEDGER_COLUMNS]]
    for field in LEDGER_SCHEMA:
        col = frame[field.name]
        if pa.types.is_string(field.type):
            frame[field.name] = col.fillna("").astype(str)
        elif pa.types.is_integer(field.type):
            frame[field.name] = pd.to_numeric(col).fillna(0).astype(np.int64)
        else:
            frame[field.name] = pd.to_numeric(col).astype(np.float64)
    bad = sorted(set(frame["status"]) - {PROCESSED, QUARANTINED})
    if bad:
        raise DataContractError(f"ledger status must be processed or quarantined, got {bad}")
    ids = frame.loc[frame["status"] == PROCESSED, "recording_id"]
    repeated = sorted(set(ids[ids.duplicated()]))
    if repeated:
        raise DataContractError(f"processed recording ids repeat in the ledger: {repeated[:5]}")
    return frame.reset_index(drop=True)


def ledger_table(frame: pd.DataFrame) -> pa.Table:
    """Return the ledger as an Arrow table with ``LEDGER_SCHEMA`` (+ inferred types for extra columns)."""
    frame = ledger_frame(frame)
    fixed = pa.Table.from_pandas(
        frame[list(LEDGER_COLUMNS)], schema=LEDGER_SCHEMA, preserve_index=False
    )
    for name in frame.columns[len(LEDGER_COLUMNS) :]:
        fixed = fixed.append_column(name, pa.array(frame[name].to_numpy(), from_pandas=True))
    return fixed


def write_ledger(rows_or_df: Iterable[Mapping[str, Any]] | pd.DataFrame, path: str | Path) -> Path:
    """Write the ledger as Parquet (explicit schema), atomically.

    Parameters
    ----------
    rows_or_df : iterable of dict, or DataFrame
        Ledger rows (``LEDGER_COLUMNS``, plus any extra columns).
    path : str or Path
        Target, normally ``data/processed/recordings.parquet``.
    """
    table = ledger_table(ledger_frame(rows_or_df))
    return write_with_atomic(path, lambda tmp: pq.write_table(table, tmp), suffix=".parquet")


def read_ledger(path: str | Path) -> pd.DataFrame:
    """Read a ledger written by :func:`write_ledger`.

    Raises
    ------
    DataContractError
        The file is missing, unreadable or lacks a fixed column.
    """
    path = Path(path)
    if not path.is_file():
        raise DataContractError(f"ledger not found: {path} (run `kinect-nao ingest` first)")
    try:
        frame = pq.read_table(path).to_pandas()
    except (OSError, pa.ArrowException) as exc:
        raise DataContractError(f"{path}: not a readable Parquet ledger: {exc}") from None
    return ledger_frame(frame)


def processed_by_motion(ledger: pd.DataFrame) -> dict[str, list[str]]:
    """Return the processed recordings of a ledger, grouped by motion.

    Parameters
    ----------
    ledger : pandas.DataFrame
        A ledger (``status``, ``motion``, ``recording_id``).

    Returns
    -------
    dict
        Motion → sorted recording ids, motions in sorted order.
    """
    ok = ledger[ledger["status"] == PROCESSED]
    return {m: sorted(g["recording_id"]) for m, g in ok.groupby("motion", sort=True)}


def ledger_counts(frame: pd.DataFrame) -> dict[str, Any]:
    """Return the counts for the end-of-ingest summary.

    Returns
    -------
    dict
        ``total``, ``processed``, ``quarantined``, ``labelled`` (processed rows
        with a non-empty label), ``by_reason`` ({reason_code: count}, most
        frequent first) and ``n_duplicates_dropped`` (sum over processed rows).
    """
    status = frame["status"]
    processed = frame[status == PROCESSED]
    reasons = Counter(frame.loc[status == QUARANTINED, "reason_code"])
    return {
        "total": int(len(frame)),
        "processed": int(len(processed)),
        "quarantined": int((status == QUARANTINED).sum()),
        "labelled": int((processed["label"] != "").sum()),
        "by_reason": dict(reasons.most_common()),
        "n_duplicates_dropped": int(processed["n_duplicates_dropped"].sum()),
    }


def format_counts(counts: Mapping[str, Any]) -> str:
    """Return a short multi-line summary of :func:`ledger_counts` for the terminal."""
    lines = [
        f"{counts['total']} recordings: {counts['processed']} processed "
        f"({counts['labelled']} labelled), {counts['quarantined']} quarantined"
    ]
    lines += [f"  quarantined {code or 'unknown'}: {n}" for code, n in counts["by_reason"].items()]
    if counts.get("n_duplicates_dropped"):
        lines.append(f"  repeated-timestamp frames dropped: {counts['n_duplicates_dropped']}")
    return "\n".join(lines)
