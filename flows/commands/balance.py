"""``kinect-nao balance``: ABTN balance control over a processed dataset (Prefect flow)."""

from __future__ import annotations

import argparse

from flows.commands._common import add_dataset_argument, run_flow, settings_from


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Options of ``kinect-nao balance``."""
    add_dataset_argument(parser)


def run(args: argparse.Namespace) -> int:
    """Run ``kinect-nao balance``; returns the exit status."""
    from flows.balance import run_balance

    settings = settings_from(args)
    result = run_flow(run_balance, settings, args.dataset)
    print(f"balance summary: {result['summary']}")
    return 0
