"""Evaluate CNN, HMM and MLP on identical splits; train and save the final models.

Protocol (docs/RECOGNITION.md): for every split kind in ``training.splits`` and
every seed in ``training.seeds`` one split is drawn (the seed also seeds the
models) and every method gets exactly those indices. The CNN uses the
validation part for its best-epoch checkpoint and early stopping; the HMM and
MLP fit on the training part only (the validation part is unused by them, so
all three are scored on the same unseen test part).

Files written to ``out_dir`` (docs/CONTRACTS.md; every row carries ``dataset``):
``runs.csv``, ``summary.csv``, ``per_class.csv``, ``confusion.json``, ``history.csv``.
``confusion.json`` is keyed by dataset name (so per-dataset files merge with
``dict.update``): ``{<dataset>: {dataset, classes, rows: "true class", columns:
"predicted class", runs: [{method, split, seed, matrix}], totals: [{method, split,
matrix}]}}``, ``matrix[i][j]`` = items of class ``classes[i]`` predicted as ``classes[j]``,
totals summed over seeds.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from pipeline import layout
from pipeline.atomic import write_json_atomic, write_with_atomic
from pipeline.config import Settings
from pipeline.errors import DataContractError
from pipeline.recognition.base import MotionClassifier, load_classifier
from pipeline.recognition.dataset import RecognitionData, as_recognition_data
from pipeline.recognition.metrics import METRIC_NAMES, classification_metrics, mean_ci95
from pipeline.recognition.registry import METHODS, make_classifier
from pipeline.recognition.splits import Split, make_split

#: The metric-table schemas live in the artefact catalogue (the report reads them too).
RUNS_COLUMNS = layout.RUNS_COLUMNS
SUMMARY_COLUMNS = layout.SUMMARY_COLUMNS
PER_CLASS_COLUMNS = layout.PER_CLASS_COLUMNS
HISTORY_COLUMNS = layout.HISTORY_COLUMNS

Progress = Callable[[str], None]


def write_csv_atomic(path: str | Path, rows: list[dict[str, Any]], columns: Sequence[str]) -> Path:
    """Write ``rows`` as CSV with exactly ``columns`` (header even when empty), atomically."""
    df = pd.DataFrame(rows, columns=list(columns))
    return write_with_atomic(path, lambda p: df.to_csv(p, index=False), suffix=".csv")


def _class_indices(labels: np.ndarray, classes: list[str]) -> np.ndarray:
    index = {c: i for i, c in enumerate(classes)}
    return np.array([index[str(v)] for v in labels], dtype=np.int64)


def proba_in_dataset_order(
    model: MotionClassifier, proba: np.ndarray, classes: list[str]
) -> np.ndarray:
    """Reorder ``proba`` columns from ``model.classes_`` to ``classes`` (0 for classes it lacks).

    Parameters
    ----------
    proba : ndarray, shape (n, len(model.classes_))

    Returns
    -------
    ndarray, shape (n, len(classes))
    """
    out = np.zeros((len(proba), len(classes)))
    out[:, _class_indices(model.classes_, classes)] = proba
    return out


def fit_on_split(
    method: str,
    data: RecognitionData,
    split: Split,
    settings: Settings,
    seed: int,
    progress: Progress | None = None,
    **overrides: Any,
) -> tuple[MotionClassifier, float]:
    """Fit one method on a split's training part (CNN: with its validation part).

    Returns
    -------
    (model, fit_seconds)
    """
    if method in ("hmm", "mlp"):
        overrides.setdefault("pad_mode", data.pad_mode)
    model = make_classifier(method, settings, seed, progress=progress, **overrides)
    labels = data.labels
    tr, va = split.train, split.val
    has_val = len(va) > 0
    t0 = time.perf_counter()
    model.fit(
        data.X[tr],
        labels[tr],
        data.lengths[tr],
        X_val=data.X[va] if has_val else None,
        y_val=labels[va] if has_val else None,
        lengths_val=data.lengths[va] if has_val else None,
        feature_names=data.feature_names,
    )
    return model, time.perf_counter() - t0


def predict_indices(
    model: MotionClassifier, data: RecognitionData, idx: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Predicted class indices (into ``data.classes``) and probabilities (dataset order)."""
    proba = model.predict_proba(data.X[idx], data.lengths[idx])
    full = proba_in_dataset_order(model, proba, data.classes)
    return np.argmax(full, axis=1), full


def evaluate_methods(
    ds: Any,
    settings: Settings,
    out_dir: str | Path,
    dataset_name: str,
    methods: Sequence[str] = METHODS,
    progress: Progress | None = print,
) -> dict[str, Any]:
    """Run every method over ``training.splits`` × ``training.seeds`` and write the metric files.

    Parameters
    ----------
    ds : TensorDataset-like
        ``X`` (n, 120, 14) float32, ``y``, ``lengths``, ``groups``, ``classes`` (see
        :func:`~pipeline.recognition.dataset.as_recognition_data`).
    settings : Settings
    out_dir : str or Path
        Where ``runs.csv``, ``summary.csv``, ``per_class.csv``, ``confusion.json`` and
        ``history.csv`` go.
    dataset_name : str
        The ``dataset`` column of every row.
    methods : sequence of {"cnn", "hmm", "mlp"}
    progress : callable(str), optional
        One line per run plus the CNN's throttled epoch lines.

    Returns
    -------
    dict
        ``files`` (name → path), ``summary`` (list of row dicts), ``seeds``,
        ``splits`` (kinds evaluated), ``skipped`` (split kinds that could not be
        drawn, with the reason).
    """
    data = as_recognition_data(ds, settings.tensors.pad_mode)
    say = progress or (lambda _line: None)
    out_dir = Path(out_dir)
    runs, per_class, confusion_runs, history = [], [], [], []
    skipped: list[dict[str, str]] = []
    evaluated: list[str] = []
    for kind in settings.training.splits:
        try:
            splits = [
                make_split(kind, data.y, data.groups, seed) for seed in settings.training.seeds
            ]
        except DataContractError as exc:
            say(f"[{kind}] split skipped: {exc}")
            skipped.append({"split": kind, "reason": str(exc)})
            continue
        evaluated.append(kind)
        for split in splits:
            if len(split.test) == 0:
                raise DataContractError(
                    f"{kind} split with seed {split.seed} has an empty test part"
                )
            seed = split.seed
            for method in methods:
                tag = f"[{dataset_name} {kind} seed {seed} {method}]"
                epoch_log = (
                    (lambda line, tag=tag: say(f"{tag} {line}")) if method == "cnn" else None
                )
                model, seconds = fit_on_split(method, data, split, settings, seed, epoch_log)
                pred, _ = predict_indices(model, data, split.test)
                m = classification_metrics(data.y[split.test], pred, len(data.classes))
                runs.append(
                    {
                        "dataset": dataset_name, "method": method, "split": kind, "seed": seed,
                        **{k: m[k] for k in METRIC_NAMES},
                        "n_train": len(split.train), "n_val": len(split.val), "n_test": len(split.test),
                        "fit_seconds": round(seconds, 3),
                    }
                )  # fmt: skip
                for c, name in enumerate(data.classes):
                    per_class.append(
                        {
                            "dataset": dataset_name, "method": method, "split": kind, "seed": seed,
                            "class": name, **{k: m["per_class"][k][c] for k in ("precision", "sensitivity", "specificity", "f1", "support")},
                        }
                    )  # fmt: skip
                confusion_runs.append(
                    {
                        "method": method,
                        "split": kind,
                        "seed": seed,
                        "matrix": m["confusion"].tolist(),
                    }
                )
                if method == "cnn":
                    for rec in model.history_:
                        history.append(
                            {"dataset": dataset_name, "split": kind, "seed": seed, **{k: rec[k] for k in HISTORY_COLUMNS[3:]}}
                        )  # fmt: skip
                say(
                    f"{tag} test accuracy {m['accuracy']:.3f} f1_macro {m['f1_macro']:.3f} "
                    f"(fit {seconds:.1f} s)"
                )
    summary = summarise_runs(runs)
    totals = {}
    for r in confusion_runs:
        key = (r["method"], r["split"])
        totals[key] = totals.get(key, 0) + np.asarray(r["matrix"])
    files = {
        "runs": write_csv_atomic(out_dir / layout.RUNS_FILE, runs, RUNS_COLUMNS),
        "summary": write_csv_atomic(out_dir / layout.SUMMARY_FILE, summary, SUMMARY_COLUMNS),
        "per_class": write_csv_atomic(out_dir / layout.PER_CLASS_FILE, per_class, PER_CLASS_COLUMNS),
        "history": write_csv_atomic(out_dir / layout.HISTORY_FILE, history, HISTORY_COLUMNS),
        "confusion": write_json_atomic(
            out_dir / layout.CONFUSION_FILE,
            {
                dataset_name: {
                    "dataset": dataset_name,
                    "classes": data.classes,
                    "rows": "true class",
                    "columns": "predicted class",
                    "runs": confusion_runs,
                    "totals": [
                        {"method": m, "split": s, "matrix": mat.tolist()}
                        for (m, s), mat in totals.items()
                    ],
                }
            },
        ),
    }
    return {
        "files": {k: str(v) for k, v in files.items()},
        "summary": summary,
        "seeds": list(settings.training.seeds),
        "splits": evaluated,
        "skipped": skipped,
    }


def summarise_runs(runs: list[dict[str, Any]]) -> list[dict[str, Any]]:
    """``summary.csv`` rows: mean and 95 % CI over seeds of each metric per method and split."""
    if not runs:
        return []
    df = pd.DataFrame(runs)
    rows = []
    for (dataset, method, split), g in df.groupby(["dataset", "method", "split"], sort=False):
        for metric in METRIC_NAMES:
            mean, low, high = mean_ci95(g[metric].to_numpy())
            rows.append(
                {
                    "dataset": dataset, "method": method, "split": split, "metric": metric,
                    "mean": mean, "ci95_low": low, "ci95_high": high, "n_seeds": int(g["seed"].nunique()),
                }
            )  # fmt: skip
    return rows


def train_final_models(
    ds: Any,
    settings: Settings,
    models_dir: str | Path,
    dataset_name: str,
    methods: Sequence[str] = METHODS,
    split_kind: str = "random",
    progress: Progress | None = print,
) -> dict[str, Any]:
    """Train each method on one split (seed ``settings.seed``), save it, predict every recording.

    Each model goes to ``models_dir/<method>/`` (``model.*`` + ``model.json`` with the
    test metrics, the dataset, the split and the seed). ``models_dir/predictions.csv``
    holds one row per (method, recording).

    Parameters
    ----------
    ds : TensorDataset-like
    settings : Settings
    models_dir : str or Path
    dataset_name : str
    methods : sequence of str
    split_kind : {"random", "subject"}
        The paper trains its deployed model on the random 60 / 20 / 20 split.
    progress : callable(str), optional

    Returns
    -------
    dict
        ``models`` (method → model folder), ``predictions`` (DataFrame with columns
        ``dataset, method, recording_id, part, true, pred, confidence,
        proba_<class>...``; ``part`` is train / val / test), ``predictions_path``,
        ``test_metrics`` (method → figures), ``split`` (kind, seed, sizes).
    """
    data = as_recognition_data(ds, settings.tensors.pad_mode)
    say = progress or (lambda _line: None)
    models_dir = Path(models_dir)
    seed = settings.seed
    split = make_split(split_kind, data.y, data.groups, seed)
    part = split.part_of(len(data))
    frames, model_dirs, test_metrics = [], {}, {}
    all_idx = np.arange(len(data))
    for method in methods:
        tag = f"[final {dataset_name} {split_kind} seed {seed} {method}]"
        epoch_log = (lambda line, tag=tag: say(f"{tag} {line}")) if method == "cnn" else None
        model, seconds = fit_on_split(method, data, split, settings, seed, epoch_log)
        pred, proba = predict_indices(model, data, all_idx)
        test_mask = part == "test"
        m = classification_metrics(data.y[test_mask], pred[test_mask], len(data.classes))
        test_metrics[method] = {k: m[k] for k in METRIC_NAMES} | {"n_test": int(test_mask.sum())}
        out = models_dir / method
        model.save(
            out,
            metrics={"test": test_metrics[method], "fit_seconds": round(seconds, 3)},
            extra={
                "dataset": dataset_name,
                "split": split_kind,
                "split_seed": seed,
                "pad_mode": data.pad_mode,
                "test_recording_ids": data.recording_ids[split.test].tolist(),
            },
        )
        model_dirs[method] = str(out)
        df = pd.DataFrame(
            {
                "dataset": dataset_name,
                "method": method,
                "recording_id": data.recording_ids,
                "part": part,
                "true": np.asarray(data.classes, dtype=object)[data.y],
                "pred": np.asarray(data.classes, dtype=object)[pred],
                "confidence": proba.max(axis=1),
            }
        )
        for c, name in enumerate(data.classes):
            df[f"proba_{name}"] = proba[:, c]
        frames.append(df)
        say(f"{tag} saved to {out}; test accuracy {m['accuracy']:.3f}")
    predictions = pd.concat(frames, ignore_index=True) if frames else pd.DataFrame()
    pred_path = write_with_atomic(
        layout.predictions(models_dir), lambda p: predictions.to_csv(p, index=False), suffix=".csv"
    )
    return {
        "models": model_dirs,
        "predictions": predictions,
        "predictions_path": str(pred_path),
        "test_metrics": test_metrics,
        "split": {
            "kind": split_kind, "seed": seed,
            "n_train": len(split.train), "n_val": len(split.val), "n_test": len(split.test),
        },
    }  # fmt: skip


def predict_dataset(model: MotionClassifier | str | Path, ds: Any) -> tuple[np.ndarray, np.ndarray]:
    """Predict every recording of a tensor dataset with a fitted or saved model.

    Parameters
    ----------
    model : MotionClassifier, or a saved model's folder / sidecar path
    ds : TensorDataset-like (``X``, ``lengths``; ``feature_names`` checked when both
        it and the model have them)

    Returns
    -------
    labels : ndarray of str, shape (n,)
        Predicted class names.
    proba : ndarray, shape (n, len(model.classes_))
        Probabilities, columns in ``model.classes_`` order.

    Raises
    ------
    DataContractError
        The dataset's feature order differs from the model's.
    """
    clf = load_classifier(model) if isinstance(model, str | Path) else model
    X = np.asarray(ds.X, dtype=np.float32)
    lengths = getattr(ds, "lengths", None)
    names = getattr(ds, "feature_names", None)
    trained = getattr(clf, "feature_names_", None)
    if names is not None and trained is not None and list(map(str, names)) != list(trained):
        raise DataContractError(
            f"the dataset's features {list(names)} differ from the model's {list(trained)}"
        )
    ds_mode, clf_mode = getattr(ds, "pad_mode", None), getattr(clf, "pad_mode", None)
    if ds_mode is not None and clf_mode is not None and ds_mode != clf_mode:
        raise DataContractError(
            f"the dataset is {ds_mode}-padded but the model expects {clf_mode}-padding"
        )
    proba = clf.predict_proba(X, lengths)
    return clf.classes_[np.argmax(proba, axis=1)].astype(str), proba
