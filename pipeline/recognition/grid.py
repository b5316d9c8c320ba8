"""The evaluation grid as independent fit jobs (contract C4).

``evaluation_jobs`` builds the grid (protocols × seeds × folds × methods × feature sets),
``run_fit_job`` runs one cell (pure: a flow may submit each as a Prefect task, on
threads or Dask), ``collect_results`` tabulates the rows, ``write_metric_files`` writes
``runs.csv``, ``summary.csv``, ``per_class.csv``, ``history.csv`` (columns:
``pipeline.layout``) and ``confusion.json``.

``confusion.json`` is keyed by dataset name: ``{<dataset>: {dataset, classes, rows:
"true class", columns: "predicted class", runs: [{method, feature_set, split, seed,
fold, matrix}], totals: [{method, feature_set, split, matrix}]}}``; ``matrix[i][j]`` =
items of class ``classes[i]`` predicted as ``classes[j]``, totals summed over runs.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from pipeline import layout
from pipeline.atomic import write_json_atomic, write_with_atomic
from pipeline.config import Settings
from pipeline.errors import DataContractError
from pipeline.recognition.base import MotionClassifier
from pipeline.recognition.dataset import RecognitionData, as_recognition_data
from pipeline.recognition.methods import ESTIMATORS, METHODS
from pipeline.recognition.metrics import METRIC_NAMES, classification_metrics, mean_ci95
from pipeline.recognition.protocols import protocol_splits, protocols_for
from pipeline.recognition.registry import make_classifier
from pipeline.recognition.splits import Split

Progress = Callable[[str], None]
_PER_CLASS_FIGURES = ("precision", "sensitivity", "specificity", "f1", "support")
_KEYS = ("method", "feature_set", "split", "seed", "fold")


def write_csv_atomic(path: str | Path, rows: list[dict[str, Any]], columns: Sequence[str]) -> Path:
    """Write ``rows`` as CSV with exactly ``columns`` (header even when empty), atomically."""
    df = pd.DataFrame(rows, columns=list(columns))
    return write_with_atomic(path, lambda p: df.to_csv(p, index=False), suffix=".csv")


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
    index = {c: i for i, c in enumerate(classes)}
    out = np.zeros((len(proba), len(classes)))
    out[:, [index[str(v)] for v in model.classes_]] = proba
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
    """Fit one method on a split.

    With its validation part when the method uses one (``MethodSpec.uses_validation``,
    and its settings section's ``use_validation`` is not false), else on training +
    validation.

    Returns
    -------
    (model, fit_seconds)
    """
    if "pad_mode" in ESTIMATORS[method].estimator_class()._param_names():
        overrides.setdefault("pad_mode", data.pad_mode)
    model = make_classifier(method, settings, seed, progress=progress, **overrides)
    labels = data.labels
    tr, va = split.train, split.val
    section = getattr(settings, method, None)
    if not (ESTIMATORS[method].uses_validation and getattr(section, "use_validation", True)):
        tr, va = np.sort(np.concatenate([tr, va])), va[:0]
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


@dataclass
class FitJob:
    """One cell of the grid: fit one method on one split, score its test part.

    Attributes
    ----------
    dataset : str
    method : str
    feature_set : str
    split : Split
        Carries the protocol (``split.kind``), the seed and the fold.
    data : RecognitionData
        The feature set's tensors (shared by that feature set's jobs).
    settings : Settings
    progress : callable(str), optional
    """

    dataset: str
    method: str
    feature_set: str
    split: Split
    data: RecognitionData
    settings: Settings
    progress: Progress | None = field(default=None, repr=False)

    @property
    def tag(self) -> str:
        """``[kg10 kfold seed 0 fold 2 cnn_plus paper14]``."""
        s = self.split
        return f"[{self.dataset} {s.kind} seed {s.seed} fold {s.fold} {self.method} {self.feature_set}]"


def feature_data(ds: Any, feature_set: str, pad_mode: str) -> RecognitionData:
    """``ds`` as :class:`RecognitionData` holding ``feature_set`` (derived from its raw material)."""
    own = getattr(ds, "feature_set", None)
    if own is not None and (own != feature_set or ds.X.shape[2] == 0):
        from pipeline.preprocess.tensors import with_feature_set

        ds = with_feature_set(ds, feature_set)
    return as_recognition_data(ds, pad_mode)


def _grid_names(settings: Settings, methods: Any, feature_sets: Any) -> tuple[list[str], list[str]]:
    t = settings.training
    m = list(methods or getattr(t, "methods", None) or METHODS)
    fs = list(feature_sets or getattr(t, "feature_sets", None) or [settings.tensors.feature_set])
    return m, fs


def evaluation_plan(
    ds: Any,
    settings: Settings,
    dataset: str,
    methods: Sequence[str] | None = None,
    feature_sets: Sequence[str] | None = None,
    populations: Mapping[str, str] | None = None,
    progress: Progress | None = None,
) -> tuple[list[FitJob], list[dict[str, str]]]:
    """Build the grid's jobs, and list the protocols that could not be drawn (``{split, reason}``).

    Parameters
    ----------
    ds : TensorDataset-like
        With raw material (``angles`` / ``positions``) when a feature set differs from its own.
    settings : Settings
        ``training.splits``, ``seeds``, ``train_subjects``, ``n_folds``, ``val_fraction``.
    dataset : str
    methods : sequence of str, optional
        Default ``training.methods`` (all of :data:`METHODS` when unset).
    feature_sets : sequence of str, optional
        Default ``training.feature_sets`` (``[tensors.feature_set]`` when unset).
    populations : mapping recording_id → population, optional
        Age groups (``adults_to_children``).
    progress : callable(str), optional
    """
    methods, sets = _grid_names(settings, methods, feature_sets)
    datas = {fs: feature_data(ds, fs, settings.tensors.pad_mode) for fs in sets}
    ref = datas[sets[0]]
    pops = None
    if populations:
        pops = np.array([populations.get(str(r), "") for r in ref.recording_ids])
    splits, skipped = [], []
    for kind in protocols_for(settings):
        try:
            splits += [sp for seed in settings.training.seeds
                       for sp in protocol_splits(kind, ref.y, ref.groups, seed, settings, pops)]  # fmt: skip
        except DataContractError as exc:
            skipped.append({"split": kind, "reason": str(exc)})
    jobs = [FitJob(dataset, m, fs, sp, datas[fs], settings, progress)
            for fs in sets for sp in splits for m in methods
            if sp.seed in method_seeds(settings, m)]  # fmt: skip
    return jobs, skipped


def method_seeds(settings: Settings, method: str) -> list[int]:
    """Return the seeds ``method`` is evaluated on: ``training.seeds`` or their first ``max_seeds``.

    A method's settings section may set ``max_seeds`` (> 0) to cap its share of the grid
    (``cnn_plus`` in the default run: it is an ensemble already, and slow on CPU).
    """
    seeds = list(settings.training.seeds)
    cap = getattr(getattr(settings, method, None), "max_seeds", 0) or 0
    return seeds[:cap] if cap > 0 else seeds


def evaluation_jobs(
    ds: Any, settings: Settings, dataset: str = "dataset", **kwargs: Any
) -> list[FitJob]:
    """Build the evaluation grid as independent jobs (see :func:`evaluation_plan`)."""
    return evaluation_plan(ds, settings, dataset, **kwargs)[0]


def batch1_latency_ms(
    model: MotionClassifier, data: RecognitionData, idx: np.ndarray, n: int = 5
) -> float:
    """Median wall time of ``n`` single-sequence ``predict_proba`` calls, milliseconds."""
    times = []
    for i in idx[:n]:
        t0 = time.perf_counter()
        model.predict_proba(data.X[i : i + 1], data.lengths[i : i + 1])
        times.append(time.perf_counter() - t0)
    return float(np.median(times) * 1e3) if times else float("nan")


def run_fit_job(job: FitJob) -> list[dict[str, Any]]:
    """Fit and score one job.

    Returns
    -------
    list of one dict
        The ``runs.csv`` columns, plus ``per_class`` (``per_class.csv`` rows),
        ``confusion`` (matrix as nested lists) and ``history`` (``history.csv`` rows).
    """
    sp, data, say = job.split, job.data, job.progress
    if len(sp.test) == 0:
        raise DataContractError(f"{job.tag} split has an empty test part")
    epoch_log = (lambda line: say(f"{job.tag} {line}")) if say else None
    model, seconds = fit_on_split(job.method, data, sp, job.settings, sp.seed, epoch_log)
    pred, _ = predict_indices(model, data, sp.test)
    m = classification_metrics(data.y[sp.test], pred, len(data.classes))
    keys = {"dataset": job.dataset, "method": job.method, "split": sp.kind, "seed": sp.seed,
            "feature_set": job.feature_set, "fold": sp.fold}  # fmt: skip
    row = keys | {k: m[k] for k in METRIC_NAMES} | {
        "n_train": len(sp.train), "n_val": len(sp.val), "n_test": len(sp.test),
        "fit_seconds": round(seconds, 3),
        "latency_ms": round(batch1_latency_ms(model, data, sp.test), 3),
    }  # fmt: skip
    row["per_class"] = [
        keys | {"class": name} | {k: m["per_class"][k][c] for k in _PER_CLASS_FIGURES}
        for c, name in enumerate(data.classes)
    ]
    row["confusion"] = m["confusion"].tolist()
    fields = layout.HISTORY_COLUMNS[3:8]
    row["history"] = [keys | {k: rec[k] for k in fields} for rec in getattr(model, "history_", [])]
    if say:
        say(f"{job.tag} test accuracy {m['accuracy']:.3f} f1_macro {m['f1_macro']:.3f} "
            f"(fit {seconds:.1f} s)")  # fmt: skip
    return [row]


def collect_results(rows: Sequence[Mapping[str, Any]]) -> pd.DataFrame:
    """``runs.csv`` as a DataFrame from :func:`run_fit_job` rows (in any order)."""
    cols = list(layout.RUNS_COLUMNS)
    df = pd.DataFrame([{k: r.get(k) for k in cols} for r in rows], columns=cols)
    order = ["dataset", "feature_set", "split", "method", "seed", "fold"]
    return df.sort_values(order, kind="stable").reset_index(drop=True)


def summarise_runs(runs: list[dict[str, Any]]) -> list[dict[str, Any]]:
    """``summary.csv`` rows: mean and 95 % CI over the runs (seeds × folds) of each metric."""
    if not runs:
        return []
    df = pd.DataFrame(runs)
    if "feature_set" not in df:
        df["feature_set"] = "paper14"
    rows = []
    for (dataset, method, split, fs), g in df.groupby(
        ["dataset", "method", "split", "feature_set"], sort=False
    ):
        for metric in METRIC_NAMES:
            mean, low, high = mean_ci95(g[metric].to_numpy())
            rows.append(
                {
                    "dataset": dataset, "method": method, "split": split, "metric": metric,
                    "mean": mean, "ci95_low": low, "ci95_high": high,
                    "n_seeds": int(g["seed"].nunique()), "feature_set": fs, "n_runs": len(g),
                }
            )  # fmt: skip
    return rows


def confusion_payload(
    rows: Sequence[Mapping[str, Any]], dataset: str, classes: list[str]
) -> dict[str, Any]:
    """Build the ``confusion.json`` content of one dataset (module docstring)."""
    runs = [{k: r[k] for k in _KEYS} | {"matrix": r["confusion"]} for r in rows]
    totals: dict[tuple[str, str, str], np.ndarray] = {}
    for r in runs:
        key = (r["method"], r["feature_set"], r["split"])
        totals[key] = totals.get(key, 0) + np.asarray(r["matrix"])
    total_rows = [{"method": m, "feature_set": f, "split": s, "matrix": t.tolist()}
                  for (m, f, s), t in totals.items()]  # fmt: skip
    return {dataset: {"dataset": dataset, "classes": classes, "rows": "true class",
                      "columns": "predicted class", "runs": runs, "totals": total_rows}}  # fmt: skip


def write_metric_files(
    rows: Sequence[Mapping[str, Any]], out_dir: str | Path, dataset: str, classes: list[str]
) -> dict[str, str]:
    """Write the metric tables of :func:`run_fit_job` rows into ``out_dir``; name → path."""
    out = Path(out_dir)
    runs = collect_results(rows).to_dict("records")
    per_class = [p for r in rows for p in r["per_class"]]
    history = [h for r in rows for h in r["history"]]
    files = {
        "runs": write_csv_atomic(out / layout.RUNS_FILE, runs, layout.RUNS_COLUMNS),
        "summary": write_csv_atomic(out / layout.SUMMARY_FILE, summarise_runs(runs), layout.SUMMARY_COLUMNS),
        "per_class": write_csv_atomic(out / layout.PER_CLASS_FILE, per_class, layout.PER_CLASS_COLUMNS),
        "history": write_csv_atomic(out / layout.HISTORY_FILE, history, layout.HISTORY_COLUMNS),
        "confusion": write_json_atomic(out / layout.CONFUSION_FILE, confusion_payload(rows, dataset, classes)),
    }  # fmt: skip
    return {k: str(v) for k, v in files.items()}


def method_timings(runs: pd.DataFrame) -> pd.DataFrame:
    """Per dataset, method and feature set: median fit time (s) and batch-1 latency (ms).

    Parameters
    ----------
    runs : DataFrame
        ``runs.csv`` (:func:`collect_results`), with ``fit_seconds`` and ``latency_ms``.

    Returns
    -------
    DataFrame
        ``dataset, method, feature_set, n_runs, fit_seconds_median, latency_ms_median``.
    """
    df = runs.copy()
    if "feature_set" not in df:
        df["feature_set"] = "paper14"
    if "latency_ms" not in df:
        df["latency_ms"] = np.nan
    g = df.groupby(["dataset", "method", "feature_set"], sort=False)
    return g.agg(
        n_runs=("fit_seconds", "size"),
        fit_seconds_median=("fit_seconds", "median"),
        latency_ms_median=("latency_ms", "median"),
    ).reset_index()
