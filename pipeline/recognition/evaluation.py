"""Evaluate every method on identical splits; train and save the final models; predict.

The grid itself (contract C4: ``evaluation_jobs``, ``run_fit_job``, ``collect_results``,
``write_metric_files``) lives in :mod:`pipeline.recognition.grid` and is re-exported
here; :func:`evaluate_methods` runs it in-process. Protocol (docs/RECOGNITION.md): every
protocol in ``training.splits`` (plus ``fixed`` when ``training.train_subjects`` is
set) × seed × fold is one split, and every method × feature set gets exactly those
indices. Methods that use a validation part (the CNNs) train on the training part; the
others on training + validation; all are scored on the same test part.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from pipeline import layout
from pipeline.atomic import write_with_atomic
from pipeline.config import Settings
from pipeline.errors import DataContractError
from pipeline.recognition.base import MotionClassifier, load_classifier
from pipeline.recognition.dataset import RecognitionData
from pipeline.recognition.grid import (
    FitJob,
    Progress,
    collect_results,
    evaluation_jobs,
    evaluation_plan,
    feature_data,
    fit_on_split,
    method_timings,
    predict_indices,
    proba_in_dataset_order,
    run_fit_job,
    summarise_runs,
    write_csv_atomic,
    write_metric_files,
)
from pipeline.recognition.methods import METHODS
from pipeline.recognition.metrics import METRIC_NAMES, classification_metrics
from pipeline.recognition.splits import make_split

__all__ = [
    "FitJob", "collect_results", "evaluate_methods", "evaluation_jobs", "evaluation_plan",
    "fit_on_split", "method_timings", "predict_dataset", "predict_indices", "proba_in_dataset_order",
    "run_fit_job", "summarise_runs", "train_final_models", "write_csv_atomic", "write_metric_files",
]  # fmt: skip

RUNS_COLUMNS = layout.RUNS_COLUMNS
SUMMARY_COLUMNS = layout.SUMMARY_COLUMNS
PER_CLASS_COLUMNS = layout.PER_CLASS_COLUMNS
HISTORY_COLUMNS = layout.HISTORY_COLUMNS


def evaluate_methods(
    ds: Any,
    settings: Settings,
    out_dir: str | Path,
    dataset_name: str,
    methods: Sequence[str] | None = None,
    progress: Progress | None = print,
    feature_sets: Sequence[str] | None = None,
    populations: Mapping[str, str] | None = None,
    run_jobs: Callable[[list[Any]], list[dict[str, Any]]] | None = None,
) -> dict[str, Any]:
    """Run the whole grid and write the metric files into ``out_dir``.

    Parameters
    ----------
    ds : TensorDataset-like
    settings : Settings
    out_dir : str or Path
    dataset_name : str
        The ``dataset`` column of every row.
    methods, feature_sets, populations :
        See :func:`~pipeline.recognition.grid.evaluation_plan`.
    progress : callable(str), optional
        One line per run plus the networks' throttled epoch lines.
    run_jobs : callable(list of FitJob) -> list of dict, optional
        Runs the independent jobs and returns their rows in job order (e.g.
        ``flows.train.run_fit_jobs``: one Prefect task per job, thread or Dask
        runner). Default: one after the other in this process.

    Returns
    -------
    dict
        ``files`` (name → path), ``summary`` (row dicts), ``seeds``, ``splits`` (the
        protocols evaluated), ``skipped`` (protocols not drawn, with the reason).
    """
    say = progress or (lambda _line: None)
    jobs, skipped = evaluation_plan(
        ds, settings, dataset_name, methods, feature_sets, populations, progress
    )
    for sk in skipped:
        say(f"[{sk['split']}] split skipped: {sk['reason']}")
    rows = run_jobs(jobs) if run_jobs else [row for job in jobs for row in run_fit_job(job)]
    classes = jobs[0].data.classes if jobs else [str(c) for c in getattr(ds, "classes", [])]
    files = write_metric_files(rows, out_dir, dataset_name, classes)
    return {
        "files": files,
        "summary": summarise_runs(collect_results(rows).to_dict("records")),
        "seeds": list(settings.training.seeds),
        "splits": list(dict.fromkeys(j.split.kind for j in jobs)),
        "skipped": skipped,
    }


def _prediction_frame(
    dataset: str, method: str, data: RecognitionData, part: np.ndarray, pred: np.ndarray, proba: np.ndarray
) -> pd.DataFrame:
    """``predictions.csv`` rows of one method: one per recording."""
    names = np.asarray(data.classes, dtype=object)
    df = pd.DataFrame({"dataset": dataset, "method": method, "recording_id": data.recording_ids,
                       "part": part, "true": names[data.y], "pred": names[pred],
                       "confidence": proba.max(axis=1)})  # fmt: skip
    for c, name in enumerate(data.classes):
        df[f"proba_{name}"] = proba[:, c]
    return df


def train_final_models(
    ds: Any,
    settings: Settings,
    models_dir: str | Path,
    dataset_name: str,
    methods: Sequence[str] | None = None,
    split_kind: str = "random",
    progress: Progress | None = print,
    feature_set: str | None = None,
) -> dict[str, Any]:
    """Train each method on one split (seed ``settings.seed``), save it, predict every recording.

    Each model goes to ``models_dir/<method>/`` (``model.*`` + ``model.json`` recording
    the test metrics, dataset, split, seed and feature set). ``models_dir/predictions.csv``
    holds one row per (method, recording): ``dataset, method, recording_id, part, true,
    pred, confidence, proba_<class>...`` (``part``: train / val / test).

    Parameters
    ----------
    methods : sequence of str, optional
        Default ``training.methods`` (all methods when unset).
    split_kind : {"random", "subject"}
        The paper trains its deployed model on the random 60 / 20 / 20 split.
    feature_set : str, optional
        Default ``tensors.feature_set``.

    Returns
    -------
    dict
        ``models`` (method → folder), ``predictions`` (DataFrame), ``predictions_path``,
        ``test_metrics`` (method → figures), ``split`` (kind, seed, sizes), ``feature_set``.
    """
    fs = feature_set or settings.tensors.feature_set
    data = feature_data(ds, fs, settings.tensors.pad_mode)
    say, models_dir, seed = progress or (lambda _line: None), Path(models_dir), settings.seed
    split = make_split(split_kind, data.y, data.groups, seed)
    part, test = split.part_of(len(data)), split.part_of(len(data)) == "test"
    frames, model_dirs, test_metrics = [], {}, {}
    for method in list(methods or getattr(settings.training, "methods", None) or METHODS):
        tag = f"[final {dataset_name} {split_kind} seed {seed} {method} {fs}]"
        model, seconds = fit_on_split(method, data, split, settings, seed, None)
        pred, proba = predict_indices(model, data, np.arange(len(data)))
        m = classification_metrics(data.y[test], pred[test], len(data.classes))
        test_metrics[method] = {k: m[k] for k in METRIC_NAMES} | {"n_test": int(test.sum())}
        extra = {"dataset": dataset_name, "split": split_kind, "split_seed": seed, "pad_mode": data.pad_mode,
                 "feature_set": fs, "test_recording_ids": data.recording_ids[split.test].tolist()}  # fmt: skip
        out = models_dir / method
        model.save(out, metrics={"test": test_metrics[method], "fit_seconds": round(seconds, 3)}, extra=extra)
        model_dirs[method] = str(out)
        frames.append(_prediction_frame(dataset_name, method, data, part, pred, proba))
        say(f"{tag} saved to {out}; test accuracy {m['accuracy']:.3f}")
    predictions = pd.concat(frames, ignore_index=True) if frames else pd.DataFrame()
    pred_path = write_with_atomic(
        layout.predictions(models_dir), lambda p: predictions.to_csv(p, index=False), suffix=".csv"
    )
    sizes = {"kind": split_kind, "seed": seed, "n_train": len(split.train), "n_val": len(split.val),
             "n_test": len(split.test)}  # fmt: skip
    return {"models": model_dirs, "predictions": predictions, "predictions_path": str(pred_path),
            "test_metrics": test_metrics, "split": sizes, "feature_set": fs}  # fmt: skip


#: ``models/<dataset>/best.json``: the method ``kinect-nao predict`` uses by default.
BEST_MODEL_FILE = layout.BEST_MODEL_FILE


def best_method(summary: Sequence[Mapping[str, Any]], methods: Sequence[str], feature_set: str) -> str | None:
    """Pick the method of ``methods`` with the highest mean test accuracy on ``feature_set``.

    Averages ``summary.csv`` accuracy rows over the protocols evaluated (ties: table order).
    """
    df = pd.DataFrame(list(summary))
    if df.empty:
        return None
    if "feature_set" not in df:
        df["feature_set"] = feature_set
    sel = df[(df["metric"] == "accuracy") & (df["feature_set"] == feature_set) & df["method"].isin(methods)]
    if sel.empty:
        return None
    means = sel.groupby("method", sort=False)["mean"].mean()
    return str(max(methods, key=lambda m: means.get(m, -np.inf)))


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


def recognition_inputs(processed_dir: str | Path, settings: Settings) -> tuple[Any, dict[str, str]]:
    """Load a processed dataset's tensors (with the raw material its feature sets need) and age groups.

    Returns
    -------
    ds : TensorDataset
        ``X`` in ``tensors.feature_set``; positions loaded only when a feature set needs them.
    populations : dict
        recording_id → ``"adult"`` / ``"child"`` where the ledger tells (else empty).
    """
    from pipeline.ingest.ledger import read_ledger
    from pipeline.preprocess.features import needs_positions
    from pipeline.preprocess.tensors import load_feature_tensors
    from pipeline.recognition.protocols import age_groups_from_ledger

    sets = [settings.tensors.feature_set, *settings.training.feature_sets]
    pos = next((f for f in sets if needs_positions(f)), None)
    ds = load_feature_tensors(processed_dir, settings, pos or settings.tensors.feature_set)
    ledger_path = layout.ProcessedLayout(Path(processed_dir)).ledger
    pops = age_groups_from_ledger(read_ledger(ledger_path)) if ledger_path.is_file() else {}
    return ds, pops


def save_best_choice(
    models_dir: str | Path, summary: Sequence[Mapping[str, Any]], settings: Settings
) -> Path | None:
    """Write ``models_dir/best.json`` naming the best evaluated method (``kinect-nao predict``'s default).

    The best method is the one of ``training.methods`` with the highest mean accuracy on
    ``tensors.feature_set`` (:func:`best_method`); nothing is written without a summary.
    """
    from pipeline.atomic import write_json_atomic

    fs = settings.tensors.feature_set
    method = best_method(summary, list(settings.training.methods), fs)
    if method is None:
        return None
    info = {"method": method, "feature_set": fs,
            "rule": "highest mean test accuracy over the evaluated protocols"}  # fmt: skip
    return write_json_atomic(Path(models_dir) / BEST_MODEL_FILE, info)
