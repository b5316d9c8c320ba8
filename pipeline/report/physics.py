"""The report's physics section: falls, slip and lift of raw / ABTN / planned trajectories.

Reads ``<reports>/physics/physics_summary.csv`` (written by ``flows/physics.py``, one row
per dataset, motion and version) and builds a table and a figure per dataset. Synthetic
datasets are labelled in every caption and title.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
from matplotlib.figure import Figure

from pipeline import layout
from pipeline.report import figures as figs
from pipeline.report import tables as tb
from pipeline.report.document import Block, FigureRef, Heading, Paragraph
from pipeline.report.load import ReportData, sha256_of

#: The physics summary, relative to the reports folder.
SUMMARY_FILE = Path(layout.PHYSICS_REPORT_DIR) / layout.PHYSICS_SUMMARY_FILE
VERSION_LABELS = {"raw": "raw mapped", "abtn": "paper ABTN", "planned": "planned balance"}
VERSION_COLOURS = {"raw": "#C44E52", "abtn": "#DD8452", "planned": "#55A868"}


def physics_summary_path(data: ReportData) -> Path:
    """Where the physics summary of this report lives."""
    return layout.ReportsLayout(data.reports_dir).physics_summary


def read_physics_summary(path: Path) -> pd.DataFrame | None:
    """Read the physics summary table, or None when the flow has not run.

    Parameters
    ----------
    path : Path
        The summary CSV (:func:`physics_summary_path`).

    Returns
    -------
    DataFrame or None
        One row per dataset / motion / version, as written by the physics flow.
    """
    return pd.read_csv(path) if path.is_file() else None


def _run_columns(summary: pd.DataFrame) -> list[str]:
    runs = [c for c in summary.columns if c.startswith("fall_rate_") and c != "fall_rate_any"]
    return sorted(
        runs,
        key=lambda c: (
            c.endswith("robust"),
            float(c[11:]) if c[11:].replace(".", "").isdigit() else 0.0,
        ),
    )


def _run_label(col: str) -> str:
    tag = col.removeprefix("fall_rate_")
    return "fell, robust variant" if tag == "robust" else f"fell at {tag.removeprefix('k')} N·m/rad"


def physics_table(summary: pd.DataFrame, dataset: str, label: str) -> tb.Table:
    """Per motion and version of one dataset: fall rates per run, pass rate, slip, lift."""
    d = summary[summary["dataset"] == dataset]
    runs = _run_columns(d)
    rows: list[list[tb.Cell]] = []
    for _, r in d.iterrows():
        rows.append([
            str(r["motion"]), VERSION_LABELS.get(str(r["version"]), str(r["version"])),
            tb.fmt_int(r["n_recordings"]),
            *[tb.fmt_pct(r[c], 100.0, 0) for c in runs],
            tb.fmt_pct(r["pass_rate"], 100.0, 0),
            tb.fmt_num(r["slip_mm_median"], 1), tb.fmt_num(r["slip_mm_max"], 1),
            tb.fmt_pct(r["lift_unloaded_mean"], 100.0, 0), tb.fmt_int(r["n_lifting"]),
        ])  # fmt: skip
    return tb.Table(
        key=f"physics-{tb.slug(dataset)}",
        caption=f"Physics check per motion — {label}: share of recordings that fell, passed the verdict",
        columns=[
            "Motion",
            "version",
            "recordings",
            *[_run_label(c) for c in runs],
            "passed",
            "slip median, mm",
            "slip max, mm",
            "lifted foot unloaded",
            "recordings lifting",
        ],  # fmt: skip
        rows=rows,
        note="Fell: torso below 60 % of its pose's standing height or tilted > 45°. Passed: no fall and "
        "margins in every run, stance slip ≤ 20 mm, lifted foot unloaded on ≥ 50 % of its lifted "
        "frames. Lifted foot unloaded: mean over recordings that lift a foot; (all) = every motion.",
    )


def physics_figure(summary: pd.DataFrame, dataset: str, title: str) -> Figure:
    """Plot grouped bars per motion: share of recordings that fell in any run, per version.

    Parameters
    ----------
    summary : DataFrame
        The physics summary table (:func:`read_physics_summary`).
    dataset : str
        The dataset whose rows are plotted.
    title : str
        The figure title.

    Returns
    -------
    Figure
        One group of bars per motion, one bar per version (share in [0, 1]).
    """
    d = summary[(summary["dataset"] == dataset)]
    motions = list(dict.fromkeys(d["motion"]))
    versions = [v for v in VERSION_LABELS if v in set(d["version"])]
    fig = figs._new_figure(max(6.0, 0.8 * len(motions) + 2.0), 3.6)
    ax = fig.subplots()
    x = np.arange(len(motions))
    width = 0.8 / max(1, len(versions))
    for i, v in enumerate(versions):
        sub = d[d["version"] == v].set_index("motion").reindex(motions)
        ax.bar(x + (i - (len(versions) - 1) / 2) * width, 100 * sub["fall_rate_any"].to_numpy(),
               width, label=VERSION_LABELS[v], color=VERSION_COLOURS[v])  # fmt: skip
    ax.set_xticks(x, motions, rotation=45, ha="right", fontsize="small")
    ax.set_ylabel("recordings that fell, %")
    ax.set_ylim(0, 105)
    ax.legend(fontsize="small")
    figs.set_title(fig, title)
    return fig


def physics_blocks(data: ReportData, fig_dir: Path) -> list[Block]:
    """Build the physics check as blocks of the balance section (none when the flow has not run).

    Parameters
    ----------
    data : ReportData
        The report inputs (locates the summary table).
    fig_dir : Path
        Directory the figures are written to.

    Returns
    -------
    list of Block
        Text, table and figure blocks; empty when the physics flow has not run.
    """
    path = physics_summary_path(data)
    summary = read_physics_summary(path)
    if summary is None or summary.empty:
        return []
    blocks: list[Block] = [
        Heading("Physics check: raw vs paper ABTN vs planned balance"),
        Paragraph(
            "Each version of a recording is exported the library's way and played on a MuJoCo NAO "
            "built from the project's robot tables (docs/PHYSICS.md), from a settled stand, then "
            "held 1 s, at each servo stiffness and in a robust variant (less friction and damping, "
            "a servo delay). Simulation results, not robot measurements."
        ),
    ]
    for d in sorted(set(summary["dataset"]), key=lambda d: (data.is_synthetic(d), d)):
        label = tb.dataset_label(d, data.is_synthetic(d))
        blocks.append(physics_table(summary, d, label))
        title = f"Recordings that fell (any run) per motion — {label}"
        name = f"physics-{tb.slug(d)}.png"
        figs.save_figure(physics_figure(summary, d, title), fig_dir / name)
        blocks.append(FigureRef(src=f"{layout.REPORT_FIGURES_DIR}/{name}", caption=title))
    rel = f"reports/{SUMMARY_FILE.as_posix()}"
    blocks.append(Paragraph(f"Source: `{rel}` (sha256 {sha256_of(path)[:12]}).", kind="source"))
    return blocks
