"""scenarioCompareFlexPanels and the panel_layout parameter (issue 13), without Basilisk.

The layout parameter (choices validated, the two root frames, each scenario's default); the
FlexPanels step rule, its refusals and its geometry; both engines agreeing on short windows;
the timing path (costs in the JSON only when timed, the runtime CSV); the engines' fast
system-CoM outputs of chain cases against their reference loops.
"""

from __future__ import annotations

import dataclasses
import json
import math

import numpy as np
import pytest

from dyncompare.attitude import mrp_to_dcm
from dyncompare.runner import build_engine, run_case
from dyncompare.scenarios import compare_flex_panels as fx
from dyncompare.scenarios.spacecraft_models import chain_dof, chain_natural_period, chain_spacecraft, chain_step
from dyncompare.timing import fit_affine_over_sizes
from dyncompare.scenarios import compare_orbit_multibody as mb
from dyncompare.scenarios import compare_rw_panels as rw
from dyncompare.scenarios.common import CheckFailed
from dyncompare.scenarios.parameters import Param
from dyncompare.scenarios.spacecraft_models import PANEL_LAYOUTS, build_spacecraft, panel_root_dcm

#: a short FlexPanels run: two sizes, a tenth of a second
QUICK = {"n_segments_list": [1, 4], "window_s": 0.1}


# ---------------------------------------------------------------- panel_layout


def test_str_choices_are_validated_naming_the_parameter_and_the_choices():
    p = Param("layout", "a", kind="str", choices=("a", "b"))
    assert p.coerce("b") == "b"
    for bad in ("c", "A", 3, None, ["a"]):
        with pytest.raises(ValueError) as info:
            p.coerce(bad)
        assert f"parameter 'layout' = {bad!r}" in str(info.value)
        assert "one of 'a', 'b'" in str(info.value)
    assert Param("free", "x", kind="str").coerce("anything") == "anything"  # no choices: any string


def test_panel_root_dcm_of_both_layouts():
    for x in (0.8, -0.8):
        np.testing.assert_array_equal(panel_root_dcm(x, "toward_minus_x"), np.eye(3))
    np.testing.assert_array_equal(panel_root_dcm(0.8, "outboard"), np.diag([-1.0, -1.0, 1.0]))
    np.testing.assert_array_equal(panel_root_dcm(-0.8, "outboard"), np.eye(3))
    np.testing.assert_array_equal(panel_root_dcm(0.8), panel_root_dcm(0.8, "outboard"))  # the earlier call
    with pytest.raises(ValueError, match="panel_layout = 'inboard'.*'toward_minus_x', 'outboard'"):
        panel_root_dcm(0.8, "inboard")


@pytest.mark.parametrize("module, default", [(rw, "toward_minus_x"), (mb, "outboard"), (fx, "toward_minus_x")])
def test_each_scenario_defaults_to_the_layout_of_basilisks_script(module, default):
    assert module.validate_parameters()["panel_layout"] == default
    with pytest.raises(ValueError, match="parameter 'panel_layout' = 'sideways'"):
        module.validate_parameters(panel_layout="sideways")
    assert set(PANEL_LAYOUTS) == {"toward_minus_x", "outboard"}


def test_panel_geometry_of_both_layouts():
    """Toward -x both panel CoMs lie at x below their hinges (the +x panel over the hub, its
    CoM at 0.8 - 1.2 = -0.4 m); outboard they point away from the hub."""
    for layout, signs in (("toward_minus_x", (-1, -1)), ("outboard", (1, -1))):
        sc = build_spacecraft(rw.validate_parameters(panel_layout=layout), True)
        for p, sign in zip(sc.panels, signs):
            r = p.r_SB_B(0.0)
            assert np.sign(r[0] - p.r_HB_B[0]) == sign, (layout, p.name, r)
    sc = build_spacecraft(rw.validate_parameters(), True)
    assert sc.panels[0].r_SB_B(0.0)[0] == pytest.approx(0.8 - 1.2)


# ---------------------------------------------------------------- FlexPanels: parameters


@pytest.mark.parametrize("bad, name", [
    ({"n_segments_list": [0, 2]}, "n_segments_list"),
    ({"n_segments_list": [1.5]}, "n_segments_list"),
    ({"n_segments_list": []}, "n_segments_list"),
    ({"n_segments_list": [2, 2]}, "n_segments_list"),
    ({"n_segments_list": 4}, "n_segments_list"),
    ({"panel_k": 0.0}, "panel_k"),
    ({"panel_k": -600.0}, "panel_k"),
    ({"panel_k": 6e13}, "panel_k"),  # T_n(32) / 200 below 1 ns
    ({"dt": 1e-10}, "dt"),
    ({"window_s": 0.0}, "window_s"),
    ({"panel_layout": "inboard"}, "panel_layout"),
    ({"hub_inertia": [100.0, 100.0, 300.0]}, "hub_inertia"),
])
def test_bad_input_is_a_value_error_naming_the_parameter_and_writes_nothing(tmp_path, bad, name):
    with pytest.raises(ValueError) as info:
        fx.run(save_json=True, results_dir=tmp_path, **bad)
    assert name in str(info.value), str(info.value)
    assert list(tmp_path.iterdir()) == []


def test_step_rule_and_window():
    """dt(N) = min(0.01, T_n/200): 0.01 s at N = 1, T_n(32)/200 = 9.505731e-5 s (series.md)
    rounded to Basilisk's 95057 ns; each run takes the first step count reaching 8 s."""
    p = fx.validate_parameters()
    assert chain_step(p, 1) == 0.01
    assert chain_step(p, 32) == pytest.approx(9.505731e-5, rel=1e-7)
    assert chain_natural_period(p, 32) == pytest.approx(200 * 9.505731e-5, rel=1e-7)
    cs = fx.cases(p)
    assert list(cs) == [f"N={n}" for n in fx.DEFAULT_N] and set(fx.TIMED) == set(cs)
    for n in fx.DEFAULT_N:
        g = cs[f"N={n}"].grid
        assert g.record_every == 1
        assert g.n_steps * g.h >= 8.0 > (g.n_steps - 1) * g.h
    assert cs["N=32"].grid.h == 95057 * 1e-9 and cs["N=32"].grid.n_steps == 84161
    assert cs["N=1"].grid.n_steps == 800
    assert [chain_dof(n) for n in (1, 32)] == [10, 134]


def test_chain_geometry_toward_minus_x_and_outboard():
    """Root hinges at (+-0.8, 0, 0); toward -x both chains' segment CoMs lie at x < hinge,
    segment mass 60/N, half-length 1.5/N; the root joint starts at 8 deg, the others at 0."""
    p = fx.validate_parameters()
    for layout, signs in (("toward_minus_x", (-1, -1)), ("outboard", (1, -1))):
        sc = chain_spacecraft({**p, "panel_layout": layout}, 4)
        for ch, sign, x in zip(sc.chains, signs, (0.8, -0.8)):
            assert ch.r_HB_B.tolist() == [x, 0.0, 0.0]
            assert ch.mass == 15.0 and ch.d == 0.375
            np.testing.assert_array_equal(ch.theta0, [math.radians(8.0), 0.0, 0.0, 0.0])
            com = ch.segment_com_B(np.zeros(4))
            assert np.all(np.sign(com[:, 0] - x) == sign), (layout, ch.name)


# ---------------------------------------------------------------- FlexPanels: physics


@pytest.fixture(scope="module")
def quick_run():
    return fx.run(**QUICK)


def test_engines_agree_on_a_short_window_and_check_passes(quick_run):
    s = quick_run.summary
    assert [r["n_segments"] for r in s["rows"]] == [1, 4]
    for r in s["rows"]:
        assert r["cross_engine_attitude_max_rad"] < 1e-13
        assert r["cross_engine_joint_theta_max_rad"] < 1e-13
        assert r["n_samples"] == r["n_steps"] + 1
        assert r["root_theta_range_rad"] > 1e-3  # the root joints move: the check compares something
    fx.check(s, quick_run.params)
    for label, traj in quick_run.trajectories.items():
        # both start the system CoM at rest at the origin; it stays there up to RK4's error on the
        # (nonlinear) CoM of the hub-origin states, the same in both engines
        b, m = traj["bsm"], traj["mujoco"]
        np.testing.assert_allclose(b.r_CN_N, 0.0, rtol=0, atol=1e-9)
        np.testing.assert_allclose(m.r_CN_N, b.r_CN_N, rtol=0, atol=1e-15)
        np.testing.assert_allclose(m.v_CN_N, b.v_CN_N, rtol=0, atol=1e-14)
    assert "bsm_s_per_step" not in s["rows"][0] and "fit_affine" not in s  # not timed
    assert set(quick_run.figures) == {"validity"}


def test_check_fails_on_a_disagreement(quick_run):
    bad = json.loads(json.dumps(quick_run.summary))
    bad["rows"][1]["cross_engine_attitude_max_rad"] = 2e-12
    with pytest.raises(CheckFailed, match="N = 4: BSM vs MuJoCo hub attitude"):
        fx.check(bad, quick_run.params)
    short = json.loads(json.dumps(quick_run.summary))
    short["rows"][0]["tf_s"] = 0.05
    with pytest.raises(CheckFailed, match="covers the window"):
        fx.check(short, quick_run.params)


def test_timing_goes_to_the_json_rows_and_the_runtime_csv(tmp_path):
    r = fx.run(save_json=True, save_timing=True, results_dir=tmp_path, timing_steps=20, timing_trials=1,
               include_basilisk=False, **QUICK)
    names = sorted(p.name for p in tmp_path.iterdir())
    assert names == sorted(f"scenarioCompareFlexPanels{s}" for s in (".json", "_runtime.csv", "_runtime.json",
                                                                        "_validity.svg", "_runtime.svg"))
    lines = (tmp_path / "scenarioCompareFlexPanels_runtime.csv").read_text().splitlines()
    assert lines[0] == "Segments per array,BSM [s],MuJoCo [s],Speedup (BSM/MuJoCo)"
    assert [ln.split(",")[0] for ln in lines[1:]] == ["1", "4"]
    data = json.loads((tmp_path / "scenarioCompareFlexPanels.json").read_text())
    assert data["timing_steps"] == 20
    for row in data["rows"]:
        assert 0 < row["bsm_s_per_step"] < 1e-2 and 0 < row["mujoco_s_per_step"] < 1e-2
    assert set(data["fit_affine"]) == {"bsm", "mujoco"}
    assert set(data["fit_affine"]["bsm"]) == {"fixed_s", "per_segment_s", "r2"}
    assert data["basilisk_timing"] == {"not_timed": "include_basilisk = False"}  # said, not silently absent
    fx.check(r.summary, r.params)


def test_affine_fit_recovers_a_line():
    f = fit_affine_over_sizes([1, 2, 4, 8], [3e-6 + 0.5e-6 * n for n in (1, 2, 4, 8)], "per_segment_s")
    assert f["fixed_s"] == pytest.approx(3e-6) and f["per_segment_s"] == pytest.approx(0.5e-6) and f["r2"] == 1.0
    assert fit_affine_over_sizes([4], [1e-5], "per_segment_s") is None


def test_bench_times_one_case_on_timing_steps():
    out = fx.bench("N=2", trials=1, timing_steps=10)
    assert out["steps"] == 10 and out["bsm_s"] > 0 and out["mujoco_s"] > 0
    with pytest.raises(ValueError, match="needs --regime"):
        fx.bench("N=3")
    assert fx.bench("N=3", trials=1, n_segments_list=[3], timing_steps=5)["steps"] == 5


# ---------------------------------------------------------------- engines: outputs of chain cases


def test_fast_system_com_outputs_match_the_reference_formulas():
    """The compiled BSM CoM of recorded states and MuJoCo's subtree sums agree with the
    per-sample reference formulas (BsmEngine.mass_properties, mujoco engine system_com) to
    round-off, on a case whose CoM moves relative to B (rates on every joint)."""
    import mujoco

    from dyncompare.engines.mujoco.engine import subtree_system_com, system_com

    p = fx.validate_parameters()
    c = fx.case(p, 3).with_grid(n_steps=50, record_every=10)
    rng = np.random.default_rng(13)
    chains = [dataclasses.replace(ch, theta_dot0=0.3 * rng.normal(size=3)) for ch in c.spacecraft.chains]
    c = c.replace(spacecraft=dataclasses.replace(c.spacecraft, chains=tuple(chains)))
    bsm = build_engine(c, "bsm")
    tr = bsm.propagate()
    n = 3
    states = np.column_stack([tr.extras["r_BN_N"], tr.extras["v_BN_N"], tr.sigma_BN, tr.omega_BN_B,
                              tr.extras["chain_theta"][:, :n], tr.extras["chain_theta_dot"][:, :n],
                              tr.extras["chain_theta"][:, n:], tr.extras["chain_theta_dot"][:, n:]])
    for y, r, v in zip(states, tr.r_CN_N, tr.v_CN_N):
        _, com, com_prime, _, _ = bsm.mass_properties(y)
        NB = mrp_to_dcm(y[6:9]).T
        np.testing.assert_allclose(r, y[0:3] + NB @ com, rtol=0, atol=1e-15)
        np.testing.assert_allclose(v, y[3:6] + NB @ (com_prime + np.cross(y[9:12], com)), rtol=0, atol=1e-15)
    assert np.ptp(tr.extras["r_BN_N"], axis=0).max() > 1e-4  # B moves: the CoM formula is exercised
    mj = build_engine(c, "mujoco")
    d = mujoco.MjData(mj.model)
    tm = mj.propagate()
    y_mj = mj.initial_state()
    d.qpos[:], d.qvel[:] = y_mj[: mj.model.nq], y_mj[mj.model.nq:]
    mujoco.mj_fwdPosition(mj.model, d)
    r_ref, v_ref = system_com(mj.model, d)
    r_fast, v_fast = subtree_system_com(mj.model, d)
    np.testing.assert_allclose(r_fast, r_ref, rtol=0, atol=1e-15)
    np.testing.assert_allclose(v_fast, v_ref, rtol=0, atol=1e-15)
    np.testing.assert_allclose(tm.r_CN_N, tr.r_CN_N, rtol=0, atol=1e-15)  # the same CoM in both engines
