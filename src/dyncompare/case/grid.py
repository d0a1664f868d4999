"""The time grid of a case: step, number of steps, sampling, and Basilisk's step convention."""

from __future__ import annotations

import math
from dataclasses import dataclass

#: largest step count a case accepts: 2**53, where consecutive floats stop being
#: consecutive integers (and far beyond any run that could finish)
MAX_STEPS = float(2**53)


def tick_step(dt: float) -> float:
    """The integrator step for a task period ``dt`` [s], as Basilisk forms it: the period in
    whole nanoseconds, times 1e-9. For 0.1 s, 0.02 s and 10 s this is ``dt`` itself; for
    30 s it is 30.000000000000004 s, and using it keeps our BSM bit-identical to Basilisk's
    there too. Periods below 1 ns are used as given."""
    ns = int(float(dt) * 1e9 + 0.5)
    return ns * 1.0e-9 if ns >= 1 else float(dt)


def steps_per(name: str, interval: float, dt: float) -> int:
    """``interval / dt`` as an integer, or ``ValueError`` naming ``name`` if it is not a whole
    multiple."""
    bad = ValueError(
        f"parameter {name!r} = {interval!r} is invalid: expected a whole multiple of dt = {dt!r} s "
        f"(at most {MAX_STEPS:.0e} steps)"
    )
    ratio = interval / dt
    # beyond 2**53 every float is a whole number (the test below would be vacuous) and the
    # step counters overflow; interval / dt can even overflow to inf (dt = 5e-324)
    if not ratio <= MAX_STEPS:
        raise bad
    n = int(round(ratio))
    if n < 1 or abs(ratio - n) > 1e-9 * max(1.0, ratio):
        raise bad
    return n


def step_count(tf: float, dt: float) -> int:
    """Number of steps of ``dt`` in ``tf`` (``tf`` is on the step grid by construction).

    Raises
    ------
    ValueError
        If the count exceeds :data:`MAX_STEPS` (``dt`` far too small for the horizon),
        naming ``dt``.
    """
    n = tf / dt
    if not n <= MAX_STEPS:
        raise ValueError(
            f"parameter 'dt' = {dt!r} is invalid: {n:.3g} steps over the horizon {tf!r} s; expected at most "
            f"{MAX_STEPS:.0e} steps"
        )
    return int(round(n))


@dataclass(frozen=True)
class TimeGrid:
    """Steps and samples of one propagation.

    Attributes
    ----------
    dt : float
        Task period [s]; the integrator step is :attr:`h` = :func:`tick_step` (dt).
    n_steps : int
        Steps from t = 0.
    record_every : int
        Steps between samples (the state at t = 0 is always a sample); 0 records only the
        final state (the benchmark mode).
    horizon_name : str
        The parameter that set the horizon (named in cost errors), e.g. ``"n_orbits"``.
    record_name : str
        The parameter that set the sampling period.
    """

    dt: float
    n_steps: int
    record_every: int
    horizon_name: str = "tf"
    record_name: str = "record_dt"

    @classmethod
    def from_horizon(cls, dt: float, tf: float, record_dt: float | None, *, horizon_name: str = "tf",
                     record_name: str = "record_dt") -> "TimeGrid":
        """``tf`` [s] in steps of ``dt`` [s], sampled every ``record_dt`` [s] (None: final state only).

        Raises
        ------
        ValueError
            ``dt`` not finite and > 0, too many steps, or ``record_dt`` not a whole multiple of ``dt``.
        """
        if not (isinstance(dt, (int, float)) and math.isfinite(dt) and dt > 0):
            raise ValueError(f"parameter 'dt' = {dt!r} is invalid: expected a finite number > 0 [s]")
        n = step_count(tf, dt)
        every = 0 if record_dt is None else steps_per(record_name, record_dt, dt)
        return cls(float(dt), n, every, horizon_name, record_name)

    @classmethod
    def covering(cls, dt: float, window: float, *, horizon_name: str = "tf") -> "TimeGrid":
        """Every step recorded, the first step count whose end ``n_steps * h`` reaches ``window``
        [s] (``h`` = :func:`tick_step` (dt), whole nanoseconds), so that no run ends short of it."""
        return cls(dt, max(1, math.ceil(window / tick_step(dt) - 1e-9)), 1, horizon_name)

    @property
    def h(self) -> float:
        """The integrator step [s] (Basilisk's nanosecond convention)."""
        return tick_step(self.dt)

    @property
    def tf(self) -> float:
        """Nominal horizon ``n_steps * dt`` [s]."""
        return self.n_steps * self.dt

    @property
    def n_samples(self) -> int:
        """Recorded samples (1 when recording is off: the final state)."""
        return self.n_steps // self.record_every + 1 if self.record_every > 0 else 1

    def unrecorded(self) -> "TimeGrid":
        """The same steps with recording off (the runtime protocol)."""
        return TimeGrid(self.dt, self.n_steps, 0, self.horizon_name, self.record_name)

    def with_steps(self, n_steps: int) -> "TimeGrid":
        """The first ``n_steps`` steps, recording off (a warm-up run)."""
        return TimeGrid(self.dt, int(n_steps), 0, self.horizon_name, self.record_name)

    def every_step(self) -> "TimeGrid":
        """The same steps with every step recorded."""
        return TimeGrid(self.dt, self.n_steps, 1, self.horizon_name, self.record_name)

    def finer(self, samples_per_record: int) -> "TimeGrid":
        """The same steps recorded every ``d`` steps, ``d`` the largest divisor of
        :attr:`record_every` that is at most ``record_every / samples_per_record`` (at least
        1), so that the finer samples contain the samples of this grid."""
        target = max(1, self.record_every // samples_per_record)
        every = max(d for d in range(1, target + 1) if self.record_every % d == 0)
        return TimeGrid(self.dt, self.n_steps, every, self.horizon_name, self.record_name)
