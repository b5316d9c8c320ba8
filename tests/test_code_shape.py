"""Code shape: no function or method of the project's code is longer than 60 lines.

A function's length counts from its ``def`` line to its last line, signature and
docstring included (decorators not). Long functions are split into named helpers.
"""

from __future__ import annotations

import ast
from pathlib import Path

from tests.conftest import ROOT

MAX_FUNCTION_LINES = 60
CHECKED_DIRS = ("pipeline", "flows", "benchmarks", "scripts")


def function_lengths(path: Path) -> list[tuple[str, int, int]]:
    """(qualified name, first line, length) of every function and method in one file."""
    tree = ast.parse(path.read_text(encoding="utf-8"), filename=str(path))
    out: list[tuple[str, int, int]] = []

    def visit(node: ast.AST, prefix: str) -> None:
        for child in ast.iter_child_nodes(node):
            if isinstance(child, ast.FunctionDef | ast.AsyncFunctionDef):
                name = f"{prefix}{child.name}"
                out.append((name, child.lineno, child.end_lineno - child.lineno + 1))
                visit(child, f"{name}.")
            elif isinstance(child, ast.ClassDef):
                visit(child, f"{prefix}{child.name}.")
            else:
                visit(child, prefix)

    visit(tree, "")
    return out


def python_files() -> list[Path]:
    return sorted(p for d in CHECKED_DIRS for p in (ROOT / d).rglob("*.py"))


def test_the_checker_counts_signature_and_docstring(tmp_path):
    f = tmp_path / "m.py"
    f.write_text('class A:\n    @staticmethod\n    def f(\n        x,\n    ):\n        """Doc."""\n        return x\n')
    assert function_lengths(f) == [("A.f", 3, 5)]


def test_no_function_is_longer_than_60_lines():
    files = python_files()
    assert len(files) > 50
    long = [
        f"{path.relative_to(ROOT)}:{line} {name} has {n} lines"
        for path in files
        for name, line, n in function_lengths(path)
        if n > MAX_FUNCTION_LINES
    ]
    assert not long, f"functions over {MAX_FUNCTION_LINES} lines (split them): " + "; ".join(long)
