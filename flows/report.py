"""Prefect flow: the comparison report (``reports/index.html`` and ``reports/report.md``).

Every number comes from the files the other flows wrote (metric tables, ledger,
balance summary, library.json). The report's tables are also published as Prefect
markdown / table artifacts so they show in the Prefect UI of a real server.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from prefect import flow, task

from flows.common import say
from flows.library import library_dir_for
from pipeline.config import Settings


def combine_ledgers(processed_root: Path, out_dir: Path) -> Path:
    """Concatenate every dataset's ledger (``<processed>/<dataset>/recordings.parquet``)
    into ``out_dir/recordings.parquet`` so the report's dataset summary covers them all.

    Returns ``out_dir`` (the folder the report reads the ledger from).
    """
    import pandas as pd

    from pipeline.atomic import write_with_atomic
    from pipeline.ingest.ledger import read_ledger

    ledgers = sorted(processed_root.glob("*/recordings.parquet"))
    out_dir.mkdir(parents=True, exist_ok=True)
    target = out_dir / "recordings.parquet"
    if not ledgers:
        target.unlink(missing_ok=True)
        return out_dir
    # name each ledger's rows after its processed dataset (``kg10``, not the adapter's
    # ``kinder-gator``) so the dataset summary lines up with the metric tables
    combined = pd.concat(
        [read_ledger(p).assign(dataset=p.parent.name) for p in ledgers], ignore_index=True
    )
    write_with_atomic(target, lambda tmp: combined.to_parquet(tmp, index=False), suffix=".parquet")
    return out_dir


@task(name="publish-artifacts")
def publish_artifacts(reports_dir: str, processed_dir: str, library_dir: str) -> int:
    """Publish the report's tables as Prefect artifacts; returns how many."""
    from prefect.artifacts import create_markdown_artifact, create_table_artifact

    from pipeline.report.artifacts import report_tables_for_artifacts
    from pipeline.report.load import load_report_data

    data = load_report_data(reports_dir, processed_dir, library_dir)
    n = 0
    for key, content in report_tables_for_artifacts(data):
        if isinstance(content, str):
            create_markdown_artifact(key=key, markdown=content)
        else:
            create_table_artifact(key=key, table=content)
        n += 1
    return n


@task(name="build-report")
def build_report_task(reports_dir: str, processed_dir: str, library_dir: str) -> dict[str, str]:
    """Write index.html, report.md and the figures; returns their paths."""
    from pipeline.report.render import build_report

    paths = build_report(reports_dir, processed_dir, library_dir)
    return {k: str(v) for k, v in paths.items() if k != "figures"}


@flow(name="report", log_prints=False, validate_parameters=False)
def report_flow(settings: Settings, primary_dataset: str = "synthetic") -> dict[str, Any]:
    """Build the report: every dataset's ledger and metrics, ``primary_dataset``'s library."""
    reports_dir = settings.paths.reports_dir
    processed = str(combine_ledgers(Path(settings.paths.processed_dir), Path(reports_dir) / "inputs"))
    library = str(library_dir_for(settings, primary_dataset))
    paths = build_report_task(reports_dir, processed, library)
    n = publish_artifacts(reports_dir, processed, library)
    say(f"[report] {paths['index_html']} and {paths['report_md']} ({n} Prefect artifacts)")
    return paths
