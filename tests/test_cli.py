"""The command line: listing, validation before any work, delegation to papermill.

No scenario is propagated here: where a run would start, ``run_notebook`` is replaced by a
recorder (the notebooks themselves run under nbval), and ``bench`` gets a stand-in for the
scenario's ``bench``. Two tests start a real kernel on a small notebook: papermill uses this
environment's interpreter and the kernel is quiet, and a failing notebook prints its
traceback and one ``error:`` line.
"""

from __future__ import annotations

import json
import math
import subprocess
import sys
from pathlib import Path

import nbformat
import pytest
import yaml

from dyncompare import cli, notebook_runner
from dyncompare.paths import REPO_ROOT, RESULTS_DIR
from dyncompare.scenarios.registry import SCENARIOS, notebooks

SCENARIO_NAMES = list(notebooks())  # scenarios, then studies (book order)


def run_cli(capsys, *argv: str) -> tuple[int, str, str]:
    status = cli.main(list(argv))
    out, err = capsys.readouterr()
    return status, out, err


@pytest.fixture
def recorded_runs(monkeypatch):
    """Replace papermill: record (notebook, output, parameters) instead of executing."""
    calls = []

    def fake_run_notebook(notebook, output, parameters=None, **kwargs):
        calls.append((Path(notebook), Path(output), dict(parameters or {})))
        return Path(output)

    monkeypatch.setattr(notebook_runner, "run_notebook", fake_run_notebook)
    return calls


# ---------------------------------------------------------------- list


def test_list_shows_every_scenario_and_parameter(capsys):
    status, out, err = run_cli(capsys, "list")
    assert status == 0, err
    for info in SCENARIOS.values():
        assert info.name in out
        for param in info.load().PARAMETERS:
            assert param.name in out, (info.name, param.name)
            if param.unit and param.unit != "-":
                assert param.unit in out


def test_list_json_matches_the_modules(capsys):
    status, out, _ = run_cli(capsys, "list", "--json")
    assert status == 0
    listed = json.loads(out)
    assert [s["name"] for s in listed] == SCENARIO_NAMES  # registry order
    for entry in listed:
        params = notebooks()[entry["name"]].load().PARAMETERS
        assert [p["name"] for p in entry["parameters"]] == [p.name for p in params]
        for shown, param in zip(entry["parameters"], params):
            assert shown["default"] == param.default
            assert shown["unit"] == param.unit
            assert shown["doc"] == param.doc


# ---------------------------------------------------------------- parameter parsing


@pytest.mark.parametrize(
    "text, expected",
    [
        ("20", 20),
        ("0.1", 0.1),
        ("1e-6", 1e-6),  # YAML 1.1 alone would read this as a string
        ("[0.01, -0.015, 0.008]", [0.01, -0.015, 0.008]),
        ("[1,2,3]", [1, 2, 3]),
        ("True", True),
        ("true", True),
        ("false", False),
        ("hello", "hello"),
    ],
)
def test_parse_value(text, expected):
    assert cli.parse_value(text) == expected


def test_parse_value_non_finite_and_strings():
    assert math.isinf(cli.parse_value("inf"))
    assert math.isnan(cli.parse_value("nan"))
    assert cli.parse_value("20", kind="path") == "20"  # strings stay strings for str/path parameters


# ---------------------------------------------------------------- validation writes nothing

BAD = [
    ("dt=-1", "dt"),
    ("dt=0", "dt"),
    ("dt=nan", "dt"),
    ("dt=abc", "dt"),
    ("record_dt=15.05", "record_dt"),  # not a whole multiple of either dt (10 s, 0.1 s)
    ("eccentricity=1.5", "eccentricity"),
    ("no_such_parameter=3", "no_such_parameter"),
]


@pytest.mark.parametrize("scenario", SCENARIO_NAMES)
@pytest.mark.parametrize("assignment, named", BAD)
def test_run_bad_parameter_prints_one_error_and_writes_nothing(
    capsys, tmp_path, recorded_runs, scenario, assignment, named
):
    results = tmp_path / "results"
    status, out, err = run_cli(capsys, "run", scenario, "-p", assignment, "--results-dir", str(results))
    assert status == cli.EXIT_USAGE
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert lines[0].startswith("error: ")
    assert named in lines[0]
    assert out == ""
    assert recorded_runs == []
    assert not results.exists()
    assert list(tmp_path.iterdir()) == []


def test_run_bad_parameter_through_the_console_script(tmp_path):
    """The installed entry point: exit status, one line, nothing in the results folder."""
    results = tmp_path / "out"
    proc = subprocess.run(
        [sys.executable, "-m", "dyncompare.cli", "run", SCENARIO_NAMES[0], "-p", "dt=-1", "--results-dir", str(results)],
        capture_output=True, text=True, cwd=tmp_path, timeout=120,
    )
    assert proc.returncode == 2, proc.stderr
    assert proc.stdout == ""
    assert len(proc.stderr.strip().splitlines()) == 1
    assert proc.stderr.startswith("error: ") and "'dt'" in proc.stderr
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize(
    "argv, message",
    [
        (["run", "scenarioDoesNotExist"], "unknown scenario"),
        (["run", SCENARIO_NAMES[0], "-p", "dt"], "name=value"),
        (["run-all", "--only", "scenarioDoesNotExist"], "unknown scenario"),
    ],
)
def test_usage_errors(capsys, recorded_runs, argv, message):
    status, _, err = run_cli(capsys, *argv)
    assert status == cli.EXIT_USAGE
    assert len(err.strip().splitlines()) == 1 and message in err
    assert recorded_runs == []


def test_run_all_validates_every_scenario_before_running_any(capsys, recorded_runs, tmp_path):
    # 'mass' exists in scenarioCompareOrbit only: the multibody scenario rejects it, so nothing runs
    assert "mass" in {p.name for p in SCENARIOS["scenarioCompareOrbit"].load().PARAMETERS}
    assert "mass" not in {p.name for p in SCENARIOS["scenarioCompareOrbitMultibody"].load().PARAMETERS}
    status, _, err = run_cli(capsys, "run-all", "-p", "mass=700", "--output-dir", str(tmp_path / "nb"))
    assert status == cli.EXIT_USAGE and "mass" in err
    assert recorded_runs == []
    assert list(tmp_path.iterdir()) == []


# ---------------------------------------------------------------- what a valid run passes on


def test_run_passes_checked_values_and_default_output(capsys, recorded_runs, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    status, _, err = run_cli(capsys, "run", "scenarioCompareOrbit", "-p", "dt=20", "--results-dir", "rel")
    assert status == 0, err
    [(notebook, output, params)] = recorded_runs
    assert notebook == SCENARIOS["scenarioCompareOrbit"].notebook
    # relative results folders are the caller's, made absolute since the kernel runs at the root
    assert params == {"dt": 20.0, "results_dir": str(tmp_path / "rel")}
    assert isinstance(params["dt"], float)
    assert output == tmp_path / "rel" / "scenarioCompareOrbit.ipynb"


def test_run_default_results_dir_is_the_repository_one(capsys, recorded_runs):
    status, _, err = run_cli(capsys, "run", "scenarioCompareOrbit", "-p", "inertia_diag=[900, 800, 600]")
    assert status == 0, err
    [(_, output, params)] = recorded_runs
    assert params == {"inertia_diag": [900.0, 800.0, 600.0]}  # notebook defaults otherwise
    assert output == RESULTS_DIR / "scenarioCompareOrbit.ipynb"


def test_run_output_notebook_option(capsys, recorded_runs, tmp_path):
    target = tmp_path / "elsewhere" / "nb.ipynb"
    status, _, _ = run_cli(capsys, "run", "scenarioCompareOrbit", "--output-notebook", str(target), "--save-timing")
    assert status == 0
    [(_, output, params)] = recorded_runs
    assert output == target and params == {"save_timing": True}


def test_run_all_runs_every_scenario_in_registry_order(capsys, recorded_runs, tmp_path):
    status, _, err = run_cli(capsys, "run-all", "--save-timing", "--output-dir", str(tmp_path))
    assert status == 0, err
    assert [out.name for _, out, _ in recorded_runs] == [f"{n}.ipynb" for n in SCENARIO_NAMES]
    assert all(out.parent == tmp_path for _, out, _ in recorded_runs)
    # the scenarios get save_timing; the studies (which time themselves) don't have it
    assert all(params == ({"save_timing": True} if n in SCENARIOS else {})
               for n, (_, _, params) in zip(SCENARIO_NAMES, recorded_runs))


def test_run_all_default_output_is_book_generated():
    args = cli.build_parser().parse_args(["run-all"])
    assert Path(args.output_dir) == REPO_ROOT / "book" / "generated"


def test_notebooks_exist_for_every_scenario():
    for info in SCENARIOS.values():
        assert info.notebook.is_file(), f"missing notebook {info.notebook}"


def test_toc_lists_every_registered_scenario_in_order():
    toc = yaml.safe_load((REPO_ROOT / "_toc.yml").read_text())
    chapters = [c["file"] for c in toc["chapters"]]
    generated = [c for c in chapters if c.startswith("book/generated/")]
    assert generated == [f"book/generated/{name}" for name in notebooks()]


# ---------------------------------------------------------------- machine, bench


def test_machine_writes_the_description(capsys, tmp_path):
    target = tmp_path / "m" / "machine.json"
    status, _, err = run_cli(capsys, "machine", "--output", str(target))
    assert status == 0, err
    data = json.loads(target.read_text())
    assert data["cpu_model"]
    text = json.dumps(data)
    for package in ("numpy", "numba", "mujoco"):
        assert package in text
    assert data["python"].startswith("3.11")


def test_bench_passes_checked_arguments_and_prints_one_json_object(capsys, monkeypatch):
    module = SCENARIOS["scenarioCompareOrbitMultibody"].load()
    seen = []

    def fake_bench(regime=None, trials=5, **params):
        seen.append((regime, trials, params))
        return {"scenario": module.NAME, "regime": regime, "steps": 1, "trials": trials, "bsm_s": 1.0, "mujoco_s": 2.0}

    monkeypatch.setattr(module, "bench", fake_bench)
    status, out, err = run_cli(capsys, "bench", "--regime", "compact", "scenarioCompareOrbitMultibody", "--trials", "2",
                               "-p", "dt=0.1")
    assert status == 0, err
    assert seen == [("compact", 2, {"dt": 0.1})]
    assert json.loads(out)["mujoco_s"] == 2.0 and len(out.strip().splitlines()) == 1


@pytest.mark.parametrize(
    "argv, message",
    [
        (["bench", "scenarioCompareOrbitMultibody"], "needs --regime"),
        (["bench", "scenarioCompareOrbit", "--regime", "compact"], "no regimes"),
        (["bench", "scenarioCompareOrbit", "--trials", "0"], "--trials"),
        (["bench", "scenarioDoesNotExist"], "unknown scenario"),
        (["bench", "scenarioCompareOrbit", "-p", "dt=-1"], "'dt'"),
        (["bench-basilisk", "--trials", "0"], "--trials"),
        (["bench-basilisk", "--min-trial-s", "-1"], "'min_trial_s'"),
        (["bench-basilisk", "--min-trial-s", "nan"], "'min_trial_s'"),
    ],
)
def test_bench_usage_errors_are_one_line(capsys, argv, message):
    status, out, err = run_cli(capsys, *argv)
    assert status == cli.EXIT_USAGE
    assert out == "" and len(err.strip().splitlines()) == 1 and message in err, err


def test_bench_blow_up_is_one_error_line_and_exit_1(capsys, monkeypatch):
    from dyncompare.integrator import PropagationError

    module = SCENARIOS["scenarioCompareOrbit"].load()

    def blowing_up(regime=None, trials=5, **params):
        raise PropagationError("bsm: non-finite state at step 2 (t = 0.04 s): r_BN_N[0] = nan")

    monkeypatch.setattr(module, "bench", blowing_up)
    status, out, err = run_cli(capsys, "bench", "scenarioCompareOrbit")
    assert status == cli.EXIT_FAILED and out == ""
    assert err.strip().splitlines() == ["error: bench scenarioCompareOrbit failed: bsm: non-finite state at step 2 "
                                        "(t = 0.04 s): r_BN_N[0] = nan"]


def test_bench_basilisk_without_basilisk_is_a_clear_error(capsys, monkeypatch):
    monkeypatch.setitem(sys.modules, "dyncompare.reference.basilisk_benchmark", None)  # import fails
    status, _, err = run_cli(capsys, "bench-basilisk")
    assert status == cli.EXIT_USAGE
    assert "basilisk extra" in err and len(err.strip().splitlines()) == 1


# ---------------------------------------------------------------- errors found while the cases are built


def _case_check(**params):
    """What a Case constructor does deep inside validation: refuse an unaffordable case."""
    raise ValueError("case 'main': n_steps = 1e+17 is too many: expected at most 1e+09 steps (dt, n_orbits)")


def _validating_deep_inside(**params):
    return _case_check(**params)


@pytest.mark.parametrize("argv", [["run", "scenarioCompareOrbit"], ["run-all"], ["run-all", "--only", "scenarioCompareOrbit"],
                                  ["bench", "scenarioCompareOrbit"]])
def test_a_value_error_from_building_the_cases_is_one_error_line(capsys, monkeypatch, recorded_runs, tmp_path, argv):
    """Not only the parameter checks: any ValueError raised while the scenario builds its
    cases, before a notebook starts, is one ``error:`` line, exit 2, nothing run or written."""
    module = SCENARIOS["scenarioCompareOrbit"].load()
    monkeypatch.setattr(module, "validate_parameters", _validating_deep_inside)
    monkeypatch.setattr(module, "bench", lambda regime=None, trials=5, **p: _validating_deep_inside(**p))
    monkeypatch.chdir(tmp_path)
    options = ["--results-dir", str(tmp_path / "out")] if argv[0] != "bench" else []
    status, out, err = run_cli(capsys, *argv, *options)
    assert status == cli.EXIT_USAGE
    assert out == ""
    assert err.strip().splitlines() == ["error: case 'main': n_steps = 1e+17 is too many: expected at most 1e+09 steps "
                                        "(dt, n_orbits)"]
    assert recorded_runs == []
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize(
    "scenario, assignments, named",
    [
        ("scenarioCompareOrbit", ["n_orbits=1e9"], "'n_orbits'"),  # ~1e11 samples: the memory budget
        ("scenarioCompareOrbit", ["dt=1e-9", "record_dt=1e-9"], "'record_dt'"),
        ("scenarioCompareRwPanels", ["panel_k=1e12"], "stability limit"),  # hinge mode far beyond RK4 at dt
    ],
)
def test_run_refuses_what_the_cases_refuse_before_any_kernel(capsys, recorded_runs, tmp_path, scenario, assignments,
                                                             named):
    """Valid parameters whose cases are refused when built (cost, memory, RK4 stability):
    the CLI builds them before starting a notebook, so it is one line, exit 2, nothing run."""
    argv = ["run", scenario, "--results-dir", str(tmp_path / "out")]
    for a in assignments:
        argv += ["-p", a]
    status, out, err = run_cli(capsys, *argv)
    assert status == cli.EXIT_USAGE and out == ""
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: ") and named in lines[0], err
    assert recorded_runs == [] and list(tmp_path.iterdir()) == []


# ---------------------------------------------------------------- a real kernel

#: what jupyter's kernel printed on every run before its sockets were encrypted
TCP_WARNING = "Kernel is running over TCP without encryption"


def _notebook(path: Path, *sources: str) -> Path:
    """A notebook with a ``parameters`` cell (``x = 1``, ``label = 'default'``) and ``sources``."""
    nb = nbformat.v4.new_notebook()
    nb.metadata["kernelspec"] = {"name": "python3", "display_name": "Python 3", "language": "python"}
    params = nbformat.v4.new_code_cell("x = 1\nlabel = 'default'")
    params.metadata["tags"] = ["parameters"]
    nb.cells = [params] + [nbformat.v4.new_code_cell(source) for source in sources]
    nbformat.write(nb, path)
    return path


def test_run_notebook_uses_this_interpreter_and_injects_parameters(tmp_path, capfd):
    """papermill through notebook_runner: the kernel is this environment's Python, cwd the
    root; the kernel prints nothing of its own (fd-level capture sees the kernel's stderr)."""
    source = _notebook(
        tmp_path / "probe.ipynb",
        "import json, os, sys\n"
        f"open({str(tmp_path / 'probe.json')!r}, 'w').write(json.dumps("
        "{'x': x, 'label': label, 'executable': sys.executable, 'cwd': os.getcwd()}))",
    )
    out = notebook_runner.run_notebook(source, tmp_path / "out" / "probe.ipynb", {"x": 2.5, "label": "set"})
    assert out.is_file()
    probe = json.loads((tmp_path / "probe.json").read_text())
    assert probe["x"] == 2.5 and probe["label"] == "set"
    assert Path(probe["executable"]).resolve() == Path(sys.executable).resolve()
    assert Path(probe["cwd"]).resolve() == REPO_ROOT.resolve()
    _, err = capfd.readouterr()
    assert TCP_WARNING not in err, err
    assert "[IPKernelApp]" not in err, err


def test_a_failing_notebook_shows_its_traceback_and_the_kernels_real_errors(tmp_path, capfd, monkeypatch):
    """``dyncompare run`` on a notebook that raises: the cell's traceback, then one
    ``error:`` line, exit 1. The kernel's quieting drops only the TCP warning and its
    shutdown-interrupt record: an error the kernel itself logs still reaches the terminal."""
    import types

    source = _notebook(
        tmp_path / "failing.ipynb",
        "from ipykernel.kernelapp import IPKernelApp\n"
        "log = IPKernelApp.instance().log\n"
        "log.error('KeyboardInterrupt caught in kernel.')  # what jupyter_client's shutdown interrupt provokes\n"
        "log.error('a real kernel error')",
        "def ratio(v):\n    return v / 0\nratio(x)",
    )
    module = types.ModuleType("probe_module")
    module.PARAMETERS = []
    module.validate_parameters = lambda **params: params
    info = types.SimpleNamespace(name="probeFailing", notebook=source, module="probe_module", load=lambda: module,
                                 regimes=())
    monkeypatch.setattr(cli, "_scenario", lambda name: info)
    output = tmp_path / "out" / "failing.ipynb"
    status = cli.main(["run", "probeFailing", "--output-notebook", str(output)])
    _, err = capfd.readouterr()
    assert status == cli.EXIT_FAILED, err
    lines = err.strip().splitlines()
    assert lines[-1] == f"error: probeFailing failed in cell 3: ZeroDivisionError: division by zero (executed notebook: {output})"
    traceback = "\n".join(lines[:-1])
    assert "ZeroDivisionError" in traceback and "----> 2     return v / 0" in traceback, err
    assert "\x1b[" not in err  # not a terminal: no colour codes
    assert "[IPKernelApp] ERROR | a real kernel error" in err
    assert TCP_WARNING not in err and "KeyboardInterrupt" not in err, err
    assert output.is_file()
