"""Prefect flow: the comparison report (``reports/index.html`` and ``reports/report.md``).

Every number comes from the files the other flows wrote (metric tables, ledger,
balance summary, library.json). The inputs are read once per run; the report's tables
are also published as Prefect markdown / table artifacts so they show in the Prefect UI
of a real server. Each task calls one function of ``pipeline.report``.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from prefect import flow, task

from flows.common import say
from pipeline import layout
from pipeline.config import Settings
from pipeline.report.inputs import combine_ledgers
from pipeline.report.load import ReportData

__all__ = ["combine_ledgers", "report_flow"]


@task(name="load-report-inputs")
def load_inputs_task(reports_dir: str, processed_dir: str, library_dir: str) -> ReportData:
    """Read every input of the report once (``pipeline.report.load.load_report_data``)."""
    from pipeline.report.load import load_report_data

    return load_report_data(reports_dir, processed_dir, library_dir)


@task(name="publish-artifacts")
def publish_artifacts(data: ReportData) -> int:
    """Publish the report's tables as Prefect artifacts; returns how many."""
    from prefect.artifacts import create_markdown_artifact, create_table_artifact

    from pipeline.report.artifacts import report_tables_for_artifacts

    n = 0
    for key, content in report_tables_for_artifacts(data):
        if isinstance(content, str):
            create_markdown_artifact(key=key, markdown=content)
        else:
            create_table_artifact(key=key, table=content)
        n += 1
    return n


@task(name="build-report")
def build_report_task(data: ReportData) -> dict[str, str]:
    """Write index.html, report.md and the figures (``pipeline.report.render.write_report``)."""
    from pipeline.report.render import write_report

    paths = write_report(data)
    return {k: str(v) for k, v in paths.items() if k != "figures"}


@flow(name="report", log_prints=False, validate_parameters=False)
def report_flow(settings: Settings, primary_dataset: str = "synthetic") -> dict[str, Any]:
    """Build the report: every dataset's ledger and metrics, ``primary_dataset``'s library."""
    reports = layout.reports(settings)
    processed = str(combine_ledgers(Path(settings.paths.processed_dir), reports.inputs))
    library = str(layout.library_dir(settings, primary_dataset))
    data = load_inputs_task(str(reports.root), processed, library)
    paths = build_report_task(data)
    n = publish_artifacts(data)
    say(f"[report] {paths['index_html']} and {paths['report_md']} ({n} Prefect artifacts)")
    return paths
