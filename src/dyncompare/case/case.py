"""The case: everything one propagation needs, validated once, the only thing engines are built from."""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field

import numpy as np

from ..checks import gravitational_parameter, vec3
from ..spacecraft import Spacecraft
from .grid import TimeGrid
from .inputs import Inputs
from .options import EngineOptions
from .state import InitialState

#: engine names a case can be run on (Basilisk's when the extra is installed: its BSM, its
#: two BSM builds of hinged chains, its MJScene)
ENGINE_NAMES = ("bsm", "mujoco", "basilisk_bsm", "basilisk_mjscene", "basilisk_nhinged", "basilisk_ndof")


@dataclass(frozen=True)
class PointMassGravity:
    """Point-mass gravity of the central body, ``g = -mu r / |r|^3``.

    Attributes
    ----------
    mu : float
        Gravitational parameter [m^3/s^2], > 0.
    """

    mu: float

    def __post_init__(self):
        mu = gravitational_parameter(self.mu)
        if mu == 0.0:
            raise ValueError("mu must be > 0 for point-mass gravity [m^3/s^2]; use gravity=None for none")
        object.__setattr__(self, "mu", mu)


@dataclass(frozen=True)
class Budget:
    """Limits a case must stay under before it is run.

    Attributes
    ----------
    max_memory_gib : float
        Recorded samples of all engines together [GiB].
    max_wall_s : float
        Estimated propagation wall time of all engines together [s].
    """

    max_memory_gib: float = 4.0
    max_wall_s: float = 4.0 * 3600.0


@dataclass(frozen=True, eq=False)
class Case:
    """A spacecraft, its gravity, initial state, inputs, time grid and integrator.

    Built once from parameters (``ValueError`` naming what is wrong); frozen afterwards.
    Engines and the runner read it and check nothing again.

    Attributes
    ----------
    spacecraft : Spacecraft
        The description both engines are generated from.
    initial : InitialState
        The state at t = 0 (system CoM, hub attitude and rate, joint states).
    grid : TimeGrid
        Step, steps and sampling.
    gravity : PointMassGravity or None
        Gravity field (None: free space).
    inputs : Inputs
        Motor torques, hinge torques, external force and torque (zero by default).
    integrator : str
        Scheme name (``euler``, ``rk2``, ``rk4``, ``rkf45``, ``rkf78``; see
        :data:`dyncompare.integrator.SCHEMES`). The adaptive pairs take macro steps of
        ``grid.dt`` with Basilisk's semantics.
    tol : float or None
        ``rel_tol = abs_tol`` of an adaptive scheme (required for one, refused otherwise).
    error_norm : str
        Adaptive error grouping: ``"basilisk"`` (each engine groups as Basilisk's engine of
        the same formulation does: the BSM one norm per registered state, MJScene one per
        component) or ``"components"`` (one norm per component on both engines).
    extrapolate : bool
        Propagate the higher-order solution of an adaptive pair (local extrapolation)
        instead of Basilisk's lower-order one.
    translational_only : bool
        A point mass: the BSM hub in translation-only mode (state ``r_BN_N, v_BN_N``) and
        the MuJoCo body on three slide joints; requires a bare hub with its CoM at B.
    engines : tuple of str
        The engines this case is meant for (:func:`dyncompare.runner.run_case` default).
    budget : Budget
        Cost limits checked when the case is built.
    name : str
        A label (results, messages).
    options : EngineOptions
        Modelling options of the engines (gravity per body or uniform, MuJoCo's frame,
        the BSM's gravity-gradient torque); the defaults are the engines as Basilisk's.
    """

    spacecraft: Spacecraft
    initial: InitialState
    grid: TimeGrid
    gravity: PointMassGravity | None = None
    inputs: Inputs | None = None
    integrator: str = "rk4"
    tol: float | None = None
    error_norm: str = "basilisk"
    extrapolate: bool = False
    translational_only: bool = False
    engines: tuple[str, ...] = ("bsm", "mujoco")
    budget: Budget = field(default_factory=Budget)
    name: str = "case"
    options: EngineOptions = EngineOptions()

    def __post_init__(self):
        sc = self.spacecraft
        n_w, n_p = len(sc.wheels), len(sc.panels)
        if self.inputs is None:
            object.__setattr__(self, "inputs", Inputs.build(n_w, n_p))
        s = self.initial
        fixed = {
            "r_CN_N": vec3("r_CN_N", s.r_CN_N),
            "v_CN_N": vec3("v_CN_N", s.v_CN_N),
            "sigma_BN": vec3("sigma_BN", s.sigma_BN),
            "omega_BN_B": vec3("omega_BN_B", s.omega_BN_B),
        }
        for name, n, value in (("wheel_speeds", n_w, s.wheel_speeds), ("hinge_theta", n_p, s.hinge_theta),
                               ("hinge_theta_dot", n_p, s.hinge_theta_dot)):
            a = np.zeros(n) if value is None or np.size(value) == 0 else np.asarray(value, dtype=float).reshape(-1)
            if a.shape != (n,) or not np.all(np.isfinite(a)):
                raise ValueError(f"{name} = {value!r} is invalid: expected {n} finite numbers (one per "
                                 f"{'wheel' if name == 'wheel_speeds' else 'panel'})")
            fixed[name] = a
        n_s = sum(c.n_segments for c in sc.chains)
        for name, given in (("chain_theta", s.chain_theta), ("chain_theta_dot", s.chain_theta_dot)):
            # empty: the chains' own theta0 / theta_dot0 (read through chain_initial, so that a
            # case with another spacecraft takes that spacecraft's)
            a = np.zeros(0) if given is None or np.size(given) == 0 else np.asarray(given, dtype=float).reshape(-1)
            if a.size and (a.shape != (n_s,) or not np.all(np.isfinite(a))):
                raise ValueError(f"{name} = {given!r} is invalid: expected {n_s} finite numbers (one per chain "
                                 "segment, chains in order, root first), or none for the chains' own")
            fixed[name] = a
        if self.gravity is not None and not np.any(fixed["r_CN_N"]):
            raise ValueError("r_CN_N = [0, 0, 0] is invalid with gravity: the system CoM must be away from the "
                             "gravitating origin [m]")
        object.__setattr__(self, "initial", InitialState(**fixed))
        inp = self.inputs
        if inp.wheel_torque.size != n_w or inp.hinge_torque.size != n_p or inp.wheel_torque_max.shape != (n_w,):
            raise ValueError(f"inputs are for {inp.wheel_torque.size} wheels and {inp.hinge_torque.size} panels; the "
                             f"spacecraft has {n_w} wheels and {n_p} panels")
        from ..integrator import scheme  # noqa: PLC0415

        adaptive = scheme(self.integrator).b_hat is not None
        if adaptive:
            if self.tol is None or isinstance(self.tol, bool) or not (math.isfinite(self.tol) and self.tol > 0):
                raise ValueError(f"tol = {self.tol!r} is invalid: the adaptive scheme {self.integrator!r} needs a "
                                 "finite tolerance > 0")
        elif self.tol is not None:
            raise ValueError(f"tol = {self.tol!r} is invalid: the fixed-step scheme {self.integrator!r} takes none")
        if self.error_norm not in ("basilisk", "components"):
            raise ValueError(f"error_norm = {self.error_norm!r} is invalid: expected 'basilisk' or 'components'")
        unknown = [e for e in self.engines if e not in ENGINE_NAMES]
        if unknown or not self.engines:
            raise ValueError(f"engines = {self.engines!r} is invalid: expected a non-empty subset of {ENGINE_NAMES}")
        object.__setattr__(self, "engines", tuple(self.engines))
        if not isinstance(self.options, EngineOptions):
            raise ValueError(f"options = {self.options!r} is invalid: expected an EngineOptions")
        if self.translational_only and (n_w or n_p or sc.chains or np.any(sc.hub.r_BcB_B)):
            raise ValueError("translational_only requires a hub without wheels, panels or chains and with r_BcB_B = 0")
        if self.translational_only and not inp.is_constant:
            raise ValueError("translational_only cases take no inputs")
        from .cost import check_budget, check_stability  # noqa: PLC0415  (cost needs the model builders)

        check_budget(self)
        if self.integrator == "rk4":  # the stability region of the other schemes is not modelled here
            check_stability(self)

    # ------------------------------------------------------------------ derived
    @property
    def mu(self) -> float:
        """Gravitational parameter [m^3/s^2]; 0 in free space."""
        return 0.0 if self.gravity is None else self.gravity.mu

    def replace(self, **changes) -> "Case":
        """A new case with ``changes`` applied (checked again: a new case is a new value)."""
        return dataclasses.replace(self, **changes)

    def with_grid(self, *, record_every: int | None = None, dt: float | None = None, n_steps: int | None = None) -> "Case":
        """The same case on another grid (``record_every=0``: the runtime protocol)."""
        g = self.grid
        return self.replace(grid=dataclasses.replace(
            g, record_every=g.record_every if record_every is None else record_every,
            dt=g.dt if dt is None else dt, n_steps=g.n_steps if n_steps is None else n_steps))

    @property
    def state_size(self) -> dict[str, int]:
        """Integrated state components per engine (MuJoCo's ``com_relative`` frame adds the
        frame origin's position and velocity, 6 more)."""
        sc = self.spacecraft
        if self.translational_only:
            return {"bsm": 6, "mujoco": 6}
        n_w, n_p = len(sc.wheels), len(sc.panels)
        n_s = sum(c.n_segments for c in sc.chains)  # chain joints: theta and theta_dot each
        frame = 6 if self.options.mujoco_frame == "com_relative" else 0
        return {"bsm": 12 + n_w + 2 * n_p + 2 * n_s, "mujoco": 7 + 6 + 2 * (n_w + n_p + n_s) + frame}

    def chain_initial(self, k: int) -> tuple[np.ndarray, np.ndarray]:
        """Initial joint angles [rad] and rates [rad/s] of chain ``k`` (root first): the initial
        state's ``chain_theta`` / ``chain_theta_dot`` where given, else the chain's own
        ``theta0`` / ``theta_dot0``."""
        chains = self.spacecraft.chains
        start = sum(c.n_segments for c in chains[:k])
        stop = start + chains[k].n_segments
        s = self.initial
        theta = s.chain_theta[start:stop] if s.chain_theta.size else chains[k].theta0
        theta_dot = s.chain_theta_dot[start:stop] if s.chain_theta_dot.size else chains[k].theta_dot0
        return np.asarray(theta, dtype=float), np.asarray(theta_dot, dtype=float)

    @property
    def chain_state0(self) -> tuple[np.ndarray, np.ndarray]:
        """Every chain's initial joint angles [rad] and rates [rad/s], chains in order
        (:meth:`chain_initial` concatenated)."""
        parts = [self.chain_initial(k) for k in range(len(self.spacecraft.chains))]
        if not parts:
            return np.zeros(0), np.zeros(0)
        return np.concatenate([p[0] for p in parts]), np.concatenate([p[1] for p in parts])

    def describe(self) -> str:
        """One line: parts, gravity, grid."""
        sc = self.spacecraft
        g = "free space" if self.gravity is None else f"point-mass gravity mu = {self.mu:.9g} m^3/s^2"
        return (f"{self.name}: hub {sc.hub.mass:g} kg, {len(sc.wheels)} wheels, {len(sc.panels)} panels, {g}; "
                f"{self.grid.n_steps} steps of {self.grid.dt:g} s, {self.grid.n_samples} samples")


def as_gravity(mu: float) -> PointMassGravity | None:
    """``PointMassGravity(mu)`` for ``mu > 0``, None for ``mu == 0``."""
    mu = gravitational_parameter(mu)
    return PointMassGravity(mu) if mu > 0.0 else None

