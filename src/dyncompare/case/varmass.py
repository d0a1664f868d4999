"""The case of a variable-mass spacecraft: a :class:`~dyncompare.case.Case` whose spacecraft
is a :class:`~dyncompare.spacecraft.propulsion.VarMassSpacecraft`.

One idea: the runner builds its engines (:mod:`dyncompare.engines.varmass_engines`) by
dispatching on this type, so scenarioCompareVariableMass goes through
:func:`dyncompare.runner.run_case`, :func:`~dyncompare.runner.plan` and the runtime protocol
like every other scenario. What the rigid/multibody :class:`Case` checks (wheels, panels,
inputs, RK4 stability of hinge modes) does not apply; this type checks what does.
"""

from __future__ import annotations

from dataclasses import dataclass

from ..checks import vec3
from ..spacecraft.propulsion import VarMassSpacecraft
from .case import Case, PointMassGravity
from .inputs import Inputs
from .options import EngineOptions
from .state import InitialState

#: engines a variable-mass case can be run on (Basilisk has its BSM only: basilisk_bsm)
VARMASS_ENGINES = ("bsm", "mujoco", "basilisk_bsm")
#: cost per RK4 step of the compiled paths [s], a generous bound of the measured ~10 us (BSM)
#: and ~40 us (MuJoCo) on the 2-core reference machine, for the budget check only
VARMASS_STEP_COST_S = {"bsm": 20.0e-6, "mujoco": 80.0e-6}
#: turning one recorded state into outputs [s per sample]
VARMASS_SAMPLE_COST_S = 20.0e-6


@dataclass(frozen=True, eq=False)
class VarMassCase(Case):
    """A :class:`Case` of a variable-mass spacecraft (RK4 only, no inputs).

    Attributes (beyond :class:`Case`'s)
    -----------------------------------
    first_stage_zero_flow : bool
        Reproduce Basilisk's one-evaluation lag of the thruster mass flow (both engines).
    update_only : bool
        Basilisk's ``FuelTank.updateOnly`` (True: the equations of motion take the mass rates as 0).

    ``options.mujoco_gravity`` and ``options.mujoco_frame`` configure the MuJoCo engine;
    ``options.bsm_gravity_gradient`` must be ``"none"`` (the BSM's field is at the system CoM).
    """

    first_stage_zero_flow: bool = False
    update_only: bool = True

    def __post_init__(self):
        if not isinstance(self.spacecraft, VarMassSpacecraft):
            raise ValueError(f"spacecraft must be a VarMassSpacecraft, got {type(self.spacecraft).__name__}")
        s = self.initial
        object.__setattr__(self, "initial", InitialState(
            vec3("r_CN_N", s.r_CN_N), vec3("v_CN_N", s.v_CN_N), vec3("sigma_BN", s.sigma_BN),
            vec3("omega_BN_B", s.omega_BN_B)))
        if self.gravity is not None and not isinstance(self.gravity, PointMassGravity):
            raise ValueError(f"gravity = {self.gravity!r} is invalid: expected a PointMassGravity or None")
        if self.inputs is None:
            object.__setattr__(self, "inputs", Inputs.build(0, 0))
        if self.integrator != "rk4" or self.tol is not None:
            raise ValueError(f"integrator = {self.integrator!r} is invalid: a variable-mass case runs RK4 only")
        if self.translational_only:
            raise ValueError("translational_only is invalid for a variable-mass case")
        if not self.engines or any(e not in VARMASS_ENGINES for e in self.engines):
            raise ValueError(f"engines = {self.engines!r} is invalid: expected a non-empty subset of {VARMASS_ENGINES}")
        object.__setattr__(self, "engines", tuple(self.engines))
        if not isinstance(self.options, EngineOptions) or self.options.bsm_gravity_gradient != "none":
            raise ValueError(f"options = {self.options!r} is invalid: expected EngineOptions with "
                             "bsm_gravity_gradient='none'")
        self._check_budget()

    def _check_budget(self) -> None:
        g, b = self.grid, self.budget
        wall = sum(g.n_steps * VARMASS_STEP_COST_S[e] + g.n_samples * VARMASS_SAMPLE_COST_S for e in self.engines)
        gib = g.n_samples * sum(self.state_size.values()) * 24 / 2**30
        if gib > b.max_memory_gib:
            raise ValueError(f"parameter {g.record_name!r} (or {g.horizon_name!r}) gives {g.n_samples:.4g} samples, "
                             f"{gib:.3g} GiB of records; the limit is {b.max_memory_gib:g} GiB")
        if wall > b.max_wall_s:
            raise ValueError(f"parameter {g.horizon_name!r} (or 'dt') gives {g.n_steps:.4g} steps, an estimated "
                             f"{wall:.3g} s of propagation; the limit is {b.max_wall_s:g} s")

    @property
    def state_size(self) -> dict[str, int]:
        """Integrated state components per engine."""
        sc = self.spacecraft
        n_s = len(sc.smds)
        n_pend = 1 if sc.pendulum is not None else 0
        n_mass = (1 if sc.tank is not None else 0) + n_pend + n_s
        frame = 6 if self.options.mujoco_frame == "com_relative" else 0
        return {"bsm": 12 + n_mass + 4 * n_pend + 2 * n_s,
                "mujoco": 13 + 4 * n_pend + 2 * n_s + n_mass + frame}

    @property
    def expected_final_mass(self) -> float:
        """The mass budget: initial mass minus the integral of the flow over the horizon [kg]
        (while propellant remains); with ``first_stage_zero_flow`` the first RK4 stage of the
        first step (weight dt / 6) has no thruster flow."""
        sc = self.spacecraft
        missing = sc.thruster.mass_flow * self.grid.h / 6.0 if self.first_stage_zero_flow and sc.use_thruster else 0.0
        return sc.wet_mass - sc.mass_flow * self.grid.tf + missing

    def describe(self) -> str:
        """One line: masses, thruster, grid."""
        sc = self.spacecraft
        thrust = "thruster" if sc.thruster is not None and sc.use_thruster else "leak"
        return (f"{self.name}: variable mass {sc.wet_mass:g} kg ({thrust}, {sc.mass_flow:.6g} kg/s), "
                f"{self.grid.n_steps} steps of {self.grid.dt:g} s, {self.grid.n_samples} samples")
