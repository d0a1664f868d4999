"""Command line: ``dyncompare list | run | run-all | compare | machine | bench | bench-basilisk``.

Every command iterates :data:`dyncompare.scenarios.registry.SCENARIOS`; each scenario module
exposes ``PARAMETERS`` (a list of :class:`~dyncompare.scenarios.parameters.Param`) and
``validate_parameters(**params)``, which raises ``ValueError`` naming the parameter.
``run`` validates first and writes nothing on a bad value: one ``error: ...`` line on
stderr, exit status 2. Notebooks run through :mod:`dyncompare.notebook_runner` (papermill);
a notebook that raises prints its cell's traceback and one ``error:`` line, exit status 1.
``bench`` and ``bench-basilisk`` time the engines in this process (:mod:`dyncompare.timing`).

Examples
--------
::

    dyncompare list
    dyncompare run scenarioCompareOrbit -p dt=20 --results-dir /tmp/x
    dyncompare run scenarioCompareOrbitMultibody -p "rw_torque=[0.02, 0, 0]" -p n_orbits=0.5
    dyncompare run-all --save-timing
    dyncompare machine --output results/machine.json
    dyncompare bench scenarioCompareOrbitMultibody --regime extended --trials 3
"""

from __future__ import annotations

import argparse
import ast
import datetime as _dt
import json
import os
import re
import sys
from pathlib import Path
from typing import Any, Sequence

from . import __version__
from .paths import BOOK_DIR, REPO_ROOT, RESULTS_DIR, resolve_results_dir
from .timing import SIDE_BY_SIDE_MIN_TRIAL_S, check_min_trial_s

EXIT_USAGE = 2  # bad scenario, parameter or option: nothing was written
EXIT_FAILED = 1  # a notebook raised while running
GENERATED_DIR = BOOK_DIR / "generated"


class CliError(Exception):
    """A user error: printed as one ``error: ...`` line, exit status 2."""


# ---------------------------------------------------------------- scenarios and parameters


def _scenarios():
    """Scenarios, then studies: every notebook the CLI can run, in book order."""
    from .scenarios.registry import notebooks

    return notebooks()


def _scenario(name: str):
    from .scenarios.registry import get

    try:
        return get(name)
    except ValueError as exc:
        raise CliError(str(exc)) from None


def _module(info):
    try:
        return info.load()
    except ImportError as exc:
        raise CliError(f"scenario {info.name!r}: module {info.module} cannot be imported ({exc})") from None


def _param_spec(module) -> dict[str, Any]:
    params = getattr(module, "PARAMETERS", None)
    if params is None:
        raise CliError(f"module {module.__name__} does not define PARAMETERS")
    return {p.name: p for p in params}


def parse_value(text: str, kind: str | None = None) -> Any:
    """Parse the value of ``-p name=value``.

    Strings stay strings for ``str``/``path`` parameters. Otherwise a Python literal
    (``20``, ``1e-6``, ``[0.01, -0.015, 0.008]``, ``True``) is tried first, then YAML
    (``true``, ``[1, 2, 3]``, ``null``); what neither reads is kept as a string, for
    ``validate_parameters`` to reject with the parameter's name.
    """
    if kind in ("str", "path"):
        return text
    try:
        return ast.literal_eval(text)
    except (ValueError, SyntaxError, TypeError, MemoryError, RecursionError):
        pass
    import yaml

    try:
        value = yaml.safe_load(text)
    except yaml.YAMLError:
        return text
    if isinstance(value, str):
        try:
            return float(value)  # "inf", "nan", "1e6" (YAML 1.1 reads those as strings)
        except ValueError:
            return value
    return value


def parse_assignments(items: Sequence[str], spec: dict[str, Any]) -> dict[str, Any]:
    """``["dt=20", "n_orbits=0.5"]`` -> ``{"dt": 20, "n_orbits": 0.5}``."""
    out: dict[str, Any] = {}
    for item in items:
        name, sep, text = item.partition("=")
        name = name.strip()
        if not sep or not name:
            raise CliError(f"-p expects name=value, got {item!r}")
        param = spec.get(name)
        out[name] = parse_value(text.strip(), getattr(param, "kind", None))
    return out


def _absolute_results_dir(value: Any) -> Any:
    """Results folders are resolved against the caller's working directory, since the kernel
    runs at the repository root."""
    if isinstance(value, (str, os.PathLike)):
        return str(resolve_results_dir(value))
    return value


def _checked(function, *args, **kwargs):
    """``function(*args, **kwargs)`` with a ``ValueError`` or ``TypeError`` raised anywhere
    inside it (a parameter check, or a check made while the cases are built) turned into a
    :class:`CliError`: one ``error:`` line, exit status 2."""
    try:
        return function(*args, **kwargs)
    except (ValueError, TypeError) as exc:
        raise CliError(str(exc)) from None


def validated_parameters(info, assignments: Sequence[str], results_dir: str | None, save_timing: bool) -> dict:
    """The parameters to inject into the notebook, checked by the scenario module.

    This is the notebook-independent pre-validation of ``run`` and ``run-all``: the scenario
    module's ``validate_parameters``, then its ``cases(params)`` where it has one (each
    :class:`~dyncompare.case.Case` checks its cost, memory and RK4 stability when built),
    run in this process before any kernel starts; any ``ValueError``/``TypeError`` raised
    inside is one ``error:`` line with exit status 2 (:func:`_checked`).

    Only the names the user gave are returned (the notebook keeps its own defaults for the
    rest); values are the ones ``validate_parameters`` coerced, when it returns a mapping.
    """
    module = _module(info)
    spec = _param_spec(module)
    params = parse_assignments(assignments, spec)
    if results_dir is not None:
        params["results_dir"] = results_dir
    if "results_dir" in params:
        params["results_dir"] = _absolute_results_dir(params["results_dir"])
    if save_timing and "save_timing" in spec:  # studies time themselves
        params["save_timing"] = True
    validate = getattr(module, "validate_parameters", None)
    if validate is None:
        raise CliError(f"module {module.__name__} does not define validate_parameters")
    checked = _checked(validate, **params)
    build_cases = getattr(module, "cases", None)
    if build_cases is not None and isinstance(checked, dict):
        _checked(build_cases, checked)  # the cases' own checks: cost, memory, RK4 stability
    if isinstance(checked, dict):
        params = {name: checked.get(name, value) for name, value in params.items()}
    return params


def _run_one(info, params: dict, output: Path) -> None:
    from papermill.exceptions import PapermillExecutionError

    from .notebook_runner import run_notebook

    shown = ", ".join(f"{k}={v!r}" for k, v in params.items()) or "defaults"
    print(f"running {info.name} ({shown}) -> {output}", file=sys.stderr)
    try:
        run_notebook(info.notebook, output, params)
    except PapermillExecutionError as exc:
        print(_traceback_text(exc), file=sys.stderr)
        raise _Failed(
            f"{info.name} failed in cell {exc.exec_count}: {exc.ename}{': ' + exc.evalue if exc.evalue else ''}"
            f" (executed notebook: {output})"
        ) from None


_ANSI_ESCAPE = re.compile(r"\x1b\[[0-9;]*[A-Za-z]")


def _traceback_text(exc) -> str:
    """The failing cell's traceback (as the notebook shows it; colours only on a terminal)."""
    text = "\n".join(getattr(exc, "traceback", None) or [f"{exc.ename}: {exc.evalue}"])
    return text if sys.stderr.isatty() else _ANSI_ESCAPE.sub("", text)


class _Failed(Exception):
    """A notebook (or a benchmark) failed while running: one ``error:`` line, exit status 1."""


def _check_notebook(info) -> None:
    if not Path(info.notebook).is_file():
        raise CliError(f"scenario {info.name!r}: notebook {info.notebook} does not exist")


# ---------------------------------------------------------------- commands


def cmd_list(args) -> int:
    rows = []
    for info in _scenarios().values():
        spec = _param_spec(_module(info))
        rows.append(
            {
                "name": info.name,
                "title": info.title,
                "module": info.module,
                "notebook": str(Path(info.notebook).relative_to(REPO_ROOT)),
                "regimes": list(info.regimes),
                "parameters": [
                    {"name": p.name, "default": p.default, "unit": p.unit, "doc": p.doc, "kind": p.kind}
                    for p in spec.values()
                ],
            }
        )
    if args.json:
        json.dump(rows, sys.stdout, indent=2)
        print()
        return 0
    for row in rows:
        regimes = f", regimes: {', '.join(row['regimes'])}" if row["regimes"] else ""
        print(f"{row['name']}  {row['title']}  ({row['notebook']}{regimes})")
        table = [(p["name"], _show(p["default"]), p["unit"], p["doc"]) for p in row["parameters"]]
        widths = [max(len(r[i]) for r in table + [("name", "default", "unit", "")]) for i in range(3)]
        print("  " + "  ".join(h.ljust(w) for h, w in zip(("name", "default", "unit"), widths)) + "  doc")
        for r in table:
            print(("  " + "  ".join(c.ljust(w) for c, w in zip(r[:3], widths)) + f"  {r[3]}").rstrip())
        print()
    return 0


def _show(value: Any) -> str:
    return repr(value) if isinstance(value, str) else json.dumps(value) if isinstance(value, list) else repr(value)


def cmd_run(args) -> int:
    info = _scenario(args.scenario)
    params = validated_parameters(info, args.param, args.results_dir, args.save_timing)
    _check_notebook(info)
    if args.output_notebook is not None:
        output = Path(args.output_notebook).expanduser().resolve()
    else:
        output = resolve_results_dir(params.get("results_dir")) / f"{info.name}.ipynb"
    _run_one(info, params, output)
    return 0


def cmd_run_all(args) -> int:
    infos = list(_scenarios().values())
    if args.only:
        infos = [_scenario(name) for name in args.only]
    # Validate every scenario before running any, so a typo costs nothing.
    plans = []
    for info in infos:
        params = validated_parameters(info, args.param, args.results_dir, args.save_timing)
        _check_notebook(info)
        plans.append((info, params))
    output_dir = Path(args.output_dir).expanduser().resolve()
    for info, params in plans:
        _run_one(info, params, output_dir / f"{info.name}.ipynb")
    return 0


def cmd_bench(args) -> int:
    """``dyncompare bench``: the runtime protocol on one case; one JSON object on stdout with
    exactly the keys ``scenario``, ``regime``, ``steps``, ``trials``, ``bsm_s``, ``mujoco_s``."""
    _check_trials(args.trials)
    info = _scenario(args.scenario)
    module = _module(info)
    if args.regime is None and info.regimes:
        raise CliError(f"{info.name} needs --regime, one of: {', '.join(info.regimes)}")
    params = parse_assignments(args.param, _param_spec(module))
    result = _measured(f"bench {info.name}", module.bench, regime=args.regime, trials=args.trials, **params)
    print(json.dumps(result))
    return 0


def cmd_bench_basilisk(args) -> int:
    """``dyncompare bench-basilisk``: our engines and Basilisk's on every case; writes
    ``basilisk_runtime.csv`` and ``.json`` into the results folder, prints the cases."""
    _check_trials(args.trials)
    _checked(check_min_trial_s, args.min_trial_s)
    try:
        from .reference.basilisk_benchmark import run_benchmark
    except ImportError as exc:
        raise CliError(f"bench-basilisk needs the basilisk extra ({exc})") from None
    out = _measured("bench-basilisk", run_benchmark, args.trials, _absolute_results_dir(args.results_dir),
                    min_trial_s=args.min_trial_s)
    print(json.dumps(out["cases"], indent=2))
    return 0


def _check_trials(trials: int) -> None:
    if trials < 1:
        raise CliError(f"--trials = {trials!r} is invalid: expected an integer >= 1")


def _measured(name: str, function, *args, **kwargs):
    """A benchmark run: bad values are usage errors (exit 2), a propagation that blows up
    is one ``error:`` line with exit status 1, like a failing notebook."""
    from .integrator import PropagationError

    try:
        return _checked(function, *args, **kwargs)
    except PropagationError as exc:
        raise _Failed(f"{name} failed: {exc}") from None


def machine_description() -> dict[str, Any]:
    """The machine description of :func:`dyncompare.timing.machine_description` (CPU, cores,
    OS, versions), with where and when it was written (commit, dirty tree, UTC time)."""
    from .io import git_commit
    from .timing import machine_description as described

    commit = git_commit()  # 40 hex digits, "-dirty" appended for a modified tree
    return {
        **described(),
        "git_commit": None if commit is None else commit.removesuffix("-dirty"),
        "git_dirty": None if commit is None else commit.endswith("-dirty"),
        "generated_utc": _dt.datetime.now(_dt.timezone.utc).replace(microsecond=0).isoformat(),
    }


def cmd_machine(args) -> int:
    description = machine_description()
    text = json.dumps(description, indent=2) + "\n"
    if args.output == "-":
        sys.stdout.write(text)
        return 0
    output = Path(args.output).expanduser().resolve()
    output.parent.mkdir(parents=True, exist_ok=True)
    output.write_text(text)
    print(f"wrote {output}", file=sys.stderr)
    return 0


def cmd_compare(args) -> int:
    """``dyncompare compare CASE.toml``: a user's own case on its engines (:mod:`dyncompare.compare`)."""
    from .compare import compare_file
    from .user_case import load_case

    results_dir = _absolute_results_dir(args.results_dir) if args.results_dir else None
    try:
        load_case(args.case_file)  # every key checked before anything runs
    except ValueError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    summary, files = compare_file(args.case_file, results_dir)
    for pair, d in summary["comparisons"].items():
        print(f"{pair}: " + ", ".join(f"{k} {v:.3g}" for k, v in d.items()))
    print(f"wrote {len(files)} files into {files[0].parent if files else results_dir}", file=sys.stderr)
    return 0


# ---------------------------------------------------------------- parser


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="dyncompare",
        description="Run the dyncompare scenario notebooks (papermill) and their benchmarks.",
    )
    parser.add_argument("--version", action="version", version=f"dyncompare {__version__}")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")

    p = sub.add_parser("list", help="every scenario and its parameters (name, default, unit, doc)")
    p.add_argument("--json", action="store_true", help="machine-readable output")
    p.set_defaults(func=cmd_list)

    def run_options(p: argparse.ArgumentParser) -> None:
        p.add_argument(
            "-p", "--param", action="append", default=[], metavar="NAME=VALUE",
            help="set a notebook parameter; VALUE is a Python/YAML literal (dt=20, 'rw_torque=[0.02,0,0]')",
        )
        p.add_argument("--results-dir", metavar="DIR", help=f"where JSON/CSV/SVG go (default {RESULTS_DIR})")
        p.add_argument("--save-timing", action="store_true", help="also run the runtime protocol (save_timing=True)")

    p = sub.add_parser("run", help="validate the parameters, then run one scenario notebook")
    p.add_argument("scenario", help="scenario name (see 'dyncompare list')")
    run_options(p)
    p.add_argument("--output-notebook", metavar="PATH", help="executed notebook (default <results-dir>/<scenario>.ipynb)")
    p.set_defaults(func=cmd_run)

    p = sub.add_parser("run-all", help="run every registered scenario notebook, in order")
    run_options(p)
    p.add_argument("--output-dir", default=str(GENERATED_DIR), metavar="DIR",
                   help=f"folder of the executed notebooks (default {GENERATED_DIR})")
    p.add_argument("--only", nargs="+", metavar="SCENARIO", help="run only these scenarios")
    p.set_defaults(func=cmd_run_all)

    p = sub.add_parser("compare", help="run your own case (a TOML file) on both engines; write JSON, SVG and .npz")
    p.add_argument("case_file", help="the case file (see examples/my_case.toml)")
    p.add_argument("--results-dir", default=None, help="where the files go (default: the repository's results/)")
    p.set_defaults(func=cmd_compare)

    p = sub.add_parser("machine", help="write the machine description JSON (CPU, cores, versions)")
    p.add_argument("--output", default=str(RESULTS_DIR / "machine.json"), metavar="PATH", help="'-' for stdout")
    p.set_defaults(func=cmd_machine)

    p = sub.add_parser("bench", help="runtime protocol on one case: one JSON object (median seconds per engine)")
    p.add_argument("scenario", help="scenario name (see 'dyncompare list')")
    p.add_argument("--regime", default=None, help="the case, for scenarios with regimes (see 'dyncompare list')")
    p.add_argument("--trials", type=int, default=5, help="measured trials per engine, after one warm-up (default 5)")
    p.add_argument("-p", "--param", action="append", default=[], metavar="NAME=VALUE", help="set a scenario parameter")
    p.set_defaults(func=cmd_bench)

    p = sub.add_parser("bench-basilisk", help="our engines and Basilisk's side by side (needs the basilisk extra)")
    p.add_argument("--trials", type=int, default=5, help="measured trials per engine, after one warm-up (default 5)")
    p.add_argument("--min-trial-s", type=float, default=SIDE_BY_SIDE_MIN_TRIAL_S, metavar="S",
                   help="shortest trial [s]: shorter propagations repeat back to back within it "
                        f"(default {SIDE_BY_SIDE_MIN_TRIAL_S})")
    p.add_argument("--results-dir", metavar="DIR", help=f"where basilisk_runtime.csv/.json go (default {RESULTS_DIR})")
    p.set_defaults(func=cmd_bench_basilisk)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return args.func(args)
    except CliError as exc:
        print(f"error: {' '.join(str(exc).split())}", file=sys.stderr)
        return EXIT_USAGE
    except _Failed as exc:
        print(f"error: {' '.join(str(exc).split())}", file=sys.stderr)
        return EXIT_FAILED


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
