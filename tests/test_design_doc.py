"""docs/design.md says where things are: every file and function it names exists, and its
layer table is the order tests/test_layers.py enforces."""

import ast
import importlib.util
import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
DESIGN = (ROOT / "docs" / "design.md").read_text(encoding="utf-8")


def _section(title: str) -> str:
    return DESIGN.split(f"## {title}\n", 1)[1].split("\n## ", 1)[0]


def _rows(section: str):
    for line in section.splitlines():
        if line.startswith("|") and not line.startswith("| ---"):
            yield [cell.strip() for cell in line.strip("|").split("|")]


def _defined(path: Path) -> set:
    tree = ast.parse(path.read_text(encoding="utf-8"))
    return {n.name for n in tree.body
            if isinstance(n, (ast.FunctionDef, ast.ClassDef, ast.AsyncFunctionDef))}


def test_every_path_named_exists():
    paths = set(re.findall(r"`(clmfit/[\w/]*(?:\.py)?)`", DESIGN))
    assert len(paths) > 30
    missing = sorted(p for p in paths if not (ROOT / p).exists())
    assert not missing, f"docs/design.md names files that do not exist: {missing}"


def test_every_formula_points_at_a_definition():
    rows = list(_rows(_section("Where each formula lives")))[1:]
    assert len(rows) > 30
    missing = []
    for formula, files, names in rows:
        tokens = re.findall(r"`([^`]+)`", files + " " + names)
        paths = [ROOT / t for t in tokens if t.endswith(".py")]
        defined = set().union(*(_defined(p) for p in paths))
        missing += [f"{t} ({formula})" for t in tokens
                    if not t.endswith(".py") and t not in defined]
    assert not missing, f"functions docs/design.md names but its files do not define: {missing}"


def test_the_layer_table_is_the_enforced_order():
    spec = importlib.util.spec_from_file_location("layers", ROOT / "tests" / "test_layers.py")
    layers = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(layers)
    table = {}
    for layer, parts, _ in list(_rows(_section("Layers")))[1:]:
        for part in re.findall(r"`([\w_]+)/?`", parts):
            table[part] = int(layer)
    enforced = {p: n for p, n in layers.LAYERS.items() if p != "__main__"}
    assert table == enforced


def test_the_code_cites_this_page_not_missing_notes():
    cited = [str(p.relative_to(ROOT)) for base in ("clmfit", "tests", "docs")
             for p in (ROOT / base).rglob("*") if p.suffix in (".py", ".md")
             and "design notes" in p.read_text(encoding="utf-8")
             and p.name != "test_design_doc.py"]
    assert not cited, f"'design notes' cited, which is docs/design.md now: {cited}"
