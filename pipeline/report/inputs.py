"""Gather the report's inputs that several datasets contribute (the combined ledger)."""

from __future__ import annotations

from pathlib import Path

import pandas as pd

from pipeline import layout
from pipeline.atomic import write_with_atomic


def combine_ledgers(processed_root: str | Path, out_dir: str | Path) -> Path:
    """Concatenate every dataset's ledger into one, for the report's dataset summary.

    Every ``<processed>/<dataset>/recordings.parquet`` goes into
    ``out_dir/recordings.parquet``, so that the dataset summary covers them all.

    Each ledger's rows are named after their processed dataset (``kg10``, not the
    adapter's ``kinder-gator``) so the dataset summary lines up with the metric tables.
    With no ledger at all, a stale combined ledger is removed.

    Parameters
    ----------
    processed_root : str or Path
        ``paths.processed_dir`` (one folder per dataset).
    out_dir : str or Path
        Where the combined ledger goes (``reports/inputs``).

    Returns
    -------
    Path
        ``out_dir`` (the folder the report reads the ledger from).
    """
    from pipeline.ingest.ledger import read_ledger

    out = Path(out_dir)
    ledgers = sorted(Path(processed_root).glob(f"*/{layout.LEDGER_FILE}"))
    out.mkdir(parents=True, exist_ok=True)
    target = layout.ProcessedLayout(out).ledger
    if not ledgers:
        target.unlink(missing_ok=True)
        return out
    combined = pd.concat(
        [read_ledger(p).assign(dataset=p.parent.name) for p in ledgers], ignore_index=True
    )
    write_with_atomic(target, lambda tmp: combined.to_parquet(tmp, index=False), suffix=".parquet")
    return out
