"""Report tables: one :class:`Table` model rendered as Markdown and as HTML, and the number formats.

The builders (:mod:`pipeline.report.tables_recognition`, :mod:`pipeline.report.tables_stages`)
are pure functions of the loaded inputs returning a :class:`Table` whose cells are already
formatted text: the same strings go into ``report.md``, ``index.html`` and the Prefect
artifacts, so the three never disagree. Number formats (``fmt_*``) live here; tests
parse them back.
"""

from __future__ import annotations

import math
import re
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

from pipeline.report.load import SYNTHETIC_LABEL, ReportData
from pipeline.report.paper import (
    method_key,
)

#: Shown for a value the input does not have.
MISSING = "–"

#: Display names of the metrics of ``summary.csv``.
METRIC_NAMES: dict[str, str] = {
    "accuracy": "Accuracy",
    "precision_macro": "Precision (macro)",
    "sensitivity_macro": "Sensitivity (macro)",
    "specificity_macro": "Specificity (macro)",
    "f1_macro": "F1 (macro)",
}

_METHOD_ORDER = {"cnn": 0, "mlp": 1, "hmm": 2}
_SPLIT_ORDER = {"subject": 0, "random": 1}


# --- formatting ------------------------------------------------------------------------------


def _finite(x: Any) -> bool:
    try:
        return math.isfinite(float(x))
    except (TypeError, ValueError):
        return False


def fmt_num(x: Any, nd: int = 2) -> str:
    """``x`` with ``nd`` decimals, or :data:`MISSING` for NaN / None."""
    return f"{float(x):.{nd}f}" if _finite(x) else MISSING


def fmt_int(x: Any) -> str:
    """``x`` as an integer, or :data:`MISSING`."""
    return str(int(round(float(x)))) if _finite(x) else MISSING


def fmt_pct(x: Any, scale: float = 100.0, nd: int = 2) -> str:
    """Return a fraction (``scale=100``) or a percentage (``scale=1``) shown in percent."""
    return fmt_num(float(x) * scale, nd) if _finite(x) else MISSING


def fmt_ci(mean: Any, low: Any, high: Any, scale: float = 100.0, nd: int = 2) -> str:
    """``"mean [low, high]"`` in percent: the mean and its 95 % confidence interval."""
    if not _finite(mean):
        return MISSING
    return f"{fmt_pct(mean, scale, nd)} [{fmt_pct(low, scale, nd)}, {fmt_pct(high, scale, nd)}]"


def slug(text: str) -> str:
    """Lower-case, dash-separated form of ``text`` (file names, HTML ids, artifact keys)."""
    s = re.sub(r"[^a-z0-9]+", "-", str(text).lower()).strip("-")
    return s or "x"


def dataset_label(dataset: str, synthetic: bool) -> str:
    """``dataset`` followed by " — SYNTHETIC data" when it is synthetic."""
    return f"{dataset} — {SYNTHETIC_LABEL}" if synthetic else str(dataset)


def method_label(method: str) -> str:
    """Return a method's display name, with the paper's name where it differs (``mlp`` → ``MLP (paper: NN)``)."""
    key = method_key(method)
    if key == "mlp":
        return f"{method} (paper: NN)"
    return str(method)


def method_sort_key(method: str) -> tuple[int, str]:
    """CNN, MLP, HMM, then the rest alphabetically."""
    return _METHOD_ORDER.get(method_key(method), 9), str(method)


def split_sort_key(split: str) -> tuple[int, str]:
    """subject, random, then the rest alphabetically."""
    return _SPLIT_ORDER.get(str(split), 9), str(split)


def group_sort_key(data: ReportData, key: tuple) -> tuple:
    """Sort key of a (dataset, [method], split) group: real datasets first, CNN/MLP/HMM, subject/random."""
    d, *rest = key
    parts: list = [data.is_synthetic(d), d]
    if len(rest) == 2:
        parts.append(method_sort_key(rest[0]))
    if rest:
        parts.append(split_sort_key(rest[-1]))
    return tuple(parts)


# --- the table model -------------------------------------------------------------------------


@dataclass(frozen=True)
class Link:
    """A table cell that links to a file (``href`` relative to ``index.html``; ``None`` = missing)."""

    text: str
    href: str | None

    def __str__(self) -> str:
        return self.text if self.href is not None else f"{self.text} (missing)"


Cell = str | Link

_NUMERIC_CELL = re.compile(r"^[-+–0-9.,%\[\]\s e]+$")


def is_numeric_cell(cell: Cell) -> bool:
    """Whether a (non-link) cell holds a number, right-aligned in HTML."""
    return isinstance(cell, str) and bool(_NUMERIC_CELL.match(cell)) and bool(cell.strip())


def _md_escape(text: str) -> str:
    return str(text).replace("|", "\\|").replace("\n", " ")


def _md_cell(cell: Cell) -> str:
    """One Markdown table cell: a link as ``[text](href)``, any other cell escaped."""
    if isinstance(cell, Link) and cell.href is not None:
        return f"[{_md_escape(cell.text)}]({cell.href})"
    return _md_escape(str(cell))


@dataclass
class Table:
    """A captioned table of preformatted cells.

    Attributes
    ----------
    key : str
        Lower-case, dash-separated id (HTML ``id``, Prefect artifact key).
    caption : str
        Caption (includes "SYNTHETIC data" where the rows are synthetic).
    columns : list of str
        Header cells.
    rows : list of list of Cell
        Body cells, ``len(columns)`` per row.
    note : str
        Optional line under the table (units, where the numbers come from).
    """

    key: str
    caption: str
    columns: list[str]
    rows: list[list[Cell]] = field(default_factory=list)
    note: str = ""

    def to_markdown(self) -> str:
        """Return a GitHub-flavoured Markdown table preceded by its bold caption (``templates/table.md.j2``)."""
        from pipeline.report.render import render_table_markdown

        return render_table_markdown(self)

    def to_html(self) -> str:
        """Return an HTML ``<table>`` with a ``<caption>``, header and body (all text escaped)."""
        from pipeline.report.render import render_table_html

        return render_table_html(self)

    def to_records(self) -> list[dict[str, str]]:
        """Rows as ``{column: text}`` dicts (for ``prefect.artifacts.create_table_artifact``)."""
        return [
            {col: str(c) for col, c in zip(self.columns, row, strict=True)} for row in self.rows
        ]


# --- labels of tables spanning datasets -----------------------------------------------------


def labeller(data: ReportData) -> Callable[[str], str]:
    """Return a function dataset → its label (" — SYNTHETIC data" appended where synthetic)."""
    return lambda d: dataset_label(d, data.is_synthetic(d))


def synthetic_rows_note(data: ReportData, datasets: Any) -> str:
    """Caption suffix for a table whose rows span datasets, when any of them is synthetic."""
    return (
        f" (rows marked {SYNTHETIC_LABEL} are synthetic)"
        if any(data.is_synthetic(d) for d in datasets)
        else ""
    )
