"""The sections of the report, built from :class:`~pipeline.report.load.ReportData`.

Each ``*_section(data, figures_dir)`` returns a :class:`~pipeline.report.document.Section`
and writes its figures into ``figures_dir``. A section whose input does not exist says
"Not run in this configuration" and names the missing file instead of failing. Every
section ends with a "Source" note naming the files (and their SHA-256) its numbers come from.
"""

from __future__ import annotations

import os
from collections.abc import Iterable
from pathlib import Path
from typing import TYPE_CHECKING

from pipeline import layout
from pipeline.atomic import write_bytes_atomic
from pipeline.report import figures as figs
from pipeline.report import tables as tb
from pipeline.report import tables_recognition as tr
from pipeline.report import tables_stages as ts
from pipeline.report.document import Block, FigureRef, Heading, Paragraph, Section
from pipeline.report.load import SYNTHETIC_LABEL, ReportData, is_synthetic_name, sha256_of
from pipeline.report.paper import PAPER_CITATION, PAPER_LABEL
from pipeline.report.physics import physics_blocks

if TYPE_CHECKING:
    from matplotlib.figure import Figure

NOT_RUN = "Not run in this configuration"


def display_path(data: ReportData, path: Path) -> str:
    """``path`` relative to the project folder (the reports folder's parent), POSIX style."""
    root = data.reports_dir.resolve().parent
    try:
        return Path(os.path.relpath(path.resolve(), root)).as_posix()
    except ValueError:  # another drive (Windows)
        return path.as_posix()


def source_note(data: ReportData, *keys: str) -> Paragraph:
    """Return a "Source:" paragraph naming the input files of ``keys`` (with a short SHA-256 or "absent")."""
    parts = []
    for k in keys:
        p = data.sources[k]
        if p.is_file():
            parts.append(f"`{display_path(data, p)}` (sha256 {sha256_of(p)[:12]})")
        else:
            parts.append(f"`{display_path(data, p)}` (absent)")
    return Paragraph("Source: " + "; ".join(parts) + ".", kind="source")


def not_run(data: ReportData, key: str, what: str = "") -> Paragraph:
    """Return the "not run in this configuration" paragraph for a missing input."""
    lead = f"{what}: " if what else ""
    return Paragraph(
        f"{lead}{NOT_RUN} (`{display_path(data, data.sources[key])}` not found).", kind="not-run"
    )


def _label(data: ReportData, dataset: str) -> str:
    return tb.dataset_label(dataset, data.is_synthetic(dataset))


def _figure(fig_dir: Path, name: str, fig: Figure, caption: str) -> FigureRef:
    figs.save_figure(fig, fig_dir / name)
    return FigureRef(src=f"{layout.REPORT_FIGURES_DIR}/{name}", caption=caption)


def _not_run_section(sec: Section, data: ReportData, key: str, what: str) -> Section:
    """``sec`` with only the "not run" paragraph of its missing input ``key`` and its source note."""
    sec.blocks += [not_run(data, key, what), source_note(data, key)]
    return sec


def _finished(sec: Section, blocks: list[Block], data: ReportData, *keys: str) -> Section:
    """``sec`` holding ``blocks`` and then the source note of its inputs ``keys``."""
    blocks.append(source_note(data, *keys))
    sec.blocks = blocks
    return sec


def _sorted_datasets(data: ReportData, names: Iterable[str]) -> list[str]:
    return sorted(set(names), key=lambda d: (data.is_synthetic(d), d))


# --- (1) dataset -----------------------------------------------------------------------------


def dataset_section(data: ReportData, fig_dir: Path) -> Section:
    """(1) The ledger: recordings per dataset/status, quarantine reasons, lengths, classes."""
    sec = Section("dataset", "Dataset summary")
    if data.ledger is None:
        return _not_run_section(sec, data, "ledger", "Ledger")
    ledger = data.ledger
    blocks: list[Block] = [
        Paragraph("Every raw file has one ledger row: processed, or quarantined with its reason."),
        ts.status_table(data),
    ]
    qt = ts.quarantine_table(data)
    blocks.append(qt if qt is not None else Paragraph("No recording was quarantined."))
    lt = ts.length_table(data)
    if lt is None:
        blocks.append(
            Paragraph(
                "The ledger has no `n_frames` / `duration_s` columns (preprocessing not run)."
            )
        )
    else:
        blocks.append(lt)
        processed = ledger[ledger["status"] == "processed"]
        for d in _sorted_datasets(data, processed["dataset"]):
            title = f"Recording lengths — {_label(data, d)}"
            fig = figs.length_distribution_figure(processed[processed["dataset"] == d], title)
            blocks.append(_figure(fig_dir, f"lengths-{tb.slug(d)}.png", fig, title))
    blocks.append(ts.class_counts_table(data))
    return _finished(sec, blocks, data, "ledger")


# --- (2) recognition -------------------------------------------------------------------------


def recognition_section(data: ReportData, fig_dir: Path) -> Section:
    """(2) Metrics per dataset, method and split, side by side with the paper's accuracy."""
    sec = Section("recognition", "Motion recognition: 1D-CNN vs MLP and HMM")
    scale = data.scales.get("summary", 100.0)
    blocks: list[Block] = [
        Paragraph(
            "Test-set metrics, mean [95 % confidence interval] over the evaluation seeds, in percent. "
            f"The paper's numbers are constants quoted from {PAPER_CITATION}; they are marked "
            f'"{PAPER_LABEL}", were measured on the authors\' own dataset, and are not reproduced here.'
        ),
        tr.paper_table(),
    ]
    for d in _sorted_datasets(data, data.summary["dataset"]):
        blocks.append(Heading(f"Dataset {_label(data, d)}"))
        blocks.append(tr.recognition_table(data, d))
        title = f"Test accuracy — {_label(data, d)}"
        fig = figs.recognition_figure(data.summary[data.summary["dataset"] == d], scale, title)
        blocks.append(
            _figure(
                fig_dir,
                f"recognition-{tb.slug(d)}.png",
                fig,
                f"{title} (bars: mean, whiskers: 95 % CI; hatched: {PAPER_LABEL})",
            )
        )
    keys = ["summary"] + (["runs"] if data.runs is not None else [])
    return _finished(sec, blocks, data, *keys)


# --- (3) training curves ---------------------------------------------------------------------


def training_section(data: ReportData, fig_dir: Path) -> Section:
    """(3) Fig. 8 analogue: 1D-CNN accuracy and loss per epoch, mean over seeds, per split."""
    sec = Section("training", "1D-CNN training curves (Fig. 8 analogue)")
    if data.history is None:
        return _not_run_section(sec, data, "history", "Training curves")
    h = data.history
    scale = data.scales.get("history", 100.0)
    group = ["dataset", "method", "split"] if "method" in h else ["dataset", "split"]
    blocks: list[Block] = [tr.training_final_table(data)]
    for key, g in sorted(h.groupby(group), key=lambda kv: tb.group_sort_key(data, kv[0])):
        d = key[0]
        what = ", ".join(f"{k} {v}" for k, v in zip(group[1:], key[1:], strict=True))
        title = f"Training curves — {_label(data, d)}, {what} (mean ± SD over {g['seed'].nunique()} seeds)"
        fig = figs.training_curves_figure(g, scale, title)
        name = "training-" + "-".join(tb.slug(str(k)) for k in key) + ".png"
        blocks.append(_figure(fig_dir, name, fig, title))
    return _finished(sec, blocks, data, "history")


# --- (4) confusion matrices ------------------------------------------------------------------


def confusion_section(data: ReportData, fig_dir: Path) -> Section:
    """(4) Row-normalised confusion matrices per dataset, method and split."""
    sec = Section("confusion", "Confusion matrices")
    if not data.confusion:
        return _not_run_section(sec, data, "confusion", "Confusion matrices")
    blocks: list[Block] = [
        Paragraph(
            "Rows are the true classes, normalised to sum to 1; matrices of the seeds are summed first."
        )
    ]
    for cm in sorted(
        data.confusion,
        key=lambda c: (
            data.is_synthetic(c.dataset),
            c.dataset,
            tb.method_sort_key(c.method),
            tb.split_sort_key(c.split),
        ),
    ):
        title = f"Confusion matrix — {_label(data, cm.dataset)}, {cm.method}, {cm.split} split"
        fig = figs.confusion_figure(cm, title)
        name = f"confusion-{tb.slug(cm.dataset)}-{tb.slug(cm.method)}-{tb.slug(cm.split)}.png"
        summed = f"; {cm.n_matrices} matrices of the file summed" if cm.n_matrices > 1 else ""
        blocks.append(_figure(fig_dir, name, fig, f"{title} (rows normalised{summed})"))
    return _finished(sec, blocks, data, "confusion")


# --- (5) experiments -------------------------------------------------------------------------


def experiments_section(data: ReportData, fig_dir: Path) -> Section:
    """(5) Fig. 10 (kernel, pool, learning rate) and Table VI (optimisers) analogues."""
    sec = Section("experiments", "Hyper-parameter experiments (Fig. 10 and Table VI analogues)")
    if data.experiments is None or data.experiments.empty:
        return _not_run_section(sec, data, "experiments", "Experiments")
    exp = data.experiments
    scale = data.scales.get("experiments", 100.0)
    blocks: list[Block] = []
    for d in _sorted_datasets(data, exp["dataset"]):
        blocks.append(Heading(f"Dataset {_label(data, d)}"))
        sub = exp[exp["dataset"] == d]
        title = f"1D-CNN accuracy vs hyper-parameters (Fig. 10 analogue) — {_label(data, d)}"
        fig = figs.experiments_figure(sub, scale, title)
        if fig is not None:
            blocks.append(
                _figure(
                    fig_dir,
                    f"experiments-{tb.slug(d)}.png",
                    fig,
                    title + f" (dashed: {PAPER_LABEL} best value)",
                )
            )
        et = tr.experiments_table(data, d)
        if et.rows:
            blocks.append(et)
        else:
            blocks.append(
                Paragraph(f"Kernel / pool / learning-rate experiments: {NOT_RUN}.", kind="not-run")
            )
        ot = tr.optimiser_table(data, d)
        blocks.append(
            ot
            if ot is not None
            else Paragraph(f"Optimiser experiment (Table VI): {NOT_RUN}.", kind="not-run")
        )
        ht = tr.hmm_grid_table(data, d)
        if ht is not None:
            blocks.append(ht)
    return _finished(sec, blocks, data, "experiments")


# --- (6) balance -----------------------------------------------------------------------------


def balance_section(data: ReportData, fig_dir: Path) -> Section:
    """(6) ABTN balance table and the robot stage's Fig. 5 / Fig. 6 analogues (copied PNGs)."""
    sec = Section("balance", "ABTN balance (Fig. 5 / Fig. 6 analogues)")
    if data.balance_summary is None and not data.balance_figures:
        return _not_run_section(sec, data, "balance_summary", "Balance")
    blocks: list[Block] = []
    if data.balance_summary is not None:
        blocks.append(ts.balance_table(data))
    else:
        blocks.append(not_run(data, "balance_summary", "Balance summary table"))
    datasets = (
        list(data.balance_summary["dataset"].unique()) if data.balance_summary is not None else []
    )
    only_synth = bool(datasets) and all(data.is_synthetic(d) for d in datasets)
    synthetic = sorted(data.synthetic_datasets | {d for d in datasets if data.is_synthetic(d)})
    for p in data.balance_figures:
        name = f"balance-{tb.slug(p.stem)}.png"
        write_bytes_atomic(fig_dir / name, p.read_bytes())
        synth = (
            only_synth
            or is_synthetic_name(p.stem)
            or any(p.stem == d or p.stem.startswith((f"{d}_", f"{d}-")) for d in synthetic)
        )
        caption = f"{p.name} (written by the robot stage)" + (
            f" — {SYNTHETIC_LABEL}" if synth else ""
        )
        blocks.append(FigureRef(src=f"{layout.REPORT_FIGURES_DIR}/{name}", caption=caption))
    if data.balance_rejected:
        blocks.append(
            Paragraph(
                "Skipped (not PNG files): "
                + ", ".join(f"`{n}`" for n in data.balance_rejected)
                + "."
            )
        )
    blocks.append(source_note(data, "balance_summary"))
    blocks.append(
        Paragraph(
            f"Figures: copied from `{display_path(data, data.sources['balance_dir'])}/*.png`.",
            kind="source",
        )
    )
    sec.blocks = blocks
    return sec


def balance_and_physics_section(data: ReportData, fig_dir: Path) -> Section:
    """(6) The balance section, then the physics check (falls, slip, lift) where it ran."""
    sec = balance_section(data, fig_dir)
    sec.blocks += physics_blocks(data, fig_dir)
    return sec


# --- (7) motion library ----------------------------------------------------------------------


def library_section(data: ReportData, fig_dir: Path) -> Section:
    """(7) The motion library: chosen exemplar per motion, scores, stability, fidelity, exports."""
    lib = data.library
    if lib is None:
        return _not_run_section(Section("library", "Motion library"), data, "library", "Motion library")
    d = str(lib.get("dataset", "?"))
    synth = bool(lib.get("synthetic")) or data.is_synthetic(d)
    sec = Section("library", f"Motion library — {tb.dataset_label(d, synth)}")
    sel = lib.get("selection") or {}
    weights = sel.get("weights") or {}
    wtext = (
        ", ".join(f"{k} {v}" for k, v in weights.items())
        if isinstance(weights, dict)
        else str(weights)
    )
    blocks: list[Block] = [
        Paragraph(
            f"Library version {lib.get('version', '?')}, created {lib.get('created_utc', '?')}, "
            f"{len(lib['entries'])} motions. Selection rule: {sel.get('rule', '?')}"
            + (f" (weights: {wtext})." if wtext else ".")
        )
    ]
    if not lib["entries"]:
        blocks.append(Paragraph("The library has no entries."))
    else:
        blocks += [ts.library_entries_table(data), ts.library_figures_table(data)]
        title = (
            f"Library: minimum CoM margin before / after balancing — {tb.dataset_label(d, synth)}"
        )
        blocks.append(
            _figure(
                fig_dir,
                layout.LIBRARY_STABILITY_FIGURE,
                figs.library_stability_figure(lib["entries"], title),
                title,
            )
        )
        blocks.append(ts.library_files_table(data))
    return _finished(sec, blocks, data, "library")


SECTION_BUILDERS = (
    dataset_section,
    recognition_section,
    training_section,
    confusion_section,
    experiments_section,
    balance_and_physics_section,
    library_section,
)


def build_sections(data: ReportData, fig_dir: Path) -> list[Section]:
    """All sections in order, writing their figures into ``fig_dir``."""
    fig_dir.mkdir(parents=True, exist_ok=True)
    return [build(data, fig_dir) for build in SECTION_BUILDERS]


def synthetic_banner(data: ReportData) -> Paragraph | None:
    """Return a warning paragraph when any dataset in the report is synthetic."""
    synth = [d for d in data.datasets() if data.is_synthetic(d)]
    if not synth:
        return None
    names = ", ".join(f"`{d}`" for d in synth)
    return Paragraph(
        f"{SYNTHETIC_LABEL}: results for {names} come from the generated synthetic corpus, "
        "not from real Kinect recordings; they test the pipeline, not the paper's claims.",
        kind="warning",
    )
