"""Modules small enough to read in one sitting: at most 400 lines of code and comments, or a
stated reason. Docstrings are not counted: a module grows by its numpydoc sections without
becoming harder to read."""

from __future__ import annotations

import ast
from pathlib import Path

import clmfit

MAX_LINES = 400
#: The phrase a longer module states near its top, followed by the reason.
REASON = "Longer than 400 lines because"
#: Lines at the top of a module searched for the reason (its docstring).
HEAD_LINES = 40


PACKAGE = Path(clmfit.__file__).parent


def _modules():
    return sorted(p for p in PACKAGE.rglob("*.py") if "__pycache__" not in p.parts)


def _docstring_lines(tree: ast.Module) -> int:
    """Lines taken by the module's, its classes' and its functions' docstrings."""
    count = 0
    for node in ast.walk(tree):
        if isinstance(node, (ast.Module, ast.ClassDef, ast.FunctionDef, ast.AsyncFunctionDef)):
            first = node.body[0] if node.body else None
            if (isinstance(first, ast.Expr) and isinstance(first.value, ast.Constant)
                    and isinstance(first.value.value, str)):
                count += first.end_lineno - first.lineno + 1
    return count


def _length(path: Path) -> int:
    """Lines of the module, its docstrings aside."""
    text = path.read_text(encoding="utf-8")
    return len(text.splitlines()) - _docstring_lines(ast.parse(text))


def _too_long(path: Path) -> bool:
    if _length(path) <= MAX_LINES:
        return False
    lines = path.read_text(encoding="utf-8").splitlines()
    return not any(REASON in line for line in lines[:HEAD_LINES])


def test_every_module_is_short_or_says_why():
    long = [f"{p.relative_to(PACKAGE).as_posix()} ({_length(p)} lines)"
            for p in _modules() if _too_long(p)]
    assert not long, f"over {MAX_LINES} lines without '{REASON} ...' at the top: {long}"


def test_a_stated_reason_is_accepted(tmp_path):
    long = tmp_path / "long.py"
    long.write_text(f'"""A module.\n\n{REASON} it is one table.\n"""\n' + "x = 1\n" * MAX_LINES)
    short = tmp_path / "short.py"
    short.write_text("x = 1\n" * MAX_LINES)
    bare = tmp_path / "bare.py"
    bare.write_text("x = 1\n" * (MAX_LINES + 1))
    documented = tmp_path / "documented.py"
    documented.write_text('def f():\n    """' + "Text.\n" * 50 + '"""\n' + "x = 1\n" * 390)
    assert not _too_long(long) and not _too_long(short) and _too_long(bare)
    assert not _too_long(documented)
