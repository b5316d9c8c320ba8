"""The report as data: sections of headings, paragraphs, tables and figures.

:mod:`pipeline.report.sections` builds a list of :class:`Section`;
:mod:`pipeline.report.render` turns the same list into Markdown and HTML, so both
formats show exactly the same numbers and figures.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from pipeline.report.tables import Table


@dataclass
class Paragraph:
    """A paragraph; text between backticks is rendered as code.

    ``kind`` is ``"text"``, ``"source"`` (where the numbers come from), ``"not-run"``
    (a section or part whose input does not exist) or ``"warning"`` (synthetic data).
    """

    text: str
    kind: str = "text"


@dataclass
class Heading:
    """A sub-heading inside a section (level 3)."""

    text: str


@dataclass
class FigureRef:
    """A PNG figure: ``src`` is relative to the reports folder (``figures/....png``)."""

    src: str
    caption: str


Block = Paragraph | Heading | FigureRef | Table


@dataclass
class Section:
    """One numbered section of the report."""

    key: str
    title: str
    blocks: list[Block] = field(default_factory=list)

    def figures(self) -> list[FigureRef]:
        """Return the figures of this section, in order."""
        return [b for b in self.blocks if isinstance(b, FigureRef)]

    def tables(self) -> list[Table]:
        """Return the tables of this section, in order."""
        return [b for b in self.blocks if isinstance(b, Table)]
