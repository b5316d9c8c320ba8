"""report.md: the Jinja2 template gives exactly the Markdown of every block kind."""

from __future__ import annotations

from pipeline.report.document import FigureRef, Heading, Paragraph, Section
from pipeline.report.render import render_markdown
from pipeline.report.tables import Link, Table

EXPECTED = """# Title

Generated 2000-01-01 00:00 UTC.

> **SYNTHETIC data**

## 1. First

### Sub

plain `code` text

*Source: `x.csv`.*

*Nothing: not run.*

![A figure](figures/a.png)

*Figure: A figure*

**Table: caption \\| with pipe**

| a\\|b | c |
|---|---|
| 1 | [file](x/y.json) |
| 2 | gone (missing) |

*note \\| one line*

## 2. Empty section

**Table: no columns**

|  |
||
"""


def test_markdown_of_every_block_kind():
    table = Table(
        "t", "caption | with pipe", ["a|b", "c"],
        [["1", Link("file", "x/y.json")], ["2", Link("gone", None)]], note="note |\none line",
    )  # fmt: skip
    sections = [
        Section("first", "First", [
            Heading("Sub"), Paragraph("plain `code` text"), Paragraph("Source: `x.csv`.", "source"),
            Paragraph("Nothing: not run.", "not-run"), FigureRef("figures/a.png", "A figure"), table,
        ]),
        Section("empty", "Empty section", [Table("u", "no columns", [], [])]),
    ]  # fmt: skip
    md = render_markdown("Title", sections, Paragraph("SYNTHETIC data", "warning"), "2000-01-01 00:00 UTC")
    assert md == EXPECTED


def test_markdown_without_banner_ends_with_one_newline():
    md = render_markdown("T", [Section("s", "S", [Paragraph("last  ")])], None, "now")
    assert md == "# T\n\nGenerated now.\n\n## 1. S\n\nlast\n"
