"""The Markdown table of ``make bench`` (``benchmarks/results.md``, the README's Performance section)."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

from benchmarks.common import Figure


def figure_from_dict(d: dict[str, Any]) -> Figure:
    """A :class:`Figure` back from its ``results.json`` entry."""
    return Figure(**d)


def _num(x: float | None) -> str:
    if x is None:
        return "—"
    if x == 0 or 0.01 <= abs(x) < 10_000:
        return f"{x:.3g}" if abs(x) < 100 else f"{x:,.0f}"
    return f"{x:.2e}" if abs(x) < 0.01 else f"{x:,.0f}"


def _met(f: Figure) -> str:
    if f.met is None:
        return ""
    return "met" if f.met else "**missed**"


def render_markdown(
    figures: Sequence[Figure],
    machine: dict[str, Any],
    created_utc: str,
    total_s: float,
    failed: dict[str, str] | None = None,
    extra_notes: Sequence[str] = (),
) -> str:
    """The results table with the machine line and notes.

    Returns
    -------
    str
        Markdown: a machine line, one row per figure (value, anchor, ratio, target,
        met/missed), then the notes (how each number was obtained, why a target is missed).
    """
    load = machine.get("load_average_1m_at_start")
    lines = [
        f"Measured {created_utc} on {machine.get('cpu', '?')}, {machine.get('cores', '?')} cores, "
        f"{machine.get('memory_gb', '?')} GB, Python {machine.get('python', '?')}"
        + (f"; 1-min load average {load} at the start (a shared machine)" if load is not None else "")
        + f"; `make bench` took {total_s:.0f} s.",
        "",
        "| figure | value | anchor (same run) | ratio | ratio is | target | |",
        "|---|---|---|---|---|---|---|",
    ]
    notes = []
    for f in figures:
        unit = f.anchor_unit or f.unit
        lines.append(
            f"| `{f.name}`: {f.what} | {_num(f.value)} {f.unit} | {f.anchor}: {_num(f.anchor_value)} {unit} "
            f"| **{_num(f.ratio)}** | {f.ratio_meaning} | {f.target} | {_met(f)} |"
        )
        if f.note:
            notes.append(f"- `{f.name}`: {f.note}")
    for name, error in (failed or {}).items():
        notes.append(f"- benchmark `{name}` failed in this run: {error}")
    notes += list(extra_notes)
    if notes:
        lines += ["", *notes]
    return "\n".join(lines) + "\n"
