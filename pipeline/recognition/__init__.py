"""Motion recognition: the paper's 1D-CNN, the HMM and MLP baselines, and their evaluation.

Modules
-------
cnn          Table V network (``MotionCNN``) and ``CNNClassifier``
training     the torch loop: optimisers, checkpoint, early stopping, progress
hmm          ``HMMClassifier`` (k-means symbols + one discrete HMM per class)
mlp          ``MLPMotionClassifier`` (per-channel statistics or flattened tensor)
base         the shared estimator interface, save/load with a JSON sidecar
registry     ``make_classifier(name, settings, seed)``
splits       random 60/20/20, subject-independent, grouped k-fold, leave-one-subject-out
metrics      accuracy, precision, sensitivity, specificity, F1, confusion, mean ± 95 % CI
evaluation   ``evaluate_methods``, ``train_final_models``, ``predict_dataset``
experiments  Fig. 10 / Table VI / HMM grid: ``run_experiments``

Names are imported lazily, so ``import pipeline.recognition.metrics`` does not load torch.
"""

from __future__ import annotations

import importlib
from typing import Any

_EXPORTS: dict[str, str] = {
    "CNNClassifier": "cnn",
    "MotionCNN": "cnn",
    "HMMClassifier": "hmm",
    "MLPMotionClassifier": "mlp",
    "MotionClassifier": "base",
    "load_classifier": "base",
    "make_classifier": "registry",
    "METHODS": "registry",
    "random_split": "splits",
    "subject_split": "splits",
    "grouped_kfold": "splits",
    "leave_one_subject_out": "splits",
    "evaluate_methods": "evaluation",
    "train_final_models": "evaluation",
    "predict_dataset": "evaluation",
    "run_experiments": "experiments",
}

__all__ = sorted(_EXPORTS)


def __getattr__(name: str) -> Any:
    if name in _EXPORTS:
        module = importlib.import_module(f"{__name__}.{_EXPORTS[name]}")
        return getattr(module, name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
