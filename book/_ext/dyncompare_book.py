"""Sphinx extension: tables read from ``results/`` when the book is built.

Numbers never get retyped into the book: these directives read the files the notebooks
wrote (``make book``: ``dyncompare run-all --save-timing``, ``dyncompare bench-basilisk``)
at build time. The rows come from :mod:`dyncompare_tables` (no Sphinx there, tested on
made-up results); a missing source shows "not run", never an empty cell.

``{dyncompare-findings}``
    The headline result of each scenario: ours, Basilisk's engines computed in the same
    build (``results/validationBasilisk.json``), and the figure of the Basilisk 2.12.1
    scenario documentation.
``{dyncompare-validation}``
    Per validated case, how far our engines are from Basilisk's (same build).
``{dyncompare-chapters}``
    The registered scenarios in book order, linked to their chapters, with the first
    sentence of each scenario module's docstring.
``{dyncompare-overview}``
    One row per scenario (per regime where a scenario has regimes) from
    ``results/<scenario>.json``.
``{dyncompare-runtime}``
    Every runtime CSV present (``<notebook>_runtime.csv``, ``basilisk_runtime.csv``,
    ``scaling_runtime.csv``), three significant figures, with the speedup explained.
``{dyncompare-machine}``
    ``results/machine.json`` (written by ``dyncompare machine``), flattened to key/value rows.

The results folder is the config value ``dyncompare_results_dir`` (default: the
repository's ``results/``). Pages using these directives are re-read on every build.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path
from typing import Any

from docutils import nodes
from sphinx import addnodes
from sphinx.util import logging
from sphinx.util.docutils import SphinxDirective

sys.path.insert(0, str(Path(__file__).resolve().parent))
from dyncompare_tables import (  # noqa: E402
    ABSENT,
    EXTRA_RUNTIME_CSVS,
    NOT_DOCUMENTED,
    NOT_RUN,
    OVERVIEW_COLUMNS,
    OVERVIEW_DISPLAY,
    SPEEDUP,
    SPEEDUP_CAPTION,
    VALIDATION_COLUMNS,
    documented_figures,
    findings_rows,
    flatten,
    format_value,
    overview_rows,
    read_csv,
    readable_case,
    regime_label,
    runtime_rows,
    short_title,
    validation_rows,
)

__all__ = [
    "ABSENT", "NOT_DOCUMENTED", "NOT_RUN", "OVERVIEW_COLUMNS", "findings_rows", "flatten", "format_value",
    "overview_rows", "read_csv", "readable_case", "documented_figures", "regime_label", "runtime_rows", "short_title", "validation_rows", "setup",
]

logger = logging.getLogger(__name__)
STATIC_DIR = Path(__file__).resolve().parent / "static"


# ---------------------------------------------------------------- docutils


def _cell(content: Any, classes=()) -> nodes.entry:
    """A table cell: text, a node, or a list of them (one paragraph each)."""
    entry = nodes.entry(classes=list(classes))
    for part in content if isinstance(content, list) else [content]:
        if isinstance(part, nodes.paragraph):
            entry += part
        elif isinstance(part, nodes.Node):
            entry += nodes.paragraph("", "", part)
        else:
            entry += nodes.paragraph(text=str(part))
    return entry


def build_table(header: list[Any], rows: list[list[Any]], title: str | None = None, classes=(),
                groups: list[tuple[str, int]] | None = None) -> nodes.table:
    """A docutils table; ``groups`` is an optional first header row of (text, columns spanned)."""
    table = nodes.table(classes=["dyncompare-table", *classes])
    if title:
        table += nodes.title(text=title)
    group = nodes.tgroup(cols=len(header))
    table += group
    for _ in header:
        group += nodes.colspec(colwidth=1)
    thead = nodes.thead()
    group += thead
    if groups:
        grow = nodes.row()
        for text, span in groups:
            entry = _cell(text, classes=["dyncompare-group"] if text else [])
            if span > 1:
                entry["morecols"] = span - 1
            grow += entry
        thead += grow
    hrow = nodes.row()
    for h in header:
        hrow += _cell(h)
    thead += hrow
    tbody = nodes.tbody()
    group += tbody
    for r in rows:
        row = nodes.row()
        cells = list(r)[: len(header)]
        for c in cells + [ABSENT] * (len(header) - len(cells)):  # docutils needs exactly one entry per column
            row += _cell(c)
        tbody += row
    return table


def _spans(labels: list[str]) -> list[tuple[str, int]]:
    """Consecutive equal group labels merged: ["", "a", "a"] -> [("", 1), ("a", 2)]."""
    out: list[tuple[str, int]] = []
    for label in labels:
        if out and label and out[-1][0] == label:
            out[-1] = (label, out[-1][1] + 1)
        else:
            out.append((label, 1))
    return out


def _literal_paragraph(*parts: str | tuple[str]) -> nodes.paragraph:
    """A paragraph from text pieces; 1-tuples become inline code."""
    para = nodes.paragraph()
    for part in parts:
        para += nodes.literal(text=part[0]) if isinstance(part, tuple) else nodes.Text(part)
    return para


def _caption(text: str) -> nodes.paragraph:
    return nodes.paragraph(text=text, classes=["dyncompare-caption"])


class _ResultsDirective(SphinxDirective):
    has_content = False
    required_arguments = 0
    optional_arguments = 0

    @property
    def results_dir(self) -> Path:
        configured = self.config.dyncompare_results_dir
        if configured:
            return Path(configured)
        from dyncompare.paths import RESULTS_DIR

        return RESULTS_DIR

    def scenarios(self):
        from dyncompare.scenarios.registry import SCENARIOS

        return list(SCENARIOS.values())

    def notebooks(self):
        from dyncompare.scenarios.registry import notebooks

        return list(notebooks().values())

    def run(self) -> list[nodes.Node]:
        docs = getattr(self.env, "dyncompare_result_docs", set())
        docs.add(self.env.docname)
        self.env.dyncompare_result_docs = docs
        return self.make()

    def note(self, path: Path) -> None:
        if path.is_file():
            self.env.note_dependency(str(path))

    def warn(self, message: str) -> None:
        logger.warning(f"{self.name}: {message}", location=(self.env.docname, self.lineno))

    def chapter_link(self, name: str, text: str) -> nodes.Node:
        """``text`` linked to the chapter of notebook ``name`` when it is in the book."""
        docname = f"book/generated/{name}"
        if docname not in self.env.found_docs:
            return nodes.Text(text)
        ref = addnodes.pending_xref(
            "", refdomain="std", reftype="doc", reftarget=f"/{docname}", refexplicit=True, refwarn=True
        )
        ref += nodes.inline(text=text)
        return ref

    def scenario_cell(self, name: str, title: str, regime: str | None) -> list[nodes.Node]:
        """The short scenario title linked to its chapter, the regime in words below it."""
        parts: list[nodes.Node] = [nodes.paragraph("", "", self.chapter_link(name, short_title(title)))]
        if regime and regime != ABSENT:
            parts.append(nodes.paragraph(text=regime_label(regime), classes=["dyncompare-regime"]))
        return parts

    def make(self) -> list[nodes.Node]:  # pragma: no cover - abstract
        raise NotImplementedError


class OverviewDirective(_ResultsDirective):
    """The results overview: one row per scenario (and regime)."""

    def make(self) -> list[nodes.Node]:
        rows = overview_rows(self.results_dir, self.scenarios())
        body = []
        for row in rows:
            self.note(row["path"])
            if row["status"] == "invalid":
                self.warn(f"{row['path']} is {row['error']}")
            body.append([self.scenario_cell(row["name"], row["title"], row["regime"]), row["dt"], *row["cells"]])
        header = ["scenario", "dt [s]", *[h for _, h in OVERVIEW_DISPLAY]]
        groups = _spans(["", "", *[g for g, _ in OVERVIEW_DISPLAY]])
        return [build_table(header, body, classes=["dyncompare-overview"], groups=groups)]


class FindingsDirective(_ResultsDirective):
    """The headline result of each scenario: ours, Basilisk's in this build, documented."""

    def make(self) -> list[nodes.Node]:
        for name in [info.name for info in self.scenarios()] + ["validationBasilisk"]:
            self.note(self.results_dir / f"{name}.json")
        rows = findings_rows(self.results_dir, self.scenarios())
        body = []
        for row in rows:
            for problem in row["problems"]:
                self.warn(problem)
            body.append([self.scenario_cell(row["scenario"], row["title"], row["regime"]), row["quantity"],
                         row["ours"], row["basilisk"], row["documented"]])
        header = ["scenario", "maximum over the run of", "ours", "Basilisk's engines", "Basilisk documentation"]
        groups = [("", 2), ("computed in this build", 2), ("Basilisk 2.12.1", 1)]
        return [build_table(header, body, classes=["dyncompare-findings"], groups=groups)]


class ValidationDirective(_ResultsDirective):
    """Per validated case: our engines against Basilisk's, from validationBasilisk.json."""

    def make(self) -> list[nodes.Node]:
        self.note(self.results_dir / "validationBasilisk.json")
        status, rows = validation_rows(self.results_dir, self.scenarios())
        if status not in ("ok", NOT_RUN):
            self.warn(f"validationBasilisk.json is {status}")
        body = [[self.scenario_cell(r["scenario"], r["title"], r["regime"]), *r["cells"], r["verdict"]]
                for r in rows]
        pairs = [h.split(": ") for h, _, _ in VALIDATION_COLUMNS]
        header = ["case", *[q for _, q in pairs], "tolerances"]
        groups = _spans(["", *[p for p, _ in pairs], ""])
        out: list[nodes.Node] = [build_table(header, body, classes=["dyncompare-validation"], groups=groups)]
        if status == NOT_RUN:
            out.append(_literal_paragraph(
                "Not run in this build: ", ("make book",), " installs Basilisk (PyPI bsk 2.12.1) and runs the "
                "validation; it was built with ", ("BASILISK=0",), " or without the basilisk extra."))
        return out


def scenario_summary(info) -> str:
    """First sentence of the scenario module's docstring, without its leading ``name:``."""
    try:
        doc = info.load().__doc__ or ""
    except ImportError:
        return ""
    first = doc.strip().split("\n\n")[0].replace("\n", " ").strip()
    prefix = f"{info.name}:"
    if first.startswith(prefix):
        first = first[len(prefix):].strip()
    return first[:1].upper() + first[1:]


class ChaptersDirective(_ResultsDirective):
    """The registered scenarios in book order, each linked to its chapter, with its summary."""

    def make(self) -> list[nodes.Node]:
        items = nodes.bullet_list()
        for info in self.scenarios():
            para = nodes.paragraph()
            if f"book/generated/{info.name}" in self.env.found_docs:
                para += self.chapter_link(info.name, info.title)
            else:
                para += nodes.Text(f"{info.title} (not built)")
            para += nodes.Text(" (")
            para += nodes.literal(text=info.name)
            para += nodes.Text(")")
            summary = scenario_summary(info)
            if summary:
                para += nodes.Text(f": {summary}")
            items += nodes.list_item("", para)
        return [items]


class RuntimeDirective(_ResultsDirective):
    """Every runtime CSV of the book's notebooks and benchmarks, three significant figures."""

    def sources(self) -> list[tuple[Path, str, str]]:
        out = []
        for info in self.notebooks():
            out.append((self.results_dir / f"{info.name}_runtime.csv", info.title, SPEEDUP_CAPTION))
        for name, (title, caption) in EXTRA_RUNTIME_CSVS.items():
            out.append((self.results_dir / name, title, caption))
        return out

    def make(self) -> list[nodes.Node]:
        out: list[nodes.Node] = []
        explained = False
        for path, title, caption in self.sources():
            if not path.is_file():
                continue
            self.note(path)
            header, rows = runtime_rows(path, {info.name: info.title for info in self.notebooks()})
            if not header or not rows:
                self.warn(f"{path} has no data rows")
                continue
            out.append(build_table(header, rows, title=f"{title} ({path.name})", classes=["dyncompare-runtime"]))
            if SPEEDUP in header:
                if not explained:
                    out.append(_caption(caption))
                    explained = True
            else:
                out.append(_caption(caption))
        if not out:
            out.append(_literal_paragraph("No runtime tables yet: ", ("make book",), " (or ",
                                          ("make comparison-runtime-tables",), ") writes them."))
        return out


class MachineDirective(_ResultsDirective):
    """``results/machine.json`` as key/value rows."""

    def make(self) -> list[nodes.Node]:
        path = self.results_dir / "machine.json"
        if not path.is_file():
            return [_literal_paragraph(
                "No machine description yet: ", ("make comparison-runtime-tables",), " (or ",
                ("dyncompare machine",), ") writes ", ("results/machine.json",), ".")]
        self.note(path)
        try:
            data = json.loads(path.read_text())
        except (OSError, ValueError) as exc:
            self.warn(f"{path} is not valid JSON: {exc}")
            return [nodes.paragraph(text=f"{path.name} is not valid JSON.")]
        return [build_table(["key", "value"], [list(kv) for kv in flatten(data)], title="results/machine.json",
                            classes=["dyncompare-machine"])]


def _always_reread(app, env, added, changed, removed):
    """Results change without any source changing: re-read the pages that show them."""
    return sorted(getattr(env, "dyncompare_result_docs", set()) - set(removed))


def _purge(app, env, docname):
    getattr(env, "dyncompare_result_docs", set()).discard(docname)


def _merge(app, env, docnames, other):
    env.dyncompare_result_docs = getattr(env, "dyncompare_result_docs", set()) | getattr(
        other, "dyncompare_result_docs", set()
    )


def _add_static(app):
    if STATIC_DIR.is_dir() and str(STATIC_DIR) not in app.config.html_static_path:
        app.config.html_static_path.append(str(STATIC_DIR))


def setup(app):
    app.add_config_value("dyncompare_results_dir", "", "env")
    app.connect("builder-inited", _add_static)
    app.add_css_file("dyncompare.css")
    app.add_directive("dyncompare-findings", FindingsDirective)
    app.add_directive("dyncompare-validation", ValidationDirective)
    app.add_directive("dyncompare-chapters", ChaptersDirective)
    app.add_directive("dyncompare-overview", OverviewDirective)
    app.add_directive("dyncompare-runtime", RuntimeDirective)
    app.add_directive("dyncompare-machine", MachineDirective)
    app.connect("env-get-outdated", _always_reread)
    app.connect("env-purge-doc", _purge)
    app.connect("env-merge-info", _merge)
    return {"version": "0.1", "parallel_read_safe": True, "parallel_write_safe": True, "env_version": 1}
