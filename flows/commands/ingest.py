"""``kinect-nao ingest``: read + validate raw recordings into the quarantine ledger.

Writes ``<out>/recordings.parquet`` (one row per recording: processed, or
quarantined with a reason) and ``<out>/ingest_config.json`` (the effective settings),
then prints the counts.
"""

from __future__ import annotations

import argparse
import sys
import time
from collections.abc import Callable
from pathlib import Path

from pipeline import layout
from pipeline.config import Settings, load_settings, write_effective_config
from pipeline.ingest.accounting import check_accounting
from pipeline.ingest.label_sets import LABEL_SETS
from pipeline.ingest.ledger import format_counts, ledger_counts, write_ledger
from pipeline.ingest.sources import SOURCES, ingest_directory
from pipeline.locking import output_lock

LEDGER_NAME = layout.LEDGER_FILE


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Options of ``kinect-nao ingest``."""
    parser.add_argument(
        "--source", choices=SOURCES, default=None,
        help="raw format (default: ingest.source)",
    )  # fmt: skip
    parser.add_argument(
        "--raw", default=None, metavar="DIR", help="raw folder (default: paths.raw_dir)"
    )
    parser.add_argument(
        "--out", default=None, metavar="DIR", help="output folder (default: paths.processed_dir)"
    )
    parser.add_argument(
        "--label-set", default=None, choices=sorted(LABEL_SETS),
        help="map motion names to classes (default: ingest.label_set), e.g. kg10 for Kinder-Gator",
    )  # fmt: skip
    parser.add_argument("--quiet", action="store_true", help="no progress lines")
    from flows.commands._common import add_allow_outside_raw

    add_allow_outside_raw(parser)


def _progress_printer(quiet: bool) -> Callable[[int, int], None]:
    started = time.monotonic()
    last = [started]

    def report(done: int, total: int) -> None:
        now = time.monotonic()
        if quiet or total < 50:
            return
        if done == total or now - last[0] >= 2.0:
            last[0] = now
            print(
                f"  ingest: {done}/{total} items ({now - started:.0f} s)",
                file=sys.stderr,
                flush=True,
            )

    return report


def run(args: argparse.Namespace) -> int:
    """Ingest one raw folder; returns 0 (quarantined files are not an error)."""
    overrides = list(args.overrides or [])
    settings = load_settings(args.config, overrides, args.profile)
    if args.source is not None:
        settings.ingest.source = args.source
    if args.label_set is not None:
        settings.ingest.label_set = args.label_set
    if getattr(args, "allow_outside_raw", False):
        settings.ingest.allow_outside_raw = True
    source = settings.ingest.source
    raw_dir = Path(args.raw or settings.paths.raw_dir)
    out_dir = Path(args.out or settings.paths.processed_dir)
    with output_lock([out_dir], "ingest", settings.flows.lock_wait_s):
        return _ingest(settings, source, raw_dir, out_dir, args.quiet)


def _ingest(settings: Settings, source: str, raw_dir: Path, out_dir: Path, quiet: bool) -> int:
    """Ingest, check the accounting, then write the ledger (one batch: kept only at the end)."""
    from flows.runtime import note_progress

    note_progress("ingest", 0, 1)
    started = time.monotonic()
    print(f"ingest: {source} from {raw_dir}", flush=True)
    _, ledger = ingest_directory(
        source, raw_dir, settings.ingest, settings.ingest.label_set or None,
        progress=_progress_printer(quiet),
    )  # fmt: skip
    accounting = check_accounting(source, raw_dir, ledger)  # raises: nothing written
    ledger_path = write_ledger(ledger, out_dir / LEDGER_NAME)
    write_effective_config(settings, out_dir, name=layout.INGEST_CONFIG_FILE)
    counts = ledger_counts(ledger)
    print(format_counts(counts))
    print(
        f"accounting: {accounting['raw_files']} raw files, all in the ledger "
        f"({counts['processed']} processed + {counts['quarantined']} quarantined)"
    )
    print(f"ledger: {ledger_path} ({time.monotonic() - started:.1f} s)")
    note_progress("ingest", 1, 1)
    return 0
