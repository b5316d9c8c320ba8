"""``cnn_plus``: a small multi-scale 1D-CNN trained for small data (not the paper's network).

What differs from the Table V network (``cnn``), and why (docs/RECOGNITION.md):

* **Input**: every channel standardised with the training part's mean and standard
  deviation (over valid frames only), padding kept at 0, plus a 0/1 "valid frame"
  channel, so the network sees where the sequence is and pools over valid frames only.
* **Network** (:class:`MultiScaleCNN`): InceptionTime-style blocks (a 1×1 bottleneck,
  parallel convolutions of 3 kernel lengths and a max-pool branch, batch norm, ReLU),
  a residual shortcut, then a masked global average pool, dropout and a linear layer.
  Multi-scale kernels see short and long parts of a movement; the global pool makes the
  decision invariant to where in the window it happens.
* **Training**: augmentation (:mod:`pipeline.recognition.augment`: left/right mirror
  with label twins, rotation, body scale, time warp + crop) and Gaussian jitter, AdamW
  weight decay, warm-up + cosine learning-rate schedule, label smoothing, early stopping
  on the validation part with the best checkpoint restored.
* **Ensemble**: ``n_models`` networks from seeds ``seed, seed + 1, ...`` (same data,
  different initialisation, batch order and augmentation); probabilities averaged.
* **Test-time mirror** (``tta_mirror``): the probabilities of a sequence and of its
  left/right mirror (class columns mapped through the label twins) are averaged, the
  mirror the training already taught; on only where every class has a twin (itself or
  its other side).
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import Any, ClassVar

import numpy as np
import torch
from torch import nn

from pipeline import layout
from pipeline.errors import DataContractError
from pipeline.options import CNNPooling, options_of
from pipeline.recognition.augment import Augmentation, Augmenter, mirror_channels, mirror_twins
from pipeline.recognition.base import EncodedFit, MotionClassifier, softmax
from pipeline.recognition.sequences import check_tensor, pad_offsets
from pipeline.recognition.training import (
    EpochProgress,
    Recipe,
    load_weights,
    predict_logits,
    resolve_device,
    save_weights,
    seed_everything,
    train_network,
)


class InceptionBlock(nn.Module):
    """Bottleneck → parallel convolutions (kernels ``kernels``) + max-pool branch → BN → ReLU."""

    def __init__(self, n_in: int, filters: int, kernels: tuple[int, ...]) -> None:
        super().__init__()
        self.bottleneck = nn.Conv1d(n_in, filters, 1, bias=False)
        self.convs = nn.ModuleList(
            nn.Conv1d(filters, filters, k, padding=k // 2, bias=False) for k in kernels
        )
        self.pool = nn.Sequential(
            nn.MaxPool1d(3, 1, padding=1), nn.Conv1d(n_in, filters, 1, bias=False)
        )
        self.bn = nn.BatchNorm1d(filters * (len(kernels) + 1))

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        """(batch, n_in, frames) → (batch, filters · (len(kernels) + 1), frames)."""
        b = self.bottleneck(x)
        h = torch.cat([c(b) for c in self.convs] + [self.pool(x)], dim=1)
        return torch.relu(self.bn(h))


class MultiScaleCNN(nn.Module):
    """Inception-style 1D-CNN with a residual shortcut and masked global average pooling.

    Parameters
    ----------
    n_features : int
        Input channels *including* the last, 0/1 valid-frame channel.
    n_classes : int
    filters : int
        Filters per branch (a block outputs ``filters · (len(kernels) + 1)`` channels).
    kernels : tuple of int
        Odd kernel lengths, frames.
    depth : int
        Inception blocks; a residual shortcut spans all of them.
    dropout : float
    downsample : int
        Average-pool the input in time by this factor first (2: 30 Hz → 15 Hz; the
        smoothed angles carry little above a few Hz, and it halves the cost).
    pooling : {"avg", "avgmax"}
        Masked global average pool, or average and max pools concatenated.
    """

    def __init__(
        self,
        n_features: int,
        n_classes: int,
        filters: int = 16,
        kernels: tuple[int, ...] = (3, 7, 15),
        depth: int = 3,
        dropout: float = 0.3,
        downsample: int = 2,
        pooling: str = "avg",
    ) -> None:
        super().__init__()
        if pooling not in options_of(CNNPooling):
            raise ValueError(f"pooling must be 'avg' or 'avgmax', not {pooling!r}")
        self.pooling = pooling
        self.down = nn.AvgPool1d(downsample, ceil_mode=True) if downsample > 1 else nn.Identity()
        width = filters * (len(kernels) + 1)
        self.blocks = nn.ModuleList(
            InceptionBlock(n_features if i == 0 else width, filters, kernels) for i in range(depth)
        )
        self.shortcut = nn.Sequential(
            nn.Conv1d(n_features, width, 1, bias=False), nn.BatchNorm1d(width)
        )
        self.dropout = nn.Dropout(dropout)
        self.fc = nn.Linear(width * (2 if pooling == "avgmax" else 1), n_classes)

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        """Logits (batch, n_classes) of x (batch, frames, features); last feature = valid mask."""
        return self.fc(self.dropout(self.embed(x)))

    def embed(self, x: torch.Tensor) -> torch.Tensor:
        """Pooled features (batch, fc inputs) of x (batch, frames, features)."""
        h0 = self.down(x.transpose(1, 2))
        mask = h0[:, -1:, :]
        h = h0
        for block in self.blocks:
            h = block(h)
        h = torch.relu(h + self.shortcut(h0))
        pooled = (h * mask).sum(-1) / mask.sum(-1).clamp_min(1.0)
        if self.pooling == "avgmax":  # h ≥ 0 after the ReLU, so masked frames (0) never win
            pooled = torch.cat([pooled, (h * mask).amax(-1)], dim=1)
        return pooled


def stretch_to_window(X: np.ndarray, lengths: np.ndarray, pad_mode: str = "post") -> np.ndarray:
    """Resample each sequence's valid frames onto all ``frames`` (linear interpolation).

    Parameters
    ----------
    X : ndarray, shape (n, frames, channels), padded by ``pad_mode``
    lengths : ndarray of int, shape (n,)

    Returns
    -------
    ndarray, shape (n, frames, channels), float32, no padding left
    """
    n, frames, _ = X.shape
    span = np.maximum(np.asarray(lengths) - 1, 0).astype(np.float64)
    src = np.linspace(0.0, 1.0, frames)[None, :] * span[:, None]
    src = src + pad_offsets(lengths, frames, pad_mode)[:, None]
    i0 = np.floor(src).astype(np.int64)
    i1 = np.minimum(i0 + 1, frames - 1)
    f = (src - i0)[..., None].astype(np.float32)
    rows = np.arange(n)[:, None]
    return (X[rows, i0] * (1 - f) + X[rows, i1] * f).astype(np.float32)


class CNNPlusClassifier(MotionClassifier):
    """Standardised, augmented, regularised multi-scale CNN ensemble (module docstring).

    Parameters
    ----------
    epochs, batch_size, learning_rate, patience : training (AdamW, cosine schedule)
    weight_decay : float
    label_smoothing : float
    dropout : float
    filters : int
    kernels : tuple of int
    depth : int
    downsample : int
        Input time pooling factor (:class:`MultiScaleCNN`).
    pooling : {"avg", "avgmax"}
        Global pooling (:class:`MultiScaleCNN`).
    time_normalise : bool
        Resample every sequence's valid frames to the whole window (linear
        interpolation) instead of zero padding.
    n_models : int
        Ensemble size (seeds ``seed … seed + n_models − 1``).
    tta_mirror : bool
        Average the prediction of each sequence and of its left/right mirror.
    readout : {"softmax", "ridge"}
        ``softmax``: the networks' own linear layers. ``ridge``: after training, a
        ridge classifier (standardised features, alpha by leave-one-out CV over
        1e-3 … 1e3) on the ensemble's concatenated pooled features of the training
        sequences (and their mirrors); ``predict_proba`` is the softmax of its scores.
    jitter : float
        Standard deviation of the Gaussian noise added to standardised inputs.
    mirror, rotation_deg, scale, time_warp, crop :
        :class:`~pipeline.recognition.augment.Augmentation` strengths.
    pad_mode : str
    device : str
    seed : int
    progress : callable(str), optional
    """

    estimator_name: ClassVar[str] = "cnn_plus"
    model_file: ClassVar[str] = layout.TORCH_MODEL_FILE
    _runtime_params: ClassVar[tuple[str, ...]] = ("progress",)

    def __init__(
        self,
        epochs: int = 80,
        batch_size: int = 32,
        learning_rate: float = 3e-3,
        patience: int = 30,
        weight_decay: float = 1e-2,
        label_smoothing: float = 0.1,
        dropout: float = 0.3,
        filters: int = 16,
        kernels: tuple[int, ...] = (3, 7, 15),
        depth: int = 3,
        downsample: int = 2,
        pooling: str = "avg",
        time_normalise: bool = False,
        n_models: int = 3,
        tta_mirror: bool = True,
        readout: str = "softmax",
        jitter: float = 0.05,
        mirror: bool = True,
        rotation_deg: float = 15.0,
        scale: float = 0.1,
        time_warp: float = 0.2,
        crop: float = 0.85,
        pad_mode: str = "post",
        device: str = "cpu",
        seed: int = 0,
        progress: Callable[[str], None] | None = None,
    ) -> None:
        self.epochs = epochs
        self.batch_size = batch_size
        self.learning_rate = learning_rate
        self.patience = patience
        self.weight_decay = weight_decay
        self.label_smoothing = label_smoothing
        self.dropout = dropout
        self.filters = filters
        self.kernels = kernels
        self.depth = depth
        self.downsample = downsample
        self.pooling = pooling
        self.time_normalise = time_normalise
        self.n_models = n_models
        self.tta_mirror = tta_mirror
        self.readout = readout
        self.jitter = jitter
        self.mirror = mirror
        self.rotation_deg = rotation_deg
        self.scale = scale
        self.time_warp = time_warp
        self.crop = crop
        self.pad_mode = pad_mode
        self.device = device
        self.seed = seed
        self.progress = progress

    # -- input preparation -------------------------------------------------------------
    def _valid(self, lengths: np.ndarray, frames: int) -> np.ndarray:
        start = pad_offsets(lengths, frames, self.pad_mode)
        t = np.arange(frames)[None, :]
        return (t >= start[:, None]) & (t < (start + lengths)[:, None])

    def _prepare(self, X: np.ndarray, lengths: np.ndarray) -> np.ndarray:
        """Standardised channels (0 on padding) + the valid-frame channel."""
        if self.time_normalise:
            X, lengths = (
                stretch_to_window(X, np.asarray(lengths), self.pad_mode),
                np.full(len(X), X.shape[1]),
            )
        valid = self._valid(np.asarray(lengths), X.shape[1])
        z = (X - self.mean_) / self.std_
        z[~valid] = 0.0
        return np.concatenate([z, valid[..., None]], axis=2).astype(np.float32)

    def _lengths(self, X: np.ndarray, lengths: Any) -> np.ndarray:
        from pipeline.recognition.sequences import infer_lengths

        return np.asarray(lengths if lengths is not None else infer_lengths(X, self.pad_mode))

    def _build(self) -> MultiScaleCNN:
        return MultiScaleCNN(
            self.n_features_ + 1, len(self.classes_), self.filters, tuple(self.kernels),
            self.depth, self.dropout, self.downsample, self.pooling,
        )  # fmt: skip

    def _batch_fn(
        self, X: np.ndarray, y: np.ndarray, lengths: np.ndarray, seed: int
    ) -> Callable[[np.ndarray], tuple[np.ndarray, np.ndarray]]:
        names = self.feature_names_ or [f"c{i}" for i in range(X.shape[2])]
        aug = Augmentation(self.mirror, self.rotation_deg, self.scale, self.time_warp, self.crop)
        augmenter = Augmenter(names, [str(c) for c in self.classes_], aug, self.pad_mode, seed)
        rng = np.random.default_rng(seed + 7919)

        def batch(idx: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
            xb, yb, lb = augmenter(X[idx], y[idx], lengths[idx])
            z = self._prepare(xb, lb)
            z[..., :-1] += (self.jitter * rng.standard_normal(z[..., :-1].shape)) * z[..., -1:]
            return z, yb

        return batch

    # -- estimator hooks -----------------------------------------------------------------
    def _fit_encoded(self, data: EncodedFit) -> None:
        X, y, lengths = data.X, data.y, data.lengths
        X_val, y_val, lengths_val = data.X_val, data.y_val, data.lengths_val
        X = check_tensor(np.asarray(X, dtype=np.float32))
        lengths = self._lengths(X, lengths)
        self.n_features_, self.input_length_ = X.shape[2], X.shape[1]
        valid = self._valid(lengths, X.shape[1])
        self.mean_ = X[valid].mean(axis=0).astype(np.float32)
        self.std_ = np.maximum(X[valid].std(axis=0), 1e-6).astype(np.float32)
        Xv = None
        if X_val is not None:
            Xv_raw = check_tensor(np.asarray(X_val, dtype=np.float32), "X_val")
            Xv = self._prepare(Xv_raw, self._lengths(Xv_raw, lengths_val))
        recipe = Recipe(
            self.epochs, self.batch_size, self.learning_rate, "adam", self.patience,
            self.weight_decay, "cosine", self.label_smoothing,
        )  # fmt: skip
        self.networks_, self.best_epochs_ = [], []
        for k in range(self.n_models):
            seed = self.seed + k
            seed_everything(seed)
            net = self._build()
            cbs = (
                [EpochProgress(self.epochs, self.progress, prefix=f"model {k + 1}: ")]
                if self.progress
                else []
            )
            res = train_network(
                net, X, y, Xv, y_val, recipe=recipe, batch_fn=self._batch_fn(X, y, lengths, seed),
                device=self.device, seed=seed, callbacks=cbs,
            )  # fmt: skip
            self.networks_.append(net)
            self.best_epochs_.append(res.best_epoch)
        self.readout_ = self._fit_readout(X, y, lengths) if self.readout == "ridge" else None

    def _embed(self, X: np.ndarray, lengths: np.ndarray) -> np.ndarray:
        """Concatenated pooled features of the ensemble, shape (n, n_models · width)."""
        z = torch.from_numpy(self._prepare(X, lengths))
        dev = resolve_device(self.device)
        out = []
        with torch.no_grad():
            for net in self.networks_:
                net.eval()
                out.append(torch.cat([net.embed(z[i : i + 1024].to(dev)).cpu()
                                      for i in range(0, len(z), 1024)]).numpy())  # fmt: skip
        return np.concatenate(out, axis=1).astype(np.float64)

    def _fit_readout(
        self, X: np.ndarray, y: np.ndarray, lengths: np.ndarray
    ) -> dict[str, np.ndarray]:
        """Ridge readout on the pooled features (and the mirrors' with twin labels, when valid)."""
        from sklearn.linear_model import RidgeClassifierCV

        F, Y = self._embed(X, lengths), np.asarray(y)
        mirror = self._test_mirror()
        if mirror is not None:
            perm, sign, twins = mirror
            F, Y = np.r_[F, self._embed(X[:, :, perm] * sign, lengths)], np.r_[Y, twins[Y]]
        mean, scale = F.mean(axis=0), np.maximum(F.std(axis=0), 1e-8)
        ridge = RidgeClassifierCV(alphas=np.logspace(-3, 3, 10)).fit((F - mean) / scale, Y)
        coef, icpt = np.atleast_2d(ridge.coef_), np.atleast_1d(ridge.intercept_)
        if len(coef) == 1:  # two classes: one score s for classes_[1], −s for classes_[0]
            coef, icpt = np.r_[-coef, coef], np.r_[-icpt, icpt]
        full_coef = np.zeros((len(self.classes_), F.shape[1]))
        full_icpt = np.full(len(self.classes_), -1e6)
        full_coef[ridge.classes_], full_icpt[ridge.classes_] = coef, icpt
        return {"mean": mean, "scale": scale, "coef": full_coef, "intercept": full_icpt}

    def _readout_scores(self, X: np.ndarray, lengths: np.ndarray) -> np.ndarray:
        r = self.readout_
        return ((self._embed(X, lengths) - r["mean"]) / r["scale"]) @ r["coef"].T + r["intercept"]

    def _predict_proba_encoded(self, X: Any, lengths: Any) -> np.ndarray:
        X = check_tensor(np.asarray(X, dtype=np.float32))
        if X.shape[2] != self.n_features_:
            raise DataContractError(
                f"X has {X.shape[2]} features, the model was trained on {self.n_features_}"
            )
        lengths = self._lengths(X, lengths)
        if getattr(self, "readout_", None) is not None:
            score = self._readout_scores
        else:

            def score(Xs: np.ndarray, ls: np.ndarray) -> np.ndarray:
                return self._ensemble_proba(self._prepare(Xs, ls))

        out = score(X, lengths)
        mirror = self._test_mirror()
        if mirror is not None:
            perm, sign, twins = mirror
            out = 0.5 * (out + score(X[:, :, perm] * sign, lengths)[:, twins])
        return softmax(out) if getattr(self, "readout_", None) is not None else out

    def _ensemble_proba(self, z: np.ndarray) -> np.ndarray:
        dev = resolve_device(self.device)
        return np.mean([softmax(predict_logits(n, z, dev)) for n in self.networks_], axis=0)

    def _test_mirror(self) -> tuple[np.ndarray, np.ndarray, np.ndarray] | None:
        """(channel perm, sign, class twins) of the test-time mirror; None where it is off."""
        if not (self.tta_mirror and self.mirror and self.feature_names_):
            return None
        perm, sign = mirror_channels(list(self.feature_names_))
        twins = mirror_twins([str(c) for c in self.classes_])
        if (twins < 0).any() or (np.array_equal(perm, np.arange(len(perm))) and (sign > 0).all()):
            return None
        return perm, sign, twins

    def _write_model(self, path: Path) -> None:
        state = {f"net{k}.{name}": v.detach().cpu() for k, n in enumerate(self.networks_)
                 for name, v in n.state_dict().items()}  # fmt: skip
        state["mean"], state["std"] = torch.from_numpy(self.mean_), torch.from_numpy(self.std_)
        for key, value in (getattr(self, "readout_", None) or {}).items():
            state[f"readout.{key}"] = torch.from_numpy(np.asarray(value))
        save_weights(path, state)

    def _read_model(self, path: Path, state: dict[str, Any]) -> None:
        self.n_features_ = int(state["n_features"])
        self.input_length_ = int(state["input_length"])
        self.best_epochs_ = state.get("best_epochs", [])
        weights = load_weights(path)
        self.mean_, self.std_ = weights.pop("mean").numpy(), weights.pop("std").numpy()
        readout = {
            k.removeprefix("readout."): weights.pop(k).numpy()
            for k in list(weights)
            if k.startswith("readout.")
        }
        self.readout_ = readout or None
        self.networks_ = []
        for k in range(self.n_models):
            net = self._build()
            prefix = f"net{k}."
            net.load_state_dict(
                {n[len(prefix) :]: v for n, v in weights.items() if n.startswith(prefix)}
            )
            self.networks_.append(net.to(resolve_device(self.device)).eval())

    def _state(self) -> dict[str, Any]:
        return {
            "n_features": self.n_features_,
            "input_length": self.input_length_,
            "best_epochs": self.best_epochs_,
        }
