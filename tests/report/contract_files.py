"""Write report inputs that follow docs/CONTRACTS.md exactly, filled with seeded random numbers."""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

METHODS = ("cnn", "mlp", "hmm")
SPLITS = ("subject", "random")
METRICS = ("accuracy", "precision_macro", "sensitivity_macro", "specificity_macro", "f1_macro")
CLASSES = ("wave", "squat", "kick", "raise_arms")


@dataclass
class Layout:
    """Where the fixture puts each folder (the project layout inside ``root``)."""

    root: Path

    @property
    def reports(self) -> Path:
        return self.root / "reports"

    @property
    def metrics(self) -> Path:
        return self.reports / "metrics"

    @property
    def processed(self) -> Path:
        return self.root / "data" / "processed"

    @property
    def library(self) -> Path:
        return self.root / "models" / "motion_library"


def write_summary(
    layout: Layout, rng: np.random.Generator, datasets: tuple[str, ...]
) -> pd.DataFrame:
    rows = []
    for d in datasets:
        for m in METHODS:
            for s in SPLITS:
                for metric in METRICS:
                    mean = rng.uniform(0.5, 0.99)
                    rows.append(
                        {
                            "dataset": d,
                            "method": m,
                            "split": s,
                            "metric": metric,
                            "mean": mean,
                            "ci95_low": mean - rng.uniform(0.001, 0.05),
                            "ci95_high": mean + rng.uniform(0.001, 0.05),
                            "n_seeds": int(rng.integers(3, 8)),
                        }
                    )
    df = pd.DataFrame(rows)
    layout.metrics.mkdir(parents=True, exist_ok=True)
    df.to_csv(layout.metrics / "summary.csv", index=False)
    return df


def write_runs(layout: Layout, rng: np.random.Generator, datasets: tuple[str, ...]) -> None:
    rows = []
    for d in datasets:
        for m in METHODS:
            for s in SPLITS:
                for seed in range(3):
                    rows.append(
                        {"dataset": d, "method": m, "split": s, "seed": seed}
                        | {k: rng.uniform(0.5, 1) for k in METRICS}
                        | {
                            "n_train": 60,
                            "n_val": 20,
                            "n_test": 20,
                            "fit_seconds": rng.uniform(1, 9),
                        }
                    )
    pd.DataFrame(rows).to_csv(layout.metrics / "runs.csv", index=False)


def write_history(
    layout: Layout, rng: np.random.Generator, datasets: tuple[str, ...], epochs: int = 12
) -> pd.DataFrame:
    rows = []
    for d in datasets:
        for s in SPLITS:
            for seed in range(3):
                n = epochs - seed  # seeds stop at different epochs (early stopping)
                for e in range(1, n + 1):
                    rows.append(
                        {
                            "dataset": d,
                            "split": s,
                            "seed": seed,
                            "epoch": e,
                            "loss": 2.0 / e + rng.uniform(0, 0.1),
                            "accuracy": min(1.0, 0.3 + 0.05 * e + rng.uniform(0, 0.05)),
                            "val_loss": 2.2 / e + rng.uniform(0, 0.1),
                            "val_accuracy": min(1.0, 0.25 + 0.05 * e + rng.uniform(0, 0.05)),
                        }
                    )
    df = pd.DataFrame(rows)
    df.to_csv(layout.metrics / "history.csv", index=False)
    return df


def write_experiments(
    layout: Layout, rng: np.random.Generator, datasets: tuple[str, ...]
) -> pd.DataFrame:
    grid = {
        "kernel_size": ["3", "4", "5", "7"],
        "pool_size": ["2", "3", "4"],
        "learning_rate": ["1e-05", "0.0001", "0.001", "0.01"],
        "optimizer": ["adam", "adamax", "nadam", "rmsprop", "sgd"],
    }
    grid["hmm_grid"] = ["5x12", "10x12", "5x24"]
    rows = []
    for d in datasets:
        for exp, values in grid.items():
            for v in values:
                for seed in (0, 1):
                    rows.append(
                        {
                            "dataset": d,
                            "experiment": exp,
                            "value": v,
                            "seed": seed,
                            "train_accuracy": rng.uniform(0.7, 1),
                            "val_accuracy": rng.uniform(0.6, 1),
                            "test_accuracy": rng.uniform(0.6, 1),
                            "epochs_run": np.nan
                            if exp == "hmm_grid"
                            else int(rng.integers(10, 60)),
                        }
                    )
        for seed in (0, 1):  # a kernel too large for the input: empty accuracies and an error text
            rows.append(
                {
                    "dataset": d,
                    "experiment": "kernel_size",
                    "value": "200",
                    "seed": seed,
                    "train_accuracy": np.nan,
                    "val_accuracy": np.nan,
                    "test_accuracy": np.nan,
                    "epochs_run": np.nan,
                    "error": "kernel_size 200 exceeds the input length 120",
                }
            )
    df = pd.DataFrame(rows)
    df.to_csv(layout.metrics / "experiments.csv", index=False)
    return df


def write_confusion(layout: Layout, rng: np.random.Generator, datasets: tuple[str, ...]) -> dict:
    """The recognition stage's layout (pipeline.recognition.evaluation): per dataset, classes at
    the dataset level, per-seed ``runs`` and per (method, split) ``totals`` (CNN and HMM here)."""
    obj: dict = {}
    for d in datasets:
        runs, totals = [], []
        for method in ("cnn", "hmm"):
            for s in SPLITS:
                total = np.zeros((len(CLASSES), len(CLASSES)), dtype=int)
                for seed in range(2):
                    mat = rng.integers(0, 6, size=(len(CLASSES), len(CLASSES)))
                    total += mat
                    runs.append(
                        {"method": method, "split": s, "seed": seed, "matrix": mat.tolist()}
                    )
                totals.append({"method": method, "split": s, "matrix": total.tolist()})
        obj[d] = {
            "dataset": d,
            "classes": list(CLASSES),
            "rows": "true class",
            "columns": "predicted class",
            "runs": runs,
            "totals": totals,
        }
    (layout.metrics / "confusion.json").write_text(json.dumps(obj))
    return obj


def write_ledger(
    layout: Layout, rng: np.random.Generator, datasets: tuple[str, ...], source_of=None
) -> pd.DataFrame:
    rows = []
    codes = [
        ("too_short", "only 4 frames (< 15)"),
        ("non_numeric", "row 7: non-numeric value 'x'"),
        ("missing_file", "file not found"),
    ]
    for d in datasets:
        n = int(rng.integers(15, 30))
        for i in range(n):
            quarantined = i % 5 == 4
            code, reason = codes[i % 3] if quarantined else ("", "")
            rows.append(
                {
                    "recording_id": f"{d}-{i:03d}",
                    "dataset": d,
                    "subject": f"s{i % 4}",
                    "motion": CLASSES[i % len(CLASSES)],
                    "label": CLASSES[i % len(CLASSES)] if i % 7 else "",
                    "repetition": i // 4,
                    "source": source_of(d)
                    if source_of
                    else ("synthetic" if d == "synthetic" else "canonical"),
                    "source_path": f"{d}/{i:03d}.csv",
                    "source_sha256": f"{i:064x}",
                    "kinect_version": 2,
                    "status": "quarantined" if quarantined else "processed",
                    "reason_code": code,
                    "reason": reason,
                    "n_frames_raw": int(rng.integers(30, 200)),
                    "n_duplicates_dropped": 0,
                    "n_inferred_samples": 0,
                    "inferred_fraction": 0.0,
                    "n_frames": float("nan") if quarantined else int(rng.integers(30, 200)),
                    "duration_s": float("nan") if quarantined else float(rng.uniform(1, 6)),
                    "max_gap_s": 0.0,
                    "n_long_gaps": 0,
                }
            )
    df = pd.DataFrame(rows)
    layout.processed.mkdir(parents=True, exist_ok=True)
    df.to_parquet(layout.processed / "recordings.parquet", index=False)
    return df


def _png(path: Path, text: str) -> None:
    fig = Figure(figsize=(3, 2), dpi=50)
    FigureCanvasAgg(fig)
    ax = fig.subplots()
    ax.plot([0, 1, 2], [0, 1, 0])
    ax.set_title(text)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, format="png")


def write_balance(
    layout: Layout, rng: np.random.Generator, datasets: tuple[str, ...]
) -> pd.DataFrame:
    rows = []
    for d in datasets:
        for m in CLASSES:
            rows.append(
                {
                    "dataset": d,
                    "motion": m,
                    "n_recordings": int(rng.integers(1, 9)),
                    "n_frames": int(rng.integers(100, 2000)),
                    "n_infeasible": int(rng.integers(0, 10)),
                    "min_margin_before_m": rng.uniform(-0.05, 0.02),
                    "min_margin_after_m": rng.uniform(0.0, 0.03),
                    "fraction_inside_before": rng.uniform(0.5, 1),
                    "fraction_inside_after": rng.uniform(0.9, 1),
                }
            )
    df = pd.DataFrame(rows)
    bal = layout.reports / "balance"
    bal.mkdir(parents=True, exist_ok=True)
    df.to_csv(bal / "balance_summary.csv", index=False)
    for d in datasets:  # the robot stage's names (flows/balance.py)
        _png(bal / f"{d}_hip_ankle_roll.png", f"{d}: hip/ankle roll")
        _png(bal / f"{d}_com_track.png", f"{d}: CoM track")
    (bal / "broken.png").write_bytes(b"not a png at all")
    return df


def write_library(layout: Layout, rng: np.random.Generator, dataset: str, synthetic: bool) -> dict:
    entries = []
    for i, m in enumerate(CLASSES[:3]):
        files = {
            "parquet": f"{m}/trajectory.parquet",
            "naoqi": f"{m}/naoqi.json",
            "webots": f"{m}/{m}.motion",
            "ros": f"{m}/ros_trajectory.json",
        }
        for k, rel in files.items():
            if not (i == 2 and k == "ros"):  # one export missing on disk
                p = layout.library / rel
                p.parent.mkdir(parents=True, exist_ok=True)
                p.write_text("{}")
        entries.append(
            {
                "motion": m,
                "recording_id": f"{dataset}-{i:03d}",
                "subject": f"s{i}",
                "n_frames": int(rng.integers(50, 150)),
                "duration_s": float(rng.uniform(1, 5)),
                "score": {
                    k: float(rng.uniform(0, 1))
                    for k in ("total", "confidence", "typicality", "stability")
                },
                "reason": f"highest total score among {int(rng.integers(3, 9))} candidates",
                "stability": {
                    "min_margin_before_m": float(rng.uniform(-0.04, 0.01)),
                    "min_margin_after_m": float(rng.uniform(0.001, 0.03)),
                    "fraction_inside_before": float(rng.uniform(0.5, 1)),
                    "fraction_inside_after": 1.0,
                    "n_infeasible": int(rng.integers(0, 4)),
                },
                "fidelity": {
                    k: float(rng.uniform(0, 1))
                    for k in ("wbf_before", "wbf_after", "llf_before", "llf_after")
                }
                | {"mean_abs_change_rad": float(rng.uniform(0, 0.2))},
                "files": files,
            }
        )
    lib = {
        "version": 1,
        "dataset": dataset,
        "synthetic": synthetic,
        "created_utc": "2024-01-01T00:00:00Z",
        "selection": {
            "weights": {"confidence": 0.4, "typicality": 0.3, "stability": 0.3},
            "rule": "max weighted score",
        },
        "entries": entries,
    }
    layout.library.mkdir(parents=True, exist_ok=True)
    (layout.library / "library.json").write_text(json.dumps(lib))
    return lib


def write_all(root: Path, seed: int = 0, datasets: tuple[str, ...] = ("kg10", "synthetic")) -> dict:
    """Every input of the report; returns the written frames/objects by name."""
    rng = np.random.default_rng(seed)
    layout = Layout(root)
    out = {"layout": layout, "summary": write_summary(layout, rng, datasets)}
    write_runs(layout, rng, datasets)
    out["history"] = write_history(layout, rng, datasets)
    out["experiments"] = write_experiments(layout, rng, datasets)
    out["confusion"] = write_confusion(layout, rng, datasets)
    out["ledger"] = write_ledger(layout, rng, datasets)
    out["balance"] = write_balance(layout, rng, datasets)
    out["library"] = write_library(layout, rng, datasets[-1], synthetic=datasets[-1] == "synthetic")
    return out
