"""Tables for notebooks and the book, generated from the JSON and CSV results."""

from __future__ import annotations

import csv
import json
import math
import re
from pathlib import Path
from typing import Any, Callable, Iterable


def format_value(v: Any) -> str:
    """Numbers in scientific notation with 4 significant digits; the rest as text."""
    if isinstance(v, bool) or v is None:
        return str(v)
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        return f"{v:.4e}" if (v != 0 and (abs(v) < 1e-3 or abs(v) >= 1e5)) else f"{v:.6g}"
    return str(v)


#: a table cell that is one number: signed or not, in e-notation or not, or a percentage
NUMBER_CELL = re.compile(r"[+-]?(\d+\.?\d*|\.\d+)([eE][+-]?\d+)?( ?%)?")
#: the inline element a number cell is wrapped in (book/_ext/static/dyncompare.css keeps it on one
#: line: a narrow column otherwise breaks ``5.6526e-08`` after its hyphen)
NUMBER_SPAN = '<span class="dc-num">{}</span>'


#: a number in e-notation inside a longer cell (``rkf45 tol=1e-05``, ``2.89e-14 (near floor)``): where
#: a narrow column breaks such a cell, it breaks after the exponent's hyphen unless the number is wrapped
E_NUMBER = re.compile(r"(?<![\w.])[+-]?(\d+\.?\d*|\.\d+)[eE][+-]?\d+(?![\w.])")


def table_cell(value: Any) -> str:
    """One cell of :func:`markdown_table`: :func:`format_value`; a cell that is one number wrapped
    in :data:`NUMBER_SPAN`, and so is each number in e-notation of a text cell (not inside a
    code span, nor in a cell that already holds markup)."""
    text = format_value(value)
    if NUMBER_CELL.fullmatch(text):
        return NUMBER_SPAN.format(text)
    if "`" in text or "<" in text:
        return text
    return E_NUMBER.sub(lambda m: NUMBER_SPAN.format(m.group(0)), text)


def markdown_table(header: list[str], rows: Iterable[Iterable[Any]]) -> str:
    """A Markdown pipe table; each cell holding one number is an unbreakable inline element
    (:func:`table_cell`), so that the book never splits a number across two lines."""
    lines = ["| " + " | ".join(header) + " |", "|" + "|".join(" --- " for _ in header) + "|"]
    for row in rows:
        lines.append("| " + " | ".join(table_cell(v) for v in row) + " |")
    return "\n".join(lines) + "\n"


def metrics_table(summary: dict[str, Any], columns: list[str] | None = None) -> str:
    """The scalar metrics of a JSON summary as a Markdown table.

    With ``columns`` (e.g. ``["compact", "extended"]``) each column is a sub-dictionary.
    """
    skip = {"scenario", "parameters", "provenance", "final_state"}
    if columns is None:
        rows = [(k, v) for k, v in summary.items() if k not in skip and not isinstance(v, dict)]
        return markdown_table(["metric", "value"], rows)
    keys = [k for k, v in summary[columns[0]].items() if k not in skip and not isinstance(v, dict)]
    rows = [[k] + [summary[c][k] for c in columns] for k in keys]
    return markdown_table(["metric"] + columns, rows)


def runtime_table(csv_path: Path, *, book: bool = False) -> str:
    """A runtime CSV as a Markdown table, or a note on how to generate it.

    ``book=True``: the form of the book chapters (:func:`book_runtime_table`: three
    significant figures, the ratios explained)."""
    csv_path = Path(csv_path)
    if book:
        return book_runtime_table(csv_path)
    if not csv_path.exists():
        return (f"*No runtime table yet: `{csv_path.name}` is written by "
                "`make comparison-runtime-tables` (or `save_timing=True`).*\n")
    with csv_path.open() as fh:
        rows = list(csv.reader(fh))
    return markdown_table(rows[0], rows[1:])


# ----------------------------------------------------------------------------- book form
#: header of a scenario runtime CSV after its first column (the contract; :ref:`runtime protocol <conventions-runtime>`)
SCENARIO_RUNTIME_HEADER = ["BSM [s]", "MuJoCo [s]", "Speedup (BSM/MuJoCo)"]
#: the inverse ratio the book shows beside ``Speedup (BSM/MuJoCo)``
INVERSE_RATIO_HEADER = "MuJoCo/BSM"

SCENARIO_RATIO_NOTE = (
    "*Speedup (BSM/MuJoCo)* is the CSV's column: the BSM time divided by the MuJoCo time, so below 1 the BSM "
    "is the faster engine. *MuJoCo/BSM* is its inverse: how many times faster the BSM is (below 1: how much "
    "slower). Medians of the runtime protocol (propagation alone, recorders off), on the machine that built "
    "this page."
)
BASILISK_RATIO_NOTE = (
    "*Speedup BSM (Basilisk/ours)* is Basilisk's `spacecraft` time divided by our BSM's, *Speedup MuJoCo "
    "(MJScene/ours)* `MJScene`'s time divided by our MuJoCo engine's: above 1 ours is the faster one."
)
BASILISK_RANGE_NOTE = (
    "In brackets: the lowest and highest value of the ratio within one pass of the interleaved trials "
    "(each pass runs every engine once, one after the other), the spread of a single reading on this machine; "
    "the ratio itself is that of the medians."
)
BASILISK_CHAIN_NOTE = (
    "For the hinged chains (scenarioCompareFlexPanels) Basilisk's spacecraft carries each chain as an "
    "nHingedRigidBodyStateEffector; *Basilisk NDOF* is the same spacecraft with spinningBodyNDOFStateEffector "
    "chains, its ratio over our BSM's time beside it. The last column is our MuJoCo engine's time over that of "
    "MuJoCo's own C stages alone at the same states (the stages our engine calls, without the loads it writes; "
    "the same derivative on these free-floating cases), the median of short alternating trials measured after "
    "the others: at 1 our engine adds nothing to MuJoCo's stages, and its speedup over MJScene is the largest "
    "that any engine evaluating those stages can have."
)
CSV_PRECISION_NOTE = (
    "Times as the CSV rounds them (four decimals of a second; fewer than three significant figures below "
    "0.01 s): the JSON with the unrounded medians is not beside it."
)


def significant(value: float, digits: int = 3) -> str:
    """``value`` with ``digits`` significant figures, in positional notation from 1e-5 to
    below 1e6 (trailing zeros kept: ``0.0500``), scientific notation outside."""
    v = float(value)
    if v == 0.0 or not math.isfinite(v):
        return f"{v:g}"
    rounded = float(f"{v:.{digits - 1}e}")
    exponent = math.floor(math.log10(abs(rounded)))
    if -5 <= exponent < digits:
        return f"{rounded:.{digits - 1 - exponent}f}"
    if digits <= exponent < 6:
        return f"{rounded:.0f}"
    return f"{rounded:.{digits - 1}e}"


def _read_csv(csv_path: Path) -> tuple[list[str], list[list[str]]]:
    with csv_path.open(newline="") as fh:
        rows = list(csv.reader(fh))
    return rows[0], rows[1:]


def _sidecar(csv_path: Path) -> dict | None:
    """The JSON written beside a runtime CSV (same stem) with the unrounded medians, if any."""
    path = csv_path.with_suffix(".json")
    try:
        data = json.loads(path.read_text())
    except (OSError, ValueError):
        return None
    return data if isinstance(data, dict) else None


def _table(header: list[str], rows: list[list[str]], notes: list[str]) -> str:
    lines = ["| " + " | ".join(header) + " |", "|" + "|".join(" --- " for _ in header) + "|"]
    lines += ["| " + " | ".join(r) + " |" for r in rows]
    return "\n".join(lines) + "\n\n" + "\n\n".join(notes) + "\n"


def _scenario_rows(header, rows, sidecar) -> tuple[list[str], list[list[str]], list[str]]:
    exact = {}
    if sidecar is not None:
        exact = {r.get("case"): r for r in sidecar.get("rows", []) if isinstance(r, dict)}
    out, notes = [], [SCENARIO_RATIO_NOTE]
    from_csv = False
    for case, bsm_txt, mj_txt, ratio_txt in rows:
        r = exact.get(case)
        if r is not None:
            bsm_s, mj_s = float(r["bsm_s"]), float(r["mujoco_s"])
            ratio = bsm_s / mj_s if mj_s > 0 else math.inf
            inverse = mj_s / bsm_s if bsm_s > 0 else math.inf
            out.append([case, significant(bsm_s), significant(mj_s), significant(ratio), significant(inverse)])
        else:  # the CSV's own digits, no more (its rounding may leave one significant figure)
            from_csv = True
            bsm_s, mj_s = float(bsm_txt), float(mj_txt)
            inverse = significant(mj_s / bsm_s, 2) if bsm_s > 0 else "-"
            out.append([case, bsm_txt, mj_txt, ratio_txt, inverse])
    if from_csv:
        notes.append(CSV_PRECISION_NOTE)
    return header + [INVERSE_RATIO_HEADER], out, notes


def _basilisk_rows(header, rows, sidecar) -> tuple[list[str], list[list[str]], list[str]]:
    cases = (sidecar or {}).get("cases", {})
    keys = ("bsm_s", "basilisk_bsm_s", "mujoco_s", "basilisk_mjscene_s")
    out, from_csv, ranged = [], False, False
    for row in rows:
        c = cases.get(row[0]) if isinstance(cases, dict) else None
        if isinstance(c, dict) and all(k in c for k in keys):
            times = [float(c[k]) for k in keys]
            ratios = [ratio_with_range(times[1] / times[0], c.get("speedup_bsm_trials")),
                      ratio_with_range(times[3] / times[2], c.get("speedup_mujoco_trials"))]
            # columns after the seventh (Basilisk's NDOF build of a chain case, "-" otherwise)
            extra = ([significant(float(c["basilisk_ndof_s"])),
                      ratio_with_range(float(c["basilisk_ndof_s"]) / times[0], c.get("speedup_ndof_trials"))]
                     if "basilisk_ndof_s" in c else list(row[7:9]))
            if "mujoco_over_stages" in c:  # ours over MuJoCo's stages alone
                extra.append(ratio_with_range(float(c["mujoco_over_stages"]), c.get("mujoco_over_stages_trials")))
            else:
                extra += list(row[9:])
            ranged = ranged or any(f"{k}_trials" in c for k in ("speedup_bsm", "speedup_mujoco"))
            out.append([row[0]] + [significant(v) for v in times] + ratios + extra)
        else:  # the CSV's own digits
            from_csv = True
            out.append(list(row))
    notes = ([BASILISK_RATIO_NOTE] + ([BASILISK_RANGE_NOTE] if ranged else [])
             + ([CSV_PRECISION_NOTE] if from_csv else []))
    if len(header) > 7:
        notes.insert(1, BASILISK_CHAIN_NOTE)
    return header, out, notes


def ratio_with_range(ratio: float, passes: Any, fmt: Callable[[float], str] = significant) -> str:
    """A ratio, followed by the range of its per-pass values ``(lo–hi)`` when there are two or
    more (``speedup_*_trials`` of ``dyncompare bench-basilisk``, ``speedup_trials`` of the
    Pareto side by side), the whole kept on one line (:data:`NUMBER_SPAN`); ``fmt`` formats
    each number."""
    cell = fmt(ratio)
    if isinstance(passes, list) and len(passes) > 1 and all(isinstance(v, (int, float)) for v in passes):
        return NUMBER_SPAN.format(f"{cell} ({fmt(min(passes))}–{fmt(max(passes))})")
    return cell


def _number_or_text(text: str) -> str:
    try:
        v = float(text)
    except ValueError:
        return text
    return text if text.strip().lstrip("-").isdigit() else significant(v)


def book_runtime_table(csv_path: Path) -> str:
    """A runtime CSV as the book shows it: three significant figures, the ratios explained
    under the table; or a note on how to generate it.

    * a scenario's ``<scenario>_runtime.csv`` gains the inverse ratio ``MuJoCo/BSM`` beside
      the contract's ``Speedup (BSM/MuJoCo)`` (BSM time over MuJoCo time);
    * ``basilisk_runtime.csv`` keeps its columns (Basilisk time over ours);
    * any other CSV (``scaling_runtime.csv``) has its numbers at three significant figures.

    The times come from the JSON written beside the CSV (same stem) when it holds the
    unrounded medians, else from the CSV itself (then a note says so). The CSV is not
    changed.
    """
    csv_path = Path(csv_path)
    if not csv_path.exists():
        return runtime_table(csv_path)
    header, rows = _read_csv(csv_path)
    sidecar = _sidecar(csv_path)
    if header[1:] == SCENARIO_RUNTIME_HEADER:
        header, out, notes = _scenario_rows(header, rows, sidecar)
    elif header[1:5] == ["BSM (ours) [s]", "Basilisk spacecraft [s]", "MuJoCo (ours) [s]", "Basilisk MJScene [s]"]:
        header, out, notes = _basilisk_rows(header, rows, sidecar)
    else:
        out, notes = [[_number_or_text(x) for x in row] for row in rows], []
    return _table(header, out, notes)
