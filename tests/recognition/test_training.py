"""The torch loop: seeds, best checkpoint, early stopping, optimisers, progress lines."""

from __future__ import annotations

import re

import numpy as np
import pytest
import torch

from pipeline.errors import ConfigError
from pipeline.recognition.cnn import CNNClassifier, MotionCNN
from pipeline.recognition.splits import random_split
from pipeline.recognition.training import (
    EpochProgress,
    evaluate_network,
    format_epoch,
    make_optimizer,
    resolve_device,
)


def _parts(tiny):
    sp = random_split(tiny.y, 0)
    labels = np.asarray(tiny.classes)[tiny.y]
    return (tiny.X[sp.train], labels[sp.train]), (tiny.X[sp.val], labels[sp.val])


@pytest.mark.parametrize("name", ["adam", "adamax", "nadam", "rmsprop", "sgd"])
def test_optimizers(name: str) -> None:
    p = [torch.nn.Parameter(torch.zeros(2))]
    opt = make_optimizer(name, p, 1e-3)
    assert opt.param_groups[0]["lr"] == 1e-3
    if name == "sgd":
        assert opt.param_groups[0]["momentum"] == 0.9


def test_unknown_optimizer_and_device() -> None:
    with pytest.raises(ConfigError):
        make_optimizer("adagrad", [torch.nn.Parameter(torch.zeros(1))], 1e-3)
    with pytest.raises(ConfigError):
        resolve_device("tpu")
    assert resolve_device("cpu").type == "cpu"


def test_same_seed_same_run_other_seed_other_run(tiny) -> None:
    (X, y), (Xv, yv) = _parts(tiny)
    kw = dict(epochs=3, batch_size=8, learning_rate=1e-3, patience=0)
    a = CNNClassifier(seed=1, **kw).fit(X, y, X_val=Xv, y_val=yv)
    b = CNNClassifier(seed=1, **kw).fit(X, y, X_val=Xv, y_val=yv)
    c = CNNClassifier(seed=2, **kw).fit(X, y, X_val=Xv, y_val=yv)
    losses = lambda m: [r["loss"] for r in m.history_]  # noqa: E731
    assert losses(a) == losses(b)
    np.testing.assert_array_equal(a.predict_proba(Xv), b.predict_proba(Xv))
    assert losses(a) != losses(c)


def test_best_checkpoint_is_restored(tiny) -> None:
    (X, _), (Xv, _) = _parts(tiny)
    # Random labels and a large learning rate: later epochs are worse than the best one.
    rng = np.random.default_rng(0)
    y, yv = rng.integers(0, 3, len(X)), rng.integers(0, 3, len(Xv))
    clf = CNNClassifier(epochs=8, batch_size=4, learning_rate=0.01, patience=0, seed=0)
    clf.fit(X, y, X_val=Xv, y_val=yv)
    hist = clf.history_
    assert clf.best_epoch_ < clf.epochs_run_ == 8
    key = [(r["val_accuracy"], -r["val_loss"]) for r in hist]
    assert clf.best_epoch_ == 1 + max(range(len(key)), key=lambda i: (key[i], -i))
    yv_idx = torch.from_numpy(clf._encode(yv))
    loss, acc = evaluate_network(clf.network_, torch.from_numpy(Xv), yv_idx)
    best = hist[clf.best_epoch_ - 1]
    assert acc == pytest.approx(best["val_accuracy"])
    assert loss == pytest.approx(best["val_loss"], rel=1e-4)


def test_early_stopping_stops(tiny) -> None:
    (X, _), (Xv, _) = _parts(tiny)
    # Random labels: nothing generalises, so the validation figures stop improving.
    rng = np.random.default_rng(0)
    y, yv = rng.integers(0, 3, len(X)), rng.integers(0, 3, len(Xv))
    clf = CNNClassifier(epochs=60, batch_size=8, learning_rate=3e-3, patience=2, seed=0)
    clf.fit(X, y, X_val=Xv, y_val=yv)
    assert clf.stopped_early_ and clf.epochs_run_ < 60
    assert clf.epochs_run_ == clf.best_epoch_ + 2
    assert len(clf.history_) == clf.epochs_run_


def test_without_validation_keeps_lowest_training_loss(tiny) -> None:
    (X, y), _ = _parts(tiny)
    clf = CNNClassifier(epochs=4, batch_size=8, learning_rate=1e-3, patience=0).fit(X, y)
    losses = [r["loss"] for r in clf.history_]
    assert clf.best_epoch_ == 1 + int(np.argmin(losses))
    assert all(np.isnan(r["val_loss"]) for r in clf.history_)


def test_progress_lines_are_throttled_and_formatted(tiny) -> None:
    (X, y), (Xv, yv) = _parts(tiny)
    lines: list[str] = []
    records: list[dict] = []
    CNNClassifier(
        epochs=20,
        batch_size=16,
        learning_rate=1e-3,
        patience=0,
        progress=lines.append,
        epoch_callback=records.append,
    ).fit(X, y, X_val=Xv, y_val=yv)
    assert len(records) == 20
    pattern = re.compile(
        r"^epoch (\d+)/20 loss \d+\.\d{3} acc \d\.\d{3} val_loss \d+\.\d{3} val_acc \d\.\d{3}$"
    )
    epochs = [int(pattern.match(line).group(1)) for line in lines[:-1]]
    assert epochs == [1, 2, 4, 6, 8, 10, 12, 14, 16, 18, 20]
    assert lines[-1].startswith("best epoch ")


def test_format_without_validation_and_custom_every() -> None:
    rec = {
        "epoch": 3.0,
        "loss": 0.5,
        "accuracy": 0.75,
        "val_loss": float("nan"),
        "val_accuracy": float("nan"),
    }
    assert format_epoch(rec, 10) == "epoch 3/10 loss 0.500 acc 0.750"
    out: list[str] = []
    p = EpochProgress(100, out.append, every=50, prefix="[x] ")
    for e in range(1, 101):
        p({**rec, "epoch": float(e)})
    assert [line.split()[2] for line in out] == ["1/100", "50/100", "100/100"]


def test_classes_unseen_in_training_count_wrong_in_validation() -> None:
    model = MotionCNN(2, 2, dropout=0.0)
    X = torch.zeros(4, 30, 2)
    y = torch.tensor([0, 1, -1, -1])
    loss, acc = evaluate_network(model, X, y)
    assert acc <= 0.5 and np.isfinite(loss)
