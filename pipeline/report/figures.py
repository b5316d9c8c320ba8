"""Report figures (matplotlib, Agg backend, object-oriented API: no pyplot state).

Each ``*_figure`` function is pure: it takes the loaded inputs and returns a
:class:`matplotlib.figure.Figure` (tests inspect its titles); :func:`save_figure`
writes it atomically as PNG. Titles carry "SYNTHETIC data" where the data are synthetic.
"""

from __future__ import annotations

import textwrap
from pathlib import Path

import numpy as np
import pandas as pd
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from pipeline.atomic import atomic_path
from pipeline.report.confusion import ConfusionMatrix
from pipeline.report.load import SYNTHETIC_LABEL
from pipeline.report.paper import (
    PAPER_ACCURACY_PCT,
    PAPER_BEST_HYPERPARAMETERS,
    PAPER_LABEL,
    method_key,
)
from pipeline.report.tables import method_sort_key, split_sort_key
from pipeline.report.tables_recognition import experiment_kind, experiment_means, value_sort_key

DPI = 100


def _new_figure(width: float, height: float) -> Figure:
    fig = Figure(figsize=(width, height), dpi=DPI, layout="constrained")
    FigureCanvasAgg(fig)
    return fig


def set_title(fig: Figure, title: str) -> None:
    """Set the figure's title, wrapped to the figure's width (about 11 characters per inch)."""
    width = max(20, int(fig.get_figwidth() * 11))
    keep = SYNTHETIC_LABEL.replace(" ", "\u00a0")  # never wrap inside the label
    fig.suptitle(textwrap.fill(title.replace(SYNTHETIC_LABEL, keep), width))


def title_of(fig: Figure) -> str:
    """Return the figure's title as one line (wrapping undone)."""
    return fig.get_suptitle().replace("\n", " ").replace("\u00a0", " ")


def save_figure(fig: Figure, path: str | Path) -> Path:
    """Write ``fig`` as a PNG to ``path`` atomically and return the path."""
    with atomic_path(path, suffix=".png") as tmp:
        fig.savefig(tmp, format="png", dpi=DPI)
    return Path(path)


def length_distribution_figure(processed: pd.DataFrame, title: str) -> Figure:
    """Histograms of ``n_frames`` and ``duration_s`` of one dataset's processed recordings.

    Parameters
    ----------
    processed : DataFrame
        Ledger rows (status "processed") with ``n_frames`` and/or ``duration_s``.
    title : str
        Figure title (includes the dataset label).
    """
    cols = [
        (c, u) for c, u in (("n_frames", "frames"), ("duration_s", "seconds")) if c in processed
    ]
    fig = _new_figure(4.2 * max(len(cols), 1), 3.2)
    axes = fig.subplots(1, max(len(cols), 1), squeeze=False)[0]
    for ax, (c, unit) in zip(axes, cols, strict=False):
        v = pd.to_numeric(processed[c], errors="coerce").dropna().to_numpy()
        if v.size:
            ax.hist(
                v,
                bins=min(30, max(5, int(np.sqrt(v.size)) + 1)),
                color="#4C72B0",
                edgecolor="white",
            )
        ax.set_xlabel(f"{c} ({unit})")
        ax.set_ylabel("recordings")
    set_title(fig, title)
    return fig


def recognition_figure(summary: pd.DataFrame, scale: float, title: str) -> Figure:
    """Test accuracy per method and split (mean with 95 % CI) beside the paper's reported values.

    Parameters
    ----------
    summary : DataFrame
        ``summary.csv`` rows of one dataset.
    scale : float
        Factor that turns the file's values into percent (100 for fractions).
    title : str
        Figure title.
    """
    acc = summary[summary["metric"] == "accuracy"]
    methods = sorted(set(acc["method"]), key=method_sort_key)
    splits = sorted(set(acc["split"]), key=split_sort_key)
    fig = _new_figure(6.4, 3.6)
    ax = fig.subplots()
    width = 0.8 / (len(splits) + 1)
    x = np.arange(len(methods))
    for i, sp in enumerate(splits):
        rows = [acc[(acc["method"] == m) & (acc["split"] == sp)] for m in methods]
        mean = np.array([r["mean"].iloc[0] * scale if len(r) else np.nan for r in rows])
        lo = np.array([r["ci95_low"].iloc[0] * scale if len(r) else np.nan for r in rows])
        hi = np.array([r["ci95_high"].iloc[0] * scale if len(r) else np.nan for r in rows])
        yerr = np.vstack([np.clip(mean - lo, 0, None), np.clip(hi - mean, 0, None)])
        ax.bar(x + i * width, mean, width, yerr=yerr, capsize=3, label=f"measured, {sp} split")
    paper = np.array([PAPER_ACCURACY_PCT.get(method_key(m), np.nan) for m in methods])
    ax.bar(x + len(splits) * width, paper, width, color="#BBBBBB", hatch="//", label=PAPER_LABEL)
    ax.set_xticks(x + width * len(splits) / 2, methods)
    ax.set_ylabel("accuracy, %")
    ax.set_ylim(0, 105)
    ax.legend(fontsize="small", loc="lower right")
    set_title(fig, title)
    return fig


def training_curves_figure(history: pd.DataFrame, scale: float, title: str) -> Figure:
    """Fig. 8 analogue: accuracy and loss per epoch, training and validation, mean ± SD over seeds.

    Parameters
    ----------
    history : DataFrame
        ``history.csv`` rows of one dataset and split (all seeds).
    scale : float
        Factor that turns accuracies into percent.
    title : str
        Figure title.
    """
    g = history.groupby("epoch")
    fig = _new_figure(9.0, 3.4)
    ax_acc, ax_loss = fig.subplots(1, 2)
    epochs = np.array(sorted(g.groups))
    for ax, cols, ylabel, mult in (
        (ax_acc, ("accuracy", "val_accuracy"), "accuracy, %", scale),
        (ax_loss, ("loss", "val_loss"), "loss", 1.0),
    ):
        for col, name in zip(cols, ("training", "validation"), strict=True):
            mean = g[col].mean().reindex(epochs).to_numpy() * mult
            sd = g[col].std(ddof=0).reindex(epochs).fillna(0).to_numpy() * mult
            ax.plot(epochs, mean, label=name)
            ax.fill_between(epochs, mean - sd, mean + sd, alpha=0.2)
        ax.set_xlabel("epoch")
        ax.set_ylabel(ylabel)
        ax.legend(fontsize="small")
    ax_acc.set_title("(a) model accuracy")
    ax_loss.set_title("(b) model loss")
    set_title(fig, title)
    return fig


def confusion_figure(cm: ConfusionMatrix, title: str) -> Figure:
    """Row-normalised confusion matrix (true class × predicted class)."""
    n = len(cm.classes)
    side = min(max(3.5, 0.5 * n + 2.0), 12.0)
    fig = _new_figure(side + 1.0, side)
    ax = fig.subplots()
    norm = cm.row_normalised()
    im = ax.imshow(norm, vmin=0.0, vmax=1.0, cmap="Blues")
    ax.set_xticks(range(n), cm.classes, rotation=60, ha="right", fontsize="small")
    ax.set_yticks(range(n), cm.classes, fontsize="small")
    ax.set_xlabel("predicted class")
    ax.set_ylabel("true class")
    if n <= 15:
        for i in range(n):
            for j in range(n):
                ax.text(
                    j,
                    i,
                    f"{norm[i, j]:.2f}",
                    ha="center",
                    va="center",
                    fontsize=7,
                    color="white" if norm[i, j] > 0.5 else "black",
                )
    fig.colorbar(im, ax=ax, fraction=0.046, label="share of the true class")
    set_title(fig, title)
    return fig


_EXPERIMENT_AXES = (
    ("kernel_size", "(a) kernel size", False),
    ("pool_size", "(b) pool size", False),
    ("learning_rate", "(c) learning rate", True),
)


def experiments_figure(experiments: pd.DataFrame, scale: float, title: str) -> Figure | None:
    """Fig. 10 analogue: train / val / test accuracy against kernel size, pool size, learning rate.

    Parameters
    ----------
    experiments : DataFrame
        ``experiments.csv`` rows of one dataset.
    scale : float
        Factor that turns accuracies into percent.
    title : str
        Figure title.

    Returns
    -------
    Figure or None
        ``None`` when none of the three numeric experiments was run.
    """
    means = experiment_means(experiments)
    means["kind"] = means["experiment"].map(experiment_kind)
    panels = [p for p in _EXPERIMENT_AXES if (means["kind"] == p[0]).any()]
    if not panels:
        return None
    fig = _new_figure(4.0 * len(panels), 3.4)
    axes = fig.subplots(1, len(panels), squeeze=False)[0]
    for ax, (kind, label, logx) in zip(axes, panels, strict=True):
        g = means[means["kind"] == kind]
        g = g.iloc[sorted(range(len(g)), key=lambda i: value_sort_key(g["value"].iloc[i]))]
        x = pd.to_numeric(g["value"], errors="coerce").to_numpy()
        for col, name in (
            ("train_accuracy", "training"),
            ("val_accuracy", "validation"),
            ("test_accuracy", "test"),
        ):
            ax.plot(x, g[col].to_numpy() * scale, marker="o", label=name)
        best = PAPER_BEST_HYPERPARAMETERS.get(kind)
        if best is not None:
            ax.axvline(best, color="grey", linestyle="--", linewidth=1, label=f"{PAPER_LABEL} best")
        if logx:
            ax.set_xscale("log")
        ax.set_xlabel(label)
        ax.set_ylabel("accuracy, %")
        ax.legend(fontsize="x-small")
    set_title(fig, title)
    return fig


def library_stability_figure(entries: list[dict], title: str) -> Figure:
    """Minimum CoM margin per library motion before and after ABTN balancing."""
    motions = [str(e.get("motion")) for e in entries]
    before = [float((e.get("stability") or {}).get("min_margin_before_m", np.nan)) for e in entries]
    after = [float((e.get("stability") or {}).get("min_margin_after_m", np.nan)) for e in entries]
    fig = _new_figure(max(5.0, 0.7 * len(motions) + 2.0), 3.4)
    ax = fig.subplots()
    x = np.arange(len(motions))
    ax.bar(x - 0.2, before, 0.4, label="before balancing", color="#C44E52")
    ax.bar(x + 0.2, after, 0.4, label="after balancing", color="#55A868")
    ax.axhline(0.0, color="black", linewidth=0.8)
    ax.set_xticks(x, motions, rotation=45, ha="right", fontsize="small")
    ax.set_ylabel("min CoM margin, m")
    ax.legend(fontsize="small")
    set_title(fig, title)
    return fig
