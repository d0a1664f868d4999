"""Inputs of a case: motor torques, hinge torques, an external force and torque on the hub.

Every input is a :class:`Schedule`, piecewise constant in time. An engine reads a schedule
once at the start of each integrator step and holds the value over the whole step, as
Basilisk's modules read their input messages when the task starts; a constant input is a
schedule with one value.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np


@dataclass(frozen=True, eq=False)
class Schedule:
    """A piecewise-constant signal: ``values[k]`` holds from ``times_s[k]`` until ``times_s[k+1]``.

    Attributes
    ----------
    times_s : ndarray, shape (K,)
        Strictly increasing switch times [s], ``times_s[0] == 0``.
    values : ndarray, shape (K, n)
        The value of each piece (units of the input).
    """

    times_s: np.ndarray
    values: np.ndarray

    @classmethod
    def constant(cls, value, n: int | None = None) -> "Schedule":
        """One value for all time (``n`` zeros when ``value`` is None)."""
        v = np.zeros(n) if value is None else np.asarray(value, dtype=float).reshape(-1)
        return cls(np.zeros(1), v[None, :].copy())

    @property
    def size(self) -> int:
        """Number of components ``n``."""
        return int(self.values.shape[1])

    @property
    def is_constant(self) -> bool:
        return self.times_s.shape[0] == 1

    @property
    def is_zero(self) -> bool:
        return not np.any(self.values)

    def at(self, t: float) -> np.ndarray:
        """The value held at time ``t`` [s] (the last piece starting at or before ``t``)."""
        k = int(np.searchsorted(self.times_s, t, side="right")) - 1
        return self.values[max(k, 0)]


def schedule(name: str, value, n: int, unit: str) -> Schedule:
    """``value`` as a checked :class:`Schedule` of ``n`` components.

    Accepts a :class:`Schedule`, None (zeros), ``n`` numbers (constant), or a mapping
    ``{"t": [t0 = 0, t1, ...], "values": [[...], [...], ...]}`` (piecewise constant).

    Raises
    ------
    ValueError
        Naming ``name``, the value and the accepted form.
    """
    form = (f"{n} finite numbers [{unit}], or {{'t': [0, t1, ...] (increasing, s), 'values': "
            f"[[{n} numbers], ...]}}")
    if isinstance(value, Schedule):
        times, values = value.times_s, value.values
    elif value is None:
        return Schedule.constant(None, n)
    elif isinstance(value, dict):
        if set(value) != {"t", "values"}:
            raise ValueError(f"{name} = {value!r} is invalid: expected {form}")
        times = np.asarray(value["t"], dtype=float).reshape(-1)
        try:
            values = np.asarray(value["values"], dtype=float)
        except (TypeError, ValueError):
            raise ValueError(f"{name} = {value!r} is invalid: expected {form}") from None
    else:
        try:
            arr = np.asarray(value, dtype=float)
        except (TypeError, ValueError):
            raise ValueError(f"{name} = {value!r} is invalid: expected {form}") from None
        times, values = np.zeros(1), arr.reshape(1, -1) if arr.ndim == 1 else arr
    values = np.atleast_2d(values)
    ok = (
        times.ndim == 1 and times.size >= 1 and values.shape == (times.size, n)
        and np.all(np.isfinite(times)) and np.all(np.isfinite(values))
        and times[0] == 0.0 and np.all(np.diff(times) > 0)
    )
    if not ok:
        raise ValueError(f"{name} = {value!r} is invalid: expected {form}")
    return Schedule(times.copy(), values.copy())


@dataclass(frozen=True, eq=False)
class Inputs:
    """What drives a case from outside its state.

    Attributes
    ----------
    wheel_torque : Schedule (n_wheels)
        Motor torque of each wheel [N m], positive about its spin axis on the wheel.
    wheel_torque_max : ndarray (n_wheels)
        Per-wheel limit [N m]; a command beyond it is clamped to ``+-limit`` (Basilisk's
        ``useMaxTorque``); ``inf`` is no limit.
    hinge_torque : Schedule (n_panels)
        Motor torque on each panel hinge [N m], about the hinge axis on the panel.
    force : Schedule (3)
        External force on the hub [N], applied at the hub origin B, in ``force_frame`` axes.
    force_frame : str
        ``"N"`` (inertial) or ``"B"`` (hub body axes).
    torque_B : Schedule (3)
        External torque on the hub [N m], body axes.
    """

    wheel_torque: Schedule
    wheel_torque_max: np.ndarray
    hinge_torque: Schedule
    force: Schedule = field(default_factory=lambda: Schedule.constant(None, 3))
    force_frame: str = "N"
    torque_B: Schedule = field(default_factory=lambda: Schedule.constant(None, 3))

    @classmethod
    def build(cls, n_wheels: int, n_panels: int, *, wheel_torque=None, wheel_torque_max=None, hinge_torque=None,
              force=None, force_frame: str = "N", torque_B=None) -> "Inputs":
        """Checked inputs for a spacecraft with ``n_wheels`` wheels and ``n_panels`` panels."""
        if force_frame not in ("N", "B"):
            raise ValueError(f"force_frame = {force_frame!r} is invalid: expected 'N' or 'B'")
        if wheel_torque_max is None:
            limit = np.full(n_wheels, math.inf)
        else:
            limit = np.asarray(wheel_torque_max, dtype=float).reshape(-1)
            if limit.shape != (n_wheels,) or np.any(np.isnan(limit)) or np.any(limit <= 0):
                raise ValueError(f"wheel_torque_max = {wheel_torque_max!r} is invalid: expected {n_wheels} numbers "
                                 "> 0 [N m] (inf: no limit)")
        return cls(
            schedule("wheel_torque", wheel_torque, n_wheels, "N m"),
            limit,
            schedule("hinge_torque", hinge_torque, n_panels, "N m"),
            schedule("force", force, 3, "N"),
            force_frame,
            schedule("torque_B", torque_B, 3, "N m"),
        )

    @property
    def schedules(self) -> tuple[Schedule, ...]:
        """In packing order: wheel torques, hinge torques, force, torque."""
        return (self.wheel_torque, self.hinge_torque, self.force, self.torque_B)

    @property
    def is_constant(self) -> bool:
        return all(s.is_constant for s in self.schedules)

    def packed(self) -> tuple[np.ndarray, np.ndarray]:
        """All inputs on one merged grid: ``(times_s (K,), values (K, n_w + n_p + 6))``,
        wheel commands already clamped to their limits."""
        times = np.unique(np.concatenate([s.times_s for s in self.schedules]))
        rows = []
        for t in times:
            u = self.wheel_torque.at(t)
            u = np.where(np.abs(u) > self.wheel_torque_max, np.copysign(self.wheel_torque_max, u), u)
            rows.append(np.concatenate([u, self.hinge_torque.at(t), self.force.at(t), self.torque_B.at(t)]))
        return times, np.array(rows).reshape(times.size, -1)

    def wheel_torque_at(self, t: float) -> np.ndarray:
        """Clamped wheel commands held at ``t`` [N m]."""
        u = self.wheel_torque.at(t)
        return np.where(np.abs(u) > self.wheel_torque_max, np.copysign(self.wheel_torque_max, u), u)
