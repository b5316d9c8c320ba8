"""Synthetic Kinect v2 corpus: ten whole-body motions from a kinematic human body model.

The embedded default data of the project (dataset ``"synthetic"``, source
``"synthetic"``): subjects with Drillis–Contini segment proportions perform the ten
motions in joint space (keyframes joined by minimum-jerk profiles), balanced over
their planted feet, seen by a simulated Kinect v2 (placement, depth-dependent
correlated noise, inferred joints, dropped frames, spikes). See docs/SYNTH.md.

Public API: :func:`generate_corpus`, :func:`write_corpus`,
:func:`write_corpus_from_settings`, :func:`simulate_recording`,
:func:`generate_recording`, ``MOTION_NAMES``, ``GENERATOR_VERSION``.
"""

from pipeline.synth.generate import (
    DATASET,
    GENERATOR_VERSION,
    SOURCE,
    Simulation,
    generate_corpus,
    generate_recording,
    models_from_settings,
    recording_id,
    simulate_recording,
    write_corpus,
    write_corpus_from_settings,
)
from pipeline.synth.motions import MOTION_NAMES

__all__ = [
    "DATASET",
    "GENERATOR_VERSION",
    "MOTION_NAMES",
    "SOURCE",
    "Simulation",
    "generate_corpus",
    "generate_recording",
    "models_from_settings",
    "recording_id",
    "simulate_recording",
    "write_corpus",
    "write_corpus_from_settings",
]
