"""Scenario parameters: declared once, validated in one place.

Each scenario declares its parameters as :class:`Param` objects (name, default, unit,
check). The notebooks, the library ``run`` functions and the command line all validate
through :func:`validate`, which rejects unknown names and bad values with a
``ValueError`` naming the parameter, the value and the accepted range, before any work.
"""

from __future__ import annotations

import dataclasses
import math
import numbers
from dataclasses import dataclass
from typing import Any, Callable

import numpy as np

from ..case.grid import MAX_STEPS, steps_per  # noqa: F401  (re-exported)
from ..orbits import MU_EARTH


@dataclass(frozen=True)
class Param:
    """A scenario parameter.

    Attributes
    ----------
    name : str
    default : Any
    unit : str
    doc : str
    kind : str
        ``"float"``, ``"int"``, ``"bool"``, ``"str"``, ``"path"`` or ``"list"``.
    low, high : float or None
        Bounds; ``low_open``/``high_open`` make them strict.
    length : int or None
        Required list length.
    choices : tuple of str or None
        The accepted values of a ``"str"`` parameter (None: any string).
    """

    name: str
    default: Any
    unit: str = ""
    doc: str = ""
    kind: str = "float"
    low: float | None = None
    high: float | None = None
    low_open: bool = False
    high_open: bool = False
    length: int | None = None
    choices: tuple[str, ...] | None = None

    def range_text(self) -> str:
        if self.kind == "list":
            return f"a list of {self.length} finite numbers" + self._bounds_text(" each")
        if self.kind == "bool":
            return "True or False"
        if self.kind == "str" and self.choices is not None:
            return "one of " + ", ".join(repr(c) for c in self.choices)
        if self.kind in ("str", "path"):
            return "a string"
        return ("a finite integer" if self.kind == "int" else "a finite number") + self._bounds_text("")

    def _bounds_text(self, each: str) -> str:
        parts = []
        if self.low is not None:
            parts.append(f"{'>' if self.low_open else '>='} {self.low:g}")
        if self.high is not None:
            parts.append(f"{'<' if self.high_open else '<='} {self.high:g}")
        unit = f" [{self.unit}]" if self.unit else ""
        return (f"{each} " + " and ".join(parts) if parts else "") + unit

    def _check_number(self, v: float) -> bool:
        if not math.isfinite(v):
            return False
        if self.low is not None and (v <= self.low if self.low_open else v < self.low):
            return False
        if self.high is not None and (v >= self.high if self.high_open else v > self.high):
            return False
        return True

    def coerce(self, value: Any) -> Any:
        """Return the checked value, or raise ``ValueError`` naming the parameter."""
        bad = ValueError(f"parameter {self.name!r} = {value!r} is invalid: expected {self.range_text()}")
        if self.kind == "bool":
            if isinstance(value, (bool, np.bool_)):
                return bool(value)
            raise bad
        if self.kind in ("str", "path"):
            if value is None and self.kind == "path":
                return None
            if self.kind == "str" and self.choices is not None:
                if isinstance(value, str) and value in self.choices:
                    return value
                raise bad
            if isinstance(value, str) or hasattr(value, "__fspath__"):
                return str(value)
            raise bad
        if self.kind == "list":
            # an ordered sequence only: a set or a dict has a length too, but no order
            if not (isinstance(value, (list, tuple)) or (isinstance(value, np.ndarray) and value.ndim == 1)):
                raise bad
            if self.length is not None and len(value) != self.length:
                raise bad
            out = []
            for item in value:
                number = _as_float(item)
                if number is None or not self._check_number(number):
                    raise bad
                out.append(number)
            return out
        number = _as_float(value)
        if number is None or not self._check_number(number):
            raise bad
        if self.kind == "int":
            if number != math.floor(number):
                raise bad
            return int(number)
        return number


def _as_float(value: Any) -> float | None:
    """``value`` as a float if it is a real number (not a bool), else None.

    Integers too large for a float give ``inf`` (rejected as non-finite by the caller)
    instead of an ``OverflowError``.
    """
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, float, np.integer, np.floating)):
        return None
    try:
        return float(value)
    except OverflowError:
        return math.inf


def common_parameters(dt: float, record_dt: float | None, dt_doc: str = "integrator step",
                      **defaults: Any) -> list[Param]:
    """The parameters every scenario notebook has (:ref:`conventions <conventions-parameters>`), with its dt defaults.

    Parameters
    ----------
    dt, record_dt : float
        Defaults of the integrator step and the sampling period [s]; ``record_dt=None``: no
        sampling period (a scenario that records every step).
    dt_doc : str
        What ``dt`` is in this scenario.
    **defaults
        Other defaults of the orbit parameters (name -> value in the parameter's unit).

    Raises
    ------
    ValueError
        ``defaults`` names no common parameter.
    """
    spec = [
        Param("results_dir", "results", kind="path", doc="where JSON, CSV and SVG files go"),
        Param("save_timing", False, kind="bool", doc="also run the runtime protocol and write the runtime CSV"),
        Param("timing_trials", 5, kind="int", low=1, doc="measured trials of the runtime protocol"),
        Param("mu", MU_EARTH, "m^3/s^2", "gravitational parameter", low=0.0, low_open=True),
        Param("semi_major_axis_m", 7000.0e3, "m", "initial orbit of the system CoM", low=0.0, low_open=True),
        Param("eccentricity", 0.01, "-", "", low=0.0, high=1.0, high_open=True),
        Param("inclination_deg", 33.3, "deg", "", low=-360.0, high=360.0),
        Param("raan_deg", 48.2, "deg", "", low=-360.0, high=360.0),
        Param("arg_periapsis_deg", 347.8, "deg", "", low=-360.0, high=360.0),
        Param("true_anomaly_deg", 85.3, "deg", "", low=-360.0, high=360.0),
        Param("dt", dt, "s", dt_doc, low=0.0, low_open=True),
    ]
    if record_dt is not None:
        spec.append(Param("record_dt", record_dt, "s", "sampling period, a whole multiple of dt", low=0.0, low_open=True))
    unknown = sorted(set(defaults) - {q.name for q in spec})
    if unknown:
        raise ValueError(f"defaults: {unknown} are not common parameters")
    return [dataclasses.replace(q, default=defaults[q.name]) if q.name in defaults else q for q in spec]


def validate(
    spec: list[Param],
    given: dict[str, Any],
    extra_checks: Callable[[dict[str, Any]], None] | None = None,
) -> dict[str, Any]:
    """Fill defaults, coerce and check ``given`` against ``spec``.

    Raises
    ------
    ValueError
        For an unknown name (listing the accepted ones) or an invalid value.
    """
    names = [p.name for p in spec]
    unknown = sorted(set(given) - set(names))
    if unknown:
        raise ValueError(f"unknown parameter(s) {', '.join(map(repr, unknown))}; accepted: {', '.join(names)}")
    out = {}
    for p in spec:
        out[p.name] = p.coerce(given[p.name]) if p.name in given else p.coerce(p.default)
    if "record_dt" in out and "dt" in out:
        steps_per("record_dt", out["record_dt"], out["dt"])
    if "semi_major_axis_m" in out:
        periapsis = out["semi_major_axis_m"] * (1.0 - out["eccentricity"])
        if not periapsis > 0:
            raise ValueError(f"parameter 'eccentricity' gives a periapsis radius {periapsis!r} m; expected > 0")
    if extra_checks is not None:
        extra_checks(out)
    return out


#: the note of a free-floating scenario's ``validate_parameters`` (its orbit parameters unused)
FREE_FLOATING = ("``mu`` and the orbit elements are accepted (common to every notebook) but unused: the\n"
                 "    spacecraft floats free at the origin.")


def validator(spec: list[Param], extra_checks: Callable[[dict[str, Any]], None] | None = None,
              note: str = "") -> Callable[..., dict[str, Any]]:
    """A scenario's ``validate_parameters(**params)``: :func:`validate` of ``params`` against
    ``spec`` with the scenario's ``extra_checks`` (consistency beyond ranges; they may also
    normalize a value in place); ``note`` is appended to its docstring."""

    def validate_parameters(**params: Any) -> dict[str, Any]:
        return validate(spec, params, extra_checks)

    validate_parameters.__doc__ = ("Defaults filled in and every value checked (``ValueError`` naming the parameter)."
                                   + (f"\n\n    {note}\n    " if note else ""))
    return validate_parameters


#: parameters that choose how a scenario runs and where its files go, not the physics
RUN_OPTIONS = ("results_dir", "save_timing", "timing_trials")


def check_whole_multiple(p: dict[str, Any], name: str, of: str) -> None:
    """``p[name]`` is a whole multiple (at least 1) of ``p[of]`` (e.g. ``tf`` of ``record_dt``), else
    ``ValueError`` naming both."""
    n = p[name] / p[of]
    if round(n) < 1 or abs(n - round(n)) > 1e-9 * max(1.0, n):
        raise ValueError(f"parameter {name!r} = {p[name]!r} is invalid: expected a whole multiple of {of} = "
                         f"{p[of]!r} s")


def check_horizon(p: dict[str, Any], name: str, tf: float, what: str = "the horizon") -> None:
    """A horizon ``tf`` [s] set by the parameter ``name`` holds at least one sampling period
    ``record_dt``, else ``ValueError`` naming ``name``."""
    if tf < p["record_dt"]:
        raise ValueError(f"parameter {name!r} = {p[name]!r} is invalid: {what} {tf:.6g} s is shorter than "
                         f"record_dt = {p['record_dt']!r} s")


def at_defaults(spec: list[Param], p: dict[str, Any], ignore: tuple[str, ...] = ()) -> bool:
    """True when every parameter of ``spec`` but :data:`RUN_OPTIONS` and ``ignore`` has its
    default value in ``p`` (checks calibrated on the defaults apply)."""
    return all(p[q.name] == q.coerce(q.default) for q in spec if q.name not in RUN_OPTIONS + tuple(ignore))


def whole_counts(name: str, value: Any) -> list[int]:
    """``value`` as a non-empty list of distinct whole numbers >= 1 (segment or panel counts),
    else ``ValueError`` naming the parameter ``name``."""
    bad = ValueError(f"parameter {name!r} = {value!r} is invalid: expected a non-empty list of distinct "
                     "whole numbers >= 1")
    if not isinstance(value, (list, tuple)) or not value:
        raise bad
    out = []
    for v in value:
        if isinstance(v, bool) or not isinstance(v, numbers.Real) or not float(v).is_integer() or v < 1:
            raise bad
        out.append(int(v))
    if len(set(out)) != len(out):
        raise bad
    return out
