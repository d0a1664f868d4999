"""No measured number typed by hand in the prose of the book's chapters.

Every digit sequence in a markdown cell of the notebooks below must be one of:

* a ``{glue:text}`key:fmt``` role: the number comes from the run (MyST-NB glue), and the key
  is glued at the top level of a code cell of the same notebook (not inside an ``if``: a key
  missing from the executed notebook fails the book build, which runs with ``-W``);
* part of an identifier (``RK4``, ``x86_64``), a one-digit subscript in an equation
  (``\\omega_0``), or part of a link target;
* a phrase of :data:`ALLOWED` for that notebook, with its reason, which starts with one of
  :data:`CATEGORIES` (genuine non-measurements: an exponent of an equation, a constant of
  mathematics, a parameter default the same cell calls a default, a version, a dimension).

Anything else fails the test, which names the notebook, the cell and the number in its
context. Numbers a chapter states about its own results are glued or written by a code
cell (``display(Markdown(...))``) from the results.

``python tests/test_notebook_prose.py`` lists every digit sequence of every markdown cell
and what it is.
"""

from __future__ import annotations

import ast
import json
import re
import sys
from pathlib import Path

import pytest

NOTEBOOKS_DIR = Path(__file__).resolve().parents[1] / "notebooks"

#: the chapters checked (the Torque and OrbitMultibody chapters are not yet in this list)
NOTEBOOKS = ["scenarioCompareOrbit", "scenarioCompareRwPanels", "validationBasilisk", "sweepOrbitDt",
             "benchmarkScaling", "scenarioCompareParetoRwPanels", "scenarioCompareParetoFlexPanels",
             "scenarioCompareVariableMass"]

#: what an allowed number may be (the first word of its reason)
CATEGORIES = ("exponent", "constant", "default", "version", "dimension")

#: notebook -> [(phrase as written in a markdown cell, reason)]
ALLOWED: dict[str, list[tuple[str, str]]] = {
    "scenarioCompareOrbit": [
        (r"|\boldsymbol r|^3", "exponent: inverse-square gravity, r / |r|^3"),
        (r"\Delta t^4", "exponent: RK4's global error is of order dt^4"),
        (r"m^{-1}", "exponent: the inverse of the mass"),
    ],
    "scenarioCompareRwPanels": [
        ("6x6 hub system", "dimension: three translational and three rotational hub equations"),
        (r"3\,m_{rw}/m", "constant: three wheels, each of mass m_rw"),
        (r"\Delta t^4", "exponent: RK4's global error is of order dt^4"),
    ],
    "validationBasilisk": [
        ("Basilisk 2.12.1", "version: the reference release (PyPI bsk), a citation"),
        (r"K\,t^{1.5}", "exponent: white acceleration noise integrated twice grows as t^1.5"),
        (r"t^{1.5}", "exponent: white acceleration noise integrated twice grows as t^1.5"),
        (r"\cdot 10^{-9}", "constant: nanoseconds to seconds"),
        (r"|\boldsymbol v|^2", "exponent: the bias force is quadratic in the velocity"),
        ("below 1 passes", "constant: a difference/tolerance ratio of one is the tolerance"),
        ("drawn at 1e-18", "constant: the floor dyncompare.plotting.semilogy_floor draws exact zeros at"),
    ],
    "sweepOrbitDt": [
        (r"\mathrm{d}t^4", "exponent: RK4's global error is of order dt^4"),
        ("divides the error by 16", "constant: 2^4, halving the step of a fourth-order method"),
        ("slope 4", "exponent: RK4's order on log-log axes"),
        ("slope -4", "exponent: RK4's order against the cost (cost ~ 1/dt)"),
        (r"d^{-4}", "exponent: the reference's error relative to the smallest step's"),
    ],
    "scenarioCompareParetoFlexPanels": [
        ("the 16-segment arrays", "default: the segment count of Basilisk's own sweep, which that sentence is about"),
    ],
    "benchmarkScaling": [
        ("an exponent below 1", "constant: the exponent of a linear law, the bound a power law fit stays under"),
    ],
}

_GLUE = re.compile(r"\{glue(?::[a-z]+)?\}`([^`]*)`")
_LINK_TARGET = re.compile(r"\]\([^)]*\)")
_ROLE = re.compile(r"\{(?:ref|doc|numref|eq|cite|cite:p|cite:t)\}`([^`<]*)(<[^>]*>)?`")
_MATH = re.compile(r"\$\$.*?\$\$|\$[^$\n]*\$", re.S)
_NUMBER = re.compile(r"\d+(?:\.\d+)?(?:[eE][-+]?\d+)?")
_LATEX_COMMAND = re.compile(r"\\[A-Za-z]+")


def _notebook(name: str) -> dict:
    return json.loads((NOTEBOOKS_DIR / f"{name}.ipynb").read_text(encoding="utf-8"))


def _markdown_cells(nb: dict) -> list[tuple[str, str]]:
    return [(c.get("id", f"#{i}"), "".join(c["source"])) for i, c in enumerate(nb["cells"])
            if c["cell_type"] == "markdown"]


def _glue_key(role_text: str) -> str:
    key = role_text.rsplit(":", 1)[0] if ":" in role_text else role_text
    return key.split("::", 1)[-1]


def _blank(text: str, start: int, end: int) -> str:
    return text[:start] + " " * (end - start) + text[end:]


def classify(name: str) -> list[tuple[str, str, str, str]]:
    """Every digit sequence (and glue role) of the markdown cells of notebook ``name``:
    ``(cell id, text, context, verdict)``; verdict ``UNEXPLAINED`` for the ones the test
    rejects."""
    out = []
    allowed = ALLOWED.get(name, [])
    for cell_id, source in _markdown_cells(_notebook(name)):
        text = source
        for m in _GLUE.finditer(text):
            out.append((cell_id, m.group(0), "", f"from the run (glue key {_glue_key(m.group(1))!r})"))
        text = _GLUE.sub(lambda m: " " * len(m.group(0)), text)
        for phrase, reason in allowed:
            while phrase in text:
                i = text.index(phrase)
                if any(ch.isdigit() for ch in phrase):
                    out.append((cell_id, phrase, "", f"allowed: {reason}"))
                text = _blank(text, i, i + len(phrase))
        text = _LINK_TARGET.sub(lambda m: "]" + " " * (len(m.group(0)) - 1), text)
        text = _ROLE.sub(lambda m: (m.group(1) if m.group(2) else "").ljust(len(m.group(0))), text)
        math_spans = [(m.start(), m.end()) for m in _MATH.finditer(text)]
        for a, b in math_spans:  # LaTeX commands (\times10) are not identifiers around a number
            text = text[:a] + _LATEX_COMMAND.sub(lambda m: " " * len(m.group(0)), text[a:b]) + text[b:]
        for m in _NUMBER.finditer(text):
            in_math = any(a <= m.start() < b for a, b in math_spans)
            before = text[m.start() - 1] if m.start() else " "
            context = source[max(0, m.start() - 40): m.end() + 40].replace("\n", " ")
            if not in_math and (before.isalpha() or before in "_."):
                out.append((cell_id, m.group(0), context, "part of an identifier"))
            elif in_math and before == "_" and len(m.group(0)) == 1:
                out.append((cell_id, m.group(0), context, "a subscript (a label, as in omega_0)"))
            else:
                out.append((cell_id, m.group(0), context, "UNEXPLAINED"))
    return out


def _glued_keys(nb: dict) -> tuple[set[str], list[str], set[str]]:
    """Keys glued at the top level of a code cell, duplicates, keys glued anywhere."""
    top, anywhere, dupes = set(), set(), []
    for cell in nb["cells"]:
        if cell["cell_type"] != "code":
            continue
        tree = ast.parse("".join(cell["source"]))
        for node in ast.walk(tree):
            if isinstance(node, ast.Call) and getattr(node.func, "id", getattr(node.func, "attr", None)) == "glue":
                for kw in node.keywords:
                    if kw.arg is None:
                        continue
                    if kw.arg in anywhere:
                        dupes.append(kw.arg)
                    anywhere.add(kw.arg)
        for stmt in tree.body:
            if isinstance(stmt, ast.Expr):
                for node in ast.walk(stmt):
                    if isinstance(node, ast.Call) and getattr(node.func, "id", None) == "glue":
                        top.update(kw.arg for kw in node.keywords if kw.arg is not None)
    return top, dupes, anywhere


@pytest.mark.parametrize("name", NOTEBOOKS)
def test_no_unexplained_number_in_the_prose(name):
    bad = [f"  cell {cid}: {tok!r} in ...{ctx}..." for cid, tok, ctx, verdict in classify(name)
           if verdict == "UNEXPLAINED"]
    assert not bad, (f"{name}: numbers in markdown cells that are neither glued from the run nor "
                     "explained in ALLOWED:\n" + "\n".join(bad))


@pytest.mark.parametrize("name", NOTEBOOKS)
def test_every_allowed_phrase_is_used_and_has_a_category(name):
    text = "\n".join(src for _, src in _markdown_cells(_notebook(name)))
    for phrase, reason in ALLOWED.get(name, []):
        assert phrase in text, f"{name}: stale ALLOWED entry {phrase!r}"
        assert reason.split(":", 1)[0] in CATEGORIES, f"{name}: {phrase!r}: reason {reason!r} has no category"


@pytest.mark.parametrize("name", NOTEBOOKS)
def test_every_glued_key_in_the_prose_is_glued_unconditionally_once(name):
    nb = _notebook(name)
    top, dupes, _ = _glued_keys(nb)
    assert not dupes, f"{name}: glue keys glued twice: {dupes}"
    used = {_glue_key(m.group(1)) for _, src in _markdown_cells(nb) for m in _GLUE.finditer(src)}
    missing = used - top
    assert not missing, f"{name}: keys used in markdown but not glued at the top level of a code cell: {missing}"


def test_the_checker_rejects_a_typed_number_and_accepts_the_others(tmp_path, monkeypatch):
    cells = [{"cell_type": "markdown", "id": "cell-00", "metadata": {}, "source": [
        "RK4 on x86_64 reaches {glue:text}`err_m:.3g` m, see [the page](../a1.md); slope $\\Delta t^4$; "
        "it took 0.42 s"]},
             {"cell_type": "code", "id": "cell-01", "metadata": {}, "outputs": [], "execution_count": None,
              "source": ["glue(err_m=1.0)\n"]}]
    (tmp_path / "probe.ipynb").write_text(json.dumps({"cells": cells}))
    monkeypatch.setattr(sys.modules[__name__], "NOTEBOOKS_DIR", tmp_path)
    monkeypatch.setitem(ALLOWED, "probe", [(r"\Delta t^4", "exponent: RK4")])
    verdicts = {tok: v for _, tok, _, v in classify("probe")}
    assert verdicts["0.42"] == "UNEXPLAINED"
    assert verdicts["4"] == "part of an identifier" and verdicts["86"] == "part of an identifier"
    assert verdicts[r"\Delta t^4"].startswith("allowed")
    assert "1" not in verdicts  # the link target
    assert [v for v in verdicts.values() if v.startswith("from the run")]
    test_every_glued_key_in_the_prose_is_glued_unconditionally_once("probe")


@pytest.mark.parametrize("name", NOTEBOOKS)
def test_no_control_characters_in_the_sources(name):
    # a "\b" typed into a JSON string became a backspace ("\x08oldsymbol": Math input error)
    for i, cell in enumerate(_notebook(name)["cells"]):
        bad = {repr(ch) for ch in "".join(cell["source"]) if ord(ch) < 32 and ch not in "\n\t"}
        assert not bad, f"{name} cell {i}: control characters {bad}"


def main() -> int:
    unexplained = 0
    for name in NOTEBOOKS:
        print(f"== {name}")
        for cid, tok, ctx, verdict in classify(name):
            unexplained += verdict == "UNEXPLAINED"
            print(f"  {cid}  {tok:<40} {verdict}" + (f"   ...{ctx}..." if verdict == "UNEXPLAINED" else ""))
    print(f"{unexplained} unexplained")
    return 1 if unexplained else 0


if __name__ == "__main__":
    sys.exit(main())
