"""``kinect-nao synth``: write the synthetic Kinect v2 corpus (canonical CSVs + manifest)."""

from __future__ import annotations

import argparse
import time

from pipeline.config import load_settings


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Options of ``kinect-nao synth`` (defaults come from ``[synth]`` in the settings)."""
    parser.add_argument("--out", default=None, help="output folder (default synth.out_dir)")
    parser.add_argument(
        "--subjects", type=int, default=None, help="number of subjects (default synth.subjects)"
    )
    parser.add_argument(
        "--repetitions",
        type=int,
        default=None,
        help="repetitions per motion (default synth.repetitions)",
    )
    parser.add_argument("--seed", type=int, default=None, help="random seed (default synth.seed)")
    parser.add_argument(
        "--motions", default=None, help="comma-separated subset of the ten motions (default all)"
    )
    parser.add_argument(
        "--clean",
        action="store_true",
        default=None,
        help="no sensor artefacts (noise-free, all frames)",
    )


def run(args: argparse.Namespace) -> int:
    """Generate and write the corpus; print one progress line per subject."""
    from pipeline.synth import write_corpus_from_settings

    settings = load_settings(args.config, args.overrides, args.profile).synth
    changes = {
        "out_dir": args.out,
        "subjects": args.subjects,
        "repetitions": args.repetitions,
        "seed": args.seed,
        "clean": args.clean,
        "motions": [m.strip() for m in args.motions.split(",") if m.strip()]
        if args.motions
        else None,
    }
    for key, value in changes.items():
        if value is not None:
            setattr(settings, key, value)  # validated on assignment (ConfigError naming the key)
    n_motions = len(settings.motions) or 10
    print(
        f"synth: {settings.subjects} subjects × {n_motions} motions × {settings.repetitions} repetitions "
        f"(seed {settings.seed}{', clean' if settings.clean else ''}) → {settings.out_dir}"
    )
    start = time.perf_counter()
    manifest = write_corpus_from_settings(settings, progress=print)
    n = settings.subjects * n_motions * settings.repetitions
    print(
        f"synth: wrote {n} recordings in {time.perf_counter() - start:.1f} s; manifest {manifest}"
    )
    return 0
