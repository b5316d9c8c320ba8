"""``kinect-nao run``: the end-to-end flow (what ``make run`` runs)."""

from __future__ import annotations

import argparse
import time

from flows.commands._common import add_data_arguments, run_flow, settings_from, torch_threads


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Options of ``kinect-nao run``."""
    add_data_arguments(parser)


def run(args: argparse.Namespace) -> int:
    """Run ``kinect-nao run``; returns the exit status."""
    from flows.end_to_end import run_end_to_end

    settings = settings_from(args)
    torch_threads(settings)
    t0 = time.monotonic()
    source = args.source or settings.ingest.source
    result = run_flow(run_end_to_end, settings, args.raw, source, args.label_set)
    minutes = (time.monotonic() - t0) / 60
    synthetic = " (SYNTHETIC data)" if result["dataset"] == "synthetic" else ""
    print()
    print(f"done in {minutes:.1f} min — dataset {result['dataset']}{synthetic}")
    print(f"  report:         {result['report']['index_html']}")
    print(f"  markdown:       {result['report']['report_md']}")
    print(f"  motion library: {result['library']['library_dir']} ({result['library']['n_entries']} entries)")
    print(f"  models:         {settings.paths.models_dir}/{result['dataset']}")
    return 0
