"""Basilisk's three builds of the FlexPanels chains against ours (issue 13).

Needs PyPI ``bsk==2.12.1`` (``pip install -e .[basilisk]``); skipped otherwise, with the
reason shown (``DYNCOMPARE_REQUIRE_BASILISK=1`` makes a missing Basilisk an error).
Short windows only: Basilisk's BSM builds take milliseconds per step at N = 32, so the
full sweep is the validation chapter's (``reference/validation.py``), not a unit test.
"""

from __future__ import annotations

import dataclasses
import json
import math
import statistics

import numpy as np
import pytest

pytest.importorskip("Basilisk", reason="Basilisk reference tests need bsk==2.12.1: pip install -e .[basilisk]")

from dyncompare import metrics  # noqa: E402
from dyncompare.case import Case, InitialState, TimeGrid  # noqa: E402
from dyncompare.reference import basilisk as B  # noqa: E402
from dyncompare.reference import basilisk_benchmark as BB  # noqa: E402
from dyncompare.reference import validation as V  # noqa: E402
from dyncompare.runner import run_case  # noqa: E402
from dyncompare.scenarios import compare_flex_panels as fx  # noqa: E402
from dyncompare.spacecraft import HingedPanel, Hub, Spacecraft  # noqa: E402
from dyncompare.timing import SIDE_BY_SIDE_MIN_TRIAL_S  # noqa: E402

pytestmark = pytest.mark.basilisk

ALL = ("bsm", "mujoco", "basilisk_nhinged", "basilisk_ndof", "basilisk_mjscene")
#: the same equations on the same RK4 (measured over 1 s, N = 1, 2, 4: <= 3e-15 rad)
ROUND_OFF_RAD = 1e-13


def _attitude(tr, a, b) -> float:
    return float(metrics.attitude_difference(tr[a].sigma_BN, tr[b].sigma_BN).max())


def _joints(tr, a, b) -> float:
    return float(np.abs(tr[a].extras["chain_theta"] - tr[b].extras["chain_theta"]).max())


def _case(n, window_s=1.0, **params) -> Case:
    return fx.case(fx.validate_parameters(window_s=window_s, **params), n)


@pytest.mark.parametrize("n", [1, 2, 4])
def test_the_five_builds_agree_to_round_off(n):
    """Our BSM, Basilisk's nHinged and NDOF builds, our MuJoCo and MJScene: hub attitude and
    every joint angle within 1e-13 rad over 1 s, every step recorded; the joints move."""
    c = _case(n)
    tr = run_case(c, ALL)
    assert {t.n_samples for t in tr.values()} == {c.grid.n_steps + 1}
    for a, b in (("bsm", "basilisk_nhinged"), ("basilisk_ndof", "basilisk_nhinged"), ("mujoco", "basilisk_mjscene")):
        assert _attitude(tr, a, b) < ROUND_OFF_RAD, (a, b)  # the same formulation: round-off
        assert _joints(tr, a, b) < ROUND_OFF_RAD, (a, b)
    for a, b in (("bsm", "mujoco"), ("basilisk_nhinged", "basilisk_mjscene")):
        # BSM against MuJoCo: the two attitude parameterizations' RK4 errors differ (2e-13 rad
        # at N = 1, dt = 0.01 s), the same for ours and Basilisk's
        assert _attitude(tr, a, b) < fx.ATTITUDE_BOUND_RAD, (a, b)
        assert _joints(tr, a, b) < ROUND_OFF_RAD, (a, b)
    assert abs(_attitude(tr, "bsm", "mujoco") - _attitude(tr, "basilisk_nhinged", "basilisk_mjscene")) < 1e-14
    assert np.ptp(tr["basilisk_ndof"].extras["chain_theta"][:, 0]) > 1e-2
    assert tr["basilisk_nhinged"].engine == "basilisk_nhinged" and tr["basilisk_ndof"].engine == "basilisk_ndof"
    # the system CoM starts at rest at the origin in every build (MJScene's hub origin is
    # placed from it with the segments), and drifts by RK4's error alike within a formulation
    for e, ours in (("basilisk_nhinged", "bsm"), ("basilisk_ndof", "bsm"), ("basilisk_mjscene", "mujoco")):
        np.testing.assert_allclose(tr[e].r_CN_N[0], 0.0, rtol=0, atol=1e-15)
        np.testing.assert_allclose(tr[e].r_CN_N, tr[ours].r_CN_N, rtol=0, atol=1e-15)


def test_outboard_chains_with_joint_rates_agree():
    """The other layout ([HB] = diag(-1, -1, 1) at +x) and rates on every joint (the
    MJScene hub starts from the CoM state with the segments' velocities): the same agreement."""
    c = _case(3, window_s=0.5, panel_layout="outboard")
    rng = np.random.default_rng(13)
    chains = tuple(dataclasses.replace(ch, theta_dot0=0.2 * rng.normal(size=3)) for ch in c.spacecraft.chains)
    c = c.replace(spacecraft=dataclasses.replace(c.spacecraft, chains=chains))
    tr = run_case(c, ALL)
    for a, b in (("bsm", "basilisk_nhinged"), ("basilisk_ndof", "basilisk_nhinged"), ("mujoco", "basilisk_mjscene")):
        assert _attitude(tr, a, b) < ROUND_OFF_RAD, (a, b)
        assert _joints(tr, a, b) < ROUND_OFF_RAD, (a, b)
        np.testing.assert_allclose(tr[a].r_CN_N, tr[b].r_CN_N, rtol=0, atol=1e-13)
    assert np.abs(tr["bsm"].extras["r_BN_N"][0]).max() > 0.02  # the hub origin starts off the CoM (deflected roots)


def test_one_segment_chain_is_basilisks_hinged_panel():
    """N = 1: an nHinged chain of one panel and an NDOF chain of one link are Basilisk's
    hingedRigidBodyStateEffector panel with the same mass, inertia, d, k, c and hinge frame."""
    c = _case(1, window_s=2.0)
    chains = c.spacecraft.chains
    panels = [HingedPanel(ch.name, ch.mass, ch.inertia_S, ch.d, ch.k, ch.c, ch.r_HB_B, ch.dcm_HB) for ch in chains]
    theta0 = [float(ch.theta0[0]) for ch in chains]
    init = InitialState(np.zeros(3), np.zeros(3), omega_BN_B=c.initial.omega_BN_B, hinge_theta=theta0,
                        hinge_theta_dot=[0.0, 0.0])
    paneled = Case(Spacecraft(c.spacecraft.hub, panels=panels), init, c.grid)
    panel_run = B.run_spacecraft(paneled)
    tr = run_case(c, ("basilisk_nhinged", "basilisk_ndof"))
    for e in ("basilisk_nhinged", "basilisk_ndof"):
        assert metrics.attitude_difference(tr[e].sigma_BN, panel_run.sigma_BN).max() < 1e-15, e
        np.testing.assert_allclose(tr[e].extras["chain_theta"], panel_run.panel_theta, rtol=0, atol=1e-15)
    assert np.ptp(panel_run.panel_theta[:, 0]) > 0.1


def test_builders_name_the_build_and_refuse_an_unknown_one():
    c = _case(2, window_s=0.05)
    assert B.build_spacecraft(c, engine="basilisk_ndof").info["chain_effector"] == "spinningBodyNDOFStateEffector"
    assert B.build_spacecraft(c).info["chain_effector"] == "nHingedRigidBodyStateEffector"
    with pytest.raises(ValueError, match="engine = 'basilisk_spinning'"):
        B.build_spacecraft(c, engine="basilisk_spinning")


def test_validation_runs_the_three_builds_on_a_capped_window():
    """The validation case of N = 2 (sample-by-sample): all five engines, Basilisk's
    nHinged build as its BSM, the window cut to CHAIN_WINDOW_CAP_S and said so; the
    tolerances hold; the chain table has its row."""
    res = V.run_case("scenarioCompareFlexPanels", "N=2", horizon_s=60.0)
    assert set(res.trajectories) >= {"basilisk_bsm", "basilisk_ndof", "basilisk_mjscene"}
    assert res.trajectories["basilisk_bsm"].engine == "basilisk_nhinged"
    m = res.metrics()
    assert "0.5" in m["window_note"] and m["overrides"]["window_s"] == pytest.approx(0.5, rel=0.02)
    assert V.check_tolerances(res) == []
    for pair in ("bsm_vs_basilisk", "bsm_vs_ndof", "ndof_vs_nhinged", "mujoco_vs_mjscene"):
        assert m[pair]["attitude_rad"] < ROUND_OFF_RAD and m[pair]["chain_theta_rad"] < ROUND_OFF_RAD
    header, rows = V.chain_rows([res])
    assert len(rows) == 1 and len(rows[0]) == len(header)
    assert V.reference_figure(res, "cross_engine_attitude_max_rad") is None  # not the 8 s window
    full_case, note = V.chain_window(fx.cases(fx.validate_parameters())["N=32"], full=True)
    assert full_case.grid.n_steps == math.ceil(1.0 / full_case.grid.h - 1e-9) and "minutes" in note
    assert V.chain_window(fx.cases(fx.validate_parameters())["N=16"], full=True)[1] is None


def test_benchmark_times_the_three_builds(monkeypatch, tmp_path):
    """bench-basilisk on a FlexPanels case: its timing_steps steps, the nHinged build in the
    spacecraft column, the NDOF build in the next two, our MuJoCo engine over MuJoCo's stages
    alone in the last; "-" there for a case without chains."""
    names = [n for n, _ in BB.timed_cases()]
    assert [n for n in names if n.startswith("scenarioCompareFlexPanels")] == [
        f"scenarioCompareFlexPanels N={n}" for n in fx.DEFAULT_N]
    case = fx.timed_case(fx.validate_parameters(timing_steps=20), "N=2")
    assert case.grid.n_steps == 20 and case.grid.record_every == 0
    plain = fx.timed_case(fx.validate_parameters(timing_steps=20), "N=1")
    plain = plain.replace(spacecraft=Spacecraft(Hub(600.0, np.diag([400.0, 380.0, 360.0]))))
    monkeypatch.setattr(BB, "timed_cases", lambda params=None: [("flex", case), ("hub", plain)])
    with pytest.raises(ValueError, match="min_trial_s"):
        BB.run_benchmark(trials=1, results_dir=tmp_path, min_trial_s=-1.0)
    assert list(tmp_path.iterdir()) == []  # refused before anything ran or was written
    out = BB.run_benchmark(trials=1, results_dir=tmp_path, min_trial_s=0.05)
    lines = (tmp_path / "basilisk_runtime.csv").read_text().splitlines()
    assert lines[0].split(",") == BB.HEADER
    flex, hub = (ln.split(",") for ln in lines[1:])
    assert flex[0] == "flex" and float(flex[7]) > 0 and float(flex[8]) > 0 and float(flex[9]) > 0
    assert hub[7:] == ["-", "-", "-"]
    # our MuJoCo engine over MuJoCo's stages alone: the median of the passes' ratios, near 1
    # (the same derivative, plus the loads it writes: zeros here)
    entry = out["cases"]["flex"]
    passes = entry["mujoco_over_stages_trials"]
    assert len(passes) == BB.STAGES_TRIALS and entry["mujoco_over_stages"] == pytest.approx(statistics.median(passes))
    assert float(flex[9]) == pytest.approx(entry["mujoco_over_stages"], abs=6e-4)
    assert 0.8 < entry["mujoco_over_stages"] < 1.25  # 31 short alternating passes of a shared machine
    assert entry["mujoco_stages_s"] > 0 and entry["stages_min_trial_s"] == BB.STAGES_MIN_TRIAL_S
    assert "mujoco_over_stages" not in out["cases"]["hub"]
    data = json.loads((tmp_path / "basilisk_runtime.json").read_text())
    assert data["cases"]["flex"]["basilisk_bsm_effector"] == "nHingedRigidBodyStateEffector"
    assert out["cases"]["flex"]["basilisk_ndof_s"] > 0 and "basilisk_ndof_s" not in out["cases"]["hub"]
    # trials of at least min_trial_s: our 20-step runs (well under a millisecond) repeat
    assert data["min_trial_s"] == 0.05
    repeats = data["cases"]["flex"]["repeats"]
    assert set(repeats) == set(BB.CHAIN_ENGINES) and min(repeats.values()) >= 1 and repeats["bsm"] > 1
    # every trial's time per engine, and each ratio within each pass of the trials
    flex_entry = data["cases"]["flex"]
    assert {k: len(v) for k, v in flex_entry["trials_s"].items()} == {k: 1 for k in BB.CHAIN_ENGINES}
    for ratio, (theirs, ours) in BB.RATIOS.items():
        assert flex_entry[f"{ratio}_trials"] == [flex_entry["trials_s"][theirs][0] / flex_entry["trials_s"][ours][0]]
    assert "speedup_ndof_trials" not in data["cases"]["hub"] and "speedup_mujoco_trials" in data["cases"]["hub"]



def test_timing_puts_basilisks_three_builds_beside_ours(tmp_path):
    """With save_timing and the extra, the runtime protocol interleaves Basilisk's nHinged,
    NDOF and MJScene builds with our engines (trials of a minimum length): every row has the
    five costs per step, the JSON the five affine fits, and the figure five curves; the runtime
    CSV keeps its two-engine header."""
    r = fx.run(save_json=True, save_timing=True, results_dir=tmp_path, timing_steps=10, timing_trials=1,
               n_segments_list=[1, 2], window_s=0.05)
    engines = ("bsm", "mujoco", "basilisk_nhinged", "basilisk_ndof", "basilisk_mjscene")
    data = json.loads((tmp_path / "scenarioCompareFlexPanels.json").read_text())
    assert list(data["fit_affine"]) == list(engines)
    for row in data["rows"]:
        for e in engines:
            assert 0 < row[f"{e}_s_per_step"] < 1.0
    # Basilisk's BSM builds cost more per step than ours at every N here (the bench's >= 10x, loosely)
    assert all(row["basilisk_nhinged_s_per_step"] > 2 * row["bsm_s_per_step"] for row in data["rows"])
    assert data["basilisk_timing"]["engines"] == fx.BASILISK_BUILDS
    assert data["basilisk_timing"]["min_trial_s"] == SIDE_BY_SIDE_MIN_TRIAL_S
    legend = [t.get_text() for t in r.figures["runtime"].axes[0].get_legend().get_texts()]
    assert [t.split(":")[0] for t in legend] == ["BSM (ours)", "MuJoCo (ours)", *fx.BASILISK_BUILDS.values()]
    header = (tmp_path / "scenarioCompareFlexPanels_runtime.csv").read_text().splitlines()[0]
    assert header == "Segments per array,BSM [s],MuJoCo [s],Speedup (BSM/MuJoCo)"
    fx.check(r.summary, r.params)


def test_basilisk_builds_take_the_case_chain_initial_state():
    """Joint angles and rates given in the case (not the description) reach Basilisk's three
    builds: over 0.2 s each agrees with our BSM to round-off, as with the description's."""
    c = fx.cases(fx.validate_parameters(n_segments_list=[2], window_s=0.2))["N=2"]
    theta = np.radians([5.0, -2.0, -4.0, 1.0])
    rates = np.array([0.01, 0.0, -0.02, 0.03])
    c = c.replace(initial=dataclasses.replace(c.initial, chain_theta=theta, chain_theta_dot=rates))
    t = run_case(c, ["bsm", "basilisk_nhinged", "basilisk_ndof", "basilisk_mjscene"])
    for e in ("basilisk_nhinged", "basilisk_ndof", "basilisk_mjscene"):
        assert metrics.attitude_difference(t["bsm"].sigma_BN, t[e].sigma_BN).max() < 1e-12, e
        np.testing.assert_allclose(t[e].extras["chain_theta"][0], theta, rtol=0, atol=1e-15, err_msg=e)
    assert metrics.attitude_difference(t["bsm"].sigma_BN, run_case(fx.cases(fx.validate_parameters(
        n_segments_list=[2], window_s=0.2))["N=2"], ["bsm"])["bsm"].sigma_BN).max() > 1e-6  # the state mattered
