"""Recognition tables: metrics vs the paper, training curves, experiments, optimisers, HMM grid.

Pure functions of :class:`~pipeline.report.load.ReportData` returning
:class:`~pipeline.report.tables.Table` objects of preformatted cells.
"""

from __future__ import annotations

from typing import Any

import pandas as pd

from pipeline.report.load import METRICS, ReportData
from pipeline.report.paper import (
    PAPER_ACCURACY_PCT,
    PAPER_FIG8_EPOCHS,
    PAPER_FIG8_FINAL,
    PAPER_LABEL,
    PAPER_METHOD_NAMES,
    PAPER_OPTIMISER_ACCURACY_PCT,
    PAPER_OPTIMISER_NAMES,
    method_key,
    optimiser_key,
)
from pipeline.report.tables import (
    METRIC_NAMES,
    MISSING,
    Cell,
    Table,
    dataset_label,
    fmt_ci,
    fmt_int,
    fmt_num,
    fmt_pct,
    group_sort_key,
    method_label,
    method_sort_key,
    slug,
    split_sort_key,
    synthetic_rows_note,
)

# --- recognition -----------------------------------------------------------------------------


def summary_metric_names(summary: pd.DataFrame) -> list[str]:
    """List the metrics of ``summary.csv``: the standard five first, then any others."""
    present = list(dict.fromkeys(summary["metric"].astype(str)))
    return [m for m in METRICS if m in present] + [m for m in present if m not in METRICS]


#: Role of each method in the tables (the peer baseline is the bar the own models must clear).
METHOD_ROLES = {"minirocket": "peer baseline", "cnn_plus": "own model", "cnn": "paper's CNN"}


def _recognition_row(g: pd.DataFrame, metrics: list[str], scale: float) -> list[Cell]:
    """Metric cells (mean [95 % CI]), seed and run counts of one method × feature set × split."""
    g = g.set_index("metric")
    cells: list[Cell] = []
    for m in metrics:
        if m in g.index:
            r = g.loc[m]
            r = r.iloc[0] if isinstance(r, pd.DataFrame) else r
            cells.append(fmt_ci(r["mean"], r["ci95_low"], r["ci95_high"], scale))
        else:
            cells.append(MISSING)
    counts = []
    for col in ("n_seeds", "n_runs"):
        if col not in g or not g[col].notna().any():
            counts.append(MISSING)
            continue
        n = g.loc["accuracy", col] if "accuracy" in g.index else g[col].min()
        counts.append(fmt_int(n.iloc[0] if isinstance(n, pd.Series) else n))
    return [*cells, *counts]


def recognition_table(data: ReportData, dataset: str) -> Table:
    """Metrics of one dataset per method × feature set × protocol (mean [95 % CI] over runs).

    The peer baseline (``minirocket``) is a row like the others, named as such; the last
    column quotes the paper's accuracy on its own dataset.

    Parameters
    ----------
    data : ReportData
    dataset : str
        A value of ``summary.csv``'s ``dataset`` column.
    """
    s = data.summary[data.summary["dataset"] == dataset]
    if "feature_set" not in s:
        s = s.assign(feature_set="paper14")
    scale = data.scales.get("summary", 100.0)
    metrics = summary_metric_names(data.summary)
    keys = sorted(
        set(zip(s["method"], s["feature_set"].astype(str), s["split"], strict=True)),
        key=lambda k: (split_sort_key(k[2]), k[1], method_sort_key(k[0])),
    )
    rows: list[list[Cell]] = []
    for method, fs, split in keys:
        g = s[(s["method"] == method) & (s["feature_set"].astype(str) == fs) & (s["split"] == split)]
        role = METHOD_ROLES.get(str(method))
        label = f"{method_label(method)} ({role})" if role else method_label(method)
        paper = PAPER_ACCURACY_PCT.get(method_key(method))
        rows.append([label, fs, str(split), *_recognition_row(g, metrics, scale),
                     fmt_num(paper, 1) if paper is not None else MISSING])  # fmt: skip
    columns = ["Method", "Feature set", "Split", *[f"{METRIC_NAMES.get(m, m)}, %" for m in metrics],
               "n_seeds", "runs", f"Accuracy, % — {PAPER_LABEL}"]  # fmt: skip
    quoted = ", ".join(f"{PAPER_METHOD_NAMES[k]} {fmt_num(v, 1)} %" for k, v in PAPER_ACCURACY_PCT.items())
    return Table(
        key=f"recognition-{slug(dataset)}",
        caption=f"Recognition metrics on {dataset_label(dataset, data.is_synthetic(dataset))} "
        "(test set; mean [95 % CI] over seeds)",
        columns=columns,
        rows=rows,
        note="The interval is over all runs (seeds × folds of the protocol). "
        f"Last column: the accuracy the paper reports on its own dataset with a random split "
        f"({PAPER_LABEL}: {quoted}); quoted, not measured here. minirocket is the peer baseline "
        "(aeon MiniRocket + ridge) every own model is compared with.",
    )


def training_final_table(data: ReportData) -> Table:
    """Final-epoch training/validation accuracy and loss per dataset and split (mean over seeds)."""
    h = data.history
    assert h is not None
    scale = data.scales.get("history", 100.0)
    group = ["dataset", "method", "split"] if "method" in h else ["dataset", "split"]
    last = h.sort_values("epoch").groupby([*group, "seed"]).tail(1)
    rows: list[list[Cell]] = []
    for key, g in sorted(last.groupby(group), key=lambda kv: group_sort_key(data, kv[0])):
        d = key[0]
        rows.append(
            [
                dataset_label(d, data.is_synthetic(d)),
                *[str(k) for k in key[1:]],
                fmt_int(len(g)),
                fmt_num(g["epoch"].mean(), 1),
                fmt_pct(g["accuracy"].mean(), scale),
                fmt_pct(g["val_accuracy"].mean(), scale),
                fmt_num(g["loss"].mean(), 4),
                fmt_num(g["val_loss"].mean(), 4),
            ]
        )
    pad = [""] * (len(group) - 1)
    rows.append(
        [
            f"{PAPER_LABEL}: own dataset, {PAPER_FIG8_EPOCHS} epochs",
            *pad,
            MISSING,
            str(PAPER_FIG8_EPOCHS),
            fmt_num(PAPER_FIG8_FINAL["accuracy"], 2),
            fmt_num(PAPER_FIG8_FINAL["val_accuracy"], 2),
            fmt_num(PAPER_FIG8_FINAL["loss"], 4),
            fmt_num(PAPER_FIG8_FINAL["val_loss"], 4),
        ]
    )
    return Table(
        key="training-final",
        caption="1D-CNN training curves: values at each seed's last epoch, mean over seeds"
        + synthetic_rows_note(data, last["dataset"].unique()),
        columns=[
            "Dataset",
            *[k.capitalize() for k in group[1:]],
            "seeds",
            "last epoch (mean)",
            "train accuracy, %",
            "val accuracy, %",
            "train loss",
            "val loss",
        ],
        rows=rows,
        note=f"Last row: Fig. 8 of the paper ({PAPER_LABEL}).",
    )


# --- experiments -----------------------------------------------------------------------------


def experiment_kind(name: str) -> str:
    """``"kernel_size"``, ``"pool_size"``, ``"learning_rate"``, ``"optimizer"`` or the name itself."""
    n = str(name).lower()
    if "kernel" in n:
        return "kernel_size"
    if "pool" in n:
        return "pool_size"
    if "learn" in n or n in ("lr", "learning-rate"):
        return "learning_rate"
    if "optim" in n:
        return "optimizer"
    return n


_EXPERIMENT_ORDER = {"kernel_size": 0, "pool_size": 1, "learning_rate": 2, "optimizer": 3}


def experiment_sort_key(name: str) -> tuple[int, str]:
    """Kernel size, pool size, learning rate, optimiser (the paper's order), then the rest."""
    return _EXPERIMENT_ORDER.get(experiment_kind(name), 9), str(name)


def experiment_means(exp: pd.DataFrame) -> pd.DataFrame:
    """Mean train/val/test accuracy and seed count per (dataset, experiment, value).

    A value the network could not take has empty accuracies (NaN means); the first
    ``error`` text of the file, where it has that column, is kept.
    """
    agg: dict[str, tuple[str, Any]] = {
        "n_seeds": ("seed", "nunique"),
        "train_accuracy": ("train_accuracy", "mean"),
        "val_accuracy": ("val_accuracy", "mean"),
        "test_accuracy": ("test_accuracy", "mean"),
    }
    if "error" in exp:
        exp = exp.assign(error=exp["error"].fillna("").astype(str))
        agg["error"] = ("error", lambda e: next((x for x in e if x), ""))
    return exp.groupby(["dataset", "experiment", "value"], sort=False).agg(**agg).reset_index()


def value_sort_key(v: str) -> tuple[int, float, str]:
    """Numbers first in numeric order, then text values alphabetically."""
    try:
        return 0, float(v), ""
    except ValueError:
        return 1, 0.0, v


def _experiment_rows(means: pd.DataFrame, scale: float) -> tuple[list[list[Cell]], bool]:
    has_error = "error" in means and bool((means["error"] != "").any())
    rows: list[list[Cell]] = []
    for exp, g in sorted(means.groupby("experiment"), key=lambda kv: experiment_sort_key(kv[0])):
        for _, r in sorted(g.iterrows(), key=lambda kv: value_sort_key(kv[1]["value"])):
            row: list[Cell] = [
                str(exp),
                str(r["value"]),
                fmt_int(r["n_seeds"]),
                fmt_pct(r["train_accuracy"], scale),
                fmt_pct(r["val_accuracy"], scale),
                fmt_pct(r["test_accuracy"], scale),
            ]
            if has_error:
                row.append(str(r["error"]))
            rows.append(row)
    return rows, has_error


_EXPERIMENT_COLUMNS = [
    "Experiment",
    "value",
    "seeds",
    "train accuracy, %",
    "val accuracy, %",
    "test accuracy, %",
]


def _experiment_kinds(data: ReportData, dataset: str) -> tuple[pd.DataFrame, pd.Series, float]:
    """Mean rows of ``dataset``'s experiments, the kind of each row and the accuracy scale."""
    assert data.experiments is not None
    scale = data.scales.get("experiments", 100.0)
    means = experiment_means(data.experiments[data.experiments["dataset"] == dataset])
    return means, means["experiment"].map(experiment_kind), scale


def _experiment_table(
    data: ReportData, dataset: str, means: pd.DataFrame, scale: float, key: str, what: str,
    detail: str, error_note: str = "",
) -> Table:
    """Tabulate ``means`` as "<what> on <dataset> (<detail>)", a ``note`` column where a value failed."""
    rows, has_error = _experiment_rows(means, scale)
    return Table(
        key=f"{key}-{slug(dataset)}",
        caption=f"{what} on {dataset_label(dataset, data.is_synthetic(dataset))} ({detail})",
        columns=_EXPERIMENT_COLUMNS + (["note"] if has_error else []),
        rows=rows,
        note=error_note if has_error else "",
    )  # fmt: skip


def experiments_table(data: ReportData, dataset: str) -> Table:
    """Fig. 10 analogue in numbers: 1D-CNN accuracy per kernel size, pool size, learning rate (and other CNN factors)."""
    means, kind, scale = _experiment_kinds(data, dataset)
    cnn = means[~kind.isin(["optimizer", "hmm_grid"])]
    return _experiment_table(data, dataset, cnn, scale, "experiments", "1D-CNN hyper-parameter experiments",
                             "mean over seeds", "Empty accuracies: the network could not be built with that value.")  # fmt: skip


def hmm_grid_table(data: ReportData, dataset: str) -> Table | None:
    """Tabulate the HMM baseline's states × symbols grid (Ajili et al.), or ``None`` if not run."""
    means, kind, scale = _experiment_kinds(data, dataset)
    grid = means[kind == "hmm_grid"]
    if grid.empty:
        return None
    return _experiment_table(data, dataset, grid, scale, "hmm-grid", "HMM states × symbols grid",
                             "value: states x symbols; mean over seeds")  # fmt: skip


def optimiser_table(data: ReportData, dataset: str) -> Table | None:
    """Table VI analogue: test accuracy per optimiser (mean over seeds) beside the paper's."""
    means, kind, scale = _experiment_kinds(data, dataset)
    opt = means[kind == "optimizer"]
    if opt.empty:
        return None
    rows: list[list[Cell]] = []
    for _, r in opt.sort_values("value").iterrows():
        key = optimiser_key(str(r["value"]))
        paper = PAPER_OPTIMISER_ACCURACY_PCT.get(key)
        rows.append(
            [
                PAPER_OPTIMISER_NAMES.get(key, str(r["value"])),
                fmt_int(r["n_seeds"]),
                fmt_pct(r["val_accuracy"], scale),
                fmt_pct(r["test_accuracy"], scale),
                fmt_num(paper, 2) if paper is not None else MISSING,
            ]
        )
    return Table(
        key=f"optimisers-{slug(dataset)}",
        caption=f"Optimisers (Table VI analogue) on {dataset_label(dataset, data.is_synthetic(dataset))}",
        columns=[
            "Optimiser",
            "seeds",
            "val accuracy, %",
            "test accuracy, %",
            f"accuracy, % — {PAPER_LABEL} (Table VI)",
        ],
        rows=rows,
    )


def paper_table() -> Table:
    """Tabulate the paper's reported accuracies (constants of :mod:`pipeline.report.paper`)."""
    rows: list[list[Cell]] = [
        [PAPER_METHOD_NAMES[k], fmt_num(v, 1)] for k, v in PAPER_ACCURACY_PCT.items()
    ]
    return Table(
        key="paper-reported",
        caption=f"Accuracy reported by the paper on its own dataset — {PAPER_LABEL}",
        columns=["Method (paper's name)", "accuracy, %"],
        rows=rows,
    )
