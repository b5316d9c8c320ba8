"""Artefact names are defined once, in pipeline/layout.py (the artefact catalogue).

Every writer and reader of ``pipeline/``, ``flows/``, ``benchmarks/`` and ``scripts/``
takes a catalogued file or folder name from :mod:`pipeline.layout`: none of those
names may appear there as a string literal (docstrings and comments aside). Tests
keep literals where they check the catalogue itself.
"""

from __future__ import annotations

import ast
import re

from pipeline import layout
from tests.conftest import ROOT

CHECKED_DIRS = ("pipeline", "flows", "benchmarks", "scripts")
#: Files allowed to spell a catalogued suffix, and why.
ALLOWED: dict[str, str] = {
    # a standalone before/after checker: its list of text-like suffixes (.md, .motion,
    # .html, ...) classifies any file, it names no artefact
    "scripts/compare_outputs.py": "generic file-type suffixes",
}


def catalogue() -> dict[str, str]:
    """Catalogued name → its constant in pipeline.layout (``*_FILE``, ``*_DIR``, ``*_SUFFIX``)."""
    return {
        value: name
        for name, value in vars(layout).items()
        if re.fullmatch(r"[A-Z][A-Z_]*_(FILE|DIR|SUFFIX|FIGURE)", name) and isinstance(value, str)
    }


def _docstrings(tree: ast.AST) -> set[int]:
    out = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Module | ast.ClassDef | ast.FunctionDef | ast.AsyncFunctionDef):
            body = node.body
            if body and isinstance(body[0], ast.Expr) and isinstance(body[0].value, ast.Constant):
                out.add(id(body[0].value))
    return out


def literal_uses(source: str, names: dict[str, str]) -> list[tuple[int, str, str]]:
    """(line, literal, catalogued name) of every catalogued name spelled in ``source``.

    A file name (``recordings.parquet``) counts anywhere inside a string, a suffix
    (``.motion``) as a whole path-like string or its end (``*.motion``), and any name
    when it is the right side of a path join (``root / "angles"``) or a path segment
    (``"figures/..."``).
    """
    tree = ast.parse(source)
    docs = _docstrings(tree)
    joined = {
        id(node.right) for node in ast.walk(tree)
        if isinstance(node, ast.BinOp) and isinstance(node.op, ast.Div)
    }  # fmt: skip
    hits = []
    for node in ast.walk(tree):
        if not (isinstance(node, ast.Constant) and isinstance(node.value, str)) or id(node) in docs:
            continue
        text = node.value
        for value in names:
            if value.startswith("."):
                found = " " not in text and text.endswith(value)
            elif "." in value:
                found = re.search(rf"(?<![\w.-]){re.escape(value)}(?![\w-]|\.\w)", text) is not None
            else:
                found = (id(node) in joined and text == value) or re.search(
                    rf"(^|/){re.escape(value)}/", text
                ) is not None
            if found or (id(node) in joined and text == value):
                hits.append((node.lineno, text, value))
    return sorted(hits)


def test_the_checker_finds_literals_but_not_docstrings():
    names = {"recordings.parquet": "LEDGER_FILE", "angles": "ANGLES_DIR", ".motion": "WEBOTS_SUFFIX"}
    source = (
        '"""Writes recordings.parquet and angles/."""\n'
        'a = root / "angles"\n'
        'b = "no recordings.parquet here"\n'
        'c = f"{folder}/{folder}.motion"\n'
        'd = {"angles": 1, "label": "Webots .motion", "t": "report.md.j2"}\n'
        'e = "no recordings.parquet."\n'
    )
    assert [(line, value) for line, _, value in literal_uses(source, names)] == [
        (2, "angles"), (3, "recordings.parquet"), (4, ".motion"), (6, "recordings.parquet"),
    ]


def test_catalogued_artefact_names_appear_only_in_layout():
    names = catalogue()
    assert {"recordings.parquet", "library.json", "floors.parquet", "angles", "skeleton", ".motion"} <= set(names)
    files = sorted(p for d in CHECKED_DIRS for p in (ROOT / d).rglob("*.py"))
    found = [
        f"{rel}:{line}: {text!r} (use layout.{names[value]})"
        for path in files
        if (rel := path.relative_to(ROOT).as_posix()) != "pipeline/layout.py" and rel not in ALLOWED
        for line, text, value in literal_uses(path.read_text(encoding="utf-8"), names)
    ]
    assert not found, "artefact names spelled outside pipeline/layout.py:\n" + "\n".join(found)
