"""``kinect-nao report``: write reports/index.html and reports/report.md (Prefect flow)."""

from __future__ import annotations

import argparse

from flows.commands._common import add_dataset_argument, run_flow, settings_from


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Options of ``kinect-nao report``."""
    add_dataset_argument(parser)


def run(args: argparse.Namespace) -> int:
    """Run ``kinect-nao report``; returns the exit status."""
    from flows.report import report_flow

    settings = settings_from(args)
    paths = run_flow(report_flow, settings, args.dataset)
    print(f"report: {paths['index_html']}")
    return 0
