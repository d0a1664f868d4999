"""Robustness of every registered scenario: bad inputs, interrupted runs, loud numerical
failure, deterministic output.

Everything iterates :data:`dyncompare.scenarios.registry.SCENARIOS`, so a new scenario is
covered as soon as it is registered (give it a short horizon in :data:`QUICK` if the
generic one of :func:`quick_params` does not fit).

1. Bad inputs: every parameter of every scenario gets the bad values of its kind (types,
   non-finite numbers, out-of-range values, wrong list lengths and containers), plus the
   cross-parameter and physical checks (dt dividing record_dt, horizons, inertia tensors,
   wheel tensors, unknown names). Each must be a ``ValueError`` before any work, naming
   the parameter, its value and what is accepted, and must write nothing.
2. Interrupted runs: after a first successful run, a second run killed at a propagation,
   while rendering figures, between temporary writes, or between renames (exception or
   KeyboardInterrupt) leaves the previous files byte for byte and no temporary file.
3. Numerical failure: a blow-up stops at its step with a ``PropagationError`` naming the
   engine, the step, the time and the state component, for both engines and both paths.
4. Determinism: same parameters, same JSON and SVG bytes, also across processes with
   different hash seeds; no timing in the JSON.
"""

from __future__ import annotations

import json
import math
import os
import re
import stat
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import dyncompare
import dyncompare.engines.base as engine_base
import dyncompare.io as dio
import dyncompare.plotting as plotting
from dyncompare.case import Case, InitialState, TimeGrid, as_gravity
from dyncompare.engines.bsm.engine import BsmEngine
from dyncompare.engines.mujoco.engine import MujocoMultibodyEngine, MujocoPointMassEngine
from dyncompare.integrator import PropagationError
from dyncompare.jit import JIT_ENABLED
from dyncompare.orbits import MU_EARTH
from dyncompare.runner import build_engine
from dyncompare.scenarios.common import orbit_elements, orbit_period
from dyncompare.scenarios.registry import SCENARIOS
from dyncompare.spacecraft import HingedPanel, Hub, Spacecraft
from test_scenarios import BAD_INPUTS as EXISTING_BAD_INPUTS

NAN = float("nan")
INF = math.inf

# ---------------------------------------------------------------------------- short runs

#: short horizons per scenario (anything not listed gets quick_params()' generic one)
QUICK = {
    "scenarioCompareOrbit": {"n_orbits": 0.5, "dt": 20.0},
    "scenarioCompareOrbitMultibody": {"n_orbits": 0.025},
    "scenarioCompareFlexPanels": {"n_segments_list": [1, 2], "window_s": 0.1},
}


def quick_params(name: str) -> dict:
    """Parameters giving a short run of scenario ``name`` (a few samples)."""
    if name in QUICK:
        return dict(QUICK[name])
    mod = SCENARIOS[name].load()
    names = {p.name for p in mod.PARAMETERS}
    p = mod.validate_parameters()
    quick = {}
    if "n_orbits" in names:  # ~2.5 sampling periods
        quick["n_orbits"] = 2.5 * p["record_dt"] / orbit_period(p["mu"], orbit_elements(p))
    if "tf" in names:
        quick["tf"] = 2.0 * p["record_dt"]
    return quick


def module(name: str):
    return SCENARIOS[name].load()


def snapshot(folder: Path) -> dict[str, bytes]:
    """Every file in ``folder`` (hidden ones included) -> bytes."""
    return {p.name: p.read_bytes() for p in sorted(Path(folder).iterdir())}


def leftovers(folder: Path) -> list[str]:
    """Temporary or backup files in ``folder``."""
    return [p.name for p in Path(folder).iterdir() if p.name.startswith(".") or p.suffix in (".tmp", ".bak", ".link")]


SCENARIO_NAMES = list(SCENARIOS)

# ---------------------------------------------------------------------------- 1. bad inputs


def _below(p) -> list:
    if p.low is None:
        return []
    return [p.low] if p.low_open else [p.low - max(1.0, abs(p.low))]


def _above(p) -> list:
    if p.high is None:
        return []
    return [p.high] if p.high_open else [p.high + max(1.0, abs(p.high))]


def bad_values(p) -> list:
    """Values a parameter of ``p``'s kind and range must refuse."""
    if p.kind == "bool":
        return [1, 0, "yes", "True", None, np.float64(1.0)]
    if p.kind in ("str", "path"):
        return [3, 4.5, ["results"], b"results"] + ([None] if p.kind == "str" else [])
    if p.kind == "int":
        return [2.5, NAN, INF, -INF, "3", True, None, 10**400, [p.default]] + [int(v) if float(v).is_integer() else v
                                                                               for v in _below(p) + _above(p)]
    if p.kind == "float":
        return [NAN, INF, -INF, np.float32("nan"), "1.0", None, True, np.bool_(True), [p.default], complex(1.0, 0.0),
                10**400, np.array([1.0])] + _below(p) + _above(p)
    assert p.kind == "list", p.kind
    good = list(p.default)
    n = len(good)
    out = [good + [good[-1]], good[:-1]] if p.length is not None else []
    out += [good[0], "1.0, 2.0, 3.0", None, set(range(1, n + 1)), dict(enumerate(good)), np.array([good]),
            np.array(5.0), [NAN] + good[1:], [INF] + good[1:], ["1"] + good[1:], [True] + good[1:], [None] + good[1:],
            [10**400] + good[1:]]
    out += [[v] + good[1:] for v in _below(p) + _above(p)]
    return out


def _generic_cases():
    for name in SCENARIO_NAMES:
        for p in module(name).PARAMETERS:
            for i, v in enumerate(bad_values(p)):
                yield pytest.param(name, p.name, v, id=f"{name}-{p.name}-{i}")


GENERIC_CASES = list(_generic_cases())


@pytest.mark.parametrize("name, param, value", GENERIC_CASES)
def test_bad_value_names_parameter_value_and_range(tmp_path, name, param, value):
    mod = module(name)
    spec = {p.name: p for p in mod.PARAMETERS}[param]
    with pytest.raises(ValueError) as info:
        mod.validate_parameters(**{param: value})
    msg = str(info.value)
    assert f"parameter {param!r} = {value!r}" in msg, msg
    assert f"expected {spec.range_text()}" in msg, msg
    where = {} if param == "results_dir" else {"results_dir": tmp_path}
    with pytest.raises(ValueError):
        mod.run(save_json=True, **where, **{param: value})
    assert list(tmp_path.iterdir()) == []


def _physical_cases():
    """Cross-parameter and physical-consistency cases, by the parameters a scenario has:
    ``(scenario, overrides, names that must appear, values that must appear)``."""
    for name in SCENARIO_NAMES:
        mod = module(name)
        spec = {p.name: p for p in mod.PARAMETERS}
        d = mod.validate_parameters()

        def case(bad, names, values=(), tag=""):
            return pytest.param(name, bad, names, values, id=f"{name}-{tag or '-'.join(bad)}")

        yield case({"dtt": 1.0}, ["dtt"], tag="unknown")
        yield case({"DT": 1.0}, ["DT"], tag="unknown-case")
        yield case({"dt": 1.0, "n_orbit": 1.0, "x": 0}, ["n_orbit", "x"], tag="unknown-several")
        # dt must divide record_dt, and not be absurdly small (a scenario that records every
        # step has no record_dt: its dt alone is named)
        if "record_dt" in spec:
            yield case({"record_dt": 1.5 * d["dt"]}, ["record_dt", "dt"], [repr(1.5 * d["dt"])], "record_dt-not-multiple")
            yield case({"dt": 2.0 * d["record_dt"]}, ["record_dt", "dt"], [repr(2.0 * d["record_dt"])], "dt-above-record_dt")
        sampled = ["record_dt", "dt"] if "record_dt" in spec else ["dt"]
        yield case({"dt": 5e-324}, sampled, ["5e-324"], "dt-denormal")
        yield case({"dt": 1e-300}, sampled, ["1e-300"], "dt-too-many-steps")
        # orbit: elliptic
        if "eccentricity" in spec:  # (e = 1 is in the generic table)
            yield case({"eccentricity": 1.5}, ["eccentricity"], ["1.5"], "hyperbolic")
        # horizons
        if "n_orbits" in spec:
            yield case({"n_orbits": 1e-9}, ["n_orbits"], ["1e-09"], "horizon-below-record_dt")
        if "tf" in spec:
            yield case({"tf": 1.5 * d["record_dt"]}, ["tf", "record_dt"], [repr(1.5 * d["record_dt"])], "tf-not-multiple")
            yield case({"tf": 0.5 * d["record_dt"]}, ["tf", "record_dt"], [repr(0.5 * d["record_dt"])], "tf-short")
        # inertia tensors: positive definite is a range; the triangle inequality is physics
        for pname in ("inertia_diag", "hub_core_inertia", "panel_inertia"):
            if pname in spec:
                yield case({pname: [100.0, 100.0, 300.0]}, [pname], ["[100.0, 100.0, 300.0]"], f"{pname}-triangle")
                yield case({pname: [300.0, 100.0, 100.0]}, [pname], ["[300.0, 100.0, 100.0]"], f"{pname}-triangle-2")
        if "rw_js" in spec and "rw_jt" in spec:
            yield case({"rw_js": 0.1, "rw_jt": 0.04}, ["rw_js", "rw_jt"], ["0.1", "0.04"], "wheel-triangle")


PHYSICAL_CASES = list(_physical_cases())

#: words that say what is accepted
ACCEPTED = re.compile(r"expected|accepted|needs|must|>=|<=|(shorter|longer) than \w+ = [0-9]")


@pytest.mark.parametrize("name, bad, names, values", PHYSICAL_CASES)
def test_inconsistent_parameters_are_a_clear_value_error(tmp_path, name, bad, names, values):
    mod = module(name)
    with pytest.raises(ValueError) as info:
        mod.run(save_json=True, results_dir=tmp_path, **bad)
    assert list(tmp_path.iterdir()) == []
    msg = str(info.value)
    for n in names:
        assert repr(n) in msg or n in msg, (n, msg)
    for v in values:
        assert v in msg, (v, msg)
    assert ACCEPTED.search(msg), f"no accepted range in: {msg}"


@pytest.mark.parametrize("module_, bad, name", EXISTING_BAD_INPUTS,
                         ids=[f"{m.NAME}-{n}-{i}" for i, (m, _, n) in enumerate(EXISTING_BAD_INPUTS)])
def test_existing_bad_input_is_a_clear_value_error_and_writes_nothing(tmp_path, module_, bad, name):
    """The 33 hand-picked cases of test_scenarios.py (collected here only): ``run`` raises a
    ``ValueError`` before any work, naming the parameter, its value and the accepted range,
    and writes nothing."""
    before = sorted(tmp_path.iterdir())
    with pytest.raises(ValueError) as info:
        module_.run(save_json=True, results_dir=tmp_path, **bad)
    msg = str(info.value)
    assert repr(name) in msg or name in msg
    assert sorted(tmp_path.iterdir()) == before
    with pytest.raises(ValueError) as checked:  # the same message from the validator alone
        module_.validate_parameters(**bad)
    assert str(checked.value) == msg
    if not msg.startswith("unknown parameter"):
        assert any(repr(v) in msg or str(v) in msg for v in bad.values()), msg
    assert ACCEPTED.search(msg), msg


def test_number_of_bad_inputs():
    """The count reported for the issue: the generic table, the physical table, the 33."""
    n = len(GENERIC_CASES) + len(PHYSICAL_CASES) + len(EXISTING_BAD_INPUTS)
    print(f"bad inputs: {len(GENERIC_CASES)} generic + {len(PHYSICAL_CASES)} cross-parameter/physical + "
          f"{len(EXISTING_BAD_INPUTS)} existing = {n}")
    assert len(EXISTING_BAD_INPUTS) == 33
    assert len(GENERIC_CASES) > 100 * len(SCENARIOS) / 2


def test_list_parameters_keep_their_order():
    """A set has a length but no order: {900, 800, 600} used to come back as [800, 600, 900]."""
    mod = module("scenarioCompareOrbit")
    assert mod.validate_parameters(inertia_diag=(900, 800, 600))["inertia_diag"] == [900.0, 800.0, 600.0]
    assert mod.validate_parameters(inertia_diag=np.array([900.0, 800.0, 600.0]))["inertia_diag"] == [900.0, 800.0, 600.0]
    with pytest.raises(ValueError, match="inertia_diag"):
        mod.validate_parameters(inertia_diag={900.0, 800.0, 600.0})


def test_a_validated_flat_panel_builds_in_mujoco():
    # check_inertia accepts the triangle inequality within 1e-12 relative, MuJoCo's compiler
    # only exactly: the model clamps I3 to I1 + I2 (engines.mujoco.model._principal)
    mod = module("scenarioCompareOrbitMultibody")
    p = mod.validate_parameters(panel_inertia=[19.0, 2.9601184099117805, 21.960118409911782])  # I3 = I1 + I2 + 1 ulp
    build_engine(mod.cases(p)["extended"], "mujoco")


# ---------------------------------------------------------------------------- 2. interrupted runs


class Boom(RuntimeError):
    """The injected failure."""


def _count_propagations(monkeypatch, name: str, params: dict, folder: Path) -> int:
    calls = []
    real = engine_base.propagate_fixed_step

    def counting(*a, **k):
        calls.append(1)
        return real(*a, **k)

    monkeypatch.setattr(engine_base, "propagate_fixed_step", counting)
    module(name).run(save_json=True, results_dir=folder, **params)
    monkeypatch.setattr(engine_base, "propagate_fixed_step", real)
    return len(calls)


def _fail_on_call(monkeypatch, owner, attr: str, k: int, exc=Boom, when=lambda *a, **kw: True):
    """Make ``owner.attr`` raise ``exc`` at its ``k``-th call matching ``when``."""
    real = getattr(owner, attr)
    seen = []

    def wrapper(*a, **kw):
        if when(*a, **kw):
            seen.append(1)
            if len(seen) == k:
                raise exc(f"injected failure at call {k} of {attr}")
        return real(*a, **kw)

    monkeypatch.setattr(owner, attr, wrapper)
    return seen


FAULTS = ["second-propagation", "last-propagation", "figure", "temp-write", "rename", "rename-interrupt"]


@pytest.fixture(scope="module")
def first_runs(tmp_path_factory):
    """Per scenario: the files of a first successful run (quick parameters) and the number
    of propagations a run makes."""
    out = {}
    mp = pytest.MonkeyPatch()
    try:
        for name in SCENARIO_NAMES:
            folder = tmp_path_factory.mktemp(name)
            n = _count_propagations(mp, name, quick_params(name), folder)
            out[name] = (snapshot(folder), n)
    finally:
        mp.undo()
    return out


@pytest.mark.parametrize("fault", FAULTS)
@pytest.mark.parametrize("name", SCENARIO_NAMES)
def test_interrupted_run_leaves_previous_results_intact(monkeypatch, tmp_path, first_runs, name, fault):
    files, n_propagations = first_runs[name]
    assert files and not leftovers_in(files), sorted(files)
    for fname, data in files.items():  # the previous results, as a first run left them
        (tmp_path / fname).write_bytes(data)
    params = quick_params(name)
    changed = {**params, "dt": module(name).validate_parameters(**params)["dt"] / 2}  # new numbers if it went through
    exc = Boom
    if fault == "second-propagation":
        _fail_on_call(monkeypatch, engine_base, "propagate_fixed_step", min(2, n_propagations))
    elif fault == "last-propagation":
        _fail_on_call(monkeypatch, engine_base, "propagate_fixed_step", n_propagations)
    elif fault == "figure":  # the second figure (or the only one) fails to render
        _fail_on_call(monkeypatch, plotting, "figure_svg_bytes", min(2, sum(f.endswith(".svg") for f in files)))
    elif fault == "temp-write":  # the second temporary file fails to reach the disk
        _fail_on_call(monkeypatch, os, "fsync", 2, exc=OSError, when=lambda fd: _fd_in(fd, tmp_path))
        exc = OSError
    else:  # the second rename into place fails (after the first went through)
        exc = KeyboardInterrupt if fault == "rename-interrupt" else OSError
        _fail_on_call(monkeypatch, os, "replace", 2, exc=exc, when=lambda src, *a, **k: _temp_in(src, tmp_path))
    with pytest.raises(exc):
        module(name).run(save_json=True, results_dir=tmp_path, **changed)
    monkeypatch.undo()
    assert leftovers(tmp_path) == []
    assert snapshot(tmp_path) == files, "the previous results changed"


def _temp_in(src, folder: Path) -> bool:
    """Whether ``src`` is a temporary results file in ``folder`` (a rename into place)."""
    return str(src).endswith(".tmp") and Path(src).parent.resolve() == Path(folder).resolve()


def _fd_in(fd: int, folder: Path) -> bool:
    """Whether file descriptor ``fd`` is a file in ``folder`` (True where /proc is missing)."""
    try:
        return Path(os.readlink(f"/proc/self/fd/{fd}")).parent == Path(folder).resolve()
    except OSError:
        return True


def leftovers_in(files: dict) -> list[str]:
    return [n for n in files if n.startswith(".") or n.endswith((".tmp", ".bak"))]


def test_interrupted_first_run_leaves_nothing(monkeypatch, tmp_path):
    """A failure in the rename phase of a first run removes what was renamed already."""
    _fail_on_call(monkeypatch, os, "replace", 3, exc=OSError, when=lambda src, *a, **k: _temp_in(src, tmp_path))
    with pytest.raises(OSError):
        module("scenarioCompareOrbit").run(save_json=True, results_dir=tmp_path, **quick_params("scenarioCompareOrbit"))
    monkeypatch.undo()
    assert list(tmp_path.iterdir()) == []


def test_control_an_uninterrupted_second_run_changes_the_files(tmp_path):
    """Without a fault the second run of the tests above does write new bytes (so a partial
    write would have been seen)."""
    name = "scenarioCompareOrbit"
    params = quick_params(name)
    module(name).run(save_json=True, results_dir=tmp_path, **params)
    before = snapshot(tmp_path)
    module(name).run(save_json=True, results_dir=tmp_path, **{**params, "dt": params["dt"] / 2})
    after = snapshot(tmp_path)
    assert set(after) == set(before)
    assert all(after[k] != before[k] for k in before), [k for k in before if after[k] == before[k]]


def test_atomic_write_failure_keeps_the_old_file(monkeypatch, tmp_path):
    target = tmp_path / "a.json"
    dio.atomic_write_text(target, "old\n")
    _fail_on_call(monkeypatch, os, "fsync", 1, exc=OSError)
    with pytest.raises(OSError):
        dio.atomic_write_text(target, "new\n")
    monkeypatch.undo()
    assert target.read_text() == "old\n" and leftovers(tmp_path) == []


def test_results_files_get_normal_permissions(tmp_path):
    """mkstemp creates 0600 files; results must be readable like any file the user writes,
    and a replaced file keeps its mode."""
    umask = os.umask(0)
    os.umask(umask)
    rs = dio.ResultSet(tmp_path)
    rs.add_text("a.csv", "x\n")
    rs.commit()
    dio.atomic_write_text(tmp_path / "b.json", "{}\n")
    for f in ("a.csv", "b.json"):
        assert stat.S_IMODE((tmp_path / f).stat().st_mode) == 0o666 & ~umask, f
    (tmp_path / "a.csv").chmod(0o640)
    rs.commit()
    assert stat.S_IMODE((tmp_path / "a.csv").stat().st_mode) == 0o640


def test_json_records_parameters_and_provenance(tmp_path):
    import matplotlib
    import mujoco
    import numba
    import scipy

    name = "scenarioCompareOrbit"
    params = quick_params(name)
    result = module(name).run(save_json=True, results_dir=tmp_path, **params)
    data = json.loads((tmp_path / f"{name}.json").read_text(), parse_constant=lambda c: pytest.fail(f"{c} in JSON"))
    assert data["scenario"] == name
    assert data["parameters"] == {**result.params, "results_dir": str(tmp_path)}
    assert data["parameters"]["n_orbits"] == 0.5 and data["parameters"]["dt"] == 20.0
    versions = data["provenance"]["versions"]
    assert versions == {"dyncompare": dyncompare.__version__, "python": sys.version.split()[0], "numpy": np.__version__,
                        "scipy": scipy.__version__, "mujoco": mujoco.__version__, "numba": numba.__version__,
                        "matplotlib": matplotlib.__version__}
    head = subprocess.run(["git", "-C", str(dio.REPO_ROOT), "rev-parse", "HEAD"], capture_output=True, text=True)
    if head.returncode == 0:
        assert re.fullmatch(r"[0-9a-f]{40}(-dirty)?", data["provenance"]["git_commit"])
        # HEAD may move while the tests run (others commit): compare with the commit recorded
        assert subprocess.run(["git", "-C", str(dio.REPO_ROOT), "cat-file", "-e",
                               data["provenance"]["git_commit"].split("-")[0]]).returncode == 0
    else:
        assert data["provenance"]["git_commit"] is None


def test_git_commit_without_git_or_outside_a_repository(monkeypatch, tmp_path):
    monkeypatch.setattr(dio, "REPO_ROOT", tmp_path)  # not a repository
    assert dio.git_commit() is None

    def no_git(*a, **k):
        raise FileNotFoundError("git")

    monkeypatch.setattr(dio.subprocess, "run", no_git)
    assert dio.git_commit() is None


def test_git_commit_is_the_hash_on_a_tagged_commit(monkeypatch, tmp_path):
    """``git describe`` would give the tag name; the JSON must record the commit."""
    git = ["git", "-C", str(tmp_path), "-c", "user.name=t", "-c", "user.email=t@example.org", "-c", "commit.gpgsign=false"]
    if subprocess.run(["git", "init", "-q", str(tmp_path)]).returncode != 0:
        pytest.skip("git not available")
    (tmp_path / "f").write_text("x")
    subprocess.run(git + ["add", "f"], check=True)
    subprocess.run(git + ["commit", "-q", "-m", "c"], check=True)
    subprocess.run(git + ["tag", "v1.0"], check=True)
    head = subprocess.run(git + ["rev-parse", "HEAD"], capture_output=True, text=True, check=True).stdout.strip()
    monkeypatch.setattr(dio, "REPO_ROOT", tmp_path)
    assert dio.git_commit() == head
    (tmp_path / "f").write_text("y")
    assert dio.git_commit() == head + "-dirty"


# ---------------------------------------------------------------------------- 3. loud numerical failure

PATHS = [pytest.param(False, id="reference"),
         pytest.param(True, id="compiled", marks=pytest.mark.skipif(not JIT_ENABLED, reason="numba disabled"))]

#: a grid RK4 follows for every case below: the Case checks its own grid (cost, stability),
#: so the blow-ups are provoked by propagating the engines on another grid
STABLE_GRID = TimeGrid(1e-3, 10, 1)


def stiff_panel_case() -> Case:
    """A free-floating hub with one panel whose hinge mode (~150 rad/s) RK4 cannot follow at
    dt = 0.1 s: the amplitude grows ~10^3 per step until the state overflows."""
    panel = HingedPanel("panel", 50.0, [30.0, 20.0, 12.0], 1.2, 1.0e6, 0.0, [0.8, 0.0, 0.0], np.diag([-1.0, -1.0, 1.0]))
    sc = Spacecraft(Hub(600.0, np.diag([400.0, 380.0, 360.0])), (), (panel,))
    initial = InitialState(np.zeros(3), np.zeros(3), omega_BN_B=np.array([0.01, -0.02, 0.015]), hinge_theta=np.array([0.2]))
    return Case(sc, initial, STABLE_GRID)


ENGINES = {"bsm": BsmEngine, "mujoco": MujocoMultibodyEngine}


def _parse(err: PropagationError, engine) -> tuple[int, float, str]:
    m = re.fullmatch(r"(\w+): non-finite state at step (\d+) \(t = ([0-9.e+-]+) s\): (\S+) = (.+)", str(err))
    assert m, str(err)
    assert m.group(1) == engine.name
    assert m.group(4) in engine.state_names()
    assert "nan" in m.group(5) or "inf" in m.group(5)
    return int(m.group(2)), float(m.group(3)), m.group(4)


@pytest.mark.parametrize("compiled", PATHS)
@pytest.mark.parametrize("engine_name", list(ENGINES))
def test_blow_up_stops_at_its_step_with_a_propagation_error(request, engine_name, compiled):
    h = 0.1  # [s]
    engine = ENGINES[engine_name](stiff_panel_case())
    with pytest.raises(PropagationError) as info:
        engine.propagate(TimeGrid(h, 1000, 1), compiled=compiled)
    step, t, _ = _parse(info.value, engine)
    assert 1 < step < 1000 and t == pytest.approx(step * h, rel=1e-12)
    # it stopped at the first bad step: one step fewer is finite everywhere
    traj = ENGINES[engine_name](stiff_panel_case()).propagate(TimeGrid(h, step - 1, 1), compiled=compiled)
    assert np.all(np.isfinite(traj.omega_BN_B)) and np.all(np.isfinite(traj.panel_theta))
    assert np.abs(traj.panel_theta).max() > 1e3  # and it was blowing up


@pytest.mark.skipif(not JIT_ENABLED, reason="numba disabled")
@pytest.mark.parametrize("engine_name", ["bsm", "mujoco"])
def test_blow_up_is_reported_at_the_same_step_by_both_paths(engine_name):
    steps = []
    for compiled in (False, True):
        with pytest.raises(PropagationError) as info:
            ENGINES[engine_name](stiff_panel_case()).propagate(TimeGrid(0.1, 1000, 0), compiled=compiled)
        steps.append(_parse(info.value, ENGINES[engine_name](stiff_panel_case()))[0])
    assert steps[0] == steps[1]


def point_mass_at_the_centre() -> Case:
    """A point mass at rest at the attracting centre of the Earth's field. A Case refuses
    that state (test_case.py), so a valid case is forced past its checks here: the engines'
    own guard against a non-finite state is what this section tests."""
    r0 = np.array([7000.0e3, 0.0, 0.0])
    v0 = np.array([0.0, np.sqrt(MU_EARTH / 7000.0e3), 0.0])
    case = Case(Spacecraft(Hub(750.0, np.diag([900.0, 800.0, 600.0]))), InitialState(r0, v0), STABLE_GRID,
                as_gravity(MU_EARTH), translational_only=True)
    object.__setattr__(case, "initial", InitialState(np.zeros(3), np.zeros(3)))
    return case


POINT_MASS = {
    "bsm": lambda: BsmEngine(point_mass_at_the_centre()),
    "mujoco": lambda: MujocoPointMassEngine(point_mass_at_the_centre()),
}


def _singular_path(engine_name, compiled):
    marks = []
    if compiled:
        marks.append(pytest.mark.skipif(not JIT_ENABLED, reason="numba disabled"))
    return pytest.param(engine_name, compiled, marks=marks, id=f"{engine_name}-{'compiled' if compiled else 'reference'}")


@pytest.mark.filterwarnings("ignore:invalid value encountered:RuntimeWarning")
@pytest.mark.parametrize("engine_name, compiled", [_singular_path(e, c) for e in POINT_MASS for c in (False, True)])
def test_gravity_singularity_is_a_propagation_error(engine_name, compiled):
    """Starting at the attracting centre: 0/0 in the first derivative, a non-finite state
    after step 1."""
    engine = POINT_MASS[engine_name]()
    with pytest.raises(PropagationError) as info:
        engine.propagate(TimeGrid(10.0, 5, 1), compiled=compiled)
    step, t, component = _parse(info.value, engine)
    assert (step, t) == (1, 10.0)


#: scenarios whose step follows the joint stiffness (a stiffer joint is a smaller step, not a refusal)
STEP_FOLLOWS_STIFFNESS = {"scenarioCompareFlexPanels"}


@pytest.mark.parametrize("name", [n for n in SCENARIO_NAMES if "panel_k" in {p.name for p in module(n).PARAMETERS}
                                  and n not in STEP_FOLLOWS_STIFFNESS])
def test_scenario_too_stiff_for_the_step_is_refused_and_writes_nothing(tmp_path, name):
    """A hinge far too stiff for the step: the case refuses it before propagating (it used
    to blow up as a PropagationError, still tested on the engines above), naming ``dt`` and
    the stability limit; the previous results stay."""
    params = quick_params(name)
    module(name).run(save_json=True, results_dir=tmp_path, **params)
    before = snapshot(tmp_path)
    with pytest.raises(ValueError, match=r"parameter 'dt' = .* is beyond RK4's stability limit .*: expected dt <= "):
        module(name).run(save_json=True, results_dir=tmp_path, **{**params, "panel_k": 1e9, "panel_c": 0.0})
    assert snapshot(tmp_path) == before


# ---------------------------------------------------------------------------- 4. determinism

TIMING_KEY = re.compile(r"runtime|wall|elapsed|duration|timing|seconds|perf|clock|date|timestamp", re.I)


def _keys(obj, path=()):
    if isinstance(obj, dict):
        for k, v in obj.items():
            yield path + (k,)
            yield from _keys(v, path + (k,))
    elif isinstance(obj, list):
        for v in obj:
            yield from _keys(v, path)


@pytest.mark.parametrize("name", SCENARIO_NAMES)
def test_same_parameters_same_bytes(monkeypatch, tmp_path, name):
    """Two runs, two folders, one relative ``results_dir``: identical JSON and SVGs, and no
    timing-like key in the JSON (outside the parameters themselves)."""
    params = quick_params(name)
    out = []
    for run_dir in ("a", "b"):
        (tmp_path / run_dir).mkdir()
        monkeypatch.chdir(tmp_path / run_dir)
        module(name).run(save_json=True, results_dir="out", **params)
        out.append(snapshot(tmp_path / run_dir / "out"))
    assert out[0] == out[1], [k for k in out[0] if out[0][k] != out[1].get(k)]
    data = json.loads(out[0][f"{name}.json"])
    timing = [k for k in _keys(data) if k[0] != "parameters" and TIMING_KEY.search(k[-1])]
    assert timing == [], timing
    for fname, svg in out[0].items():
        if fname.endswith(".svg"):
            assert b"<dc:date>" not in svg, fname


def test_timing_does_not_reach_the_json(monkeypatch, tmp_path):
    """With the runtime protocol on, the runtime CSV carries the times; the JSON stays the same."""
    name = "scenarioCompareOrbit"
    params = {**quick_params(name), "save_timing": True, "timing_trials": 1}
    jsons = []
    for run_dir in ("a", "b"):
        (tmp_path / run_dir).mkdir()
        monkeypatch.chdir(tmp_path / run_dir)
        module(name).run(save_json=True, results_dir="out", **params)
        jsons.append((tmp_path / run_dir / "out" / f"{name}.json").read_bytes())
        assert (tmp_path / run_dir / "out" / f"{name}_runtime.csv").exists()
    assert jsons[0] == jsons[1]


_CHILD = """
import sys
from dyncompare.scenarios import compare_orbit
compare_orbit.run(save_json=True, results_dir="out", n_orbits=0.5, dt=20.0)
"""


def test_byte_identical_across_processes_with_different_hash_seeds(monkeypatch, tmp_path):
    """scenarioCompareOrbit (n_orbits 0.5, dt 20 s) in two fresh interpreters with
    PYTHONHASHSEED 1 and 2, and in this process: the same bytes everywhere."""
    procs = []
    for seed in ("1", "2"):
        cwd = tmp_path / f"seed{seed}"
        cwd.mkdir()
        env = {**os.environ, "PYTHONHASHSEED": seed}
        procs.append((cwd, subprocess.Popen([sys.executable, "-c", _CHILD], cwd=cwd, env=env,
                                            stdout=subprocess.PIPE, stderr=subprocess.PIPE)))
    (tmp_path / "here").mkdir()
    monkeypatch.chdir(tmp_path / "here")
    module("scenarioCompareOrbit").run(save_json=True, results_dir="out", n_orbits=0.5, dt=20.0)
    here = snapshot(tmp_path / "here" / "out")
    for cwd, proc in procs:
        _, err = proc.communicate(timeout=300)
        assert proc.returncode == 0, err.decode()[-2000:]
        there = snapshot(cwd / "out")
        assert sorted(there) == sorted(here)
        assert there == here, [k for k in here if here[k] != there[k]]
    assert len([k for k in here if k.endswith(".svg")]) == 3
