"""Build a recogniser by name from the run's settings."""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from pipeline.config import Settings
from pipeline.errors import ConfigError
from pipeline.recognition.base import MotionClassifier
from pipeline.recognition.cnn import CNNClassifier
from pipeline.recognition.hmm import HMMClassifier
from pipeline.recognition.mlp import MLPMotionClassifier

METHODS: tuple[str, ...] = ("cnn", "hmm", "mlp")


def make_classifier(
    name: str,
    settings: Settings,
    seed: int,
    progress: Callable[[str], None] | None = None,
    **overrides: Any,
) -> MotionClassifier:
    """A fresh, unfitted classifier configured from ``settings``.

    Parameters
    ----------
    name : {"cnn", "hmm", "mlp"}
    settings : Settings
        ``training`` configures the CNN, ``hmm`` and ``mlp`` the baselines;
        ``tensors.pad_mode`` tells the baselines where the valid frames are.
    seed : int
    progress : callable(str), optional
        CNN per-epoch progress lines.
    **overrides
        Constructor parameters replacing the settings' (e.g. ``kernel_size=5``).

    Raises
    ------
    ConfigError
        Unknown method name or parameter.
    """
    if name == "cnn":
        t = settings.training
        params: dict[str, Any] = dict(
            epochs=t.epochs,
            batch_size=t.batch_size,
            learning_rate=t.learning_rate,
            optimizer=t.optimizer,
            patience=t.patience,
            dropout=t.dropout,
            kernel_size=t.kernel_size,
            pool_size=t.pool_size,
            device=t.device,
            seed=seed,
            progress=progress,
        )
        cls: type[MotionClassifier] = CNNClassifier
    elif name == "hmm":
        h = settings.hmm
        params = dict(
            n_states=h.n_states,
            n_symbols=h.n_symbols,
            n_iter=h.n_iter,
            emission_floor=h.emission_floor,
            pad_mode=settings.tensors.pad_mode,
            seed=seed,
        )
        cls = HMMClassifier
    elif name == "mlp":
        m = settings.mlp
        params = dict(
            hidden_layers=tuple(m.hidden_layers),
            features=m.features,
            max_iter=m.max_iter,
            pad_mode=settings.tensors.pad_mode,
            seed=seed,
        )
        cls = MLPMotionClassifier
    else:
        raise ConfigError(
            f"unknown recognition method {name!r} (expected one of {', '.join(METHODS)})"
        )
    unknown = set(overrides) - set(cls._param_names())
    if unknown:
        raise ConfigError(f"unknown {name} parameter(s): {', '.join(sorted(unknown))}")
    params.update(overrides)
    return cls(**params)
