"""Read every input of the report into one :class:`ReportData`.

Inputs (docs/CONTRACTS.md):

* ``<reports>/metrics/summary.csv`` — **required**; the other metric files
  (``runs.csv``, ``history.csv``, ``experiments.csv``, ``confusion.json``) are optional.
* ``<processed>/recordings.parquet`` — the ledger (optional).
* ``<reports>/balance/balance_summary.csv`` and ``<reports>/balance/*.png`` (optional).
* ``<library>/library.json`` (optional).

A missing optional input is normal (its report section then says "not run in this
configuration"); a missing or malformed required input, or an optional input that
exists but breaks its contract, raises :class:`~pipeline.errors.DataContractError`
with the file and the reason.
"""

from __future__ import annotations

import hashlib
import json
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from pipeline import layout
from pipeline.errors import DataContractError
from pipeline.report.confusion import ConfusionMatrix, best_model_matrices, parse_confusion

#: Text that marks synthetic data wherever its results appear.
SYNTHETIC_LABEL = "SYNTHETIC data"

#: The metric names of ``summary.csv`` (``runs.csv`` column names) in display order, and
#: the shared table schemas: defined once, in the artefact catalogue (pipeline.layout).
METRICS: tuple[str, ...] = layout.METRIC_COLUMNS
SUMMARY_COLUMNS = layout.SUMMARY_REQUIRED
RUNS_COLUMNS = layout.RUNS_REQUIRED
HISTORY_COLUMNS = layout.HISTORY_REQUIRED
EXPERIMENTS_COLUMNS = layout.EXPERIMENT_REQUIRED
BALANCE_COLUMNS = layout.BALANCE_SUMMARY_COLUMNS
#: The ledger columns the report cannot do without (the others degrade gracefully).
LEDGER_REQUIRED = ("recording_id", "dataset", "status")

_PNG_MAGIC = b"\x89PNG\r\n\x1a\n"


@dataclass
class ReportData:
    """Everything the report shows, read from disk (see module docstring).

    ``summary`` is always present; the other tables are ``None`` (or empty lists)
    where the input does not exist. ``sources`` maps an input key (``"summary"``,
    ``"ledger"``, ...) to the file it was read from, for the per-section notes.
    ``scales`` maps ``"summary"``, ``"history"``, ``"experiments"`` to the factor
    (100 or 1) that turns the file's accuracies into percent.
    """

    reports_dir: Path
    processed_dir: Path
    library_dir: Path
    summary: pd.DataFrame
    runs: pd.DataFrame | None = None
    history: pd.DataFrame | None = None
    experiments: pd.DataFrame | None = None
    confusion: list[ConfusionMatrix] = field(default_factory=list)
    ledger: pd.DataFrame | None = None
    balance_summary: pd.DataFrame | None = None
    balance_figures: list[Path] = field(default_factory=list)
    balance_rejected: list[str] = field(default_factory=list)
    library: dict[str, Any] | None = None
    sources: dict[str, Path] = field(default_factory=dict)
    scales: dict[str, float] = field(default_factory=dict)
    synthetic_datasets: frozenset[str] = frozenset()

    def is_synthetic(self, dataset: str) -> bool:
        """Whether ``dataset`` is synthetic (named so, or ledger source ``synthetic``)."""
        return dataset in self.synthetic_datasets or is_synthetic_name(dataset)

    def datasets(self) -> list[str]:
        """Every dataset named by any input, sorted (real datasets first, then synthetic)."""
        names: set[str] = set(self.summary["dataset"])
        for df in (self.ledger, self.history, self.experiments, self.balance_summary):
            if df is not None and "dataset" in df:
                names.update(df["dataset"].astype(str))
        if self.library and self.library.get("dataset"):
            names.add(str(self.library["dataset"]))
        return sorted(names, key=lambda d: (self.is_synthetic(d), d))


def is_synthetic_name(dataset: str) -> bool:
    """Return ``True`` when a dataset's name says it is synthetic (``"synthetic"``, ``"synthetic-v2"``)."""
    return "synthetic" in str(dataset).lower()


def sha256_of(path: Path) -> str:
    """Hex SHA-256 of a file's bytes."""
    h = hashlib.sha256()
    with open(path, "rb") as fh:
        for chunk in iter(lambda: fh.read(1 << 20), b""):
            h.update(chunk)
    return h.hexdigest()


def _read_csv(
    path: Path, columns: tuple[str, ...], dtype: dict[str, Any] | None = None
) -> pd.DataFrame:
    """Read a CSV and check that it has ``columns``."""
    try:
        df = pd.read_csv(path, dtype=dtype, keep_default_na=True)
    except (pd.errors.ParserError, pd.errors.EmptyDataError, UnicodeDecodeError, OSError) as exc:
        raise DataContractError(f"{path}: cannot be read as CSV: {exc}") from None
    _require_columns(df, columns, path)
    return df


def _require_columns(df: pd.DataFrame, columns: tuple[str, ...], path: Path) -> None:
    missing = [c for c in columns if c not in df.columns]
    if missing:
        raise DataContractError(f"{path}: missing column(s) {', '.join(missing)}")


def _numeric(df: pd.DataFrame, columns: tuple[str, ...], path: Path) -> pd.DataFrame:
    """Convert ``columns`` to numbers; a non-numeric cell is a contract error."""
    out = df.copy()
    for c in columns:
        converted = pd.to_numeric(out[c], errors="coerce")
        bad = converted.isna() & out[c].notna()
        if bad.any():
            raise DataContractError(
                f"{path}: column {c!r} has non-numeric value {out.loc[bad, c].iloc[0]!r}"
            )
        out[c] = converted.astype(float)
    return out


def percent_scale(values: pd.Series | np.ndarray) -> float:
    """Factor that turns accuracies into percent: 100 for fractions (all ≤ 1), else 1.

    The contract does not fix the scale; the recognition stage writes fractions in
    [0, 1] (scikit-learn's convention). A file whose values exceed 1 is taken to be
    in percent already.
    """
    arr = np.asarray(values, dtype=float)
    arr = arr[np.isfinite(arr)]
    return 1.0 if arr.size and float(arr.max()) > 1.0 + 1e-9 else 100.0


def load_summary(path: Path) -> pd.DataFrame:
    """Read ``summary.csv`` (required). Raises DataContractError when absent, empty or malformed."""
    if not path.is_file():
        raise DataContractError(
            f"{path}: no recognition metrics ({layout.SUMMARY_FILE} not found); run training first"
        )
    df = _read_csv(
        path, SUMMARY_COLUMNS, dtype={"dataset": str, "method": str, "split": str, "metric": str}
    )
    if df.empty:
        raise DataContractError(f"{path}: no recognition metrics (the file has no rows)")
    df = _numeric(df, ("mean", "ci95_low", "ci95_high", "n_seeds"), path)
    if "feature_set" not in df:  # files written before feature sets
        df["feature_set"] = "paper14"
    df["feature_set"] = df["feature_set"].fillna("paper14").astype(str)
    return df


def load_history(path: Path) -> pd.DataFrame | None:
    """Read ``history.csv`` or return ``None`` when absent."""
    if not path.is_file():
        return None
    df = _read_csv(path, HISTORY_COLUMNS, dtype={"dataset": str, "split": str})
    return _numeric(df, ("seed", "epoch", "loss", "accuracy", "val_loss", "val_accuracy"), path)


def load_experiments(path: Path) -> pd.DataFrame | None:
    """Read ``experiments.csv`` (``value`` kept as text: it is a number or an optimiser name)."""
    if not path.is_file():
        return None
    df = _read_csv(
        path, EXPERIMENTS_COLUMNS, dtype={"dataset": str, "experiment": str, "value": str}
    )
    return _numeric(df, ("seed", "train_accuracy", "val_accuracy", "test_accuracy"), path)


def load_runs(path: Path) -> pd.DataFrame | None:
    """Read ``runs.csv`` or return ``None`` when absent (``feature_set`` filled for older files)."""
    if not path.is_file():
        return None
    df = _read_csv(path, RUNS_COLUMNS, dtype={"dataset": str, "method": str, "split": str})
    if "feature_set" not in df:
        df["feature_set"] = "paper14"
    return _numeric(df, ("seed", *METRICS), path)


def load_balance_summary(path: Path) -> pd.DataFrame | None:
    """Read ``balance_summary.csv`` or return ``None`` when absent."""
    if not path.is_file():
        return None
    df = _read_csv(path, BALANCE_COLUMNS, dtype={"dataset": str, "motion": str})
    return _numeric(df, BALANCE_COLUMNS[2:], path)


def load_ledger(path: Path) -> pd.DataFrame | None:
    """Read the ledger ``recordings.parquet`` or return ``None`` when absent."""
    if not path.is_file():
        return None
    try:
        df = pd.read_parquet(path)
    except Exception as exc:  # pyarrow raises several types for a broken file
        raise DataContractError(f"{path}: cannot be read as Parquet: {exc}") from None
    _require_columns(df, LEDGER_REQUIRED, path)
    df = df.copy()
    for c in ("dataset", "status", "recording_id"):
        df[c] = df[c].astype(str)
    return df


def is_png(path: Path) -> bool:
    """Whether ``path`` starts with the PNG signature."""
    try:
        with open(path, "rb") as fh:
            return fh.read(8) == _PNG_MAGIC
    except OSError:
        return False


def find_balance_figures(balance_dir: Path) -> tuple[list[Path], list[str]]:
    """Return the robot stage's PNGs in ``balance_dir``: (valid PNGs sorted by name, rejected names)."""
    if not balance_dir.is_dir():
        return [], []
    good: list[Path] = []
    bad: list[str] = []
    for p in sorted(balance_dir.glob("*.png")):
        if p.is_file() and is_png(p):
            good.append(p)
        else:
            bad.append(p.name)
    return good, bad


def load_library(path: Path) -> dict[str, Any] | None:
    """Read ``library.json`` or return ``None`` when absent."""
    if not path.is_file():
        return None
    try:
        lib = json.loads(path.read_text(encoding="utf-8"))
    except (json.JSONDecodeError, UnicodeDecodeError) as exc:
        raise DataContractError(f"{path}: not valid JSON: {exc}") from None
    if not isinstance(lib, dict) or not isinstance(lib.get("entries"), list):
        raise DataContractError(f"{path}: expected an object with an 'entries' list")
    for i, entry in enumerate(lib["entries"]):
        if not isinstance(entry, dict) or "motion" not in entry:
            raise DataContractError(f"{path}: entries[{i}] has no 'motion'")
    return lib


def load_confusion(path: Path, summary: pd.DataFrame) -> list[ConfusionMatrix]:
    """Read ``confusion.json`` or return ``[]`` when absent."""
    if not path.is_file():
        return []
    try:
        obj = json.loads(path.read_text(encoding="utf-8"))
    except (json.JSONDecodeError, UnicodeDecodeError) as exc:
        raise DataContractError(f"{path}: not valid JSON: {exc}") from None
    return best_model_matrices(parse_confusion(obj, summary, path), summary)


# --- everything -----------------------------------------------------------------------------


def input_paths(reports_dir: Path, processed_dir: Path, library_dir: Path) -> dict[str, Path]:
    """Where each input lives (key → path), whether or not it exists."""
    rep = layout.ReportsLayout(Path(reports_dir))
    return {
        "summary": rep.metrics.summary,
        "runs": rep.metrics.runs,
        "history": rep.metrics.history,
        "experiments": rep.metrics.experiments,
        "confusion": rep.metrics.confusion,
        "ledger": layout.ProcessedLayout(Path(processed_dir)).ledger,
        "balance_summary": rep.balance_summary,
        "balance_dir": rep.balance_dir,
        "library": Path(library_dir) / layout.LIBRARY_FILE,
    }


def synthetic_datasets_of(
    ledger: pd.DataFrame | None, library: dict[str, Any] | None, names: set[str]
) -> frozenset[str]:
    """Datasets to label synthetic: named so, ledger ``source == "synthetic"``, or a synthetic library."""
    out = {n for n in names if is_synthetic_name(n)}
    if ledger is not None and "source" in ledger:
        src = ledger["source"].astype(str).str.lower()
        out.update(ledger.loc[src.str.contains("synthetic"), "dataset"].astype(str))
    if library and library.get("synthetic") and library.get("dataset"):
        out.add(str(library["dataset"]))
    return frozenset(out)


def _percent_scales(
    summary: pd.DataFrame, history: pd.DataFrame | None, experiments: pd.DataFrame | None
) -> dict[str, float]:
    """Per table, the factor to percent (:func:`percent_scale`; 100 for an absent table)."""
    return {
        "summary": percent_scale(summary["mean"]),
        "history": percent_scale(history[["accuracy", "val_accuracy"]].to_numpy())
        if history is not None
        else 100.0,
        "experiments": percent_scale(
            experiments[["train_accuracy", "val_accuracy", "test_accuracy"]].to_numpy()
        )
        if experiments is not None
        else 100.0,
    }


def load_report_data(
    reports_dir: str | Path, processed_dir: str | Path, library_dir: str | Path
) -> ReportData:
    """Read every input of the report.

    Parameters
    ----------
    reports_dir : str or Path
        ``reports/`` (holds ``metrics/`` and ``balance/``).
    processed_dir : str or Path
        ``data/processed/`` (holds the ledger ``recordings.parquet``).
    library_dir : str or Path
        ``models/motion_library/`` (holds ``library.json``).

    Returns
    -------
    ReportData

    Raises
    ------
    DataContractError
        ``summary.csv`` is missing or empty, or an input breaks its contract.
    """
    reports_dir, processed_dir, library_dir = (
        Path(reports_dir),
        Path(processed_dir),
        Path(library_dir),
    )
    paths = input_paths(reports_dir, processed_dir, library_dir)
    summary = load_summary(paths["summary"])
    history = load_history(paths["history"])
    experiments = load_experiments(paths["experiments"])
    ledger = load_ledger(paths["ledger"])
    library = load_library(paths["library"])
    balance_figs, rejected = find_balance_figures(paths["balance_dir"])
    data = ReportData(
        reports_dir=reports_dir,
        processed_dir=processed_dir,
        library_dir=library_dir,
        summary=summary,
        runs=load_runs(paths["runs"]),
        history=history,
        experiments=experiments,
        confusion=load_confusion(paths["confusion"], summary),
        ledger=ledger,
        balance_summary=load_balance_summary(paths["balance_summary"]),
        balance_figures=balance_figs,
        balance_rejected=rejected,
        library=library,
        sources=paths,
    )
    data.scales = _percent_scales(summary, history, experiments)
    data.synthetic_datasets = synthetic_datasets_of(ledger, library, set(data.datasets()))
    return data
