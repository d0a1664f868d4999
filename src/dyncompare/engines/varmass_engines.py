"""The two variable-mass models as :class:`~dyncompare.engines.Engine` s of a
:class:`~dyncompare.case.varmass.VarMassCase` (what :mod:`dyncompare.runner` builds for one).

Thin adapters: the kernels are those of :class:`~dyncompare.engines.bsm.varmass.VarMassBsm`
(reference path and :mod:`~dyncompare.engines.bsm.varmass_kernel`) and of
:class:`~dyncompare.engines.mujoco.varmass.VarMassMujoco`, propagated by the shared
:meth:`Engine.propagate`. Both engines' outputs carry ``extras["history"]``, a
:class:`~dyncompare.varmass_metrics.VarMassHistory` formed from the states in the BSM's
layout with the same arithmetic (MuJoCo's through ``to_bsm_layout``), so every metric is
defined once for both.
"""

from __future__ import annotations

import numpy as np

from ..jit import JIT_ENABLED
from ..varmass_metrics import history_from_states
from .base import Engine, Trajectory
from .bsm.varmass import VarMassBsm, _post, _rhs


def _bsm_model(case) -> VarMassBsm:
    return VarMassBsm(case.spacecraft, case.mu, first_stage_zero_flow=case.first_stage_zero_flow,
                      update_only=case.update_only)


def _trajectory(name: str, layout: VarMassBsm, t_s: np.ndarray, states_bsm: np.ndarray, switches: int) -> Trajectory:
    h = history_from_states(layout, t_s, states_bsm, depletion_velocity=True)
    return Trajectory(name, h.t, h.r_CN_N, h.v_CN_N, h.sigma_BN, h.omega_BN_B, mrp_switches=int(switches),
                      extras={"history": h})


class _VarMassEngine(Engine):
    """What the two variable-mass engines share: ``self.case`` and a ``self.model`` with
    ``state_names()`` and ``initial_state(r_CN_N, v_CN_N, sigma_BN, omega_BN_B)``."""

    def state_names(self) -> list[str]:
        return self.model.state_names()

    def initial_state(self) -> np.ndarray:
        s = self.case.initial
        return self.model.initial_state(s.r_CN_N, s.v_CN_N, s.sigma_BN, s.omega_BN_B)


class VarMassBsmEngine(_VarMassEngine):
    """Our variable-mass BSM on a :class:`~dyncompare.case.varmass.VarMassCase`."""

    name = "bsm"

    def __init__(self, case):
        self.case = case
        self.model = _bsm_model(case)

    def kernels(self, compiled: bool):
        """Fresh kernel arguments (the first-evaluation counter at 0)."""
        if compiled:
            from .bsm import varmass_kernel as k
            from .bsm.kernel import post_step

            packed = k.pack(self.model)
            return k.rhs, post_step, k.VarMassArgs(packed, k.workspace(packed))
        self.model.n_evaluations = 0
        return _rhs, _post, self.model

    def outputs(self, t_s, states, switches: int = 0) -> Trajectory:
        return _trajectory(self.name, self.model, t_s, np.atleast_2d(states), switches)


class VarMassMujocoEngine(_VarMassEngine):
    """Our variable-mass MuJoCo model on a :class:`~dyncompare.case.varmass.VarMassCase`
    (``case.options``: gravity per body or uniform, inertial or CoM-relative frame)."""

    name = "mujoco"

    def __init__(self, case):
        from .mujoco.varmass import VarMassMujoco

        self.case = case
        o = case.options
        self.model = VarMassMujoco(case.spacecraft, case.mu, gravity=o.mujoco_gravity, frame=o.mujoco_frame,
                                   first_stage_zero_flow=case.first_stage_zero_flow, update_only=case.update_only)
        self.layout = _bsm_model(case)

    def kernels(self, compiled: bool):
        rhs, post, args, _ = self.model.kernels(compiled)
        return rhs, post, args

    def propagate(self, grid=None, compiled: bool | None = None) -> Trajectory:
        """:meth:`Engine.propagate`, the compiled path where MuJoCo's C API is reachable."""
        from .mujoco import capi

        compiled = JIT_ENABLED if compiled is None else compiled
        return super().propagate(grid, bool(compiled) and JIT_ENABLED and capi.AVAILABLE)

    def outputs(self, t_s, states, switches: int = 0) -> Trajectory:
        return _trajectory(self.name, self.layout, t_s, self.model.to_bsm_layout(states), switches)
