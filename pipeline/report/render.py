"""Render the report sections as ``report.md`` and ``index.html`` and write them.

:func:`build_report` is the stage's entry point: read the inputs, build the sections
(writing ``figures/*.png``), render both documents from the same sections and write
them atomically. Both documents come from the Jinja2 templates in ``templates/``: the
Markdown from ``report.md.j2`` and ``table.md.j2`` (table cells escaped for Markdown), the
HTML from ``report.html.j2`` and ``table.html.j2`` with the inlined CSS and script (every
value escaped as ``html.escape`` does). The HTML is self-contained except for the PNGs, which it references
by relative ``figures/...`` paths; a small inline script records how many images
loaded (``data-images-total`` / ``data-images-loaded`` on ``<body>``) for
:mod:`pipeline.report.check`.
"""

from __future__ import annotations

import html
import re
from datetime import UTC, datetime
from functools import lru_cache
from pathlib import Path

from jinja2 import Environment, FileSystemLoader, StrictUndefined
from markupsafe import Markup

from pipeline import layout
from pipeline.atomic import write_text_atomic
from pipeline.report.document import FigureRef, Heading, Paragraph, Section
from pipeline.report.load import SYNTHETIC_LABEL, ReportData, load_report_data
from pipeline.report.sections import build_sections, synthetic_banner
from pipeline.report.tables import Link, Table, is_numeric_cell

DEFAULT_TITLE = "Kinect → NAO motion pipeline: report"

_TEMPLATES = Path(__file__).resolve().parent / "templates"


def _escape(value: object) -> object:
    """Jinja2 ``finalize``: escape every output like ``html.escape`` (``Markup`` passes as is)."""
    if isinstance(value, Markup):
        return value
    return html.escape(str(value))


def _html_inline(text: str) -> Markup:
    """Escape ``text`` and render `backticked` spans as ``<code>``."""
    return Markup(re.sub(r"`([^`]*)`", r"<code>\1</code>", html.escape(text)))


#: Jinja2 tests of both documents' templates: the block kinds and the kinds of table cell.
_BLOCK_TESTS = {
    "heading": lambda b: isinstance(b, Heading),
    "paragraph": lambda b: isinstance(b, Paragraph),
    "figure": lambda b: isinstance(b, FigureRef),
    "table": lambda b: isinstance(b, Table),
    "link": lambda c: isinstance(c, Link),
    "numeric": is_numeric_cell,
}


@lru_cache(maxsize=1)
def _environment() -> Environment:
    """Return the report's Jinja2 environment (templates in ``pipeline/report/templates``)."""
    env = Environment(
        loader=FileSystemLoader(str(_TEMPLATES)),
        autoescape=False,  # every output is escaped by ``finalize`` (html.escape, as before)
        finalize=_escape,
        trim_blocks=True,
        lstrip_blocks=True,
        keep_trailing_newline=True,
        undefined=StrictUndefined,
    )
    env.filters["inline"] = _html_inline
    env.tests.update(_BLOCK_TESTS)
    return env


@lru_cache(maxsize=1)
def _markdown_environment() -> Environment:
    """Return the Jinja2 environment of the Markdown report (no HTML escaping; ``md`` filters)."""
    from pipeline.report.tables import _md_cell, _md_escape

    env = Environment(
        loader=FileSystemLoader(str(_TEMPLATES)),
        autoescape=False,
        trim_blocks=True,
        lstrip_blocks=True,
        keep_trailing_newline=True,
        undefined=StrictUndefined,
    )
    env.filters.update(md=_md_escape, md_cell=_md_cell)
    env.tests.update(_BLOCK_TESTS)
    return env


def render_markdown(
    title: str, sections: list[Section], banner: Paragraph | None, generated_utc: str
) -> str:
    """Return the report as Markdown (GitHub flavour), from ``templates/report.md.j2``.

    Parameters
    ----------
    title : str
        Document title (level-1 heading).
    sections : list of Section
        From :func:`pipeline.report.sections.build_sections`.
    banner : Paragraph or None
        The synthetic-data warning, shown under the title.
    generated_utc : str
        Generation time shown under the title.
    """
    text = _markdown_environment().get_template("report.md.j2").render(
        title=title, sections=sections, banner=banner, generated=generated_utc
    )
    return text.rstrip() + "\n"


def render_html(
    title: str, sections: list[Section], banner: Paragraph | None, generated_utc: str
) -> str:
    """Return the report as one HTML page.

    ``templates/report.html.j2``: inline CSS and script; figures by relative path.
    """
    env = _environment()
    return env.get_template("report.html.j2").render(
        title=title,
        sections=sections,
        banner=banner,
        generated=generated_utc,
        css=Markup((_TEMPLATES / "report.css").read_text(encoding="utf-8")),
        script=Markup((_TEMPLATES / "report.js").read_text(encoding="utf-8")),
    )


def render_table_html(table: Table) -> str:
    """One table as HTML (``templates/table.html.j2``)."""
    return _environment().get_template("table.html.j2").render(b=table)


def render_table_markdown(table: Table) -> str:
    """One table as Markdown under its bold caption (``templates/table.md.j2``)."""
    return _markdown_environment().get_template("table.md.j2").render(b=table)


def default_title(data: ReportData) -> str:
    """Return the default title; says "SYNTHETIC data" when every recognition result is synthetic."""
    datasets = set(data.summary["dataset"])
    if datasets and all(data.is_synthetic(d) for d in datasets):
        return f"{DEFAULT_TITLE} — {SYNTHETIC_LABEL}"
    return DEFAULT_TITLE


def _remove_stale_figures(fig_dir: Path, keep: set[str]) -> None:
    """Delete PNGs in ``fig_dir`` that this run did not write (left by an earlier run)."""
    for p in fig_dir.glob("*.png"):
        if p.name not in keep:
            p.unlink(missing_ok=True)


def build_report(
    reports_dir: str | Path,
    processed_dir: str | Path,
    library_dir: str | Path,
    *,
    title: str | None = None,
) -> dict[str, object]:
    """Write ``index.html``, ``report.md`` and ``figures/*.png`` into ``reports_dir``.

    Parameters
    ----------
    reports_dir : str or Path
        ``reports/``: holds ``metrics/`` and ``balance/`` (inputs) and receives the report.
    processed_dir : str or Path
        ``data/processed/`` (the ledger ``recordings.parquet``).
    library_dir : str or Path
        ``models/motion_library/`` (``library.json``).
    title : str, optional
        Document title; default :data:`DEFAULT_TITLE` (+ " — SYNTHETIC data" when
        every recognition result is synthetic).

    Returns
    -------
    dict
        ``{"index_html": Path, "report_md": Path, "figures_dir": Path, "figures": [Path, ...]}``.

    Raises
    ------
    DataContractError
        No recognition metrics (``metrics/summary.csv`` missing or empty), or an input
        that breaks its contract.
    """
    data = load_report_data(reports_dir, processed_dir, library_dir)
    return write_report(data, title=title)


def write_report(data: ReportData, *, title: str | None = None) -> dict[str, object]:
    """Build the sections from loaded ``data`` and write the report (see :func:`build_report`)."""
    reports_dir = data.reports_dir
    fig_dir = layout.ReportsLayout(reports_dir).figures
    sections = build_sections(data, fig_dir)
    banner = synthetic_banner(data)
    title = title or default_title(data)
    generated = datetime.now(UTC).strftime("%Y-%m-%d %H:%M UTC")
    figures = [reports_dir / f.src for s in sections for f in s.figures()]
    _remove_stale_figures(fig_dir, {p.name for p in figures})
    md = write_text_atomic(
        reports_dir / layout.REPORT_MARKDOWN_FILE, render_markdown(title, sections, banner, generated)
    )
    index = write_text_atomic(
        reports_dir / layout.REPORT_HTML_FILE, render_html(title, sections, banner, generated)
    )
    return {"index_html": index, "report_md": md, "figures_dir": fig_dir, "figures": figures}
