"""``kinect-nao library``: regenerate the motion library from processed data and the CNN."""

from __future__ import annotations

import argparse

from flows.commands._common import add_dataset_argument, run_flow, settings_from


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Options of ``kinect-nao library``."""
    add_dataset_argument(parser)


def run(args: argparse.Namespace) -> int:
    """Run ``kinect-nao library``; returns the exit status."""
    from flows.library import library_flow

    settings = settings_from(args)
    result = run_flow(library_flow, settings, args.dataset)
    print(f"motion library: {result['library_dir']} ({result['n_entries']} entries)")
    return 0
