"""Tables of the other stages: the ledger (dataset summary), ABTN balance, the motion library.

Pure functions of :class:`~pipeline.report.load.ReportData` returning
:class:`~pipeline.report.tables.Table` objects of preformatted cells.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from pipeline.report.load import ReportData
from pipeline.report.tables import (
    MISSING,
    Cell,
    Link,
    Table,
    dataset_label,
    fmt_int,
    fmt_num,
    fmt_pct,
    labeller,
    synthetic_rows_note,
)

# --- dataset (ledger) tables -----------------------------------------------------------------


def status_table(data: ReportData) -> Table:
    """Tabulate the recordings per dataset and status (every raw file has one ledger row)."""
    ledger = data.ledger
    assert ledger is not None
    counts = ledger.groupby(["dataset", "status"]).size().unstack(fill_value=0)
    statuses = [s for s in ("processed", "quarantined") if s in counts.columns]
    statuses += sorted(c for c in counts.columns if c not in statuses)
    lab = labeller(data)
    rows: list[list[Cell]] = []
    for d in sorted(counts.index, key=lambda d: (data.is_synthetic(d), d)):
        rows.append(
            [lab(d), *[fmt_int(counts.loc[d, s]) for s in statuses], fmt_int(counts.loc[d].sum())]
        )
    return Table(
        key="dataset-status",
        caption="Recordings per dataset and status" + synthetic_rows_note(data, counts.index),
        columns=["Dataset", *statuses, "total"],
        rows=rows,
    )


def quarantine_table(data: ReportData) -> Table | None:
    """Quarantined recordings per dataset and reason code, with an example reason."""
    ledger = data.ledger
    assert ledger is not None
    q = ledger[ledger["status"] == "quarantined"]
    if q.empty:
        return None
    code = q["reason_code"].astype(str) if "reason_code" in q else pd.Series("?", index=q.index)
    reason = q["reason"].astype(str) if "reason" in q else pd.Series("", index=q.index)
    frame = pd.DataFrame({"dataset": q["dataset"], "code": code, "reason": reason})
    lab = labeller(data)
    rows: list[list[Cell]] = []
    for (d, c), g in sorted(
        frame.groupby(["dataset", "code"]),
        key=lambda kv: (data.is_synthetic(kv[0][0]), kv[0][0], -len(kv[1]), kv[0][1]),
    ):
        rows.append([lab(d), c, fmt_int(len(g)), g["reason"].iloc[0]])
    return Table(
        key="quarantine-reasons",
        caption="Quarantined recordings by reason code"
        + synthetic_rows_note(data, frame["dataset"].unique()),
        columns=["Dataset", "reason_code", "count", "example reason"],
        rows=rows,
    )


def length_table(data: ReportData) -> Table | None:
    """Distribution of ``n_frames`` and ``duration_s`` of processed recordings per dataset."""
    ledger = data.ledger
    assert ledger is not None
    cols = [c for c in ("n_frames", "duration_s") if c in ledger]
    if not cols:
        return None
    p = ledger[ledger["status"] == "processed"]
    lab = labeller(data)
    rows: list[list[Cell]] = []
    for d, g in sorted(p.groupby("dataset"), key=lambda kv: (data.is_synthetic(kv[0]), kv[0])):
        row: list[Cell] = [lab(d), fmt_int(len(g))]
        for c in cols:
            v = pd.to_numeric(g[c], errors="coerce").dropna()
            lo, med, mean, hi = (
                (v.min(), v.median(), v.mean(), v.max()) if len(v) else (np.nan,) * 4
            )
            if c == "n_frames":
                row += [fmt_int(lo), fmt_num(med, 1), fmt_num(mean, 1), fmt_int(hi)]
            else:
                row += [fmt_num(x, 2) for x in (lo, med, mean, hi)]
        rows.append(row)
    columns = ["Dataset", "processed"]
    for c in cols:
        columns += [f"{c} min", f"{c} median", f"{c} mean", f"{c} max"]
    return Table(
        key="recording-lengths",
        caption="Lengths of processed recordings"
        + synthetic_rows_note(data, p["dataset"].unique()),
        columns=columns,
        rows=rows,
        note="n_frames: frames on the uniform resampled grid; duration_s: seconds.",
    )


def class_counts_table(data: ReportData) -> Table:
    """Tabulate the processed recordings per dataset and recognition class (``label``, else ``motion``)."""
    ledger = data.ledger
    assert ledger is not None
    col = "label" if "label" in ledger else "motion" if "motion" in ledger else None
    p = ledger[ledger["status"] == "processed"]
    classes = p[col].fillna("").astype(str) if col else pd.Series("", index=p.index)
    classes = classes.replace("", "(outside the label set)")
    frame = pd.DataFrame({"dataset": p["dataset"], "cls": classes})
    lab = labeller(data)
    rows: list[list[Cell]] = []
    for (d, c), g in sorted(
        frame.groupby(["dataset", "cls"]), key=lambda kv: (data.is_synthetic(kv[0][0]), kv[0])
    ):
        rows.append([lab(d), c, fmt_int(len(g))])
    return Table(
        key="class-counts",
        caption=f"Processed recordings per class (ledger column '{col}')"
        + synthetic_rows_note(data, frame["dataset"].unique()),
        columns=["Dataset", "class", "recordings"],
        rows=rows,
    )


# --- balance ---------------------------------------------------------------------------------


def balance_table(data: ReportData) -> Table:
    """ABTN balance per dataset and motion (``balance_summary.csv``)."""
    b = data.balance_summary
    assert b is not None
    rows: list[list[Cell]] = []
    for _, r in sorted(
        b.iterrows(),
        key=lambda kv: (data.is_synthetic(kv[1]["dataset"]), kv[1]["dataset"], kv[1]["motion"]),
    ):
        rows.append(
            [
                dataset_label(r["dataset"], data.is_synthetic(r["dataset"])),
                str(r["motion"]),
                fmt_int(r["n_recordings"]),
                fmt_int(r["n_frames"]),
                fmt_int(r["n_infeasible"]),
                fmt_num(r["min_margin_before_m"], 4),
                fmt_num(r["min_margin_after_m"], 4),
                fmt_pct(r["fraction_inside_before"], 100.0, 1),
                fmt_pct(r["fraction_inside_after"], 100.0, 1),
            ]
        )
    return Table(
        key="balance-summary",
        caption="ABTN balance: CoM margin to the support polygon before and after balancing"
        + synthetic_rows_note(data, b["dataset"].unique()),
        columns=[
            "Dataset",
            "motion",
            "recordings",
            "frames",
            "infeasible frames",
            "min margin before, m",
            "min margin after, m",
            "inside before, %",
            "inside after, %",
        ],
        rows=rows,
        note="Margin: signed distance of the ground-projected CoM to the support polygon edge "
        "(negative = outside). Inside: share of frames with the CoM inside the polygon.",
    )


# --- motion library --------------------------------------------------------------------------


def _get(d: Any, *keys: str) -> Any:
    for k in keys:
        if not isinstance(d, dict):
            return None
        d = d.get(k)
    return d


def _library_caption(data: ReportData, what: str) -> str:
    lib = data.library or {}
    d = str(lib.get("dataset", "?"))
    synth = bool(lib.get("synthetic")) or data.is_synthetic(d)
    return f"Motion library ({dataset_label(d, synth)}): {what}"


def library_entries_table(data: ReportData) -> Table:
    """One row per library entry: the chosen recording, its score breakdown and the reason."""
    lib = data.library
    assert lib is not None
    rows: list[list[Cell]] = []
    for e in lib["entries"]:
        rows.append(
            [
                str(e.get("motion")),
                str(e.get("recording_id", MISSING)),
                str(e.get("subject", MISSING)),
                fmt_int(e.get("n_frames")),
                fmt_num(e.get("duration_s"), 2),
                fmt_num(_get(e, "score", "total"), 3),
                fmt_num(_get(e, "score", "confidence"), 3),
                fmt_num(_get(e, "score", "typicality"), 3),
                fmt_num(_get(e, "score", "stability"), 3),
                str(e.get("reason", "")),
            ]
        )
    for u in lib.get("unavailable") or []:  # no candidate passed the physics check
        rows.append(
            [str(u.get("motion")), "not exported", *[MISSING] * 7, str(u.get("reason", ""))]
        )
    return Table(
        key="library-entries",
        caption=_library_caption(data, "chosen exemplar per motion and its score"),
        columns=[
            "Motion",
            "recording",
            "subject",
            "frames",
            "duration, s",
            "score",
            "confidence",
            "typicality",
            "stability",
            "reason",
        ],
        rows=rows,
    )


def library_figures_table(data: ReportData) -> Table:
    """Stability and fidelity figures of each library entry."""
    lib = data.library
    assert lib is not None
    rows: list[list[Cell]] = []
    for e in lib["entries"]:
        st, fi = e.get("stability") or {}, e.get("fidelity") or {}
        rows.append(
            [
                str(e.get("motion")),
                fmt_num(st.get("min_margin_before_m"), 4),
                fmt_num(st.get("min_margin_after_m"), 4),
                fmt_pct(st.get("fraction_inside_before"), 100.0, 1),
                fmt_pct(st.get("fraction_inside_after"), 100.0, 1),
                fmt_int(st.get("n_infeasible")),
                fmt_num(fi.get("wbf_before"), 3),
                fmt_num(fi.get("wbf_after"), 3),
                fmt_num(fi.get("llf_before"), 3),
                fmt_num(fi.get("llf_after"), 3),
                fmt_num(fi.get("mean_abs_change_rad"), 4),
            ]
        )
    return Table(
        key="library-stability",
        caption=_library_caption(data, "stability and fidelity before / after balancing"),
        columns=[
            "Motion",
            "min margin before, m",
            "min margin after, m",
            "inside before, %",
            "inside after, %",
            "infeasible frames",
            "WBF before",
            "WBF after",
            "LLF before",
            "LLF after",
            "mean |Δangle|, rad",
        ],
        rows=rows,
        note="WBF / LLF: whole-body and limb-level fidelity (reference/mapping.md §4).",
    )


def library_files_table(data: ReportData) -> Table:
    """Links to each entry's exported files (relative to ``index.html``; "(missing)" if absent)."""
    lib = data.library
    assert lib is not None
    kinds = ["parquet", "naoqi", "webots", "ros"]
    rows: list[list[Cell]] = []
    for e in lib["entries"]:
        files = e.get("files") or {}
        row: list[Cell] = [str(e.get("motion"))]
        for k in kinds:
            rel = files.get(k)
            if not rel:
                row.append(MISSING)
                continue
            target = data.library_dir / str(rel)
            href = (
                Path(os.path.relpath(target, data.reports_dir)).as_posix()
                if target.is_file()
                else None
            )
            row.append(Link(Path(str(rel)).name, href))
        rows.append(row)
    return Table(
        key="library-files",
        caption=_library_caption(data, "exported files"),
        columns=["Motion", "trajectory (Parquet)", "NAOqi JSON", "Webots .motion", "ROS JSON"],
        rows=rows,
    )
