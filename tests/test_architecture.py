"""The layers of docs/architecture.md, checked by import-linter (the contracts in setup.cfg).

``lint-imports`` counts every import, those inside functions included. The tests run it
on this tree, on copies of the package with one bad import planted (so that each
contract is seen to break), and compare the layer table of docs/architecture.md with the
contract's list of layers.
"""
import configparser
import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]

#: ``lint-imports --no-cache`` with the interpreter running the tests, from the directory
#: given (the tree's own package comes first: import-linter puts the working directory
#: first on the path).
LINT = [sys.executable, "-c",
        "import sys; from importlinter.cli import lint_imports; "
        "sys.exit(lint_imports(no_cache=True, no_logo=True))"]


def lint_imports(cwd):
    return subprocess.run(LINT, cwd=cwd, capture_output=True, text=True, timeout=300)


def contract_layers():
    """The layers contract of setup.cfg: a list, top layer first, of (modules, independent).

    A layer of one module counts as independent (the contract's default).
    """
    config = configparser.ConfigParser()
    config.read(ROOT / "setup.cfg")
    contract = config["importlinter:contract:layers"]
    layers = []
    for line in contract["layers"].strip().splitlines():
        sep = ":" if ":" in line else "|"
        layers.append((tuple(m.strip() for m in line.split(sep)), sep == "|"))
    return layers


def documented_layers():
    """The layer table of docs/architecture.md, in the same form as :func:`contract_layers`."""
    text = (ROOT / "docs" / "architecture.md").read_text(encoding="utf-8")
    layers = []
    for line in text.splitlines():
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if len(cells) != 4 or not re.match(r"\d+\. ", cells[0]):
            continue
        modules = tuple(m.rstrip("/") for m in re.findall(r"`([^`]+)`", cells[1]))
        kind = {"one module": len(modules) == 1, "independent": len(modules) > 1,
                "import each other": len(modules) > 1}
        assert kind.get(cells[2]), line
        layers.append((modules, cells[2] != "import each other"))
    return layers


def test_every_import_contract_is_kept():
    result = lint_imports(ROOT)
    assert result.returncode == 0, result.stdout + result.stderr


def test_the_layer_table_of_the_docs_is_the_contract():
    documented = documented_layers()
    assert documented, "no layer table found in docs/architecture.md"
    assert documented == contract_layers()


def test_every_module_is_in_exactly_one_layer():
    package = ROOT / "ogahc_nx"
    children = {p.stem for p in package.glob("*.py") if p.stem != "__init__"}
    children |= {p.parent.name for p in package.glob("*/__init__.py")}
    placed = [m for modules, _ in contract_layers() for m in modules]
    assert sorted(placed) == sorted(children)


@pytest.mark.parametrize("module, planted, message", [
    # an import from a higher layer, inside a function
    ("weights.py", "from .agglomerative import Agglomeration",
     "ogahc_nx.weights is not allowed to import ogahc_nx.agglomerative"),
    # two modules of one layer importing each other
    ("constraints.py", "from .refinement import refine_partition",
     "No cycles are allowed in ogahc_nx."),
    # a cycle inside a subpackage
    ("io/chunks.py", "from .reader import TransitionReader",
     "No cycles are allowed in ogahc_nx.io."),
    # the top library layer importing the public face, which imports it
    ("agents/options.py", "import ogahc_nx",
     "ogahc_nx.agents.options is not allowed to import ogahc_nx"),
    ("linkages.py", "import matplotlib", "ogahc_nx.linkages -> matplotlib"),
    ("online.py", "import numba", "ogahc_nx.online -> numba"),
])
def test_a_planted_import_breaks_a_contract(tmp_path, module, planted, message):
    shutil.copytree(ROOT / "ogahc_nx", tmp_path / "ogahc_nx",
                    ignore=shutil.ignore_patterns("__pycache__", "data"))
    shutil.copy(ROOT / "setup.cfg", tmp_path)
    with open(tmp_path / "ogahc_nx" / module, "a", encoding="utf-8") as f:
        f.write(f"\n\ndef _planted():\n    {planted}\n")
    result = lint_imports(tmp_path)
    assert result.returncode == 1, result.stdout
    assert message in result.stdout, result.stdout


def test_no_module_imports_another_modules_private_names():
    """A name another module needs is public in its module (private modules are fine)."""
    import ast
    import pathlib

    import ogahc_nx

    root = pathlib.Path(ogahc_nx.__file__).parent
    found = []
    for path in sorted(root.rglob("*.py")):
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if isinstance(node, ast.ImportFrom) and (node.level or (node.module or "").startswith("ogahc_nx")):
                base = f"{'.' * node.level}{node.module or ''}"
                for alias in node.names:
                    private = alias.name.startswith("_") and not alias.name.startswith("__")
                    is_module = (path.parent / alias.name).with_suffix(".py").exists() or (
                        path.parent / alias.name).is_dir()
                    if private and not is_module:
                        found.append(f"{path.relative_to(root)}: from {base} import {alias.name}")
    assert not found, found
