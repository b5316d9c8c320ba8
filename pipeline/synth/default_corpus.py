"""The default data of ``make run``: the synthetic corpus when ``data/raw`` holds no recordings."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

from pipeline import layout
from pipeline.config import Settings
from pipeline.synth.generate import write_corpus_from_settings
from pipeline.synth.motions import MOTION_NAMES


def raw_dir_is_empty(raw_dir: str | Path) -> bool:
    """Whether ``raw_dir`` holds no recording files (``.csv``/``.txt``; a README alone does not count).

    Parameters
    ----------
    raw_dir : str or Path
        The raw folder (a missing folder is empty).

    Returns
    -------
    bool
    """
    raw = Path(raw_dir)
    if not raw.is_dir():
        return True
    return not any(p.suffix.lower() in (".csv", ".txt") for p in raw.rglob("*") if p.is_file())


def ensure_default_corpus(settings: Settings, say: Callable[[str], None] = print) -> str:
    """Generate the synthetic corpus when the raw folder is empty; the raw folder to use.

    Parameters
    ----------
    settings : Settings
        ``paths.raw_dir`` and ``[synth]`` (its ``out_dir`` and corpus size).
    say : callable
        Receives the one line announcing a generation.

    Returns
    -------
    str
        ``synth.out_dir`` when it already holds a manifest or was just generated,
        else ``paths.raw_dir``.
    """
    raw = Path(settings.paths.raw_dir)
    synth_dir = Path(settings.synth.out_dir)
    if (synth_dir / layout.MANIFEST_FILE).is_file():
        return str(synth_dir)
    if raw_dir_is_empty(raw):
        s = settings.synth
        n_motions = len(s.motions) or len(MOTION_NAMES)
        say(
            f"[synth] data/raw is empty: generating the SYNTHETIC default corpus "
            f"({s.subjects} subjects × {s.repetitions} repetitions × {n_motions} motions) "
            f"→ {synth_dir}"
        )
        write_corpus_from_settings(settings.synth, synth_dir)
        return str(synth_dir)
    return str(raw)
