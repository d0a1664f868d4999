"""A user's own case from a TOML file (``dyncompare compare my_case.toml``).

The file describes a spacecraft (hub, reaction wheels, hinged panels), its gravity, its
initial state, its inputs and its time grid; :func:`load_case` turns it into a validated
:class:`~dyncompare.case.Case`. Every error names the key (``panels[1].k``), the value and
the accepted range, before anything runs. ``examples/my_case.toml`` is a complete example.

Layout (units in brackets; optional keys have defaults)::

    name = "my_spacecraft"
    engines = ["bsm", "mujoco"]            # and "basilisk_bsm", "basilisk_mjscene"
    [grid]      dt [s], tf [s], record_dt [s]
    [gravity]   mu [m^3/s^2]               # omit the table for free space
    [orbit]     semi_major_axis_m, eccentricity, inclination_deg, raan_deg,
                arg_periapsis_deg, true_anomaly_deg      # the system CoM's orbit, or
    [initial]   r_CN_N [m], v_CN_N [m/s],                # the CoM state directly, and
                sigma_BN, omega_BN_B [rad/s]
    [hub]       mass [kg], inertia [kg m^2] (3 moments or 3x3), r_BcB_B [m],
                inertia_includes_wheels (Basilisk's IHubPntBc_B with balanced wheels)
    [[wheels]]  name, axis, js, jt [kg m^2], mass [kg], speed0 [rad/s],
                torque [N m] (number or {t = [...], values = [...]}), torque_max [N m]
    [[panels]]  name, mass, inertia (principal, panel frame), d [m], k [N m/rad],
                c [N m s/rad], hinge [m], dcm_HB, theta0_deg, theta_dot0 [rad/s],
                torque [N m] (number or schedule)
    [inputs]    force [N] (3 numbers or schedule), force_frame ("N" | "B"),
                torque_B [N m] (3 numbers or schedule)
"""

from __future__ import annotations

import math
import tomllib
from pathlib import Path
from typing import Any

import numpy as np

from .case import Case, InitialState, Inputs, TimeGrid, as_gravity
from .orbits import ClassicalElements, elements_to_rv
from .spacecraft import HingedPanel, Hub, ReactionWheel, Spacecraft

_TABLES = {"name", "engines", "grid", "gravity", "orbit", "initial", "hub", "wheels", "panels", "inputs"}
_ORBIT = ("semi_major_axis_m", "eccentricity", "inclination_deg", "raan_deg", "arg_periapsis_deg", "true_anomaly_deg")


class CaseFileError(ValueError):
    """A key of a case file is missing, unknown or out of range."""


def _err(key: str, value: Any, expected: str) -> CaseFileError:
    return CaseFileError(f"{key} = {value!r} is invalid: expected {expected}")


def _table(doc: dict, key: str, allowed: set[str], required: bool = True,
           required_keys: tuple[str, ...] = ()) -> dict:
    t = doc.get(key)
    if t is None:
        if required:
            raise CaseFileError(f"[{key}] is missing")
        return {}
    if not isinstance(t, dict):
        raise _err(key, t, "a table")
    _check_keys(key, t, allowed, required_keys)
    return t


def _check_keys(key: str, t: dict, allowed: set[str], required_keys: tuple[str, ...] = ()) -> None:
    """``CaseFileError`` for the first of: keys of table ``t`` (named ``key``) outside ``allowed``
    (all of them named), a key of ``required_keys`` missing (the first, in that order)."""
    unknown = sorted(set(t) - allowed)
    if unknown:
        raise CaseFileError(f"unknown key(s) {', '.join(f'{key}.{u}' for u in unknown)}; accepted: {', '.join(sorted(allowed))}")
    for req in required_keys:
        if req not in t:
            raise CaseFileError(f"{key}.{req} is missing")


def _number(key: str, value: Any, *, low: float | None = None, low_open: bool = False, high: float | None = None,
            high_open: bool = False, unit: str = "") -> float:
    rng = []
    if low is not None:
        rng.append(f"{'>' if low_open else '>='} {low:g}")
    if high is not None:
        rng.append(f"{'<' if high_open else '<='} {high:g}")
    expected = "a finite number" + (" " + " and ".join(rng) if rng else "") + (f" [{unit}]" if unit else "")
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise _err(key, value, expected)
    v = float(value)
    if low is not None and (v <= low if low_open else v < low):
        raise _err(key, value, expected)
    if high is not None and (v >= high if high_open else v > high):
        raise _err(key, value, expected)
    return v


def _vector(key: str, value: Any, n: int = 3, unit: str = "") -> np.ndarray:
    expected = f"a list of {n} finite numbers" + (f" [{unit}]" if unit else "")
    if not isinstance(value, list) or len(value) != n:
        raise _err(key, value, expected)
    return np.array([_number(f"{key}[{i}]", v, unit=unit) for i, v in enumerate(value)])


def _matrix_or_moments(key: str, value: Any) -> np.ndarray:
    if isinstance(value, list) and value and isinstance(value[0], list):
        if len(value) != 3:
            raise _err(key, value, "3 principal moments or a 3x3 matrix [kg m^2]")
        return np.array([_vector(f"{key}[{i}]", row, 3, "kg m^2") for i, row in enumerate(value)])
    return np.diag(_vector(key, value, 3, "kg m^2"))


def _signal(key: str, value: Any, n: int, unit: str):
    """A constant (number / list) or a schedule ``{t = [...], values = [...]}``."""
    if isinstance(value, dict):
        if set(value) != {"t", "values"}:
            raise _err(key, value, f"{{t = [0, t1, ...] (s, increasing), values = [...]}} with {n} number(s) per time")
        t = [_number(f"{key}.t[{i}]", v, low=0.0, unit="s") for i, v in enumerate(value["t"])]
        vals = value["values"]
        if not isinstance(vals, list) or len(vals) != len(t):
            raise _err(f"{key}.values", vals, f"one value per entry of {key}.t")
        rows = [[_number(f"{key}.values[{i}]", v, unit=unit)] if n == 1 else
                list(_vector(f"{key}.values[{i}]", v, n, unit)) for i, v in enumerate(vals)]
        if not t or t[0] != 0.0 or any(b <= a for a, b in zip(t, t[1:])):
            raise _err(f"{key}.t", value["t"], "increasing times starting at 0 [s]")
        return {"t": t, "values": rows}
    return [_number(key, value, unit=unit)] if n == 1 else list(_vector(key, value, n, unit))


def _array_of_tables(doc: dict, kind: str) -> tuple[list, list[str]]:
    """The tables ``[[<kind>s]]`` of ``doc`` (none: empty) and their names (default ``<kind><i>``, unique)."""
    items = doc.get(f"{kind}s", [])
    if not isinstance(items, list):
        raise _err(f"{kind}s", items, f"an array of tables [[{kind}s]]")
    names = [str(it.get("name", f"{kind}{i}")) for i, it in enumerate(items)]
    if len(set(names)) != len(names):
        raise _err(f"{kind}s[].name", names, "unique names")
    return items, names


def _wheels(doc: dict):
    items, names = _array_of_tables(doc, "wheel")
    wheels, speeds, torques, limits = [], [], [], []
    allowed = {"name", "axis", "js", "jt", "mass", "speed0", "torque", "torque_max"}
    for i, (w, name) in enumerate(zip(items, names)):
        k = f"wheels[{i}]"
        _check_keys(k, w, allowed, ("axis", "js", "jt"))
        axis = _vector(f"{k}.axis", w["axis"])
        if not np.any(axis):
            raise _err(f"{k}.axis", w["axis"], "a non-zero vector")
        js = _number(f"{k}.js", w["js"], low=0.0, low_open=True, unit="kg m^2")
        jt = _number(f"{k}.jt", w["jt"], low=0.0, low_open=True, unit="kg m^2")
        if 2.0 * jt < js:
            raise _err(f"{k}.jt", w["jt"], f">= js / 2 = {js / 2:g} (triangle inequality of the wheel tensor)")
        mass = _number(f"{k}.mass", w.get("mass", 1e-6), low=0.0, low_open=True, unit="kg")
        wheels.append(ReactionWheel(name, axis, js, jt, mass))
        speeds.append(_number(f"{k}.speed0", w.get("speed0", 0.0), unit="rad/s"))
        torques.append(_signal(f"{k}.torque", w.get("torque", 0.0), 1, "N m"))
        limits.append(_number(f"{k}.torque_max", w.get("torque_max", math.inf), low=0.0, low_open=True, unit="N m")
                      if w.get("torque_max") is not None else math.inf)
    return wheels, speeds, torques, limits


def _panels(doc: dict):
    items, names = _array_of_tables(doc, "panel")
    panels, theta, theta_dot, torques = [], [], [], []
    allowed = {"name", "mass", "inertia", "d", "k", "c", "hinge", "dcm_HB", "theta0_deg", "theta_dot0", "torque"}
    for i, (p, name) in enumerate(zip(items, names)):
        k = f"panels[{i}]"
        _check_keys(k, p, allowed, ("mass", "inertia", "d", "k", "hinge"))
        dcm = np.eye(3) if "dcm_HB" not in p else np.array(
            [_vector(f"{k}.dcm_HB[{j}]", row) for j, row in enumerate(p["dcm_HB"])]) if isinstance(p["dcm_HB"], list) \
            and len(p["dcm_HB"]) == 3 else None
        if dcm is None:
            raise _err(f"{k}.dcm_HB", p["dcm_HB"], "a 3x3 rotation matrix")
        try:
            panels.append(HingedPanel(
                name, _number(f"{k}.mass", p["mass"], low=0.0, low_open=True, unit="kg"),
                _vector(f"{k}.inertia", p["inertia"], 3, "kg m^2"),
                _number(f"{k}.d", p["d"], low=0.0, low_open=True, unit="m"),
                _number(f"{k}.k", p["k"], low=0.0, unit="N m/rad"),
                _number(f"{k}.c", p.get("c", 0.0), low=0.0, unit="N m s/rad"),
                _vector(f"{k}.hinge", p["hinge"], 3, "m"), dcm))
        except CaseFileError:
            raise
        except ValueError as exc:
            raise CaseFileError(f"{k}: {exc}") from None
        theta.append(math.radians(_number(f"{k}.theta0_deg", p.get("theta0_deg", 0.0), low=-180.0, high=180.0, unit="deg")))
        theta_dot.append(_number(f"{k}.theta_dot0", p.get("theta_dot0", 0.0), unit="rad/s"))
        torques.append(_signal(f"{k}.torque", p.get("torque", 0.0), 1, "N m"))
    return panels, theta, theta_dot, torques


def _merge(signals: list, key: str):
    """Per-part signals (constants or schedules) as one multi-component schedule or constant."""
    if not signals:
        return None
    if all(isinstance(s, list) for s in signals):
        return [s[0] for s in signals]
    times = sorted({t for s in signals if isinstance(s, dict) for t in s["t"]})

    def at(s, t):
        if isinstance(s, list):
            return s[0]
        k = max(i for i, ti in enumerate(s["t"]) if ti <= t)
        return s["values"][k][0]

    return {"t": times, "values": [[at(s, t) for s in signals] for t in times]}


def case_from_dict(doc: dict, source: str = "case file") -> Case:
    """The :class:`Case` of a parsed case file (``CaseFileError`` naming the key)."""
    unknown = sorted(set(doc) - _TABLES)
    if unknown:
        raise CaseFileError(f"unknown key(s) {', '.join(unknown)} in {source}; accepted: {', '.join(sorted(_TABLES))}")
    name = str(doc.get("name", Path(source).stem))
    grid_t = _table(doc, "grid", {"dt", "tf", "record_dt"}, required_keys=("dt", "tf"))
    dt = _number("grid.dt", grid_t["dt"], low=0.0, low_open=True, unit="s")
    tf = _number("grid.tf", grid_t["tf"], low=0.0, low_open=True, unit="s")
    record_dt = _number("grid.record_dt", grid_t.get("record_dt", dt), low=0.0, low_open=True, unit="s")
    n_rec = tf / record_dt
    if abs(n_rec - round(n_rec)) > 1e-9 * max(1.0, n_rec) or round(n_rec) < 1:
        raise _err("grid.tf", grid_t["tf"], f"a whole multiple of grid.record_dt = {record_dt:g} s")
    grav = _table(doc, "gravity", {"mu"}, required=False)
    mu = _number("gravity.mu", grav["mu"], low=0.0, low_open=True, unit="m^3/s^2") if grav else 0.0
    orbit = _table(doc, "orbit", set(_ORBIT), required=False)
    init = _table(doc, "initial", {"r_CN_N", "v_CN_N", "sigma_BN", "omega_BN_B"}, required=False)
    if orbit:
        if not grav:
            raise CaseFileError("[orbit] needs [gravity] (the orbit's mu)")
        if "r_CN_N" in init or "v_CN_N" in init:
            raise CaseFileError("give the CoM state once: [orbit] or initial.r_CN_N / initial.v_CN_N, not both")
        missing = [k for k in _ORBIT if k not in orbit]
        if missing:
            raise CaseFileError(f"orbit.{missing[0]} is missing")
        ecc = _number("orbit.eccentricity", orbit["eccentricity"], low=0.0, high=1.0, high_open=True)
        oe = ClassicalElements.from_degrees(_number("orbit.semi_major_axis_m", orbit["semi_major_axis_m"], low=0.0,
                                                    low_open=True, unit="m"), ecc,
                                            *[_number(f"orbit.{k}", orbit[k], unit="deg") for k in _ORBIT[2:]])
        r0, v0 = elements_to_rv(mu, oe)
    else:
        r0 = _vector("initial.r_CN_N", init.get("r_CN_N", [0.0, 0.0, 0.0]), 3, "m")
        v0 = _vector("initial.v_CN_N", init.get("v_CN_N", [0.0, 0.0, 0.0]), 3, "m/s")
        if mu > 0 and not np.any(r0):
            raise _err("initial.r_CN_N", init.get("r_CN_N"), "a position away from the gravitating origin [m]")
    hub_t = _table(doc, "hub", {"mass", "inertia", "r_BcB_B", "inertia_includes_wheels"},
                   required_keys=("mass", "inertia"))
    wheels, speeds, w_torques, limits = _wheels(doc)
    panels, theta, theta_dot, h_torques = _panels(doc)
    includes = hub_t.get("inertia_includes_wheels", False)
    if not isinstance(includes, bool):
        raise _err("hub.inertia_includes_wheels", includes, "true or false")
    try:
        hub = Hub(_number("hub.mass", hub_t["mass"], low=0.0, low_open=True, unit="kg"),
                  _matrix_or_moments("hub.inertia", hub_t["inertia"]),
                  _vector("hub.r_BcB_B", hub_t.get("r_BcB_B", [0.0, 0.0, 0.0]), 3, "m"))
        sc = Spacecraft(hub, wheels, panels, hub_inertia_includes_wheels=includes)
    except CaseFileError:
        raise
    except ValueError as exc:
        raise CaseFileError(f"hub: {exc}") from None
    inp = _table(doc, "inputs", {"force", "force_frame", "torque_B"}, required=False)
    frame = inp.get("force_frame", "N")
    if frame not in ("N", "B"):
        raise _err("inputs.force_frame", frame, "'N' or 'B'")
    engines = doc.get("engines", ["bsm", "mujoco"])
    if not isinstance(engines, list) or not engines:
        raise _err("engines", engines, "a non-empty list of engine names")
    try:
        inputs = Inputs.build(len(wheels), len(panels), wheel_torque=_merge(w_torques, "wheels[].torque"),
                              wheel_torque_max=limits if wheels else None, hinge_torque=_merge(h_torques, "panels[].torque"),
                              force=_signal("inputs.force", inp["force"], 3, "N") if "force" in inp else None,
                              force_frame=frame,
                              torque_B=_signal("inputs.torque_B", inp["torque_B"], 3, "N m") if "torque_B" in inp else None)
        state = InitialState(r0, v0, _vector("initial.sigma_BN", init.get("sigma_BN", [0.0, 0.0, 0.0])),
                             _vector("initial.omega_BN_B", init.get("omega_BN_B", [0.0, 0.0, 0.0]), 3, "rad/s"),
                             np.array(speeds), np.array(theta), np.array(theta_dot))
        grid = TimeGrid.from_horizon(dt, tf, record_dt, horizon_name="grid.tf", record_name="grid.record_dt")
        return Case(sc, state, grid, as_gravity(mu), inputs, engines=tuple(engines), name=name)
    except CaseFileError:
        raise
    except ValueError as exc:
        raise CaseFileError(f"{source}: {exc}") from None


def load_case(path) -> Case:
    """Read a TOML case file (``CaseFileError`` naming the key for any bad entry)."""
    path = Path(path)
    try:
        doc = tomllib.loads(path.read_text())
    except FileNotFoundError:
        raise CaseFileError(f"case file {str(path)!r} does not exist") from None
    except tomllib.TOMLDecodeError as exc:
        raise CaseFileError(f"{path}: not valid TOML ({exc})") from None
    return case_from_dict(doc, str(path))
