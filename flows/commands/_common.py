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
    add_allow_outside_raw(parser)


def add_allow_outside_raw(parser: argparse.ArgumentParser) -> None:
    """``--allow-outside-raw``: read manifest paths that resolve outside the raw folder."""
    parser.add_argument(
        "--allow-outside-raw", action="store_true",
        help="read files a manifest lists outside the raw folder (default: quarantined as path_outside_raw)",
    )  # fmt: skip


def dataset_name(value: str) -> str:
    """Argparse type of ``--dataset``: a plain name (it names output folders)."""
    from pipeline.ingest.canonical import unsafe_name

    problem = unsafe_name(value) or ("is empty" if not value.strip() else None)
    if problem:
        raise argparse.ArgumentTypeError(f"dataset {value!r} {problem}")
    return value


def add_dataset_argument(parser: argparse.ArgumentParser) -> None:
    """``--dataset`` (which processed dataset a stage works on)."""
    parser.add_argument("--dataset", default="synthetic", type=dataset_name, help="processed dataset name (default: synthetic)")


def settings_from(args: argparse.Namespace) -> Settings:
    """Load settings from ``--config``, ``--profile`` and ``--set`` overrides (and ``--allow-outside-raw``)."""
    settings = load_settings(args.config, args.overrides, args.profile)
    if getattr(args, "allow_outside_raw", False):
        settings.ingest.allow_outside_raw = True
    return settings


def output_folders(settings: Settings) -> list[str]:
    """Return the configured output folders a flow may write (each locked while it runs)."""
    paths = settings.paths
    return [paths.processed_dir, paths.models_dir, paths.reports_dir]


def run_flow(fn: Callable[..., T], *args: Any, **kwargs: Any) -> T:
    """Run a flow function inside the project's quiet Prefect session."""
    from flows.runtime import configure_environment, note_progress, prefect_session
    from pipeline.locking import output_lock

    settings = next((a for a in args if isinstance(a, Settings)), None)
    folders = output_folders(settings) if settings is not None else []
    wait_s = settings.flows.lock_wait_s if settings is not None else 0.0
    configure_environment()
    os.environ.setdefault("OMP_NUM_THREADS", "2")
    command = getattr(fn, "__name__", "flow").removeprefix("run_").removesuffix("_flow")
    note_progress(command, 0, 1)  # a stage without batches keeps nothing until it ends
    with output_lock(folders, command, wait_s), prefect_session():
        return fn(*args, **kwargs)


def torch_threads(settings: Settings) -> None:
    """Use every worker thread the flow settings allow for torch (CPU)."""
    try:
        import torch
    except ImportError:  # pragma: no cover
        return
    torch.set_num_threads(max(1, settings.flows.max_workers))
