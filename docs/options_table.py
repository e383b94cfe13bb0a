"""Print the README's table of command-line options, made from the parsers themselves.

Run from the repository root: ``python docs/options_table.py``. The test suite checks that the
README holds exactly this table, so the table cannot go stale.
"""

from __future__ import annotations

import argparse

from clmfit.cli import build_parser

#: Options every subcommand has, listed once under the table.
COMMON = ("-h", "--help", "-q", "--quiet", "--no-progress")


def _subparsers(parser):
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            return action.choices
    return {}


def _deprecated(action) -> bool:
    return action.help == argparse.SUPPRESS


def options_table() -> str:
    """The Markdown table: one row per subcommand, its options and its deprecated spellings."""
    rows = ["| command | options | old spellings (deprecated, one release) |",
            "| --- | --- | --- |"]
    for name, sub in _subparsers(build_parser()).items():
        current, old = [], []
        for action in sub._actions:
            strings = [s for s in action.option_strings if s not in COMMON]
            if not strings:
                continue
            if _deprecated(action):
                old.append(f"`{strings[0]}` → `{action.new}`")
            else:
                current.append(f"`{max(strings, key=len)}`")
        rows.append(f"| `{name}` | {' '.join(current)} | {', '.join(old) or '–'} |")
    return "\n".join(rows)


if __name__ == "__main__":
    print(options_table())
