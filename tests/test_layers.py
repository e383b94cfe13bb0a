"""The package's layers import only downward (the design notes' "Where the house goes next").

From the top: ``cli`` → ``report`` → ``studies`` → physics (``fit``, ``lsq``, ``soil``,
``track``, ``surrogate``, ``vibration``, …) → ``io`` and ``plotting``. ``io`` reads files into,
and writes them from, the package's data objects (:data:`DATA`: parameters, spectra, results),
and may import those modules and no other physics. Every import of every module is read with
:mod:`ast`, those inside functions included (the package imports lazily), so a deferred upward
import counts as much as one at the top.
"""

import ast
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parents[1] / "clmfit"

#: Layer of each top-level part of the package; a module may import its own layer or lower.
LAYERS = {"cli": 4, "__main__": 4, "report": 3, "studies": 2}
#: The bottom layer: files, figures, errors, the shared checks and the provenance records.
BOTTOM = {"io", "plotting", "errors", "checks", "progress", "provenance", "combination"}
#: The data objects that io reads into and writes from (frozen parameter and result classes).
DATA = {
    "clmfit", "clmfit.model", "clmfit.spectra", "clmfit.calibration", "clmfit.soil.profile",
    "clmfit.soil.properties", "clmfit.soil.transfer_result", "clmfit.run.forces",
}


def _part(module: str) -> str:
    parts = module.split(".")
    return parts[1] if len(parts) > 1 else ""


def _layer(part: str) -> int:
    if part in LAYERS:
        return LAYERS[part]
    return 0 if part in BOTTOM else 1


def _imports(path: Path):
    tree = ast.parse(path.read_text(encoding="utf-8"))
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            for alias in node.names:
                yield node.lineno, alias.name
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            if node.module == "clmfit":  # ``from clmfit import studies`` names a module
                for alias in node.names:
                    yield node.lineno, ("clmfit" if alias.name.startswith("__")
                                        else f"clmfit.{alias.name}")
            else:
                yield node.lineno, node.module


def _module_name(path: Path) -> str:
    return ".".join(path.relative_to(PACKAGE.parent).with_suffix("").parts)


MODULES = sorted(p for p in PACKAGE.rglob("*.py") if "__pycache__" not in p.parts)


def test_the_layers_are_known():
    parts = {_part(_module_name(p)) for p in MODULES}
    assert {"cli", "report", "studies", "io", "plotting", "fit", "track", "soil"} <= parts


@pytest.mark.parametrize("path", MODULES, ids=lambda p: str(p.relative_to(PACKAGE)))
def test_no_upward_import(path):
    name = _module_name(path)
    own = _part(name)
    if own == "__init__":
        pytest.skip("the top-level namespace re-exports every layer (lazily)")
    upward = []
    for line, target in _imports(path):
        if not target.startswith("clmfit"):
            continue
        other = _part(target)
        if own in BOTTOM and target in DATA:
            continue
        if other != own and _layer(other) > _layer(own):
            upward.append(f"line {line}: {target}")
    assert not upward, f"{name} (layer {_layer(own)}) imports upward: {upward}"


def test_the_rule_catches_an_upward_import(tmp_path):
    """The check itself: a physics module importing the report is caught, a data import is not."""
    fake = tmp_path / "mod.py"
    fake.write_text("def f():\n    from clmfit.report import build_report\n"
                    "    from clmfit.model import CLMParameters\n")
    found = [(line, t) for line, t in _imports(fake)]
    assert found == [(2, "clmfit.report"), (3, "clmfit.model")]
    assert _layer(_part("clmfit.report")) > _layer(_part("clmfit.run.fe"))
    assert _layer(_part("clmfit.model")) <= _layer(_part("clmfit.run.fe"))


@pytest.mark.parametrize("path", sorted((PACKAGE / "cli").glob("*.py")), ids=lambda p: p.name)
def test_no_cli_command_imports_another(path):
    if path.name.startswith("_"):
        pytest.skip("the CLI's own helpers and its entry point")
    others = [(line, target) for line, target in _imports(path)
              if target.startswith("clmfit.cli.") and not target.split(".")[2].startswith("_")]
    assert not others, f"cli/{path.name} imports another command: {others}"
