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

import io
import math
import random
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import torch
from torch import nn

from pipeline.errors import ConfigError
from pipeline.options import Optimizer, options_of

OPTIMIZERS = options_of(Optimizer)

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


def make_optimizer(
    name: str, params: Any, learning_rate: float, weight_decay: float = 0.0
) -> torch.optim.Optimizer:
    """One of the optimisers of Table VI.

    Parameters
    ----------
    name : {"adam", "adamax", "nadam", "rmsprop", "sgd"}
        ``sgd`` is SGD with momentum 0.9 ("SGD + momentum"). ``adam`` with a weight
        decay is AdamW (decoupled weight decay).
    params : iterable of parameters
    learning_rate : float
    weight_decay : float
        L2 / decoupled weight decay (0 = none, the paper's setup).
    """
    wd = weight_decay
    if name == "adam":
        if wd > 0:
            return torch.optim.AdamW(params, lr=learning_rate, weight_decay=wd)
        return torch.optim.Adam(params, lr=learning_rate)
    if name == "adamax":
        return torch.optim.Adamax(params, lr=learning_rate, weight_decay=wd)
    if name == "nadam":
        return torch.optim.NAdam(params, lr=learning_rate, weight_decay=wd, decoupled_weight_decay=wd > 0)
    if name == "rmsprop":
        return torch.optim.RMSprop(params, lr=learning_rate, weight_decay=wd)
    if name == "sgd":
        return torch.optim.SGD(params, lr=learning_rate, momentum=0.9, weight_decay=wd)
    raise ConfigError(f"unknown optimizer {name!r} (expected one of {', '.join(OPTIMIZERS)})")


#: Learning-rate schedules: constant (the paper), or 5 % linear warm-up then cosine decay.
SCHEDULES = ("constant", "cosine")


def make_schedule(
    opt: torch.optim.Optimizer, schedule: str, epochs: int
) -> torch.optim.lr_scheduler.LRScheduler:
    """Per-epoch learning-rate schedule (stepped once per epoch)."""
    if schedule not in SCHEDULES:
        raise ConfigError(f"unknown schedule {schedule!r} (expected one of {', '.join(SCHEDULES)})")
    warm = max(1, round(0.05 * epochs))

    def factor(e: int) -> float:
        if schedule == "constant":
            return 1.0
        if e < warm:
            return (e + 1) / warm
        return 0.5 * (1 + math.cos(math.pi * (e - warm) / max(1, epochs - warm)))

    return torch.optim.lr_scheduler.LambdaLR(opt, factor)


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
        """Print the record's line when it is due."""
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


def save_weights(path: Path, state: Mapping[str, torch.Tensor]) -> None:
    """Write tensors (a network's ``state_dict``, CPU) with ``torch.save``, in one write."""
    buffer = io.BytesIO()
    torch.save(state, buffer)
    path.write_bytes(buffer.getvalue())


def load_weights(path: Path) -> dict[str, torch.Tensor]:
    """Read tensors written by :func:`save_weights` onto the CPU (tensors only: ``weights_only``)."""
    return torch.load(path, map_location="cpu", weights_only=True)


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


#: Maps a batch's indices into the training set to the (inputs, labels) arrays to learn
#: from (augmentation, standardisation); default: the rows as they are.
BatchFn = Callable[[np.ndarray], tuple[np.ndarray, np.ndarray]]


@dataclass(frozen=True)
class Recipe:
    """How a network is trained (the paper's: Adam 1e-4, constant rate, no decay).

    Attributes
    ----------
    epochs, batch_size : int
    learning_rate : float
    optimizer : str
        One of :data:`OPTIMIZERS`.
    patience : int
        Early stopping after this many epochs without a new best (0 = off).
    weight_decay : float
    schedule : {"constant", "cosine"}
    label_smoothing : float
    """

    epochs: int = 150
    batch_size: int = 121
    learning_rate: float = 1e-4
    optimizer: str = "adam"
    patience: int = 0
    weight_decay: float = 0.0
    schedule: str = "constant"
    label_smoothing: float = 0.0


class _Checkpoint:
    """Best-validation weights and the early-stopping counter."""

    def __init__(self) -> None:
        self.key: tuple[float, float] | None = None
        self.state: dict[str, torch.Tensor] | None = None
        self.since = 0
        self.epoch = 0

    def update(self, model: nn.Module, record: EpochRecord, epoch: int) -> None:
        if math.isnan(record["val_loss"]):
            key = (0.0, record["loss"])
        else:
            key = (record["val_accuracy"], record["val_loss"])
        if math.isnan(key[1]):
            key = (key[0], math.inf)
        if _better(key, self.key):
            self.key, self.since, self.epoch = key, 0, epoch
            self.state = {k: v.detach().clone() for k, v in model.state_dict().items()}
        else:
            self.since += 1


def _train_epoch(
    model: nn.Module,
    opt: torch.optim.Optimizer,
    loss_fn: nn.Module,
    order: np.ndarray,
    batch_size: int,
    batch_fn: BatchFn,
    dev: torch.device,
) -> tuple[float, float]:
    """One pass over the shuffled training set: (mean loss, accuracy)."""
    model.train()
    sum_loss, n_correct = 0.0, 0
    for start in range(0, len(order), batch_size):
        xb_np, yb_np = batch_fn(order[start : start + batch_size])
        xb = torch.from_numpy(np.ascontiguousarray(xb_np, dtype=np.float32)).to(dev)
        yb = torch.from_numpy(np.asarray(yb_np, dtype=np.int64)).to(dev)
        opt.zero_grad(set_to_none=True)
        logits = model(xb)
        loss = loss_fn(logits, yb)
        loss.backward()
        opt.step()
        sum_loss += float(loss.detach()) * len(yb)
        n_correct += int((logits.detach().argmax(1) == yb).sum())
    return sum_loss / len(order), n_correct / len(order)


def _to_device(X: np.ndarray | None, y: np.ndarray | None, dev: torch.device) -> tuple | None:
    """(X, y) as tensors on ``dev``; None for an absent or empty set."""
    if X is None or len(X) == 0:
        return None
    return (torch.from_numpy(np.ascontiguousarray(X, dtype=np.float32)).to(dev),
            torch.from_numpy(np.asarray(y, dtype=np.int64)).to(dev))  # fmt: skip


def _log_epoch(
    result: TrainingResult, record: EpochRecord, stop: bool, callbacks: Sequence[EpochCallback]
) -> bool:
    """Append the record (``stop=1.0`` on early stopping), call the callbacks; True = stop."""
    if stop:
        record["stop"] = 1.0
    result.history.append(record)
    for cb in callbacks:
        cb(record)
    result.epochs_run, result.stopped_early = int(record["epoch"]), stop
    return stop


def _epoch_record(
    model: nn.Module, epoch: int, loss: float, acc: float, val: tuple | None
) -> EpochRecord:
    """One epoch's history record (validation figures NaN without a validation set)."""
    record: EpochRecord = {"epoch": float(epoch), "loss": loss, "accuracy": acc,
                           "val_loss": float("nan"), "val_accuracy": float("nan")}  # fmt: skip
    if val is not None:
        record["val_loss"], record["val_accuracy"] = evaluate_network(model, *val)
    return record


def train_network(
    model: nn.Module,
    X: np.ndarray,
    y: np.ndarray,
    X_val: np.ndarray | None = None,
    y_val: np.ndarray | None = None,
    *,
    recipe: Recipe | None = None,
    batch_fn: BatchFn | None = None,
    device: str | torch.device = "auto",
    seed: int = 0,
    callbacks: Sequence[EpochCallback] = (),
) -> TrainingResult:
    """Train a classification network and restore its best-validation weights.

    Parameters
    ----------
    model : nn.Module
        (batch, frames, features) float32 → (batch, n_classes) logits, seeded weights.
    X, y : ndarray (n, frames, features) float32; int64 class indices (n,)
    X_val, y_val : optional
        Validation set in the network's input form (label -1 = unseen class: wrong).
    recipe : Recipe, optional
        Epochs, batch, optimiser, schedule, weight decay, patience (default: the paper's).
    batch_fn : callable(indices) -> (X_batch, y_batch), optional
        Builds each training batch (augmentation); default ``X[idx], y[idx]``.
    device : {"auto", "cpu", "cuda"} or torch.device
    seed : int (seeds the mini-batch order and dropout)
    callbacks : sequence of callable(EpochRecord), after every epoch (``stop=1.0`` at an early stop)

    Returns
    -------
    TrainingResult
    """
    r, t0 = recipe or Recipe(), time.perf_counter()
    dev = device if isinstance(device, torch.device) else resolve_device(device)
    seed_everything(seed)
    model.to(dev)
    opt = make_optimizer(r.optimizer, model.parameters(), r.learning_rate, r.weight_decay)
    sched = make_schedule(opt, r.schedule, r.epochs)
    loss_fn = nn.CrossEntropyLoss(label_smoothing=r.label_smoothing)
    batch_fn = batch_fn or (lambda idx: (X[idx], y[idx]))
    val = _to_device(X_val, y_val, dev)
    gen = torch.Generator().manual_seed(seed)
    result, best = TrainingResult(seed=seed, device=str(dev)), _Checkpoint()
    for epoch in range(1, r.epochs + 1):
        te = time.perf_counter()
        order = torch.randperm(len(X), generator=gen).numpy()
        loss, acc = _train_epoch(model, opt, loss_fn, order, r.batch_size, batch_fn, dev)
        sched.step()
        record = _epoch_record(model, epoch, loss, acc, val)
        best.update(model, record, epoch)
        record["seconds"] = time.perf_counter() - te
        if _log_epoch(result, record, best.since >= r.patience > 0 and epoch < r.epochs, callbacks):
            break
    if best.state is not None:
        model.load_state_dict(best.state)
    model.eval()
    result.best_epoch, result.seconds = best.epoch, time.perf_counter() - t0
    return result
