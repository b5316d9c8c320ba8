"""The paper's deep 7-layer 1D-CNN (§3.3, Table V) and its estimator.

Table V, for a (120 frames × 14 angles) input and 10 classes::

    1 Conv1d 14→100, kernel 3, stride 1, ReLU     118 × 100     4,300
    2 Conv1d 100→100, kernel 3, stride 1, ReLU    116 × 100    30,100
    3 MaxPool, size 3, stride 3                    38 × 100         0
    4 Conv1d 100→256, kernel 3, stride 1, ReLU     36 × 256    77,056
    5 Conv1d 256→256, kernel 3, stride 1, ReLU     34 × 256   196,864
    6 Global average pooling                            256         0
    7 Dropout p=0.2, Linear 256→10, softmax              10     2,570
                                                          total 310,890

Kernel and pool size are parameters (the Fig. 10 experiments vary them). The
network returns logits; training uses cross-entropy on logits (= softmax +
categorical cross-entropy) and ``predict_proba`` applies the softmax.
"""

from __future__ import annotations

from collections import OrderedDict
from collections.abc import Callable
from pathlib import Path
from typing import Any, ClassVar

import numpy as np
import torch
from torch import nn

from pipeline import layout
from pipeline.config import TrainingSettings
from pipeline.errors import ConfigError, DataContractError
from pipeline.recognition.base import EncodedFit, MotionClassifier, softmax
from pipeline.recognition.sequences import check_tensor
from pipeline.recognition.training import (
    EpochCallback,
    EpochProgress,
    Recipe,
    load_weights,
    predict_logits,
    resolve_device,
    save_weights,
    seed_everything,
    train_network,
)

#: Table V's filters per convolution layer.
TABLE_V_FILTERS: tuple[int, int, int, int] = (100, 100, 256, 256)


def min_input_length(kernel_size: int = 3, pool_size: int = 3) -> int:
    """Shortest input (frames) the network accepts: every layer keeps ≥ 1 frame."""
    # conv, conv → L - 2(k-1); pool → floor(. / p); conv, conv → . - 2(k-1) ≥ 1
    return pool_size * (2 * (kernel_size - 1) + 1) + 2 * (kernel_size - 1)


#: The estimator defaults are the ``[training]`` defaults (one source: pipeline.config).
_DEFAULTS = TrainingSettings()


class MotionCNN(nn.Module):
    """The Table V network.

    Parameters
    ----------
    n_features : int
        Joint-angle channels (14 for ``paper14``).
    n_classes : int
    kernel_size : int
        Kernel of all four convolutions (Table V: 3).
    pool_size : int
        Max-pooling size and stride (Table V: 3).
    dropout : float
        Drop probability before the fully-connected layer (0.2, see docs/RECOGNITION.md).
    filters : tuple of 4 int
        Filters of the four convolutions (Table V: 100, 100, 256, 256).

    Notes
    -----
    ``forward`` takes (batch, frames, features), the tensor contract's layout, and
    transposes it to Conv1d's (batch, channels, frames).
    """

    def __init__(
        self,
        n_features: int = 14,
        n_classes: int = 10,
        kernel_size: int = 3,
        pool_size: int = 3,
        dropout: float = 0.2,
        filters: tuple[int, int, int, int] = TABLE_V_FILTERS,
    ) -> None:
        super().__init__()
        f1, f2, f3, f4 = filters
        self.features = nn.Sequential(
            OrderedDict(
                [
                    ("conv1", nn.Conv1d(n_features, f1, kernel_size)),
                    ("relu1", nn.ReLU()),
                    ("conv2", nn.Conv1d(f1, f2, kernel_size)),
                    ("relu2", nn.ReLU()),
                    ("pool", nn.MaxPool1d(pool_size, stride=pool_size)),
                    ("conv3", nn.Conv1d(f2, f3, kernel_size)),
                    ("relu3", nn.ReLU()),
                    ("conv4", nn.Conv1d(f3, f4, kernel_size)),
                    ("relu4", nn.ReLU()),
                ]
            )
        )
        self.gap = nn.AdaptiveAvgPool1d(1)
        self.dropout = nn.Dropout(dropout)
        self.fc = nn.Linear(f4, n_classes)

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        """Logits, shape (batch, n_classes), of x, shape (batch, frames, features)."""
        h = self.features(x.transpose(1, 2))
        h = self.gap(h).squeeze(-1)
        return self.fc(self.dropout(h))


def count_parameters(model: nn.Module) -> int:
    """Count the trainable parameters."""
    return sum(p.numel() for p in model.parameters() if p.requires_grad)


@torch.inference_mode()
def layer_output_shapes(model: MotionCNN, n_frames: int = 120) -> list[tuple[str, tuple[int, ...]]]:
    """Each Table V layer's output shape, in the paper's (frames × units) orientation.

    Returns
    -------
    list of (name, shape)
        ``conv1`` (118, 100), ``conv2`` (116, 100), ``pool`` (38, 100),
        ``conv3`` (36, 256), ``conv4`` (34, 256), ``gap`` (256,), ``fc`` (10,) for the
        default network and 120 frames.
    """
    n_features = model.features.conv1.in_channels
    h = torch.zeros(1, n_features, n_frames)
    shapes = []
    for name, layer in model.features.named_children():
        h = layer(h)
        if not name.startswith("relu"):
            shapes.append((name, (h.shape[2], h.shape[1])))
    h = model.gap(h).squeeze(-1)
    shapes.append(("gap", (h.shape[1],)))
    h = model.fc(model.dropout(h))
    shapes.append(("fc", (h.shape[1],)))
    return shapes


class CNNClassifier(MotionClassifier):
    """The 1D-CNN recogniser with the paper's training setup.

    The defaults are ``pipeline.config.TrainingSettings``'s (``[training]`` in
    pipeline.toml); the paper's values are noted per parameter.

    Parameters
    ----------
    epochs : int
        Maximum epochs (paper: 1,000).
    batch_size : int
        Paper: 121.
    learning_rate : float
        Paper: 1e-4.
    optimizer : {"adam", "adamax", "nadam", "rmsprop", "sgd"}
        Paper: Adam.
    patience : int
        Early stopping patience on the validation set (0 = off).
    dropout : float
        Drop probability before the fully-connected layer.
    kernel_size, pool_size : int
        Table V: 3 and 3.
    device : {"auto", "cpu", "cuda"}
    seed : int
        Seeds weight initialisation, batch order and dropout.
    progress : callable(str), optional
        Receives throttled per-epoch lines (``epoch 12/150 loss 0.53 acc 0.81 ...``).
    log_every : int
        Print every this many epochs (0 = about ten lines per run).
    epoch_callback : callable(dict), optional
        Called with every epoch's record.

    Attributes
    ----------
    classes_ : ndarray, shape (n_classes,)
    network_ : MotionCNN
    history_ : list of dict
        Per epoch: epoch, loss, accuracy, val_loss, val_accuracy, seconds.
    best_epoch_, epochs_run_ : int
    """

    estimator_name: ClassVar[str] = "cnn"
    model_file: ClassVar[str] = layout.TORCH_MODEL_FILE
    _runtime_params: ClassVar[tuple[str, ...]] = ("progress", "log_every", "epoch_callback")

    def __init__(
        self,
        epochs: int = _DEFAULTS.epochs,
        batch_size: int = _DEFAULTS.batch_size,
        learning_rate: float = _DEFAULTS.learning_rate,
        optimizer: str = _DEFAULTS.optimizer,
        patience: int = _DEFAULTS.patience,
        dropout: float = _DEFAULTS.dropout,
        kernel_size: int = _DEFAULTS.kernel_size,
        pool_size: int = _DEFAULTS.pool_size,
        device: str = _DEFAULTS.device,
        seed: int = 0,
        progress: Callable[[str], None] | None = None,
        log_every: int = 0,
        epoch_callback: EpochCallback | None = None,
    ) -> None:
        self.epochs = epochs
        self.batch_size = batch_size
        self.learning_rate = learning_rate
        self.optimizer = optimizer
        self.patience = patience
        self.dropout = dropout
        self.kernel_size = kernel_size
        self.pool_size = pool_size
        self.device = device
        self.seed = seed
        self.progress = progress
        self.log_every = log_every
        self.epoch_callback = epoch_callback

    def _build(self, n_features: int, n_classes: int) -> MotionCNN:
        return MotionCNN(n_features, n_classes, self.kernel_size, self.pool_size, self.dropout)

    def _check_input(self, X: Any, name: str = "X") -> np.ndarray:
        if not isinstance(X, np.ndarray):
            raise DataContractError(f"the CNN needs a padded (n, frames, features) array as {name}")
        X = check_tensor(X, name)
        need = min_input_length(self.kernel_size, self.pool_size)
        if X.shape[1] < need:
            raise ConfigError(
                f"{X.shape[1]} frames are too few for kernel_size={self.kernel_size}, "
                f"pool_size={self.pool_size} (the network needs ≥ {need})"
            )
        if hasattr(self, "n_features_") and X.shape[2] != self.n_features_:
            raise DataContractError(
                f"{name} has {X.shape[2]} features, the model was trained on {self.n_features_}"
            )
        return X

    def _fit_encoded(self, data: EncodedFit) -> None:
        X, y, X_val, y_val = data.X, data.y, data.X_val, data.y_val
        if hasattr(self, "n_features_"):
            del self.n_features_
        X = self._check_input(X)
        Xv = self._check_input(X_val, "X_val") if X_val is not None else None
        self.n_features_ = X.shape[2]
        self.input_length_ = X.shape[1]
        seed_everything(self.seed)
        self.network_ = self._build(self.n_features_, len(self.classes_))
        callbacks: list[EpochCallback] = []
        if self.progress is not None:
            callbacks.append(EpochProgress(self.epochs, self.progress, self.log_every or None))
        if self.epoch_callback is not None:
            callbacks.append(self.epoch_callback)
        result = train_network(
            self.network_,
            X,
            y,
            Xv,
            y_val,
            recipe=Recipe(
                self.epochs, self.batch_size, self.learning_rate, self.optimizer, self.patience
            ),
            device=self.device,
            seed=self.seed,
            callbacks=callbacks,
        )
        self.history_ = [{k: v for k, v in rec.items() if k != "stop"} for rec in result.history]
        self.best_epoch_ = result.best_epoch
        self.epochs_run_ = result.epochs_run
        self.stopped_early_ = result.stopped_early
        self.device_ = result.device
        self.fit_seconds_ = result.seconds
        if self.progress is not None:
            best = self.history_[self.best_epoch_ - 1]
            self.progress(
                f"best epoch {self.best_epoch_}/{self.epochs_run_} restored "
                f"(val_acc {best['val_accuracy']:.3f}, val_loss {best['val_loss']:.3f})"
            )

    def _predict_proba_encoded(self, X: Any, lengths: Any) -> np.ndarray:
        X = self._check_input(X)
        dev = next(self.network_.parameters()).device
        return softmax(predict_logits(self.network_, X, dev))

    def _write_model(self, path: Path) -> None:
        save_weights(path, {k: v.detach().cpu() for k, v in self.network_.state_dict().items()})

    def _read_model(self, path: Path, state: dict[str, Any]) -> None:
        self.n_features_ = int(state["n_features"])
        self.input_length_ = int(state["input_length"])
        self.history_ = state.get("history", [])
        self.best_epoch_ = state.get("best_epoch")
        self.epochs_run_ = state.get("epochs_run")
        self.stopped_early_ = state.get("stopped_early")
        self.network_ = self._build(self.n_features_, len(self.classes_))
        self.network_.load_state_dict(load_weights(path))
        self.network_.to(resolve_device(self.device)).eval()

    def _state(self) -> dict[str, Any]:
        return {
            "n_features": self.n_features_,
            "input_length": self.input_length_,
            "n_parameters": count_parameters(self.network_),
            "best_epoch": self.best_epoch_,
            "epochs_run": self.epochs_run_,
            "stopped_early": self.stopped_early_,
            "device_trained": getattr(self, "device_", None),
            "history": [
                {k: (None if isinstance(v, float) and v != v else v) for k, v in rec.items()}
                for rec in self.history_
            ],
        }
