"""A finer sampling of a grid and a finely recorded trajectory picked back onto the main samples.

Truths used: divisibility (the finer samples contain the main ones exactly when the finer
period divides the main one) and the identity of picked samples with the originals.
"""

from __future__ import annotations

import numpy as np
import pytest

from dyncompare.case import TimeGrid
from dyncompare.engines import Trajectory
from dyncompare.sampling import on_samples, samples_per


@pytest.mark.parametrize("every, per_record, expected",
                         [(600, 60, 10), (600, 7, 75), (7, 3, 1), (5, 60, 1), (1, 60, 1)])
def test_finer_grid_divides_the_main_sampling(every, per_record, expected):
    grid = TimeGrid(0.1, 6000, every, horizon_name="n_orbits")
    fine = grid.finer(per_record)
    assert fine.record_every == expected
    assert every % fine.record_every == 0 and fine.record_every <= max(1, every // per_record)
    assert (fine.dt, fine.n_steps, fine.horizon_name) == (grid.dt, grid.n_steps, grid.horizon_name)


def _trajectory(t_s: np.ndarray) -> Trajectory:
    n = t_s.size
    ramp = np.outer(t_s, [1.0, 2.0, 3.0])
    return Trajectory("bsm", t_s, ramp, 2 * ramp, sigma_BN=1e-3 * ramp, omega_BN_B=-ramp, wheel_speeds=ramp[:, :2],
                      panel_theta=np.zeros((n, 0)), panel_theta_dot=np.zeros((n, 0)), extras={"x": t_s})


def test_on_samples_picks_the_main_samples_of_a_fine_run():
    fine, main = _trajectory(np.arange(0.0, 60.5, 0.5)), _trajectory(np.arange(0.0, 61.0, 6.0))
    assert samples_per(fine, main) == 12
    picked = on_samples(fine, main)
    assert np.array_equal(picked.t_s, main.t_s)
    for name in ("r_CN_N", "v_CN_N", "sigma_BN", "omega_BN_B", "wheel_speeds"):
        assert np.array_equal(getattr(picked, name), getattr(main, name)), name
    assert picked.extras == {}


def test_on_samples_refuses_a_fine_run_that_misses_the_main_samples():
    fine, main = _trajectory(np.arange(0.0, 60.5, 0.5)), _trajectory(np.arange(0.0, 61.0, 6.25))
    with pytest.raises(RuntimeError, match="do not contain"):
        on_samples(fine, main)
