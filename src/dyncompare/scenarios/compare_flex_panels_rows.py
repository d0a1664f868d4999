"""The rows of scenarioCompareFlexPanels' summary: one per segment count N.

Each row (:func:`row`) holds the case's grid, the cross-engine maxima over the accuracy
window and the root joints' range; with timing (:func:`summary_rows`) each row also gets
each engine's cost per RK4 step [s], fitted as ``cost = a + b N``; the maxima over every N
are what the book's overview reads.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from .. import metrics
from ..case import Case
from .common import attach_step_costs
from .spacecraft_models import chain_dof


def row(n: int, c: Case, bsm, mj) -> dict[str, Any]:
    """One row of the summary: the case's grid and the cross-engine maxima over the window."""
    return {
        "n_segments": n, "dof": chain_dof(n), "dt_s": c.grid.h, "natural_period_s": c.spacecraft.chains[0].natural_period(),
        "n_steps": c.grid.n_steps, "tf_s": float(bsm.t_s[-1]), "n_samples": bsm.n_samples,
        **metrics.max_differences(bsm, mj, ("attitude", "rate", "joint_theta", "position")),
        "root_theta_range_rad": float(np.ptp(bsm.extras["chain_theta"][:, 0])),
        "joints": 2 * n,
    }


#: Basilisk's builds of a chain case timed beside ours (``include_basilisk``): runner engine -> label
BASILISK_BUILDS = {
    "basilisk_nhinged": "Basilisk nHinged (BSM)",
    "basilisk_ndof": "Basilisk NDOF (BSM)",
    "basilisk_mjscene": "Basilisk MJScene (MuJoCo)",
}


def summary_rows(p: dict[str, Any], cases: dict[str, Case], trajectories: dict,
                 timing: list[tuple[str, dict]] | None = None) -> dict[str, Any]:
    """The rows' conventions (``dof_axis``, ``initial_state``), ``rows`` (one per case,
    :func:`row`); with ``timing`` (the runtime rows of
    :func:`~dyncompare.scenarios.common.run`) each row gains ``bsm_s_per_step`` and
    ``mujoco_s_per_step`` [s], and the block ``timing_steps`` and the affine fits
    ``fit_affine``; then the total ``n_samples`` and the largest cross-engine attitude [rad]
    and position [m] differences over every N."""
    rows = [row(c.spacecraft.chains[0].n_segments, c, trajectories[label]["bsm"], trajectories[label]["mujoco"])
            for label, c in cases.items()]
    out: dict[str, Any] = {
        "dof_axis": "6 + 4 N, the DOF axis of Basilisk's script (mechanical DOF: 6 + 2 N)",
        "initial_state": "both engines start the system CoM at rest at the origin",
        "rows": rows,
    }
    if timing is not None:
        out["timing_steps"] = p["timing_steps"]
        out["fit_affine"] = attach_step_costs(rows, timing, "n_segments", per="per_segment_s")
    # over every size (the book's overview reads these)
    out["n_samples"] = sum(r["n_samples"] for r in rows)
    out["cross_engine_attitude_max_rad"] = max(r["cross_engine_attitude_max_rad"] for r in rows)
    out["cross_engine_position_max_m"] = max(r["cross_engine_position_max_m"] for r in rows)
    return out
