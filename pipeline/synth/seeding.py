"""Independent, reproducible random streams for every part of the corpus.

Each random choice draws from ``np.random.default_rng`` seeded by
``SeedSequence(seed, spawn_key=(stream, *keys))``: the subject ``s03`` or the third
repetition of her squat are the same whatever else is generated, so a corpus of two
subjects is a subset of one of ten.
"""

from __future__ import annotations

from enum import IntEnum

import numpy as np


class Stream(IntEnum):
    """What a random stream is for (part of its spawn key)."""

    SUBJECT = 0
    MOTION_STYLE = 1
    REPETITION = 2
    SENSOR = 3
    PLACEMENT = 4


def rng_for(seed: int, stream: Stream, *keys: int) -> np.random.Generator:
    """Return the generator for ``(seed, stream, *keys)``.

    Parameters
    ----------
    seed : int
        Corpus seed (≥ 0).
    stream : Stream
    *keys : int
        Subject index, motion index, repetition, ... (≥ 0).
    """
    return np.random.default_rng(
        np.random.SeedSequence(int(seed), spawn_key=(int(stream), *map(int, keys)))
    )
