"""Read tables and images back out of report.md and index.html (independently of the renderer)."""

from __future__ import annotations

import re
from html.parser import HTMLParser


def markdown_tables(md: str) -> dict[str, list[dict[str, str]]]:
    """``{caption: rows}`` for every ``**Table: caption**`` followed by a pipe table."""
    out: dict[str, list[dict[str, str]]] = {}
    lines = md.splitlines()
    for i, line in enumerate(lines):
        m = re.fullmatch(r"\*\*Table: (.*)\*\*", line.strip())
        if not m:
            continue
        j = i + 1
        while j < len(lines) and not lines[j].startswith("|"):
            j += 1
        header = _md_cells(lines[j])
        rows = []
        for row in lines[j + 2 :]:
            if not row.startswith("|"):
                break
            rows.append(dict(zip(header, _md_cells(row), strict=True)))
        out[m.group(1).replace("\\|", "|")] = rows
    return out


def _md_cells(line: str) -> list[str]:
    inner = line.strip()[1:-1]
    cells = re.split(r"(?<!\\)\|", inner)
    return [c.strip().replace("\\|", "|") for c in cells]


class _HTMLTables(HTMLParser):
    def __init__(self) -> None:
        super().__init__()
        self.tables: dict[str, list[dict[str, str]]] = {}
        self.imgs: list[str] = []
        self._caption: str | None = None
        self._in: str | None = None
        self._text = ""
        self._header: list[str] = []
        self._row: list[str] = []
        self._rows: list[list[str]] = []

    def handle_starttag(self, tag, attrs):
        if tag == "img":
            self.imgs.append(dict(attrs)["src"])
        if tag == "table":
            self._caption, self._header, self._rows = None, [], []
        if tag in ("caption", "th", "td"):
            self._in, self._text = tag, ""
        if tag == "tr":
            self._row = []

    def handle_data(self, data):
        if self._in:
            self._text += data

    def handle_endtag(self, tag):
        if tag == "caption":
            self._caption = self._text.strip()
        elif tag == "th":
            self._header.append(self._text.strip())
        elif tag == "td":
            self._row.append(self._text.strip())
        elif tag == "tr" and self._row:
            self._rows.append(self._row)
        elif tag == "table":
            self.tables[self._caption or ""] = [
                dict(zip(self._header, r, strict=True)) for r in self._rows
            ]
        if tag in ("caption", "th", "td"):
            self._in = None


def html_tables(text: str) -> dict[str, list[dict[str, str]]]:
    """``{caption: rows}`` of every ``<table>`` in an HTML page."""
    p = _HTMLTables()
    p.feed(text)
    return p.tables


def html_images(text: str) -> list[str]:
    """Every ``<img src>`` of an HTML page, in order."""
    p = _HTMLTables()
    p.feed(text)
    return p.imgs


def markdown_images(md: str) -> list[str]:
    """Every ``![alt](src)`` target of a Markdown document, in order."""
    return re.findall(r"!\[[^\]]*\]\(([^)]+)\)", md)


CI = re.compile(r"^(-?\d+\.\d+) \[(-?\d+\.\d+), (-?\d+\.\d+)\]$")


def parse_ci(cell: str) -> tuple[float, float, float]:
    """``"95.12 [94.01, 96.23]"`` → (95.12, 94.01, 96.23)."""
    m = CI.match(cell)
    assert m, f"not a 'mean [low, high]' cell: {cell!r}"
    return float(m.group(1)), float(m.group(2)), float(m.group(3))
