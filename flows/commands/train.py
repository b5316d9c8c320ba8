"""``kinect-nao train``: evaluate CNN, HMM and MLP and train the final models (Prefect flow)."""

from __future__ import annotations

import argparse

from flows.commands._common import add_dataset_argument, run_flow, settings_from, torch_threads


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Options of ``kinect-nao train``."""
    add_dataset_argument(parser)
    parser.add_argument("--experiments", action="store_true", help="also run the Fig. 10 / Table VI experiments")


def run(args: argparse.Namespace) -> int:
    """Run ``kinect-nao train``; returns the exit status."""
    from flows.train import run_train

    settings = settings_from(args)
    if args.experiments:
        settings.training.experiments = True
    torch_threads(settings)
    result = run_flow(run_train, settings, args.dataset)
    print(f"metrics in {settings.paths.reports_dir}/metrics; models in {settings.paths.models_dir}/{result['dataset']}")
    return 0
