"""Report: the comparison report (``reports/index.html``, ``report.md``, ``figures/*.png``).

Every number is read from the stage outputs (metric files, ledger, balance summary,
motion library); the paper's own figures are constants in :mod:`pipeline.report.paper`,
labelled "paper (reported)". See ``docs/REPORT.md``.
"""

from pipeline.report.artifacts import report_tables_for_artifacts
from pipeline.report.load import ReportData, load_report_data
from pipeline.report.render import build_report, write_report

__all__ = [
    "ReportData",
    "build_report",
    "check_report_in_browser",
    "load_report_data",
    "report_tables_for_artifacts",
    "write_report",
]


def __getattr__(name: str) -> object:
    # Lazy, so ``python -m pipeline.report.check`` does not import the module twice.
    if name == "check_report_in_browser":
        from pipeline.report.check import check_report_in_browser

        return check_report_in_browser
    raise AttributeError(f"module 'pipeline.report' has no attribute {name!r}")
