"""Render the report sections as ``report.md`` and ``index.html`` and write them.

:func:`build_report` is the stage's entry point: read the inputs, build the sections
(writing ``figures/*.png``), render both documents from the same sections and write
them atomically. The HTML is self-contained except for the PNGs, which it references
by relative ``figures/...`` paths; a small inline script records how many images
loaded (``data-images-total`` / ``data-images-loaded`` on ``<body>``) for
:mod:`pipeline.report.check`.
"""

from __future__ import annotations

import html
import re
from datetime import UTC, datetime
from pathlib import Path

from pipeline import layout
from pipeline.atomic import write_text_atomic
from pipeline.report.document import FigureRef, Heading, Paragraph, Section
from pipeline.report.load import SYNTHETIC_LABEL, ReportData, load_report_data
from pipeline.report.sections import build_sections, synthetic_banner
from pipeline.report.tables import Table

DEFAULT_TITLE = "Kinect → NAO motion pipeline: report"

_CSS = """
body { font-family: system-ui, -apple-system, "Segoe UI", Roboto, sans-serif; margin: 0 auto;
       max-width: 72rem; padding: 1rem 2rem 4rem; line-height: 1.45; color: #222; }
h1 { border-bottom: 2px solid #444; padding-bottom: .3rem; }
h2 { margin-top: 2.5rem; border-bottom: 1px solid #bbb; padding-bottom: .2rem; }
table { border-collapse: collapse; margin: 1rem 0; font-size: .9rem; }
caption { caption-side: top; text-align: left; font-weight: 600; padding: .3rem 0; }
th, td { border: 1px solid #ccc; padding: .25rem .5rem; vertical-align: top; }
th { background: #f0f0f0; text-align: left; }
td.num { text-align: right; font-variant-numeric: tabular-nums; white-space: nowrap; }
tbody tr:nth-child(even) { background: #fafafa; }
figure { margin: 1.2rem 0; }
figure img { max-width: 100%; height: auto; border: 1px solid #ddd; }
figcaption { font-size: .9rem; color: #444; }
p.source, p.table-note { font-size: .85rem; color: #555; }
p.not-run { font-style: italic; color: #8a5a00; background: #fff8e6; padding: .4rem .6rem; }
p.warning, .synthetic-banner { background: #fde8e8; border-left: 5px solid #c0392b; padding: .5rem .8rem;
       font-weight: 600; color: #7b1d12; }
span.missing { color: #a00; }
code { background: #f3f3f3; padding: 0 .2rem; border-radius: 3px; }
nav ol { columns: 2; }
"""

_SCRIPT = """
window.addEventListener("load", function () {
  var images = Array.prototype.slice.call(document.images);
  var loaded = images.filter(function (img) { return img.complete && img.naturalWidth > 0; });
  document.body.dataset.imagesTotal = String(images.length);
  document.body.dataset.imagesLoaded = String(loaded.length);
});
"""


def _html_inline(text: str) -> str:
    """Escape ``text`` and render `backticked` spans as ``<code>``."""
    return re.sub(r"`([^`]*)`", r"<code>\1</code>", html.escape(text))


def render_markdown(
    title: str, sections: list[Section], banner: Paragraph | None, generated_utc: str
) -> str:
    """The report as Markdown (GitHub flavour).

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
    out = [f"# {title}", "", f"Generated {generated_utc}.", ""]
    if banner is not None:
        out += [f"> **{banner.text}**", ""]
    for i, sec in enumerate(sections, start=1):
        out += [f"## {i}. {sec.title}", ""]
        for b in sec.blocks:
            if isinstance(b, Heading):
                out += [f"### {b.text}", ""]
            elif isinstance(b, Paragraph):
                out += [f"*{b.text}*" if b.kind in ("source", "not-run") else b.text, ""]
            elif isinstance(b, FigureRef):
                out += [f"![{b.caption}]({b.src})", "", f"*Figure: {b.caption}*", ""]
            elif isinstance(b, Table):
                out += [b.to_markdown()]
    return "\n".join(out).rstrip() + "\n"


def render_html(
    title: str, sections: list[Section], banner: Paragraph | None, generated_utc: str
) -> str:
    """The report as one HTML page (inline CSS and script; figures by relative path)."""
    esc = html.escape
    out = [
        "<!DOCTYPE html>",
        '<html lang="en">',
        "<head>",
        '<meta charset="utf-8">',
        '<meta name="viewport" content="width=device-width, initial-scale=1">',
        f"<title>{esc(title)}</title>",
        f"<style>{_CSS}</style>",
        "</head>",
        "<body>",
        f"<h1>{esc(title)}</h1>",
        f"<p>Generated {esc(generated_utc)}.</p>",
    ]
    if banner is not None:
        out.append(f'<p class="synthetic-banner">{_html_inline(banner.text)}</p>')
    out.append("<nav><ol>")
    out += [f'<li><a href="#{esc(s.key)}">{esc(s.title)}</a></li>' for s in sections]
    out.append("</ol></nav>")
    for i, sec in enumerate(sections, start=1):
        out.append(f'<section id="{esc(sec.key)}">')
        out.append(f"<h2>{i}. {esc(sec.title)}</h2>")
        for b in sec.blocks:
            if isinstance(b, Heading):
                out.append(f"<h3>{esc(b.text)}</h3>")
            elif isinstance(b, Paragraph):
                out.append(f'<p class="{esc(b.kind)}">{_html_inline(b.text)}</p>')
            elif isinstance(b, FigureRef):
                out.append(
                    f'<figure><img src="{esc(b.src)}" alt="{esc(b.caption)}" loading="eager">'
                    f"<figcaption>{esc(b.caption)}</figcaption></figure>"
                )
            elif isinstance(b, Table):
                out.append(b.to_html())
        out.append("</section>")
    out += [f"<script>{_SCRIPT}</script>", "</body>", "</html>"]
    return "\n".join(out) + "\n"


def default_title(data: ReportData) -> str:
    """The default title; says "SYNTHETIC data" when every recognition result is synthetic."""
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
    fig_dir = reports_dir / "figures"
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
