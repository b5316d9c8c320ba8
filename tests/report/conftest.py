"""Fixtures of the report tests: contract-conforming inputs written into tmp folders."""

from __future__ import annotations

import pytest

from pipeline.report import build_report
from tests.report.contract_files import write_all


@pytest.fixture(scope="session")
def full_report(tmp_path_factory):
    """Every input (two datasets: ``kg10`` and ``synthetic``), and the report built from them."""
    root = tmp_path_factory.mktemp("full")
    written = write_all(root, seed=7)
    layout = written["layout"]
    paths = build_report(layout.reports, layout.processed, layout.library)
    md = paths["report_md"].read_text(encoding="utf-8")
    html = paths["index_html"].read_text(encoding="utf-8")
    return {"written": written, "layout": layout, "paths": paths, "md": md, "html": html}
