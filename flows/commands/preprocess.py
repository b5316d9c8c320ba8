"""``kinect-nao preprocess``: ingest → spline → map → smooth → Parquet → tensors (Prefect flow)."""

from __future__ import annotations

import argparse

from flows.commands._common import add_data_arguments, run_flow, settings_from


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Options of ``kinect-nao preprocess``."""
    add_data_arguments(parser)
    parser.add_argument("--out", default=None, metavar="DIR", help="processed folder (default: data/processed/<dataset>)")


def run(args: argparse.Namespace) -> int:
    """Run ``kinect-nao preprocess``; returns the exit status."""
    from flows.end_to_end import ensure_default_corpus
    from flows.preprocess import run_preprocess

    settings = settings_from(args)
    raw = args.raw or ensure_default_corpus(settings)
    source = args.source or settings.ingest.source
    summary = run_flow(run_preprocess, settings, raw, source, args.label_set, args.out)
    print(f"processed data in {summary['processed_dir']} ({summary['n_cached']}/{summary['n_batches']} batches cached)")
    return 0
