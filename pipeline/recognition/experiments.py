"""The paper's parameter experiments: Fig. 10, Table VI, and the HMM grid.

Fig. 10 varies kernel, pool and learning rate, Table VI the optimisers, and Ajili et
al.'s grid the HMM states × symbols.

One factor varies at a time; every other CNN parameter stays at the run's
``training`` settings (Table V / §3.3 values by default), and every run trains for
``training.experiment_epochs`` with the run's early-stopping patience. Each value
is trained once per seed on the same split (the paper's random 60 / 20 / 20 by
default) and scored on all three parts, the training part in evaluation mode
after the best checkpoint is restored.

``experiments.csv`` (docs/CONTRACTS.md): ``dataset, experiment, value, seed,
train_accuracy, val_accuracy, test_accuracy, epochs_run``. ``experiment`` is
``kernel_size``, ``pool_size``, ``learning_rate``, ``optimizer`` or ``hmm_grid``
(``value`` ``"<states>x<symbols>"``, ``epochs_run`` empty). A value the network
cannot take (a kernel too large for the input) gets a row with empty accuracies.
The file is rewritten atomically after every row, so an interrupted run keeps
what it finished.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from pipeline import layout
from pipeline.config import Settings
from pipeline.errors import ConfigError
from pipeline.recognition.dataset import RecognitionData, as_recognition_data
from pipeline.recognition.evaluation import fit_on_split, predict_indices, write_csv_atomic
from pipeline.recognition.splits import Split, make_split

EXPERIMENT_COLUMNS = layout.EXPERIMENT_COLUMNS  # the catalogue's schema (the report reads it)

#: The grids. "full": the paper's ranges (Fig. 10 a–c, Table VI, Ajili et al.'s 5–100 grid).
GRIDS: dict[str, dict[str, list[Any]]] = {
    "full": {
        "kernel_size": [3, 4, 5, 6, 7, 8, 9, 10],
        "pool_size": [2, 3, 4, 5, 6],
        "learning_rate": [1e-5, 5e-5, 1e-4, 5e-4, 1e-3, 5e-3, 1e-2],
        "optimizer": ["adamax", "nadam", "rmsprop", "adam", "sgd"],
        "hmm_grid": [(s, m) for s in (5, 10, 20, 50, 100) for m in (5, 12, 20, 50, 100)],
    },
    "reduced": {
        "kernel_size": [3, 5, 7],
        "pool_size": [2, 3, 4],
        "learning_rate": [1e-4, 1e-3],
        "optimizer": ["adam", "adamax", "sgd"],
        "hmm_grid": [(5, 12), (10, 12), (5, 24)],
    },
}

CNN_FACTORS = ("kernel_size", "pool_size", "learning_rate", "optimizer")


def _accuracy(model: Any, data: RecognitionData, idx: np.ndarray) -> float:
    if len(idx) == 0:
        return float("nan")
    pred, _ = predict_indices(model, data, idx)
    return float(np.mean(pred == data.y[idx]))


def run_one(
    experiment: str,
    value: Any,
    data: RecognitionData,
    split: Split,
    settings: Settings,
    seed: int,
) -> dict[str, Any]:
    """Train one configuration and return its accuracies (an experiments.csv row minus dataset).

    Raises
    ------
    ConfigError
        Unknown experiment name.
    """
    if experiment in CNN_FACTORS:
        overrides = {experiment: value, "epochs": settings.training.experiment_epochs}
        method, label = "cnn", value
    elif experiment == "hmm_grid":
        n_states, n_symbols = value
        overrides = {"n_states": int(n_states), "n_symbols": int(n_symbols)}
        method, label = "hmm", f"{n_states}x{n_symbols}"
    else:
        raise ConfigError(
            f"unknown experiment {experiment!r} (expected {', '.join(CNN_FACTORS)} or hmm_grid)"
        )
    row: dict[str, Any] = {"experiment": experiment, "value": label, "seed": seed}
    try:
        model, _ = fit_on_split(method, data, split, settings, seed, **overrides)
    except ConfigError as exc:  # e.g. kernel too large for the input length
        row.update(
            train_accuracy=np.nan, val_accuracy=np.nan, test_accuracy=np.nan, epochs_run=np.nan
        )
        row["error"] = str(exc)
        return row
    row.update(
        train_accuracy=_accuracy(model, data, split.train),
        val_accuracy=_accuracy(model, data, split.val),
        test_accuracy=_accuracy(model, data, split.test),
        epochs_run=getattr(model, "epochs_run_", np.nan),
    )
    return row


def _note_row(
    row: dict[str, Any],
    experiment: str,
    seed: int,
    say: Callable[[str], None],
    failed: list[dict[str, Any]],
) -> None:
    """Say how one experiment row went; a failed row is copied to ``failed``, its error removed from ``row``."""
    if "error" in row:
        failed.append(dict(row))
        say(f"[experiments {experiment}={row['value']} seed {seed}] not run: {row.pop('error')}")
    else:
        say(
            f"[experiments {experiment}={row['value']} seed {seed}] train "
            f"{row['train_accuracy']:.3f} val {row['val_accuracy']:.3f} "
            f"test {row['test_accuracy']:.3f}"
        )


def run_experiments(
    ds: Any,
    settings: Settings,
    out_dir: str | Path,
    dataset_name: str,
    grid: dict[str, Sequence[Any]] | None = None,
    seeds: Sequence[int] | None = None,
    split_kind: str = "random",
    progress: Callable[[str], None] | None = print,
) -> dict[str, Any]:
    """Run the parameter experiments and write ``out_dir/experiments.csv``.

    Parameters
    ----------
    ds : TensorDataset-like
    settings : Settings
        ``training`` gives the baseline CNN, ``experiment_epochs`` and (when ``grid`` is
        None) ``experiment_grid``; ``hmm`` the baseline HMM.
    out_dir : str or Path
    dataset_name : str
    grid : dict of experiment → values, optional
        Default ``GRIDS[settings.training.experiment_grid]``.
    seeds : sequence of int, optional
        Default ``[settings.seed]``.
    split_kind : {"random", "subject"}
    progress : callable(str), optional

    Returns
    -------
    dict
        ``path`` (experiments.csv), ``rows`` (the row dicts), ``grid``, ``seeds``,
        ``failed`` (rows whose configuration could not be trained, with the reason).
    """
    data = as_recognition_data(ds, settings.tensors.pad_mode)
    say = progress or (lambda _line: None)
    grid = dict(GRIDS[settings.training.experiment_grid] if grid is None else grid)
    seeds = list(seeds) if seeds is not None else [settings.seed]
    path = Path(out_dir) / layout.EXPERIMENTS_FILE
    rows: list[dict[str, Any]] = []
    failed: list[dict[str, Any]] = []
    for seed in seeds:
        split = make_split(split_kind, data.y, data.groups, seed)
        for experiment, values in grid.items():
            for value in values:
                row = run_one(experiment, value, data, split, settings, seed)
                _note_row(row, experiment, seed, say, failed)
                rows.append({"dataset": dataset_name, **row})
                write_csv_atomic(path, rows, EXPERIMENT_COLUMNS)
    if not rows:
        write_csv_atomic(path, rows, EXPERIMENT_COLUMNS)
    return {
        "path": str(path),
        "rows": rows,
        "grid": {k: [list(v) if isinstance(v, tuple) else v for v in vs] for k, vs in grid.items()},
        "seeds": seeds,
        "failed": failed,
    }
