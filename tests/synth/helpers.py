"""Shared helpers of the synth tests (noise-free simulations, cached)."""

from __future__ import annotations

from functools import lru_cache

import numpy as np

from pipeline.joints import JOINT_INDEX
from pipeline.synth.generate import Simulation, simulate_recording

J = JOINT_INDEX


@lru_cache(maxsize=256)
def clean(motion: str, subject: int = 1, repetition: int = 1, seed: int = 0) -> Simulation:
    """A noise-free simulation (cached: tests only read it)."""
    return simulate_recording(seed, subject, motion, repetition, clean=True)


def joint(sim: Simulation, name: str) -> np.ndarray:
    """World-frame trajectory of one joint, shape (n, 3)."""
    return sim.body.positions[:, J[name]]


def peak_frame(sim: Simulation) -> int:
    """Frame farthest from the rest posture (sum of joint displacements)."""
    p = sim.body.positions
    return int(np.argmax(np.linalg.norm(p - p[0], axis=-1).sum(axis=1)))


def typical_cases(motion: str, n: int = 6) -> list[Simulation]:
    """The first ``n`` repetitions (subjects 1–6 × repetitions 1–3) that are not half-hearted."""
    out = []
    for subject in range(1, 7):
        for rep in range(1, 4):
            sim = clean(motion, subject, rep)
            if not sim.plan.half_hearted:
                out.append(sim)
            if len(out) == n:
                return out
    return out
