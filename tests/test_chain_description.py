"""HingedChain: validation and the series.md geometry (scenarioCompareFlexPanels)."""

import math

import numpy as np
import pytest

from dyncompare.spacecraft.chain import HingedChain

ARRAY = dict(array_mass=60.0, array_length=3.0, k=600.0, c=5.0)


def test_from_array_segment_properties():
    """Segment mass M/N, d = L/(2N), I_bar = m (2d)^2/12, I_ax = max(0.05 I_bar, 1e-4);
    and series.md's step rule dt(32) = T_n/200 = 9.505731e-5 s, dt(1) = 0.01 s."""
    for n in (1, 4, 32):
        ch = HingedChain.from_array("a", n, r_HB_B=(0.8, 0.0, 0.0), **ARRAY)
        m, d = 60.0 / n, 1.5 / n
        i_bar = m * (2 * d) ** 2 / 12
        assert ch.mass == pytest.approx(m, rel=1e-15)
        assert ch.d == pytest.approx(d, rel=1e-15)
        np.testing.assert_allclose(ch.inertia_S, [max(0.05 * i_bar, 1e-4), i_bar, i_bar], rtol=1e-15)
        assert ch.total_mass == pytest.approx(60.0, rel=1e-14)
    ch32 = HingedChain.from_array("a", 32, **ARRAY)
    assert ch32.inertia_S[0] == 1e-4  # the floor is active at N = 32
    assert min(0.01, ch32.natural_period() / 200) == pytest.approx(9.505731e-5, abs=5e-12)  # 7 digits as printed
    assert min(0.01, HingedChain.from_array("a", 1, **ARRAY).natural_period() / 200) == 0.01


def test_geometry_toward_minus_x_and_positive_angle_lifts_to_plus_z():
    """Straight chain from (+0.8, 0, 0) with dcm_HB = I: CoMs at 0.8 - (2i+1) d, tip at
    0.8 - L; a positive root angle swings everything to +z with r_S = r_H + R_y(theta) (-d,0,0)."""
    n = 4
    ch = HingedChain.from_array("a", n, r_HB_B=(0.8, 0.0, 0.0), **ARRAY)
    d = ch.d
    r = ch.segment_com_B(np.zeros(n))
    np.testing.assert_allclose(r[:, 0], 0.8 - (2 * np.arange(n) + 1) * d, atol=1e-15)
    np.testing.assert_allclose(r[:, 1:], 0.0, atol=0)
    np.testing.assert_allclose(ch.tip_B(np.zeros(n)), [0.8 - 3.0, 0.0, 0.0], atol=1e-15)
    th = math.radians(8.0)
    theta = np.array([th, 0.0, 0.0, 0.0])
    r = ch.segment_com_B(theta)
    R_y = np.array([[math.cos(th), 0, math.sin(th)], [0, 1, 0], [-math.sin(th), 0, math.cos(th)]])
    np.testing.assert_allclose(r[0], [0.8, 0, 0] + R_y @ [-d, 0, 0], atol=1e-15)
    assert np.all(r[:, 2] > 0)
    # relative angles: bending joint 1 back by -8 deg makes segments 1.. horizontal again
    r2 = ch.segment_com_B(np.array([th, -th, 0.0, 0.0]))
    np.testing.assert_allclose(r2[1:, 2], r2[1, 2], atol=1e-15)
    np.testing.assert_allclose(ch.hinge_points_B(np.array([th, -th, 0, 0]))[1], [0.8 - 2 * d * math.cos(th), 0, 2 * d * math.sin(th)], atol=1e-15)


@pytest.mark.parametrize(
    "kwargs, match",
    [
        (dict(n_segments=0), "n_segments"),
        (dict(n_segments=2.5), "n_segments"),
        (dict(n_segments="3"), "n_segments"),
        (dict(n_segments=True), "n_segments"),
        (dict(k=0.0), "k must"),
        (dict(k=-1.0), "k must"),
        (dict(c=-0.1), "c must"),
        (dict(c=float("nan")), "c must"),
        (dict(array_mass=0.0), "array_mass"),
        (dict(array_length=-3.0), "array_length"),
        (dict(r_HB_B=(1.0, 2.0)), "r_HB_B"),
        (dict(dcm_HB=np.diag([1.0, 1.0, -1.0])), "dcm_HB"),
        (dict(theta0=[0.1]), "theta0"),
    ],
)
def test_from_array_rejects_bad_input(kwargs, match):
    args = dict(name="a", n_segments=3, **ARRAY)
    args.update(kwargs)
    with pytest.raises(ValueError, match=match):
        HingedChain.from_array(**args)


def test_direct_constructor_rejects_bad_segment():
    good = dict(name="a", n_segments=2, mass=1.0, inertia_S=[0.1, 0.2, 0.2], d=0.5, k=10.0, c=0.0)
    HingedChain(**good)
    for key, value, match in [
        ("mass", 0.0, "segment_mass"),
        ("d", 0.0, "d must"),
        ("inertia_S", [1.0, 0.1, 0.1], "triangle"),
        ("inertia_S", np.ones((3, 3)) * 0.1 + np.eye(3), "principal"),
        ("name", "", "name"),
    ]:
        with pytest.raises(ValueError, match=match):
            HingedChain(**{**good, key: value})
    ch = HingedChain(**good)
    with pytest.raises(AttributeError):
        ch.k = 3.0  # frozen
    with pytest.raises(ValueError):
        ch.theta0[0] = 1.0  # read-only arrays
