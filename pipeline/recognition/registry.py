"""Build a recogniser by name from the run's settings (the table is ``methods.ESTIMATORS``)."""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from pipeline.config import Settings
from pipeline.errors import ConfigError
from pipeline.recognition.base import MotionClassifier
from pipeline.recognition.methods import ESTIMATORS, METHODS

__all__ = ["METHODS", "make_classifier"]


def make_classifier(
    name: str,
    settings: Settings,
    seed: int,
    progress: Callable[[str], None] | None = None,
    **overrides: Any,
) -> MotionClassifier:
    """Make a fresh, unfitted classifier configured from ``settings``.

    Parameters
    ----------
    name : str
        One of :data:`~pipeline.recognition.methods.METHODS`.
    settings : Settings
        ``training`` configures the CNN, ``hmm`` / ``mlp`` / ``cnn_plus`` /
        ``minirocket`` their methods; ``tensors.pad_mode`` tells them where the valid
        frames are.
    seed : int
    progress : callable(str), optional
        Per-epoch progress lines (the methods that train networks).
    **overrides
        Constructor parameters replacing the settings' (e.g. ``kernel_size=5``).

    Raises
    ------
    ConfigError
        Unknown method name or parameter.
    """
    spec = ESTIMATORS.get(name)
    if spec is None:
        raise ConfigError(
            f"unknown recognition method {name!r} (expected one of {', '.join(METHODS)})"
        )
    cls = spec.estimator_class()
    accepted = set(cls._param_names())
    unknown = set(overrides) - accepted
    if unknown:
        raise ConfigError(f"unknown {name} parameter(s): {', '.join(sorted(unknown))}")
    params = spec.params(settings) | {"seed": seed}
    if "progress" in accepted:
        params["progress"] = progress
    params.update(overrides)
    return cls(**params)
