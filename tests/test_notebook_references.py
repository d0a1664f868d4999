"""Every name a notebook takes from the library exists, found without running a notebook.

A notebook fails at the first cell that calls a function the library no longer has, but
only when it runs (under nbval or in the book's build, tens of minutes in). Here each code
cell of every notebook in ``notebooks/`` is parsed; each ``from dyncompare... import name``
must name something the module has, and each attribute read off a dyncompare module bound
by an import (``pareto_figures.frontier_table``, ``V.run_case``) must exist on it.
"""

from __future__ import annotations

import ast
import importlib
import json
from pathlib import Path

import pytest

NOTEBOOKS = sorted((Path(__file__).resolve().parents[1] / "notebooks").glob("*.ipynb"))


def _code(path: Path) -> list[str]:
    nb = json.loads(path.read_text())
    return ["".join(c["source"]) for c in nb["cells"] if c["cell_type"] == "code"]


def _source_tree(path: Path) -> ast.Module:
    # IPython magics and shell lines are not Python: blank them (none of them imports)
    lines = [("" if ln.lstrip().startswith(("%", "!")) else ln) for cell in _code(path) for ln in cell.splitlines()]
    return ast.parse("\n".join(lines))


def references(tree: ast.Module) -> tuple[list[tuple[str, str]], dict[str, str]]:
    """``(imported, modules)``: ``(module, name)`` of each ``from dyncompare... import
    name``, and each local name bound to a dyncompare module (by either import form)."""
    imported, modules = [], {}
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom) and node.module and node.module.split(".")[0] == "dyncompare":
            for alias in node.names:
                imported.append((node.module, alias.name))
                full = f"{node.module}.{alias.name}"
                if importlib.util.find_spec(node.module) and _is_module(full):
                    modules[alias.asname or alias.name] = full
        elif isinstance(node, ast.Import):
            for alias in node.names:
                if alias.name.split(".")[0] == "dyncompare" and alias.asname:
                    modules[alias.asname] = alias.name
    return imported, modules


def _is_module(name: str) -> bool:
    try:
        return importlib.util.find_spec(name) is not None
    except ModuleNotFoundError:
        return False


def attribute_reads(tree: ast.Module, modules: dict[str, str]) -> list[tuple[str, str]]:
    """``(module, attribute)`` of each ``alias.attribute`` read where ``alias`` is a module
    of ``modules`` (names rebound by an assignment anywhere in the notebook are skipped)."""
    rebound = {t.id for node in ast.walk(tree) if isinstance(node, (ast.Assign, ast.AugAssign, ast.AnnAssign))
               for t in (node.targets if isinstance(node, ast.Assign) else [node.target]) if isinstance(t, ast.Name)}
    return [(modules[node.value.id], node.attr) for node in ast.walk(tree)
            if isinstance(node, ast.Attribute) and isinstance(node.value, ast.Name)
            and node.value.id in modules and node.value.id not in rebound]


def test_the_checks_find_a_missing_name():
    tree = ast.parse("from dyncompare.studies import pareto_figures\n"
                     "from dyncompare.reference import validation as V\n"
                     "from dyncompare.plotting import no_such_function\n"
                     "pareto_figures.frontier_table({})\nV.gone_function()\n")
    imported, modules = references(tree)
    assert modules == {"pareto_figures": "dyncompare.studies.pareto_figures", "V": "dyncompare.reference.validation"}
    missing = [(m, n) for m, n in imported if not _has(m, n)] + \
              [(m, a) for m, a in attribute_reads(tree, modules) if not hasattr(importlib.import_module(m), a)]
    assert missing == [("dyncompare.plotting", "no_such_function"), ("dyncompare.reference.validation", "gone_function")]


def _has(module: str, name: str) -> bool:
    return hasattr(importlib.import_module(module), name) or _is_module(f"{module}.{name}")


@pytest.mark.parametrize("path", NOTEBOOKS, ids=[p.stem for p in NOTEBOOKS])
def test_every_library_name_a_notebook_uses_exists(path):
    tree = _source_tree(path)
    imported, modules = references(tree)
    missing = [f"from {m} import {n}" for m, n in imported if not _has(m, n)]
    missing += [f"{m}.{a}" for m, a in attribute_reads(tree, modules) if not hasattr(importlib.import_module(m), a)]
    assert imported, f"{path.name}: no import of dyncompare found (is the parser reading the cells?)"
    assert not missing, f"{path.name} uses names the library does not have: {missing}"
