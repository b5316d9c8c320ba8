"""Argument helpers and the Prefect bridge shared by the subcommands."""

from __future__ import annotations

import argparse
import os
from collections.abc import Callable
from typing import Any, TypeVar

from pipeline.config import Settings, load_settings
from pipeline.options import SourceFormat, options_of

T = TypeVar("T")

SOURCES = options_of(SourceFormat)


def add_data_arguments(parser: argparse.ArgumentParser) -> None:
    """``--raw``, ``--source`` and ``--label-set`` (which raw data a flow reads)."""
    parser.add_argument("--raw", default=None, metavar="DIR", help="raw data folder (default: the synthetic corpus, generated if data/raw is empty)")
    parser.add_argument("--source", choices=SOURCES, default=None, help="raw format (default: ingest.source)")
    parser.add_argument("--label-set", default=None, help="class mapping, e.g. kg10 for Kinder-Gator")


def add_dataset_argument(parser: argparse.ArgumentParser) -> None:
    """``--dataset`` (which processed dataset a stage works on)."""
    parser.add_argument("--dataset", default="synthetic", help="processed dataset name (default: synthetic)")


def settings_from(args: argparse.Namespace) -> Settings:
    """Load settings from ``--config``, ``--profile`` and ``--set`` overrides."""
    return load_settings(args.config, args.overrides, args.profile)


def run_flow(fn: Callable[..., T], *args: Any, **kwargs: Any) -> T:
    """Run a flow function inside the project's quiet Prefect session."""
    from flows.runtime import configure_environment, prefect_session

    configure_environment()
    os.environ.setdefault("OMP_NUM_THREADS", "2")
    with prefect_session():
        return fn(*args, **kwargs)


def torch_threads(settings: Settings) -> None:
    """Use every worker thread the flow settings allow for torch (CPU)."""
    try:
        import torch
    except ImportError:  # pragma: no cover
        return
    torch.set_num_threads(max(1, settings.flows.max_workers))
