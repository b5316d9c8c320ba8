"""The artefact catalogue: every file and folder the pipeline writes, and the shared schemas.

One place names each artefact, so writers and readers cannot drift apart. Paths are
functions of the dataset folders the settings give (``paths.processed_dir``,
``paths.models_dir``, ``paths.reports_dir``)::

    data/raw/synthetic/                the synthetic corpus: manifest.csv, <id>.csv,
                                       <id>.contacts.csv, generator.json
    data/processed/<dataset>/          processed(settings, dataset) -> ProcessedLayout
        recordings.parquet             ledger (one row per raw item)
        items.json                     the raw items of the run
        config.json, ingest_config.json   effective settings (preprocess, ingest)
        angles/dataset=/motion=/*.parquet     NAO angle store (pipeline.preprocess.store)
        skeleton/dataset=/motion=/*.parquet   resampled Kinect positions
        floors.parquet                 floor plane per recording
        tensors.npz (+ .json)          zero-padded recogniser input
        balanced.parquet, balance_frames.parquet, balance_recordings.parquet
    models/<dataset>/<method>/         model.pt or model.npz + model.json sidecar
    models/<dataset>/                  predictions.csv, best.json
    models/motion_library/<dataset>/   library.json, candidates.csv, one folder per motion
        <motion>/                      trajectory.parquet, naoqi.json, ros_trajectory.json,
                                       <motion>.motion (Webots)
    reports/                           index.html, report.md, figures/, metrics/, balance/,
                                       physics/, inputs/
    reports/metrics/                   runs.csv, summary.csv, per_class.csv, history.csv,
                                       experiments.csv, confusion.json (by_dataset/<name>/ too)
    reports/balance/                   balance_summary.csv, <dataset>_hip_ankle_roll.png,
                                       <dataset>_com_track.png
    reports/physics/                   physics_recordings.csv, physics_summary.csv
    <each output folder>/.kinect-nao.lock   held while a command writes there
    benchmarks/                        results.json, results.md, results/ (make bench)

The schemas are the column tuples of the tables whose writer and reader live in
different modules (the metric tables: ``pipeline.recognition`` writes them,
``pipeline.report.load`` reads them). This module imports nothing from the stages.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Protocol

# --------------------------------------------------------------------------- file names

LEDGER_FILE = "recordings.parquet"
ITEMS_FILE = "items.json"
MANIFEST_FILE = "manifest.csv"
#: The synthetic corpus: every generator parameter, beside its manifest.
GENERATOR_FILE = "generator.json"
#: Ground-truth foot contacts of a synthetic recording: ``<id>.contacts.csv`` beside ``<id>.csv``.
CONTACTS_SUFFIX = ".contacts.csv"
INGEST_CONFIG_FILE = "ingest_config.json"
#: The effective settings of a run, next to its outputs (``write_effective_config``).
CONFIG_FILE = "config.json"
ANGLES_DIR = "angles"
SKELETON_DIR = "skeleton"
FLOORS_FILE = "floors.parquet"
TENSORS_FILE = "tensors.npz"
RAW_TENSORS_FILE = "raw_tensors.npz"
BALANCED_FILE = "balanced.parquet"
BALANCE_FRAMES_FILE = "balance_frames.parquet"
BALANCE_RECORDINGS_FILE = "balance_recordings.parquet"
PREDICTIONS_FILE = "predictions.csv"
MODEL_SIDECAR_FILE = "model.json"
#: Model files of the recognisers: torch weights (CNNs) or plain arrays (the others).
TORCH_MODEL_FILE = "model.pt"
ARRAY_MODEL_FILE = "model.npz"
#: ``models/<dataset>/best.json``: the best evaluated method (``kinect-nao predict``'s default).
BEST_MODEL_FILE = "best.json"
MOTION_LIBRARY_DIR = "motion_library"
LIBRARY_FILE = "library.json"
CANDIDATES_FILE = "candidates.csv"
#: The exports of one library entry (folder ``<motion>/``; Webots: ``<motion>.motion``).
TRAJECTORY_FILE = "trajectory.parquet"
NAOQI_FILE = "naoqi.json"
ROS_TRAJECTORY_FILE = "ros_trajectory.json"
WEBOTS_SUFFIX = ".motion"
METRICS_DIR = "metrics"
BY_DATASET_DIR = "by_dataset"
RUNS_FILE = "runs.csv"
SUMMARY_FILE = "summary.csv"
PER_CLASS_FILE = "per_class.csv"
HISTORY_FILE = "history.csv"
EXPERIMENTS_FILE = "experiments.csv"
CONFUSION_FILE = "confusion.json"
#: The metric tables of one evaluation (merged over datasets by the train flow).
METRIC_TABLE_FILES: tuple[str, ...] = (RUNS_FILE, SUMMARY_FILE, PER_CLASS_FILE, HISTORY_FILE, EXPERIMENTS_FILE)
BALANCE_REPORT_DIR = "balance"
BALANCE_SUMMARY_FILE = "balance_summary.csv"
PHYSICS_REPORT_DIR = "physics"
PHYSICS_RECORDINGS_FILE = "physics_recordings.csv"
PHYSICS_SUMMARY_FILE = "physics_summary.csv"
REPORT_INPUTS_DIR = "inputs"
REPORT_FIGURES_DIR = "figures"
REPORT_HTML_FILE = "index.html"
REPORT_MARKDOWN_FILE = "report.md"
#: The report's figure of the library's stability table (``reports/figures/``).
LIBRARY_STABILITY_FIGURE = "library-stability.png"
#: Held in each output folder while a command writes there (``pipeline.locking``).
LOCK_FILE = ".kinect-nao.lock"
#: ``make bench``: the collected figures (``benchmarks/``) and each run's JSON (``benchmarks/results/``).
BENCH_RESULTS_FILE = "results.json"
BENCH_RESULTS_MARKDOWN_FILE = "results.md"
BENCH_RESULTS_DIR = "results"
BENCH_SCALE_FILE = "scale-10000.json"


class _PathSettings(Protocol):
    processed_dir: str
    models_dir: str
    reports_dir: str


class _HasPaths(Protocol):
    paths: _PathSettings


# --------------------------------------------------------------------------- folders


@dataclass(frozen=True)
class ProcessedLayout:
    """The artefacts of one processed dataset folder (``<processed>/<dataset>``)."""

    root: Path

    @property
    def ledger(self) -> Path:
        """``recordings.parquet``: one row per raw item (pipeline.ingest.ledger)."""
        return self.root / LEDGER_FILE

    @property
    def items(self) -> Path:
        """``items.json``: the raw items of the run."""
        return self.root / ITEMS_FILE

    @property
    def angles(self) -> Path:
        """``angles/``: the hive-partitioned NAO angle store."""
        return self.root / ANGLES_DIR

    @property
    def skeleton(self) -> Path:
        """``skeleton/``: resampled Kinect positions, partitioned like ``angles/``."""
        return self.root / SKELETON_DIR

    @property
    def floors(self) -> Path:
        """``floors.parquet``: the floor plane of each recording."""
        return self.root / FLOORS_FILE

    @property
    def tensors(self) -> Path:
        """``tensors.npz``: zero-padded recogniser input (sidecar ``tensors.json``)."""
        return self.root / TENSORS_FILE

    @property
    def raw_tensors(self) -> Path:
        """``raw_tensors.npz``: the tensors' raw material cache."""
        return self.root / RAW_TENSORS_FILE

    @property
    def balanced(self) -> Path:
        """``balanced.parquet``: balanced joint trajectories."""
        return self.root / BALANCED_FILE

    @property
    def balance_frames(self) -> Path:
        """``balance_frames.parquet``: per-frame balance report."""
        return self.root / BALANCE_FRAMES_FILE

    @property
    def balance_recordings(self) -> Path:
        """``balance_recordings.parquet``: per-recording balance summary."""
        return self.root / BALANCE_RECORDINGS_FILE

    @property
    def config(self) -> Path:
        """``config.json``: the effective settings of the preprocess run."""
        return self.root / CONFIG_FILE

    @property
    def ingest_config(self) -> Path:
        """``ingest_config.json``: the effective settings of ``kinect-nao ingest``."""
        return self.root / INGEST_CONFIG_FILE


@dataclass(frozen=True)
class MetricsLayout:
    """The metric tables of an evaluation (``reports/metrics`` or one ``by_dataset/<name>``)."""

    root: Path

    def table(self, name: str) -> Path:
        """One of :data:`METRIC_TABLE_FILES` (or ``confusion.json``) in this folder."""
        return self.root / name

    @property
    def runs(self) -> Path:
        """``runs.csv``: one row per (dataset, method, split, seed, ...)."""
        return self.root / RUNS_FILE

    @property
    def summary(self) -> Path:
        """``summary.csv``: mean and 95 % CI per metric."""
        return self.root / SUMMARY_FILE

    @property
    def per_class(self) -> Path:
        """``per_class.csv``: per-class precision, sensitivity, specificity, F1."""
        return self.root / PER_CLASS_FILE

    @property
    def history(self) -> Path:
        """``history.csv``: per-epoch training curves."""
        return self.root / HISTORY_FILE

    @property
    def experiments(self) -> Path:
        """``experiments.csv``: the Fig. 10 / Table VI experiments."""
        return self.root / EXPERIMENTS_FILE

    @property
    def confusion(self) -> Path:
        """``confusion.json``: summed confusion matrices."""
        return self.root / CONFUSION_FILE

    def by_dataset(self, dataset: str) -> MetricsLayout:
        """Return the per-dataset folder the train flow writes before merging."""
        return MetricsLayout(self.root / BY_DATASET_DIR / dataset)


@dataclass(frozen=True)
class ReportsLayout:
    """The report folder (``paths.reports_dir``)."""

    root: Path

    @property
    def metrics(self) -> MetricsLayout:
        """``metrics/``: the merged metric tables."""
        return MetricsLayout(self.root / METRICS_DIR)

    @property
    def balance_dir(self) -> Path:
        """``balance/``: balance figures and the merged summary."""
        return self.root / BALANCE_REPORT_DIR

    @property
    def balance_summary(self) -> Path:
        """``balance/balance_summary.csv``: per-motion balance figures."""
        return self.balance_dir / BALANCE_SUMMARY_FILE

    @property
    def physics_dir(self) -> Path:
        """``physics/``: the physics tables (``flows/physics.py``)."""
        return self.root / PHYSICS_REPORT_DIR

    @property
    def physics_recordings(self) -> Path:
        """``physics/physics_recordings.csv``: one row per recording and version."""
        return self.physics_dir / PHYSICS_RECORDINGS_FILE

    @property
    def physics_summary(self) -> Path:
        """``physics/physics_summary.csv``: per dataset, motion and version."""
        return self.physics_dir / PHYSICS_SUMMARY_FILE

    @property
    def inputs(self) -> Path:
        """``inputs/``: the combined ledger the report reads."""
        return self.root / REPORT_INPUTS_DIR

    @property
    def figures(self) -> Path:
        """``figures/``: the report's PNG figures."""
        return self.root / REPORT_FIGURES_DIR

    @property
    def html(self) -> Path:
        """``index.html``: the report page."""
        return self.root / REPORT_HTML_FILE

    @property
    def markdown(self) -> Path:
        """``report.md``: the report as Markdown."""
        return self.root / REPORT_MARKDOWN_FILE


def processed(settings: _HasPaths, dataset: str) -> ProcessedLayout:
    """``<paths.processed_dir>/<dataset>``."""
    return ProcessedLayout(Path(settings.paths.processed_dir) / dataset)


def models_dir(settings: _HasPaths, dataset: str) -> Path:
    """``<paths.models_dir>/<dataset>``: the final models (one folder per method) and predictions."""
    return Path(settings.paths.models_dir) / dataset


def predictions(models_root: str | Path) -> Path:
    """``predictions.csv`` in a dataset's models folder."""
    return Path(models_root) / PREDICTIONS_FILE


def library_dir(settings: _HasPaths, dataset: str) -> Path:
    """``<paths.models_dir>/motion_library/<dataset>``: the motion library of a dataset."""
    return Path(settings.paths.models_dir) / MOTION_LIBRARY_DIR / dataset


def reports(settings: _HasPaths) -> ReportsLayout:
    """``<paths.reports_dir>``."""
    return ReportsLayout(Path(settings.paths.reports_dir))


def contacts_sidecar(recording_csv: str | Path) -> Path:
    """``<id>.contacts.csv`` beside a synthetic recording's ``<id>.csv``."""
    p = Path(recording_csv)
    return p.with_name(f"{p.stem}{CONTACTS_SUFFIX}")


def webots_motion_file(folder: str) -> str:
    """``<folder>/<folder>.motion``: a library entry's Webots export, relative to the library."""
    return f"{folder}/{folder}{WEBOTS_SUFFIX}"


def balance_figure_files(dataset: str) -> tuple[str, str]:
    """Return the balance figures of a dataset in ``reports/balance/``: hip/ankle roll, CoM track."""
    return f"{dataset}_hip_ankle_roll.png", f"{dataset}_com_track.png"


# --------------------------------------------------------------------------- schemas

#: Headline metrics, in display order (columns of ``runs.csv``; ``metric`` values of ``summary.csv``).
METRIC_COLUMNS: tuple[str, ...] = (
    "accuracy",
    "precision_macro",
    "sensitivity_macro",
    "specificity_macro",
    "f1_macro",
)
#: ``runs.csv``: one row per (dataset, method, split, seed) (+ feature set and fold, appended
#: last so readers of the older columns keep working; ``latency_ms``: batch-1 predict time).
RUNS_COLUMNS: tuple[str, ...] = (
    "dataset", "method", "split", "seed", *METRIC_COLUMNS, "n_train", "n_val", "n_test", "fit_seconds",
    "feature_set", "fold", "latency_ms",
)  # fmt: skip
#: The ``runs.csv`` columns a reader needs (older files lack the counts).
RUNS_REQUIRED: tuple[str, ...] = RUNS_COLUMNS[: 4 + len(METRIC_COLUMNS)]
#: ``summary.csv``: mean and 95 % CI over the runs (seeds × folds), one row per metric.
SUMMARY_COLUMNS: tuple[str, ...] = (
    "dataset", "method", "split", "metric", "mean", "ci95_low", "ci95_high", "n_seeds",
    "feature_set", "n_runs",
)  # fmt: skip
#: The ``summary.csv`` columns a reader needs (the first eight; later ones were appended).
SUMMARY_REQUIRED: tuple[str, ...] = SUMMARY_COLUMNS[:8]
#: ``per_class.csv``.
PER_CLASS_COLUMNS: tuple[str, ...] = (
    "dataset", "method", "split", "seed", "class", "precision", "sensitivity", "specificity", "f1", "support",
    "feature_set", "fold",
)  # fmt: skip
#: ``history.csv``: the CNN's per-epoch curves (Fig. 8).
HISTORY_COLUMNS: tuple[str, ...] = (
    "dataset", "split", "seed", "epoch", "loss", "accuracy", "val_loss", "val_accuracy",
    "method", "feature_set", "fold",
)  # fmt: skip
#: The ``history.csv`` columns a reader needs.
HISTORY_REQUIRED: tuple[str, ...] = HISTORY_COLUMNS[:8]
#: ``experiments.csv``: the Fig. 10 / Table VI one-factor experiments.
EXPERIMENT_COLUMNS: tuple[str, ...] = (
    "dataset", "experiment", "value", "seed", "train_accuracy", "val_accuracy", "test_accuracy", "epochs_run",
)  # fmt: skip
#: The ``experiments.csv`` columns a reader needs.
EXPERIMENT_REQUIRED: tuple[str, ...] = EXPERIMENT_COLUMNS[:-1]
#: ``balance/balance_summary.csv``: per (dataset, motion) balance figures.
BALANCE_SUMMARY_COLUMNS: tuple[str, ...] = (
    "dataset", "motion", "n_recordings", "n_frames", "n_infeasible", "min_margin_before_m",
    "min_margin_after_m", "fraction_inside_before", "fraction_inside_after",
)  # fmt: skip
