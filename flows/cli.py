"""The ``kinect-nao`` command line.

Each subcommand lives in its own module under ``flows.commands`` with two
functions: ``add_arguments(parser)`` and ``run(args) -> int``. User mistakes
(:class:`~pipeline.errors.PipelineError`) exit non-zero with one line, never a
traceback.
"""

from __future__ import annotations

import argparse
import importlib
import sys

from pipeline.errors import PipelineError

#: subcommand → (module, one-line help)
COMMANDS: dict[str, tuple[str, str]] = {
    "synth": ("flows.commands.synth", "generate the synthetic Kinect v2 corpus"),
    "ingest": ("flows.commands.ingest", "read + validate raw recordings into the ledger"),
    "preprocess": ("flows.commands.preprocess", "spline, map, smooth → Parquet + tensors"),
    "train": ("flows.commands.train", "train and evaluate CNN, HMM and MLP"),
    "predict": ("flows.commands.predict", "predict the motion of one raw recording"),
    "balance": ("flows.commands.balance", "run ABTN on processed angles"),
    "library": ("flows.commands.library", "build the motion library and its exports"),
    "report": ("flows.commands.report", "write the comparison report"),
    "run": ("flows.commands.run", "the end-to-end flow (what `make run` runs)"),
}


def add_common_arguments(parser: argparse.ArgumentParser) -> None:
    """Options every subcommand takes: configuration file, profile, overrides."""
    parser.add_argument("--config", default=None, help="TOML settings file (default pipeline.toml)")
    parser.add_argument("--profile", default=None, help="settings profile, e.g. 'paper'")
    parser.add_argument(
        "--set",
        dest="overrides",
        action="append",
        default=[],
        metavar="SECTION.KEY=VALUE",
        help="override one setting (repeatable)",
    )


def build_parser() -> argparse.ArgumentParser:
    """Return the ``kinect-nao`` argument parser: common options and one subcommand per module."""
    parser = argparse.ArgumentParser(
        prog="kinect-nao",
        description="Kinect skeleton recordings → NAO motion recognition, ABTN balance and a motion library.",
    )
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    for name, (module_name, help_text) in COMMANDS.items():
        p = sub.add_parser(name, help=help_text, description=help_text)
        add_common_arguments(p)
        module = importlib.import_module(module_name)
        module.add_arguments(p)
        p.set_defaults(_run=module.run)
    return parser


def main(argv: list[str] | None = None) -> int:
    """Entry point of ``kinect-nao``: parse, run the subcommand, one-line errors; returns the exit status."""
    parser = build_parser()
    args = parser.parse_args(argv)
    if not args.command:
        parser.print_help()
        return 2
    from flows.runtime import interrupted_message, interrupts_as_keyboard_interrupt

    try:
        with interrupts_as_keyboard_interrupt():  # SIGTERM ends a command like Ctrl-C
            return int(args._run(args) or 0)
    except PipelineError as exc:
        print(f"kinect-nao {args.command}: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        import signal

        # the command is ending: a late, re-delivered interrupt must not turn exit 130 into a kill
        signal.signal(signal.SIGINT, signal.SIG_IGN)
        signal.signal(signal.SIGTERM, signal.SIG_IGN)
        print(f"kinect-nao {args.command}: {interrupted_message()}", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
