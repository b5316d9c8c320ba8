"""End-of-ingest accounting: every raw file seen is in the ledger, processed or quarantined.

The raw files are listed again, independently of discovery (each source's file
pattern on disk), and compared with the ledger's ``source_path`` column. A file on
disk with no ledger row, or a row whose status is neither processed nor quarantined,
means a bug lost a recording: the command must fail instead of reporting success.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import pandas as pd

from pipeline.errors import PipelineError
from pipeline.ingest.ledger import (
    PROCESSED,
    QUARANTINED,
    ledger_counts,
    ledger_frame,
    write_ledger,
)


class AccountingError(PipelineError):
    """Raw files seen ≠ processed + quarantined."""


def raw_files_on_disk(source: str, raw_dir: str | Path) -> set[str]:
    """Return the raw files of ``source`` under ``raw_dir``, resolved (links followed).

    canonical: every ``*.csv`` except ``manifest.csv`` and ``<id>.contacts.csv``
    sidecars; kinder-gator: ``*.csv``;
    irds: ``*.txt`` (``Version…`` files); utkinect: ``joints_*.txt``.
    """
    from pipeline.ingest.sources import MANIFEST_NAME, SIDECAR_SUFFIXES

    root = Path(raw_dir)
    if source == "canonical":
        files = [
            p
            for p in root.rglob("*.csv")
            if p.name != MANIFEST_NAME and not p.name.endswith(SIDECAR_SUFFIXES)
        ]
    elif source == "kinder-gator":
        files = list(root.rglob("*.csv"))
    elif source == "utkinect":
        files = list(root.rglob("joints_*.txt"))
    else:
        from pipeline.ingest.irds import irds_files

        files = list(irds_files(root))
    return {str(p.resolve()) for p in files if p.is_file()}


def check_accounting(source: str, raw_dir: str | Path, ledger: pd.DataFrame) -> dict[str, int]:
    """Check raw files seen = processed + quarantined.

    Parameters
    ----------
    source : str
    raw_dir : str or Path
    ledger : DataFrame
        The ledger about to be written (``source_path``, ``status``).

    Returns
    -------
    dict
        ``raw_files``, ``rows``, ``processed``, ``quarantined``.

    Raises
    ------
    AccountingError
        A raw file without a ledger row, or a row with another status.
    """
    seen = raw_files_on_disk(source, raw_dir)
    status = ledger["status"].astype(str)
    processed, quarantined = int((status == PROCESSED).sum()), int((status == QUARANTINED).sum())
    if processed + quarantined != len(ledger):
        raise AccountingError(
            f"accounting failed: {len(ledger)} ledger rows but {processed} processed + "
            f"{quarantined} quarantined; the ledger was not written"
        )
    listed = {str(Path(p).resolve()) for p in ledger["source_path"].astype(str) if p}
    missing = sorted(seen - listed)
    if missing:
        shown = ", ".join(Path(p).name for p in missing[:3])
        raise AccountingError(
            f"accounting failed: {len(seen)} raw files seen but {len(missing)} of them are in "
            f"no ledger row (processed {processed} + quarantined {quarantined}), e.g. {shown}; "
            "this is a bug — please report it"
        )
    return {
        "raw_files": len(seen),
        "rows": len(ledger),
        "processed": processed,
        "quarantined": quarantined,
    }


def write_accounted_ledger(
    source: str, raw_dir: str | Path, rows: list[dict[str, Any]], path: str | Path
) -> tuple[Path, dict[str, Any]]:
    """Check the accounting of an ingest run, then write its ledger.

    Parameters
    ----------
    source : str
        The source format.
    raw_dir : str or Path
        The raw folder ingested.
    rows : list of dict
        One ledger row per raw item (discovery rows and batch rows).
    path : str or Path
        The ledger file (``recordings.parquet``).

    Returns
    -------
    path : Path
        The ledger written.
    counts : dict
        :func:`~pipeline.ingest.ledger.ledger_counts` of the ledger.

    Raises
    ------
    AccountingError
        Raw files seen ≠ processed + quarantined (the ledger is then not written).
    """
    check_accounting(source, raw_dir, ledger_frame(rows))
    written = write_ledger(rows, path)
    return written, ledger_counts(ledger_frame(rows))
