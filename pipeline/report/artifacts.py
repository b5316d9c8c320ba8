"""Tables for Prefect artifacts (the lead's report flow publishes them; no Prefect import here)."""

from __future__ import annotations

from pipeline.report import tables as tb
from pipeline.report import tables_recognition as tr
from pipeline.report import tables_stages as ts
from pipeline.report.load import ReportData

#: A value is Markdown (``str``: ``create_markdown_artifact``) or rows (``list[dict]``: ``create_table_artifact``).
ArtifactValue = str | list[dict[str, str]]


def report_tables_for_artifacts(data: ReportData) -> list[tuple[str, ArtifactValue]]:
    """Return the report's main tables as Prefect artifact payloads.

    Parameters
    ----------
    data : ReportData
        From :func:`pipeline.report.load.load_report_data`.

    Returns
    -------
    list of (key, value)
        ``key`` is lower-case letters, digits and dashes (a valid Prefect artifact key);
        ``value`` is a Markdown string or a list of row dicts. Always contains
        ``"recognition-summary"`` (rows) and ``"paper-reported"`` (Markdown); the ledger,
        training, experiments, balance and library entries appear when their inputs exist.
    """
    out: list[tuple[str, ArtifactValue]] = []
    rows: list[dict[str, str]] = []
    for d in sorted(set(data.summary["dataset"]), key=lambda d: (data.is_synthetic(d), d)):
        for rec in tr.recognition_table(data, d).to_records():
            rows.append({"Dataset": tb.dataset_label(d, data.is_synthetic(d)), **rec})
    out.append(("recognition-summary", rows))
    out.append(("paper-reported", tr.paper_table().to_markdown()))
    if data.ledger is not None:
        parts = [ts.status_table(data), ts.quarantine_table(data), ts.class_counts_table(data)]
        out.append(("dataset-summary", "\n".join(t.to_markdown() for t in parts if t is not None)))
    if data.history is not None:
        out.append(("training-curves", tr.training_final_table(data).to_markdown()))
    if data.experiments is not None and not data.experiments.empty:
        md = []
        for d in sorted(set(data.experiments["dataset"])):
            md.append(tr.experiments_table(data, d).to_markdown())
            ot = tr.optimiser_table(data, d)
            if ot is not None:
                md.append(ot.to_markdown())
            ht = tr.hmm_grid_table(data, d)
            if ht is not None:
                md.append(ht.to_markdown())
        out.append(("experiments", "\n".join(md)))
    if data.balance_summary is not None:
        out.append(("balance-summary", ts.balance_table(data).to_records()))
    if data.library is not None and data.library["entries"]:
        md = [
            ts.library_entries_table(data).to_markdown(),
            ts.library_figures_table(data).to_markdown(),
        ]
        out.append(("motion-library", "\n".join(md)))
    return out
