"""The one list of recognition methods: name → estimator class and its settings.

Every recogniser is a :class:`~pipeline.recognition.base.MotionClassifier` (a
scikit-learn ``BaseEstimator`` + ``ClassifierMixin``); this table is what
``make_classifier``, ``load_classifier`` and the evaluation grid all read. Classes are
named by ``"module:Class"`` and imported on use, so this module imports no torch.
To add a method: write its estimator, add one :class:`MethodSpec` here.
"""

from __future__ import annotations

import importlib
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

#: Settings → constructor parameters (without ``seed``).
ParamsFn = Callable[[Any], dict[str, Any]]


def _section(settings: Any, name: str) -> Any:
    return getattr(settings, name, None)


def _cnn_params(settings: Any) -> dict[str, Any]:
    t = settings.training
    return dict(
        epochs=t.epochs, batch_size=t.batch_size, learning_rate=t.learning_rate,
        optimizer=t.optimizer, patience=t.patience, dropout=t.dropout,
        kernel_size=t.kernel_size, pool_size=t.pool_size, device=t.device,
    )  # fmt: skip


def _fields(settings: Any, section: str, names: tuple[str, ...]) -> dict[str, Any]:
    """Read the constructor parameters a settings section defines (absent: class defaults)."""
    sec = _section(settings, section)
    if sec is None:
        return {}
    out = {n: getattr(sec, n) for n in names if hasattr(sec, n)}
    return {k: tuple(v) if isinstance(v, list) else v for k, v in out.items()}


def _cnn_plus_params(settings: Any) -> dict[str, Any]:
    names = (
        "epochs", "batch_size", "learning_rate", "patience", "weight_decay", "label_smoothing",
        "dropout", "filters", "kernels", "depth", "downsample", "pooling", "time_normalise", "n_models", "tta_mirror", "readout", "jitter", "mirror", "rotation_deg",
        "scale", "time_warp", "crop",
    )  # fmt: skip
    out = _fields(settings, "cnn_plus", names)
    device = settings.training.device
    return out | {"pad_mode": settings.tensors.pad_mode, "device": "cpu" if device == "auto" else device}


def _hmm_params(settings: Any) -> dict[str, Any]:
    h = settings.hmm
    return dict(n_states=h.n_states, n_symbols=h.n_symbols, n_iter=h.n_iter,
                emission_floor=h.emission_floor, pad_mode=settings.tensors.pad_mode)  # fmt: skip


def _mlp_params(settings: Any) -> dict[str, Any]:
    m = settings.mlp
    return dict(hidden_layers=tuple(m.hidden_layers), features=m.features, max_iter=m.max_iter,
                pad_mode=settings.tensors.pad_mode)  # fmt: skip


def _minirocket_params(settings: Any) -> dict[str, Any]:
    return _fields(settings, "minirocket", ("n_kernels", "max_dilations_per_kernel"))


@dataclass(frozen=True)
class MethodSpec:
    """One recognition method.

    Attributes
    ----------
    name : str
    target : str
        ``"module:Class"`` of its estimator.
    params : callable(settings) -> dict
        Constructor parameters from the run's settings (``seed`` added by the caller).
    uses_validation : bool
        Whether ``fit`` uses a validation part (checkpoint / early stopping). Methods that
        do not are fitted on training + validation parts (same test part for all).
    own : bool
        The project's own model (False: the peer baseline, or the paper's baselines).
    description : str
    """

    name: str
    target: str
    params: ParamsFn
    uses_validation: bool
    own: bool
    description: str

    def estimator_class(self) -> type:
        """Import and return the estimator class."""
        module, cls = self.target.split(":")
        return getattr(importlib.import_module(module), cls)


ESTIMATORS: dict[str, MethodSpec] = {
    spec.name: spec
    for spec in (
        MethodSpec("cnn", "pipeline.recognition.cnn:CNNClassifier", _cnn_params, True, False,
                   "the paper's Table V 1D-CNN and training recipe"),
        MethodSpec("hmm", "pipeline.recognition.hmm:HMMClassifier", _hmm_params, False, False,
                   "discrete HMM baseline (paper)"),
        MethodSpec("mlp", "pipeline.recognition.mlp:MLPMotionClassifier", _mlp_params, False, False,
                   "MLP baseline (paper)"),
        MethodSpec("minirocket", "pipeline.recognition.minirocket:MiniRocketClassifier",
                   _minirocket_params, False, False, "peer baseline: aeon MiniRocket + ridge"),
        MethodSpec("cnn_plus", "pipeline.recognition.cnn_plus:CNNPlusClassifier", _cnn_plus_params,
                   True, True, "multi-scale CNN ensemble, standardised, augmented, regularised"),
    )
}  # fmt: skip

#: Method names in table order.
METHODS: tuple[str, ...] = tuple(ESTIMATORS)
#: The peer baseline every own model is compared with.
PEER_METHOD = "minirocket"
