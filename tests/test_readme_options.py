"""The README's options table is the one the parsers make (docs/options_table.py)."""

import re
import runpy
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def test_readme_lists_every_option_of_every_command():
    table = runpy.run_path(str(ROOT / "docs" / "options_table.py"))["options_table"]()
    readme = (ROOT / "README.md").read_text(encoding="utf-8")
    block = re.search(r"<!-- options-table:.*?-->\n(.*?)\n<!-- /options-table -->", readme, re.S)
    assert block, "README.md has no options-table block"
    assert block.group(1) == table, "README options table is stale: run docs/options_table.py"
    assert "`--fit-fmin`" in table and "`--lysmer-params`" in table
