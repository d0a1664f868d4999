"""One runner for every case: build the engines a case names, propagate, return trajectories.

:func:`run_case` is the only place engines are built from cases; the scenarios, the
benchmark, the validation against Basilisk, the dt sweep and the scaling study all go
through it (or through :func:`plan`, its build-only half). Basilisk's two engines are
engines of this runner when the basilisk extra is installed. A
:class:`~dyncompare.case.varmass.VarMassCase` gets the variable-mass engines of
:mod:`dyncompare.engines.varmass_engines` (dispatch on the case type, in the two builders).
"""

from __future__ import annotations

from typing import Callable, Iterable

from .case import Case, TimeGrid
from .case.varmass import VarMassCase
from .engines import Engine, PlannedRun, Trajectory


def _bsm(case: Case) -> Engine:
    from .engines.bsm.engine import BsmEngine  # noqa: PLC0415

    if isinstance(case, VarMassCase):
        from .engines.varmass_engines import VarMassBsmEngine  # noqa: PLC0415

        return VarMassBsmEngine(case)
    return BsmEngine(case)


def _mujoco(case: Case) -> Engine:
    from .engines.mujoco.engine import MujocoMultibodyEngine, MujocoPointMassEngine  # noqa: PLC0415

    if isinstance(case, VarMassCase):
        from .engines.varmass_engines import VarMassMujocoEngine  # noqa: PLC0415

        return VarMassMujocoEngine(case)
    return MujocoPointMassEngine(case) if case.translational_only else MujocoMultibodyEngine(case)


def _mujoco_stages(case: Case) -> Engine:
    from .engines.mujoco.engine import MujocoStagesEngine  # noqa: PLC0415

    return MujocoStagesEngine(case)


def _basilisk(kind: str) -> Callable[[Case], Engine]:
    def build(case: Case) -> Engine:
        from .reference import basilisk_engines  # noqa: PLC0415  (optional extra)

        return basilisk_engines.build(kind, case)

    return build


#: engine name -> builder from a case
BUILDERS: dict[str, Callable[[Case], Engine]] = {
    "bsm": _bsm,
    "mujoco": _mujoco,
    "mujoco_stages": _mujoco_stages,
    "basilisk_bsm": _basilisk("basilisk_bsm"),
    "basilisk_mjscene": _basilisk("basilisk_mjscene"),
    "basilisk_nhinged": _basilisk("basilisk_nhinged"),
    "basilisk_ndof": _basilisk("basilisk_ndof"),
}


def build_engine(case: Case, engine: str) -> Engine:
    """The engine ``engine`` built from ``case``.

    Raises
    ------
    ValueError
        For an unknown engine name.
    """
    try:
        builder = BUILDERS[engine]
    except KeyError:
        raise ValueError(f"engine = {engine!r} is invalid: expected one of {', '.join(BUILDERS)}") from None
    return builder(case)


def plan(case: Case, engine: str, *, record: bool = True) -> PlannedRun:
    """``engine`` built from ``case``, not yet propagated (``record=False``: recorders off,
    the runtime protocol)."""
    grid: TimeGrid = case.grid if record else case.grid.unrecorded()
    return PlannedRun(build_engine(case, engine), grid)


def run_case(case: Case, engines: Iterable[str] | None = None, *, compiled: bool | None = None,
             record: bool = True) -> dict[str, Trajectory]:
    """Propagate ``case`` on each engine (default: ``case.engines``), in order.

    Returns
    -------
    dict
        ``{engine: Trajectory}``.
    """
    names = tuple(case.engines if engines is None else engines)
    return {name: plan(case, name, record=record).execute(compiled) for name in names}
