"""The torch training loop of the 1D-CNN (paper §3.3).

Mini-batch back-propagation with categorical cross-entropy, one of the five
optimisers of Table VI, the best-validation checkpoint restored at the end, and
optional early stopping. Every epoch's training loss and accuracy (running mean
over the epoch's mini-batches, dropout active, as Keras reports them) and
validation loss and accuracy (evaluation mode) go into the history and to the
callbacks.

Checkpoint rule: the best epoch is the one with the highest validation accuracy,
ties broken by the lower validation loss (validation sets are small, so accuracy
alone ties often). Early stopping with ``patience`` > 0 stops after that many
epochs without a new best. Without a validation set the rule uses the training
loss instead.
"""

from __future__ import annotations

import math
import random
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import torch
from torch import nn

from pipeline.errors import ConfigError

OPTIMIZERS = ("adam", "adamax", "nadam", "rmsprop", "sgd")

#: One epoch's figures: epoch (1-based), loss, accuracy, val_loss, val_accuracy
#: (NaN without a validation set), seconds.
EpochRecord = dict[str, float]
EpochCallback = Callable[[EpochRecord], None]


def resolve_device(device: str = "auto") -> torch.device:
    """``"auto"`` → CUDA when available, else CPU; ``"cpu"``/``"cuda"`` as given.

    Raises
    ------
    ConfigError
        ``"cuda"`` requested but not available, or an unknown name.
    """
    if device == "auto":
        return torch.device("cuda" if torch.cuda.is_available() else "cpu")
    if device == "cuda" and not torch.cuda.is_available():
        raise ConfigError("training.device is 'cuda' but no CUDA device is available")
    if device not in ("cpu", "cuda"):
        raise ConfigError(f"training.device must be 'auto', 'cpu' or 'cuda', got {device!r}")
    return torch.device(device)


def seed_everything(seed: int) -> None:
    """Seed Python's, numpy's and torch's (CPU and CUDA) global generators.

    Also makes cuDNN deterministic, so a CUDA run repeats itself.
    """
    random.seed(seed)
    np.random.seed(seed % (2**32))  # noqa: NPY002 - third-party code may draw from it
    torch.manual_seed(seed)
    if torch.cuda.is_available():
        torch.cuda.manual_seed_all(seed)
        torch.backends.cudnn.deterministic = True
        torch.backends.cudnn.benchmark = False


def make_optimizer(name: str, params: Any, learning_rate: float) -> torch.optim.Optimizer:
    """One of the optimisers of Table VI.

    Parameters
    ----------
    name : {"adam", "adamax", "nadam", "rmsprop", "sgd"}
        ``sgd`` is SGD with momentum 0.9 ("SGD + momentum").
    params : iterable of parameters
    learning_rate : float
    """
    if name == "adam":
        return torch.optim.Adam(params, lr=learning_rate)
    if name == "adamax":
        return torch.optim.Adamax(params, lr=learning_rate)
    if name == "nadam":
        return torch.optim.NAdam(params, lr=learning_rate)
    if name == "rmsprop":
        return torch.optim.RMSprop(params, lr=learning_rate)
    if name == "sgd":
        return torch.optim.SGD(params, lr=learning_rate, momentum=0.9)
    raise ConfigError(f"unknown optimizer {name!r} (expected one of {', '.join(OPTIMIZERS)})")


def format_epoch(record: EpochRecord, total_epochs: int) -> str:
    """``epoch 12/150 loss 0.530 acc 0.810 val_loss 0.610 val_acc 0.780``."""
    line = (
        f"epoch {int(record['epoch'])}/{total_epochs} loss {record['loss']:.3f} "
        f"acc {record['accuracy']:.3f}"
    )
    if not math.isnan(record["val_loss"]):
        line += f" val_loss {record['val_loss']:.3f} val_acc {record['val_accuracy']:.3f}"
    return line


class EpochProgress:
    """Throttled console progress: the first epoch, every ``every``-th and the last.

    Parameters
    ----------
    total_epochs : int
    write : callable(str), default print
    every : int, optional
        Print every this many epochs; default ``ceil(total_epochs / 10)`` so a run
        prints about a dozen lines whatever its length.
    prefix : str
        Put before each line (e.g. ``"[cnn subject seed 0] "``).
    """

    def __init__(
        self,
        total_epochs: int,
        write: Callable[[str], None] = print,
        every: int | None = None,
        prefix: str = "",
    ) -> None:
        self.total_epochs = total_epochs
        self.write = write
        self.every = every if every and every > 0 else max(1, math.ceil(total_epochs / 10))
        self.prefix = prefix

    def __call__(self, record: EpochRecord) -> None:
        epoch = int(record["epoch"])
        if (
            epoch == 1
            or epoch % self.every == 0
            or epoch == self.total_epochs
            or record.get("stop")
        ):
            self.write(self.prefix + format_epoch(record, self.total_epochs))


@dataclass
class TrainingResult:
    """What a training run did.

    Attributes
    ----------
    history : list of dict
        One :data:`EpochRecord` per epoch run.
    best_epoch : int
        1-based epoch whose weights were restored.
    epochs_run : int
    stopped_early : bool
    seed : int
    device : str
    seconds : float
    """

    history: list[EpochRecord] = field(default_factory=list)
    best_epoch: int = 0
    epochs_run: int = 0
    stopped_early: bool = False
    seed: int = 0
    device: str = "cpu"
    seconds: float = 0.0


def _better(candidate: tuple[float, float], best: tuple[float, float] | None) -> bool:
    """(accuracy, loss) lexicographic: higher accuracy, then lower loss."""
    if best is None:
        return True
    acc, loss = candidate
    b_acc, b_loss = best
    return acc > b_acc or (acc == b_acc and loss < b_loss)


@torch.inference_mode()
def evaluate_network(
    model: nn.Module,
    X: torch.Tensor,
    y: torch.Tensor,
    batch_size: int = 1024,
) -> tuple[float, float]:
    """Mean cross-entropy and accuracy of ``model`` (evaluation mode) on ``(X, y)``.

    Labels of -1 (a class absent from training) count as wrong and are left out
    of the loss.

    Parameters
    ----------
    X : tensor, shape (n, frames, features), on the model's device
    y : tensor of int64, shape (n,)

    Returns
    -------
    (loss, accuracy) : tuple of float
    """
    model.eval()
    total_loss, n_loss, n_correct = 0.0, 0, 0
    for start in range(0, len(X), batch_size):
        logits = model(X[start : start + batch_size])
        yb = y[start : start + batch_size]
        known = yb >= 0
        if known.any():
            total_loss += float(
                nn.functional.cross_entropy(logits[known], yb[known], reduction="sum")
            )
            n_loss += int(known.sum())
        n_correct += int((logits.argmax(1) == yb).sum())
    loss = total_loss / n_loss if n_loss else float("nan")
    return loss, n_correct / max(1, len(X))


@torch.inference_mode()
def predict_logits(
    model: nn.Module, X: np.ndarray, device: torch.device, batch_size: int = 1024
) -> np.ndarray:
    """Logits of ``model`` (evaluation mode).

    Parameters
    ----------
    X : ndarray, shape (n, frames, features), float32

    Returns
    -------
    ndarray, shape (n, n_classes), float64
    """
    model.eval()
    out = []
    for start in range(0, len(X), batch_size):
        xb = torch.from_numpy(np.ascontiguousarray(X[start : start + batch_size])).to(device)
        out.append(model(xb).double().cpu().numpy())
    if not out:
        return np.zeros((0, 0))
    return np.concatenate(out, axis=0)


def train_network(
    model: nn.Module,
    X: np.ndarray,
    y: np.ndarray,
    X_val: np.ndarray | None = None,
    y_val: np.ndarray | None = None,
    *,
    epochs: int = 150,
    batch_size: int = 121,
    learning_rate: float = 1e-4,
    optimizer: str = "adam",
    patience: int = 0,
    device: str | torch.device = "auto",
    seed: int = 0,
    callbacks: Sequence[EpochCallback] = (),
) -> TrainingResult:
    """Train a classification network and restore its best-validation weights.

    Parameters
    ----------
    model : nn.Module
        Maps (batch, frames, features) float32 to (batch, n_classes) logits. Its
        weights should already be initialised under the same ``seed``.
    X : ndarray, shape (n, frames, features), float32
    y : ndarray of int64, shape (n,)
        Class indices in ``[0, n_classes)``.
    X_val, y_val : optional
        Validation set (labels -1 = class unseen in training: always wrong).
    epochs : int
        Maximum number of epochs.
    batch_size : int
    learning_rate : float
    optimizer : {"adam", "adamax", "nadam", "rmsprop", "sgd"}
    patience : int
        Early stopping after this many epochs without a new best (0 = off).
    device : {"auto", "cpu", "cuda"} or torch.device
    seed : int
        Seeds the mini-batch order and dropout.
    callbacks : sequence of callable(EpochRecord)
        Called after every epoch (e.g. :class:`EpochProgress`). The record of the
        last epoch carries ``stop=1.0`` when early stopping ends the run.

    Returns
    -------
    TrainingResult
    """
    t0 = time.perf_counter()
    dev = device if isinstance(device, torch.device) else resolve_device(device)
    seed_everything(seed)
    model.to(dev)
    opt = make_optimizer(optimizer, model.parameters(), learning_rate)
    loss_fn = nn.CrossEntropyLoss()
    Xt = torch.from_numpy(np.ascontiguousarray(X, dtype=np.float32)).to(dev)
    yt = torch.from_numpy(np.asarray(y, dtype=np.int64)).to(dev)
    has_val = X_val is not None and len(X_val) > 0
    if has_val:
        Xv = torch.from_numpy(np.ascontiguousarray(X_val, dtype=np.float32)).to(dev)
        yv = torch.from_numpy(np.asarray(y_val, dtype=np.int64)).to(dev)
    gen = torch.Generator().manual_seed(seed)
    n = len(Xt)
    result = TrainingResult(seed=seed, device=str(dev))
    best_key: tuple[float, float] | None = None
    best_state: dict[str, torch.Tensor] | None = None
    since_best = 0
    for epoch in range(1, epochs + 1):
        te = time.perf_counter()
        model.train()
        order = torch.randperm(n, generator=gen).to(dev)
        sum_loss, n_correct = 0.0, 0
        for start in range(0, n, batch_size):
            idx = order[start : start + batch_size]
            xb, yb = Xt[idx], yt[idx]
            opt.zero_grad(set_to_none=True)
            logits = model(xb)
            loss = loss_fn(logits, yb)
            loss.backward()
            opt.step()
            sum_loss += float(loss.detach()) * len(idx)
            n_correct += int((logits.detach().argmax(1) == yb).sum())
        record: EpochRecord = {
            "epoch": float(epoch),
            "loss": sum_loss / n,
            "accuracy": n_correct / n,
            "val_loss": float("nan"),
            "val_accuracy": float("nan"),
        }
        if has_val:
            record["val_loss"], record["val_accuracy"] = evaluate_network(model, Xv, yv)
            key = (record["val_accuracy"], record["val_loss"])
        else:
            key = (0.0, record["loss"])
        if math.isnan(key[1]):
            key = (key[0], math.inf)
        if _better(key, best_key):
            best_key, since_best = key, 0
            result.best_epoch = epoch
            best_state = {k: v.detach().clone() for k, v in model.state_dict().items()}
        else:
            since_best += 1
        record["seconds"] = time.perf_counter() - te
        stop = patience > 0 and since_best >= patience and epoch < epochs
        if stop:
            record["stop"] = 1.0
        result.history.append(record)
        for cb in callbacks:
            cb(record)
        result.epochs_run = epoch
        if stop:
            result.stopped_early = True
            break
    if best_state is not None:
        model.load_state_dict(best_state)
    model.eval()
    result.seconds = time.perf_counter() - t0
    return result
