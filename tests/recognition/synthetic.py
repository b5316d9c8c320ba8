"""A tiny synthetic motion dataset for the recognition tests.

Each class moves its own block of angle channels with its own frequency (a
sinusoid with a random phase and amplitude per recording); the other channels
hold a constant pose plus noise. Sequences have random lengths and are
zero-padded to ``pad_length`` with the requested pad mode, exactly like the
preprocess stage's tensors.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from pipeline.recognition.sequences import pad_offsets


@dataclass
class SyntheticTensors:
    """Duck-typed stand-in for ``pipeline.preprocess.tensors.TensorDataset``."""

    X: np.ndarray
    y: np.ndarray
    lengths: np.ndarray
    groups: np.ndarray
    classes: list[str]
    recording_ids: np.ndarray
    feature_names: list[str]
    pad_mode: str
    sequences: list[np.ndarray]


def make_motion_tensors(
    n_classes: int = 3,
    n_per_class: int = 12,
    n_subjects: int = 4,
    pad_length: int = 60,
    n_features: int = 14,
    min_length: int = 25,
    pad_mode: str = "post",
    noise: float = 0.05,
    seed: int = 0,
) -> SyntheticTensors:
    """``n_classes × n_per_class`` zero-padded sequences, subjects assigned round-robin."""
    rng = np.random.default_rng(seed)
    block = max(1, n_features // n_classes)
    seqs, labels, groups = [], [], []
    for c in range(n_classes):
        for r in range(n_per_class):
            n = int(rng.integers(min_length, pad_length + 1))
            t = np.arange(n) / 30.0
            s = 0.2 + noise * rng.standard_normal((n, n_features))
            ch = np.arange(c * block, min(n_features, (c + 1) * block))
            amp = 0.6 + 0.2 * rng.random()
            s[:, ch] += amp * np.sin(2 * np.pi * (0.5 + 0.5 * c) * t[:, None] + rng.random() * 6.28)
            seqs.append(s.astype(np.float32))
            labels.append(c)
            groups.append(f"S{r % n_subjects:02d}")
    lengths = np.array([len(s) for s in seqs], dtype=np.int64)
    X = np.zeros((len(seqs), pad_length, n_features), dtype=np.float32)
    for i, (s, off) in enumerate(
        zip(seqs, pad_offsets(lengths, pad_length, pad_mode), strict=True)
    ):
        X[i, off : off + len(s)] = s
    return SyntheticTensors(
        X=X,
        y=np.array(labels, dtype=np.int64),
        lengths=lengths,
        groups=np.array(groups),
        classes=[f"motion_{chr(ord('a') + c)}" for c in range(n_classes)],
        recording_ids=np.array([f"rec{i:03d}" for i in range(len(seqs))]),
        feature_names=[f"angle{j}" for j in range(n_features)],
        pad_mode=pad_mode,
        sequences=seqs,
    )
