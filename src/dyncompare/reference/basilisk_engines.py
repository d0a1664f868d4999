"""Basilisk's engines as engines of the runner (:mod:`dyncompare.runner`).

``basilisk_bsm`` is Basilisk's C++ ``spacecraft`` (back-substitution), ``basilisk_mjscene``
its ``MJScene`` (MuJoCo), both on the Basilisk integrator of the case's scheme (``svIntegratorEuler``
... ``svIntegratorRKF78``, :func:`~dyncompare.reference.basilisk.check_integrator`), built from the same
:class:`~dyncompare.case.Case` as ours by :mod:`dyncompare.reference.basilisk`. For hinged
chains Basilisk's BSM has two builds: ``basilisk_nhinged`` (each chain one
``nHingedRigidBodyStateEffector``, N hinged panels; ``basilisk_bsm`` builds chains the same
way) and ``basilisk_ndof`` (each chain one ``spinningBodyNDOFStateEffector``, N links);
``basilisk_mjscene`` nests the chain bodies of our MuJoCo spec. Needs the basilisk extra
(PyPI ``bsk==2.12.1``): importing this module without it raises ``ImportError``.
"""

from __future__ import annotations

from ..case import Case, TimeGrid
from ..engines.base import Trajectory
from . import basilisk

#: the engine names this module builds
KINDS = ("basilisk_bsm", "basilisk_nhinged", "basilisk_ndof", "basilisk_mjscene")


class BasiliskEngine:
    """One of Basilisk's engines for a case. Each propagation builds and initialises a
    fresh Basilisk simulation (setup, not timed) and then executes it; the trajectory's
    ``runtime_s`` is ``ExecuteSimulation`` alone.

    Parameters
    ----------
    kind : {"basilisk_bsm", "basilisk_nhinged", "basilisk_ndof", "basilisk_mjscene"}
    case : Case
        Its :class:`~dyncompare.case.EngineOptions` must be the defaults: they change how our
        engines model gravity and frames, and Basilisk's engines have no such switches (a
        case with other options is refused, not silently run as the default).
    """

    def __init__(self, kind: str, case: Case):
        if kind not in KINDS:
            raise ValueError(f"engine = {kind!r} is invalid: expected one of {', '.join(map(repr, KINDS))}")
        from ..case.varmass import VarMassCase  # noqa: PLC0415

        if isinstance(case, VarMassCase) and kind != "basilisk_bsm":
            raise ValueError(f"engine = {kind!r} is invalid for a variable-mass case: Basilisk models it with its "
                             "BSM only (basilisk_bsm); its MuJoCo side is a scaffold")
        self.name = kind
        self.case = case

    def build(self, grid: TimeGrid | None = None):
        """The Basilisk run of the case on ``grid`` (default the case's), initialised, not run.
        A variable-mass case has Basilisk's BSM only (:mod:`.basilisk_varmass`)."""
        from ..case.varmass import VarMassCase  # noqa: PLC0415

        if isinstance(self.case, VarMassCase):
            from .basilisk_varmass import build_varmass  # noqa: PLC0415

            return build_varmass(self.case, grid)
        if self.name == "basilisk_mjscene":
            return basilisk.build_mjscene(self.case, grid)
        return basilisk.build_spacecraft(self.case, grid, engine=self.name)

    def propagate(self, grid: TimeGrid | None = None, compiled: bool | None = None) -> Trajectory:
        """Build on ``grid`` and execute (``compiled`` is ignored: Basilisk is C++)."""
        return self.build(grid).execute()


def build(kind: str, case: Case) -> BasiliskEngine:
    """The runner's builder for Basilisk's engines."""
    return BasiliskEngine(kind, case)
