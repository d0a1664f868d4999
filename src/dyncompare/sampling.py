"""A finely recorded trajectory against one on the main sampling.

A run recorded on a finer grid (:meth:`dyncompare.case.TimeGrid.finer`, whose samples
contain the main ones) serves two purposes: quadratures along it, and, picked back onto the
main samples (:func:`on_samples`), the same comparisons as a run on the main grid.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from .engines import Trajectory


def samples_per(fine: Trajectory, main: Trajectory) -> int:
    """Samples of ``fine`` per sampling period of ``main`` (both grids start at t = 0; 1 when
    ``main`` has a single sample)."""
    if main.t_s.size < 2:
        return 1
    return int(round((main.t_s[1] - main.t_s[0]) / (fine.t_s[1] - fine.t_s[0])))


def on_samples(fine: Trajectory, main: Trajectory) -> Trajectory:
    """The finely recorded trajectory ``fine`` at the samples of ``main`` (a copy with only
    those, without ``extras``).

    Raises
    ------
    RuntimeError
        If the samples of ``fine`` do not contain those of ``main``.
    """
    pick = slice(0, None, samples_per(fine, main))
    picked = dataclasses.replace(fine, t_s=fine.t_s[pick], r_CN_N=fine.r_CN_N[pick], v_CN_N=fine.v_CN_N[pick],
                                 sigma_BN=fine.sigma_BN[pick], omega_BN_B=fine.omega_BN_B[pick],
                                 wheel_speeds=fine.wheel_speeds[pick], panel_theta=fine.panel_theta[pick],
                                 panel_theta_dot=fine.panel_theta_dot[pick], extras={})
    if not np.array_equal(picked.t_s, main.t_s):
        raise RuntimeError("the fine run's samples do not contain the main samples")
    return picked
