"""The data of the book's generated tables, read from ``results/`` (no Sphinx here).

:mod:`dyncompare_book` turns these rows into tables when the book is built. Every
function takes the results folder and returns text cells, formatted one way
(:func:`format_value`: three significant figures, scientific outside [1e-3, 1e4)); a
missing source is a cell saying so (:data:`NOT_RUN`), never an empty one.
"""

from __future__ import annotations

import csv
import json
import math
from pathlib import Path
from typing import Any, Iterable

NOT_RUN = "not run"
#: a figure the Basilisk documentation does not give
NOT_DOCUMENTED = "not stated"
#: the quantity does not exist for this case (a point mass has no attitude)
ABSENT = "—"

#: (column header, candidate JSON keys). The two scenarios name the CoM difference differently.
OVERVIEW_COLUMNS: tuple[tuple[str, tuple[str, ...]], ...] = (
    ("Samples", ("n_samples",)),
    ("BSM vs Kepler [m]", ("bsm_vs_kepler_max_m",)),
    ("MuJoCo vs Kepler [m]", ("mujoco_vs_kepler_max_m",)),
    ("BSM vs MuJoCo CoM [m]", ("cross_engine_position_max_m", "cross_engine_orbit_max_m")),
    ("BSM vs MuJoCo attitude [rad]", ("cross_engine_attitude_max_rad",)),
    ("BSM vs MuJoCo wheel speed [rad/s]", ("cross_engine_wheel_speed_max_radps",)),
)
#: how the overview shows those columns: (group header, column header) in the same order
OVERVIEW_DISPLAY: tuple[tuple[str, str], ...] = (
    ("", "samples"),
    ("CoM vs Kepler", "BSM [m]"),
    ("CoM vs Kepler", "MuJoCo [m]"),
    ("BSM vs MuJoCo", "CoM [m]"),
    ("BSM vs MuJoCo", "hub attitude [rad]"),
    ("BSM vs MuJoCo", "wheel speeds [rad/s]"),
)

#: The landing page's headline results: (scenario, regime, what, our JSON key, where the
#: Basilisk value is in a validationBasilisk.json case, key of the documented figure).
#: a Basilisk path of :data:`HEADLINES` starting here is read from the top of
#: ``validationBasilisk.json``, not from the scenario's case there
VALIDATION_ROOT = "/"
HEADLINES: tuple[tuple[str, str | None, str, str | tuple[str, ...], tuple[str, ...], str], ...] = (
    ("scenarioCompareOrbit", None, "CoM vs Kepler, BSM [m]", "bsm_vs_kepler_max_m",
     ("vs_truth", "basilisk_bsm"), "bsm_vs_kepler_max_m"),
    ("scenarioCompareOrbit", None, "CoM, BSM vs MuJoCo [m]", "cross_engine_position_max_m",
     ("cross_engine_basilisk", "com_position_m"), "cross_engine_position_max_m"),
    ("scenarioCompareTorque", "orbiting", "hub attitude, BSM vs MuJoCo [rad]", "cross_engine_attitude_max_rad",
     ("cross_engine_basilisk", "attitude_rad"), "cross_engine_attitude_max_rad"),
    ("scenarioCompareTorque", "at_rest", "hub attitude, BSM vs MuJoCo [rad]", "cross_engine_attitude_max_rad",
     ("cross_engine_basilisk", "attitude_rad"), "cross_engine_attitude_max_rad"),
    ("scenarioCompareRwPanels", None, "hub attitude, BSM vs MuJoCo [rad]", "cross_engine_attitude_max_rad",
     ("cross_engine_basilisk", "attitude_rad"), "cross_engine_attitude_max_rad"),
    ("scenarioCompareFlexPanels", None, "hub attitude, BSM vs MuJoCo, largest over N [rad]",
     "cross_engine_attitude_max_rad", ("cross_engine_basilisk", "attitude_rad"), "cross_engine_attitude_max_rad"),
    ("scenarioCompareOrbitMultibody", "compact", "hub attitude, BSM vs MuJoCo [rad]",
     "cross_engine_attitude_max_rad", ("cross_engine_basilisk", "attitude_rad"), "cross_engine_attitude_max_rad"),
    ("scenarioCompareOrbitMultibody", "extended", "hub attitude, BSM vs MuJoCo [rad]",
     "cross_engine_attitude_max_rad", ("cross_engine_basilisk", "attitude_rad"), "cross_engine_attitude_max_rad"),
    ("scenarioCompareOrbitMultibody", "extended", "wheel speeds, BSM vs MuJoCo [rad/s]",
     "cross_engine_wheel_speed_max_radps", ("cross_engine_basilisk", "wheel_speed_radps"),
     "cross_engine_wheel_speed_max_radps"),
    # Basilisk has this case on its BSM only: its figure is the BSM's, from the validation's own section
    ("scenarioCompareVariableMass", None, "angle to the velocity frame at the end, BSM [rad]",
     ("bsm", "angle_to_velocity_frame_rad"), (VALIDATION_ROOT, "variable_mass", "burn", "basilisk_bsm",
                                              "angle_to_velocity_frame_rad"), "angle_to_velocity_frame_rad"),
)

#: The runtime CSVs that are not ``<notebook>_runtime.csv``: file -> (title, caption).
EXTRA_RUNTIME_CSVS = {
    "basilisk_runtime.csv": (
        "Our engines beside Basilisk's C++ engines",
        "The same cases on Basilisk's spacecraft (back-substitution) and MJScene (MuJoCo), same RK4, step and "
        "horizon, under the same protocol (dyncompare bench-basilisk, part of make book), with trials of at least "
        "0.2 s (a shorter propagation is repeated back to back within its trial and timed as the mean; "
        "basilisk_runtime.json records the repeats and every trial). Each ratio is "
        "Basilisk's time over ours: above 1, our engine is faster; in brackets, where recorded, its lowest and "
        "highest value within one pass of the trials (a pass runs every engine of the case once), how far a single "
        "reading moves on this machine. For the hinged chains, Basilisk NDOF is the spacecraft with "
        "spinningBodyNDOFStateEffector chains, and the last column is our MuJoCo engine's time over that of "
        "MuJoCo's own stages alone at the same states (measured apart, in short alternating trials): at 1 our "
        "engine adds nothing to MuJoCo's stages, and its speedup over MJScene is the largest any engine that "
        "evaluates them can have.",
    ),
    "scaling_runtime.csv": (
        "Cost per RK4 step against the number of panels",
        "Microseconds per RK4 step of a free-floating hub with a ring of identical panels (benchmarkScaling).",
    ),
}
SPEEDUP = "Speedup (BSM/MuJoCo)"
INVERSE = "MuJoCo/BSM"
SPEEDUP_CAPTION = (
    f"{SPEEDUP} is the BSM time divided by the MuJoCo time (Basilisk's definition, kept as the CSV header): "
    "below 1 the BSM is faster, e.g. 0.08 means the BSM needs 8 % of MuJoCo's time. "
    f"{INVERSE} is its inverse, how many times faster the BSM is (0.08 gives 12.5)."
)


# ---------------------------------------------------------------- formatting


def format_value(value: Any) -> str:
    """One number format for every generated table: integers as they are; floats to three
    significant figures, positional in [1e-3, 1e4) (``0.0305``, ``0.794``, ``123``),
    scientific outside it (``5.19e-8``, ``1.16e4``); None as :data:`ABSENT`."""
    if value is None:
        return ABSENT
    if isinstance(value, bool):
        return str(value)
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        if not math.isfinite(value):
            return str(value)
        if value == 0.0:
            return "0"
        rounded = float(f"{value:.3g}")
        if 1e-3 <= abs(rounded) < 1e4:
            decimals = max(0, 2 - math.floor(math.log10(abs(rounded))))
            return f"{rounded:.{decimals}f}"
        mantissa, exponent = f"{value:.2e}".split("e")
        return f"{mantissa}e{int(exponent)}"
    if isinstance(value, list):
        return "[" + ", ".join(format_value(v) for v in value) + "]"
    return str(value)


def format_parameter(value: Any) -> str:
    """A parameter as given (``0.1``, ``10``): parameters are exact, not measurements."""
    if isinstance(value, float) and math.isfinite(value):
        return f"{value:g}"
    return format_value(value)


def format_text_number(text: str) -> str:
    """A number written as text in a CSV, in :func:`format_value`'s format (text stays)."""
    try:
        number = float(text)
    except ValueError:
        return text
    return format_value(int(number)) if text.strip().lstrip("-").isdigit() else format_value(number)


def regime_label(regime: str) -> str:
    """``at_rest`` -> ``at rest``: identifiers never reach a reader."""
    return regime.replace("_", " ")


def short_title(title: str) -> str:
    """A registry title up to its first comma (``Torque-driven rigid body, orbiting and at
    rest`` -> ``Torque-driven rigid body``): the regime has its own line."""
    return title.split(",")[0].strip()


# ---------------------------------------------------------------- reading results


def read_json(path: Path) -> tuple[dict | None, str | None]:
    """``(data, None)``, ``(None, NOT_RUN)`` when missing, ``(None, error)`` when invalid."""
    if not path.is_file():
        return None, NOT_RUN
    try:
        data = json.loads(path.read_text())
    except (OSError, ValueError) as exc:
        return None, f"not valid JSON: {exc}"
    if not isinstance(data, dict):
        return None, "not valid JSON: top level is not an object"
    return data, None


def _first(data: dict, keys: Iterable[str]) -> Any:
    for key in keys:
        if key in data:
            return data[key]
    return None


def _dig(data: Any, path: Iterable[str]) -> Any:
    for key in path:
        if not isinstance(data, dict) or key not in data:
            return None
        data = data[key]
    return data


def overview_rows(results_dir: Path, scenarios) -> list[dict]:
    """Rows of the overview table.

    Each row: ``name``, ``title``, ``regime``, ``dt`` and one cell per
    :data:`OVERVIEW_COLUMNS`; ``status`` is ``"ok"``, ``"not run"`` or ``"invalid"``
    (with ``error``).
    """
    rows = []
    for info in scenarios:
        path = Path(results_dir) / f"{info.name}.json"
        base = {"name": info.name, "title": info.title, "path": path}
        data, problem = read_json(path)
        if data is None and problem == NOT_RUN:
            rows.append({**base, "status": NOT_RUN, "regime": ABSENT, "dt": NOT_RUN,
                         "cells": [NOT_RUN] * len(OVERVIEW_COLUMNS)})
            continue
        if data is None:
            rows.append({**base, "status": "invalid", "error": problem, "regime": ABSENT, "dt": ABSENT,
                         "cells": ["invalid results file"] * len(OVERVIEW_COLUMNS)})
            continue
        dt = format_parameter((data.get("parameters") or {}).get("dt"))
        regimes = list(getattr(info, "regimes", ()) or ())
        blocks = [(r, data.get(r)) for r in regimes] if regimes else [(ABSENT, data)]
        for regime, block in blocks:
            if not isinstance(block, dict):
                rows.append({**base, "status": NOT_RUN, "regime": regime, "dt": dt,
                             "cells": [NOT_RUN] * len(OVERVIEW_COLUMNS)})
                continue
            cells = [format_value(_first(block, keys)) for _, keys in OVERVIEW_COLUMNS]
            rows.append({**base, "status": "ok", "regime": regime, "dt": dt, "cells": cells})
    return rows


def documented_figures() -> dict:
    """The [Basilisk] figures of the scenario contract, as the library records them
    (``dyncompare.reference.documented.BASILISK_REFERENCE_FIGURES``: plain data, importing
    it loads no Basilisk module into the build)."""
    from dyncompare.reference.documented import BASILISK_REFERENCE_FIGURES

    return BASILISK_REFERENCE_FIGURES


def validation_cases(results_dir: Path) -> tuple[list[dict] | None, str]:
    """The full-horizon cases of ``validationBasilisk.json`` (Basilisk's engines at the
    scenario defaults, this build), or ``(None, reason)``."""
    data, problem = read_json(Path(results_dir) / "validationBasilisk.json")
    if data is None:
        return None, problem or NOT_RUN
    cases = _dig(data, ("full_horizon", "cases"))
    if not isinstance(cases, list):
        return None, NOT_RUN
    return cases, "ok"


def _validation_case(cases: list[dict] | None, scenario: str, regime: str | None) -> dict | None:
    for case in cases or ():
        if case.get("scenario") == scenario and case.get("regime") == regime and not case.get("overrides"):
            return case
    return None


def _largest_over_cases(cases: list[dict] | None, scenario: str, path: tuple[str, ...]) -> str | None:
    """Basilisk's value of a headline over a scenario's several cases (one per size, e.g.
    FlexPanels' N): the largest, and the cases run over a shorter window than the
    scenario's named beside it; None when a case lacks the value."""
    sub = [c for c in cases or () if c.get("scenario") == scenario and c.get("regime") is not None]
    values = [_dig(c, path) for c in sub]
    if not sub or not all(isinstance(v, (int, float)) for v in values):
        return None
    short = [f"{c['regime']} over {c['overrides']['window_s']:g} s" for c in sub
             if isinstance(c.get("overrides"), dict) and "window_s" in c["overrides"]]
    note = f" (largest of {len(sub)} cases" + (f"; {', '.join(short)})" if short else ")")
    return format_value(max(values)) + note


def findings_rows(results_dir: Path, scenarios, documented: dict | None = None) -> list[dict]:
    """The headline results (:data:`HEADLINES`) of the registered ``scenarios``: ours from
    ``<scenario>.json``, Basilisk's from ``validationBasilisk.json`` (same build), the
    documented figure. Each row: ``scenario``, ``title``, ``regime``, ``quantity``,
    ``ours``, ``basilisk``, ``documented`` (text, never empty) and ``problems``."""
    results_dir = Path(results_dir)
    documented = documented_figures() if documented is None else documented
    cases, _ = validation_cases(results_dir)
    validation, _ = read_json(results_dir / "validationBasilisk.json")
    infos = {info.name: info for info in scenarios}
    rows = []
    for scenario, regime, quantity, key, basilisk_path, doc_key in HEADLINES:
        if scenario not in infos:
            continue
        problems = []
        data, problem = read_json(results_dir / f"{scenario}.json")
        block = data.get(regime) if (data is not None and regime) else data
        path = (key,) if isinstance(key, str) else tuple(key)
        found = _dig(block, path) if isinstance(block, dict) else None
        if data is None:
            ours = NOT_RUN if problem == NOT_RUN else "invalid results file"
            if problem != NOT_RUN:
                problems.append(f"{scenario}.json is {problem}")
        elif found is None:
            ours = "missing from results"
            problems.append(f"{scenario}.json has no {regime + '.' if regime else ''}{'.'.join(path)}")
        else:
            ours = format_value(found)
        if basilisk_path[0] == VALIDATION_ROOT:
            value = _dig(validation, basilisk_path[1:]) if validation is not None else None
        else:
            case = _validation_case(cases, scenario, regime)
            value = _dig(case, basilisk_path) if case is not None else None
        basilisk = format_value(value) if isinstance(value, (int, float)) else NOT_RUN
        if basilisk == NOT_RUN and regime is None and basilisk_path[0] != VALIDATION_ROOT:
            basilisk = _largest_over_cases(cases, scenario, basilisk_path) or NOT_RUN
        fig = documented.get(scenario, {})
        fig = fig.get(regime, {}) if regime else fig
        doc = fig.get(doc_key) if isinstance(fig, dict) else None
        rows.append({
            "scenario": scenario, "title": infos[scenario].title, "regime": regime, "quantity": quantity,
            "ours": ours, "basilisk": basilisk,
            "documented": format_value(doc) if isinstance(doc, (int, float)) else NOT_DOCUMENTED,
            "problems": problems,
        })
    return rows


#: (header, pair, quantity) of the validation summary: our engines against Basilisk's
VALIDATION_COLUMNS = (
    ("BSM vs spacecraft: hub attitude [rad]", "bsm_vs_basilisk", "attitude_rad"),
    ("BSM vs spacecraft: CoM [m]", "bsm_vs_basilisk", "com_position_m"),
    ("MuJoCo vs MJScene: hub attitude [rad]", "mujoco_vs_mjscene", "attitude_rad"),
    ("MuJoCo vs MJScene: CoM [m]", "mujoco_vs_mjscene", "com_position_m"),
)


def validation_rows(results_dir: Path, scenarios) -> tuple[str, list[dict]]:
    """Per validated case at the defaults: the largest difference of our BSM against
    Basilisk's ``spacecraft`` and of our MuJoCo engine against ``MJScene``, and whether
    every tolerance held. ``(status, rows)``; without the file, one row per scenario
    saying "not run"."""
    cases, status = validation_cases(results_dir)
    infos = {info.name: info for info in scenarios}
    rows = []
    if cases is None:
        for name, info in infos.items():
            for regime in (getattr(info, "regimes", ()) or (None,)):
                rows.append({"scenario": name, "title": info.title, "regime": regime,
                             "cells": [NOT_RUN] * len(VALIDATION_COLUMNS), "verdict": NOT_RUN})
        return status, rows
    for case in cases:
        name = case.get("scenario")
        if name not in infos or case.get("overrides"):
            continue
        cells = []
        for _, pair, quantity in VALIDATION_COLUMNS:
            value = _dig(case, (pair, quantity))
            cells.append(format_value(value) if isinstance(value, (int, float)) else ABSENT)
        failures = case.get("tolerance_failures")
        verdict = NOT_RUN if failures is None else ("all held" if not failures else f"{len(failures)} failed")
        rows.append({"scenario": name, "title": infos[name].title, "regime": case.get("regime"),
                     "cells": cells, "verdict": verdict})
    return status, rows


def flatten(data: Any, prefix: str = "") -> list[tuple[str, str]]:
    """Nested JSON as ``("versions.numpy", "2.4.6")`` pairs, in file order (values as
    written: a machine description is not a measurement)."""
    if isinstance(data, dict):
        out = []
        for key, value in data.items():
            out.extend(flatten(value, f"{prefix}{key}."))
        return out
    text = ABSENT if data is None else (", ".join(map(str, data)) if isinstance(data, list) else str(data))
    return [(prefix.rstrip("."), text)]


def read_csv(path: Path) -> tuple[list[str], list[list[str]]]:
    """Header and rows of a runtime CSV.

    A row with more fields than the header is a first column holding unquoted commas (the
    case ``Two-body orbit (2 orbits, dt=10 s)``): the trailing fields are the numeric
    columns, the leading ones are joined back. Short rows are padded.
    """
    with open(path, newline="") as fh:
        rows = [row for row in csv.reader(fh) if row]
    if not rows:
        return [], []
    header, body = rows[0], []
    n = len(header)
    for row in rows[1:]:
        if len(row) > n > 1:
            row = [",".join(row[: len(row) - n + 1]), *row[len(row) - n + 1:]]
        body.append(row + [""] * (n - len(row)))
    return header, body


def readable_case(case: str, titles: dict[str, str]) -> str:
    """A case named by its scenario (``scenarioCompareOrbitMultibody compact``) in words
    (``Multibody spacecraft in orbit, compact``); other text stays."""
    name, _, rest = case.partition(" ")
    if name not in titles:
        return case
    return short_title(titles[name]) + (f", {regime_label(rest.strip())}" if rest.strip() else "")


#: a ratio column of ``basilisk_runtime.csv`` -> the key of its per-pass values in the JSON beside it
PASS_RATIOS = {"Speedup BSM (Basilisk/ours)": "speedup_bsm_trials",
               "Speedup MuJoCo (MJScene/ours)": "speedup_mujoco_trials",
               "Speedup BSM (NDOF/ours)": "speedup_ndof_trials",
               "MuJoCo (ours)/MuJoCo stages alone": "mujoco_over_stages_trials"}


def pass_ranges(path: Path) -> dict[str, dict[str, str]]:
    """Case -> ratio column -> ``"(lo–hi)"``: the lowest and highest per-pass value of each
    ratio, from the JSON beside the CSV (``dyncompare bench-basilisk``); empty without it."""
    data, _ = read_json(path.with_suffix(".json"))
    cases = (data or {}).get("cases")
    out: dict[str, dict[str, str]] = {}
    if not isinstance(cases, dict):
        return out
    for case, entry in cases.items():
        if not isinstance(entry, dict):
            continue
        for column, key in PASS_RATIOS.items():
            values = entry.get(key)
            if isinstance(values, list) and len(values) > 1 and all(isinstance(v, (int, float)) for v in values):
                out.setdefault(case, {})[column] = f"({format_value(float(min(values)))}–{format_value(float(max(values)))})"
    return out


def runtime_rows(path: Path, titles: dict[str, str] | None = None) -> tuple[list[str], list[list[str]]]:
    """A runtime CSV for the book: every number to three significant figures; where the
    CSV has Basilisk's ``Speedup (BSM/MuJoCo)`` (BSM time over MuJoCo time, written to two
    decimals), the ratio is recomputed from the seconds and its inverse ``MuJoCo/BSM`` is
    added beside it; a ratio of ``basilisk_runtime.csv`` is followed by the range of its
    passes where the JSON beside it has them (:func:`pass_ranges`). Empty CSV cells read
    :data:`ABSENT`; a first column naming a scenario is put in words (:func:`readable_case`,
    ``titles``: scenario -> title)."""
    header, rows = read_csv(path)
    if SPEEDUP not in header or "BSM [s]" not in header or "MuJoCo [s]" not in header:
        ranges = pass_ranges(path)
        columns = {i: c for i, c in enumerate(header) if c in PASS_RATIOS}
        out = []
        for row in rows:
            cells = [format_text_number(c) if c.strip() else ABSENT for c in row]
            for i, column in columns.items():
                extra = ranges.get(row[0], {}).get(column)
                if extra and cells[i] != ABSENT:
                    cells[i] = f"{cells[i]} {extra}"
            out.append([readable_case(row[0], titles or {}), *cells[1:]])
        return header, out
    rows = [[readable_case(row[0], titles or {}), *row[1:]] for row in rows]
    i_bsm, i_mj, i_speed = header.index("BSM [s]"), header.index("MuJoCo [s]"), header.index(SPEEDUP)
    out = []
    for row in rows:
        cells = [format_text_number(c) if c.strip() else ABSENT for c in row]
        try:
            bsm, mj = float(row[i_bsm]), float(row[i_mj])
            ratio = bsm / mj
        except (ValueError, ZeroDivisionError):
            ratio = None
        if ratio is None:
            try:
                ratio = float(row[i_speed])
            except ValueError:
                ratio = None
        if ratio is not None and ratio > 0:
            cells[i_speed] = format_value(ratio)
            cells.insert(i_speed + 1, format_value(1.0 / ratio))
        else:
            cells.insert(i_speed + 1, ABSENT)
        out.append(cells)
    return header[: i_speed + 1] + [INVERSE] + header[i_speed + 1:], out
