"""The interface both engines implement, and the common result format.

An engine owns a state layout, an initial state, a right-hand side and a post-step hook
(handed to the shared RK4 of :mod:`dyncompare.integrator`), and turns recorded states into
a :class:`Trajectory` of physical outputs (system CoM, hub attitude, joint states).
"""

from __future__ import annotations

import time
from abc import ABC, abstractmethod
from dataclasses import dataclass, field, fields, replace

import numpy as np

from ..case import TimeGrid, tick_step  # noqa: F401  (tick_step re-exported)
from ..integrator import propagate_adaptive, propagate_fixed_step, scheme
from ..jit import JIT_ENABLED


@dataclass
class Trajectory:
    """Recorded outputs of one propagation (the format every engine and the reference return).

    Attributes
    ----------
    engine : str
        ``"bsm"``, ``"mujoco"``, ``"basilisk_bsm"``, ``"basilisk_mjscene"``, ``"kepler"``.
    t_s : ndarray (N,)
        Sample times [s].
    r_CN_N, v_CN_N : ndarray (N, 3)
        System centre of mass position [m] and velocity [m/s], inertial.
    sigma_BN : ndarray (N, 3) or None
        Hub attitude MRP (short set); None for translation-only models.
    omega_BN_B : ndarray (N, 3) or None
        Hub angular velocity in B [rad/s].
    wheel_speeds : ndarray (N, n_wheels)
        Wheel speeds relative to the hub [rad/s].
    panel_theta, panel_theta_dot : ndarray (N, n_panels)
        Hinge angles [rad] and rates [rad/s].
    mrp_switches : int
        MRP shadow switches made during the propagation (BSM).
    runtime_s : float
        Wall time of the propagation alone [s] (``time.perf_counter``), less the time the
        thread waited for the GIL after the compiled loop returned (``extras
        ["return_wait_s"]``; nonzero only beside another thread running Python, as in the
        studies' thread workers: :mod:`dyncompare.integrator.clock`).
    extras : dict
        Engine-specific outputs (e.g. hub-origin position), arrays of length N.
    final : Trajectory or None
        The single sample after the last step (the end of the horizon, which need not
        fall on the sampling grid).
    """

    engine: str
    t_s: np.ndarray
    r_CN_N: np.ndarray
    v_CN_N: np.ndarray
    sigma_BN: np.ndarray | None = None
    omega_BN_B: np.ndarray | None = None
    wheel_speeds: np.ndarray = field(default_factory=lambda: np.zeros((0, 0)))
    panel_theta: np.ndarray = field(default_factory=lambda: np.zeros((0, 0)))
    panel_theta_dot: np.ndarray = field(default_factory=lambda: np.zeros((0, 0)))
    mrp_switches: int = 0
    runtime_s: float = float("nan")
    extras: dict = field(default_factory=dict)
    final: "Trajectory | None" = None

    @property
    def n_samples(self) -> int:
        return int(self.t_s.size)

    def copy(self) -> "Trajectory":
        """A copy whose arrays (and the arrays of ``extras``) are copies; ``final`` is shared."""
        arrays = {f.name: getattr(self, f.name).copy() for f in fields(self)
                  if isinstance(getattr(self, f.name), np.ndarray)}
        extras = {k: v.copy() if isinstance(v, np.ndarray) else v for k, v in self.extras.items()}
        return replace(self, **arrays, extras=extras)


class Engine(ABC):
    """An engine: state layout, initial state, kernels for the shared RK4, outputs.

    Every engine is built from one :class:`~dyncompare.case.Case` (its ``case``).
    """

    #: short name used in results and error messages
    name: str = "engine"
    case = None

    @abstractmethod
    def state_names(self) -> list[str]:
        """Names of the integrated state components, in order."""

    @abstractmethod
    def initial_state(self) -> np.ndarray:
        """The integrated state at t = 0 (after the engine's t = 0 conversions)."""

    @abstractmethod
    def kernels(self, compiled: bool):
        """``(rhs, post_step, args)`` for :func:`~dyncompare.integrator.propagate_fixed_step`.

        ``compiled=True`` gives the fast path (numba kernels), ``False`` the plain
        Python/numpy reference path.
        """

    @abstractmethod
    def outputs(self, t_s: np.ndarray, states: np.ndarray, switches: int = 0) -> Trajectory:
        """Physical outputs of recorded states, shape (N, n)."""

    def state_derivative(self, t: float, y: np.ndarray, compiled: bool = False) -> np.ndarray:
        """``dy/dt`` at ``(t, y)``, scipy-style convenience (not used in the loops)."""
        rhs, _, args = self.kernels(compiled)
        ydot = np.zeros_like(np.asarray(y, float))
        rhs(t, np.array(y, float), args, ydot)
        return ydot

    def pre_step_kernel(self, compiled: bool):
        """The input latch called at the start of every step, or None (constant inputs)."""
        return None

    def norm_groups(self) -> np.ndarray:
        """Boundaries of the adaptive error groups (group g = ``y[b[g]:b[g+1]]``): one per
        state component, as MJScene does; the BSM overrides it with Basilisk's grouping."""
        return np.arange(len(self.state_names()) + 1, dtype=np.int64)

    def relative_tolerance_off(self) -> np.ndarray | None:
        """State components whose adaptive tolerance is ``abs_tol`` alone (relative
        tolerance 0), boolean, shape (n,); None (the default): none. A property of the
        engine's tolerances, not of the grouping: it applies under both ``error_norm``
        choices (a group is absolute-only when all its components are)."""
        return None

    def projects_trial_steps(self) -> bool:
        """Whether the adaptive loop applies the engine's ``post_step`` to both trial
        solutions of every step (before the error test) as well as after each macro step;
        False (the default): only after each macro step."""
        return False

    def release_kernels(self, args) -> None:
        """Take back the ``args`` of a :meth:`kernels` call once its propagation is over (an
        engine may hand its scratch to the next propagation); default: nothing."""

    def start_state(self) -> np.ndarray:
        """A fresh copy of :meth:`initial_state`, computed once per engine (its case is
        frozen; the MuJoCo engine's takes milliseconds, more than a short run)."""
        y0 = self.__dict__.get("_start_state")
        if y0 is None:
            y0 = self.__dict__["_start_state"] = np.array(self.initial_state(), dtype=np.float64)
        return y0.copy()

    def propagate(self, grid: TimeGrid | None = None, compiled: bool | None = None) -> Trajectory:
        """Propagate from the initial state with the shared RK4 and return the outputs.

        Parameters
        ----------
        grid : TimeGrid, optional
            Steps and sampling; default the case's own (:attr:`case`). The step is
            ``grid.h``, Basilisk's nanosecond convention.
        compiled : bool, optional
            Fast path (default where numba is available) or reference path.
        """
        grid = self.case.grid if grid is None else grid
        compiled = JIT_ENABLED if compiled is None else compiled
        rhs, post_step, args = self.kernels(compiled)
        try:
            return self._propagate(grid, compiled, rhs, post_step, args)
        finally:
            self.release_kernels(args)

    def _propagate(self, grid: TimeGrid, compiled: bool, rhs, post_step, args) -> Trajectory:
        pre_step = self.pre_step_kernel(compiled)
        h, n_steps = grid.h, grid.n_steps
        y0 = self.start_state()
        if pre_step is not None:
            pre_step(0.0, y0, args)
        post_step(y0, args)  # the zero-length step at t = 0 (shadow switch / normalization)
        case = self.case
        tableau = scheme(case.integrator)
        names = self.state_names()  # for an error message; setup, outside the timed loop
        counts = None
        timing: dict = {}
        if tableau.b_hat is None:
            extra = {} if pre_step is None else {"pre_step": pre_step}
            start = time.perf_counter()
            t_s, states, final, switches = propagate_fixed_step(
                rhs, post_step, y0, h, n_steps, grid.record_every, args, compiled=compiled,
                state_names=names, engine=self.name, scheme=tableau, timing=timing, **extra,
            )
        else:
            groups = self.norm_groups() if case.error_norm == "basilisk" else Engine.norm_groups(self)
            off = self.relative_tolerance_off()
            if off is not None:
                off = np.array([bool(np.all(off[lo:hi])) for lo, hi in zip(groups[:-1], groups[1:])])
            project = self.projects_trial_steps()
            start = time.perf_counter()
            t_s, states, final, switches, counts = propagate_adaptive(
                tableau, rhs, pre_step, post_step, y0, h, n_steps, grid.record_every, args, rel_tol=case.tol,
                abs_tol=case.tol, norm_groups=groups, relative_off=off,
                project_trials=project, extrapolate=case.extrapolate, compiled=compiled,
                state_names=names, engine=self.name, timing=timing,
            )
        runtime = time.perf_counter() - start - timing["return_wait_s"]
        traj = self.outputs(t_s, states, switches)
        if grid.record_every == 0:  # the one sample is the final state: the same outputs
            traj.final = traj.copy()
        else:
            traj.final = self.outputs(np.array([n_steps * h]), final[None, :], switches)
        traj.runtime_s = runtime
        traj.extras["return_wait_s"] = timing["return_wait_s"]
        if counts is not None:
            traj.extras["step_counts"] = counts
        return traj


@dataclass
class PlannedRun:
    """An engine built from its case, not yet propagated.

    Attributes
    ----------
    engine : Engine
    grid : TimeGrid
        The steps and sampling of this run (the case's own, or e.g. recording off).
    """

    engine: Engine
    grid: TimeGrid

    @property
    def dt(self) -> float:
        return self.grid.dt

    @property
    def n_steps(self) -> int:
        return self.grid.n_steps

    @property
    def record_every(self) -> int:
        return self.grid.record_every

    @property
    def tf(self) -> float:
        return self.grid.n_steps * self.grid.dt

    def execute(self, compiled: bool | None = None) -> Trajectory:
        """Propagate and return the trajectory."""
        return self.engine.propagate(self.grid, compiled)
