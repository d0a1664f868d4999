"""The spacecraft of the multibody scenarios, built once from scenario parameters (the single
source both engines are generated from): the reaction-wheel-and-panel spacecraft
(:data:`SPACECRAFT_PARAMETERS`, :func:`build_spacecraft`) and the hub with two arrays of
hinged-chain segments (:data:`CHAIN_ARRAY_PARAMETERS`, :func:`chain_spacecraft`, with the
step rule :func:`chain_step` and the DOF axis :func:`chain_dof` of Basilisk's series)."""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from ..case import Case, InitialState, Inputs, TimeGrid
from ..spacecraft import HingedPanel, Hub, ReactionWheel, Spacecraft
from ..spacecraft.chain import HingedChain
from ..spacecraft.description import check_inertia
from .parameters import Param

WHEEL_NAMES = ("rw_x", "rw_y", "rw_z")
PANEL_NAMES = ("panel_px", "panel_mx")  # order: +x panel, -x panel
#: where panels and chains extend from their root hinges (Basilisk's series scripts):
#: ``toward_minus_x`` both toward -x (the +x one folds back across the hub), as Basilisk's
#: RwPanels, FlexPanels and Pareto scripts build them; ``outboard`` each away from the hub, as
#: Basilisk's OrbitMultibody does
PANEL_LAYOUTS = ("toward_minus_x", "outboard")


def panel_layout_parameter(default: str) -> Param:
    """The ``panel_layout`` parameter with the default of the scenario's Basilisk script."""
    return Param("panel_layout", default, "", "where panels and chains extend: 'toward_minus_x' (both toward -x) "
                 "or 'outboard' (each away from the hub)", kind="str", choices=PANEL_LAYOUTS)


#: parameters of the spacecraft itself (scenarioCompareOrbitMultibody; :ref:`model matching <conventions-model-matching>`)
SPACECRAFT_PARAMETERS: list[Param] = [
    Param("hub_mass", 600.0, "kg", "hub mass", low=0.0, low_open=True),
    Param("hub_core_inertia", [400.0, 380.0, 360.0], "kg m^2", "bare hub principal inertia (wheels not folded in)",
          kind="list", length=3, low=0.0, low_open=True),
    Param("rw_js", 0.08, "kg m^2", "wheel axial inertia", low=0.0, low_open=True),
    Param("rw_jt", 0.04, "kg m^2", "wheel transverse inertia", low=0.0, low_open=True),
    Param("rw_mass", 1.0e-6, "kg", "wheel body mass (MuJoCo only; negligible)", low=0.0, low_open=True),
    Param("rw_torque", [0.010, -0.015, 0.008], "N m", "constant motor torque of the x, y, z wheels", kind="list", length=3),
    Param("panel_mass", 50.0, "kg", "mass of each panel", low=0.0, low_open=True),
    Param("panel_inertia", [30.0, 20.0, 12.0], "kg m^2", "panel inertia about its CoM, panel frame S",
          kind="list", length=3, low=0.0, low_open=True),
    Param("panel_d", 1.2, "m", "hinge axis to panel CoM", low=0.0, low_open=True),
    Param("panel_k", 150.0, "N m/rad", "hinge stiffness", low=0.0),
    Param("panel_c", 8.0, "N m s/rad", "hinge damping", low=0.0),
    Param("panel_hinge_x", 0.8, "m", "hinges at (+x_h, 0, 0) and (-x_h, 0, 0)", low=0.0),
    Param("panel_theta0_deg", 12.0, "deg", "initial deflection of both panels", low=-90.0, high=90.0),
    Param("omega0_B", [0.010, -0.020, 0.015], "rad/s", "initial hub rate (attitude identity)", kind="list", length=3),
    panel_layout_parameter("outboard"),  # scenarioCompareOrbitMultibody's; see spacecraft_parameters
]


def spacecraft_parameters(panel_layout: str) -> list[Param]:
    """:data:`SPACECRAFT_PARAMETERS` with the default ``panel_layout`` of a scenario
    (``"outboard"`` in OrbitMultibody, ``"toward_minus_x"`` in RwPanels: each reproduces
    Basilisk's script of the same name)."""
    return [panel_layout_parameter(panel_layout) if q.name == "panel_layout" else q for q in SPACECRAFT_PARAMETERS]


def check_spacecraft_parameters(p: dict[str, Any]) -> None:
    """Physical consistency beyond ranges (inertia tensors, wheel triangle inequality)."""
    check_inertia("hub_core_inertia", p["hub_core_inertia"])
    check_inertia("panel_inertia", p["panel_inertia"])
    if 2.0 * p["rw_jt"] < p["rw_js"]:
        raise ValueError(
            f"parameters 'rw_js' = {p['rw_js']!r}, 'rw_jt' = {p['rw_jt']!r} are invalid: the wheel tensor needs "
            "2 rw_jt >= rw_js (triangle inequality)"
        )


def panel_root_dcm(hinge_x: float, layout: str = "outboard") -> np.ndarray:
    """``dcm_HB`` of the panel (or chain) hinged at ``(hinge_x, 0, 0)``.

    ``layout = "outboard"``: diag(-1, -1, 1) on the +x side (the panel extends toward +x),
    identity on the -x side; both hang outboard. The sign of zero counts (``-0.0`` is the -x
    side). ``layout = "toward_minus_x"``: the identity on both sides, so both extend toward
    -x (the +x one across the hub), Basilisk's RwPanels and FlexPanels geometry.
    """
    if layout == "toward_minus_x":
        return np.eye(3)
    if layout != "outboard":
        raise ValueError(f"panel_layout = {layout!r} is invalid: expected one of {', '.join(map(repr, PANEL_LAYOUTS))}")
    return np.diag([-1.0, -1.0, 1.0]) if math.copysign(1.0, hinge_x) > 0 else np.eye(3)


def build_spacecraft(p: dict[str, Any], with_panels: bool, *, panel_damping: bool = True) -> Spacecraft:
    """The spacecraft description from validated parameters.

    Parameters
    ----------
    p : dict
        Validated parameters (see :data:`SPACECRAFT_PARAMETERS`; ``panel_layout`` places the
        panels, :func:`panel_root_dcm`).
    with_panels : bool
        Extended regime (hub + wheels + two panels) or compact (hub + wheels).
    panel_damping : bool
        Switch the hinge damping off (free-floating conservation tests).
    """
    hub = Hub(p["hub_mass"], np.diag(p["hub_core_inertia"]))
    wheels = [ReactionWheel(name, axis, p["rw_js"], p["rw_jt"], p["rw_mass"]) for name, axis in zip(WHEEL_NAMES, np.eye(3))]
    panels = []
    if with_panels:
        for name, x_h in zip(PANEL_NAMES, (p["panel_hinge_x"], -p["panel_hinge_x"])):
            panels.append(HingedPanel(name, p["panel_mass"], p["panel_inertia"], p["panel_d"], p["panel_k"],
                                      p["panel_c"] if panel_damping else 0.0, [x_h, 0.0, 0.0],
                                      panel_root_dcm(x_h, p["panel_layout"])))
    return Spacecraft(hub, wheels, panels)


def initial_state(p: dict[str, Any], sc: Spacecraft, r_CN_N, v_CN_N) -> InitialState:
    """The system CoM at ``r_CN_N`` [m], ``v_CN_N`` [m/s]; identity attitude, ``omega0_B``;
    wheels at rest relative to the hub; every panel at ``panel_theta0_deg``, at rest."""
    theta0 = math.radians(p["panel_theta0_deg"])  # = deg * (pi/180), Basilisk's conversion
    n_p = len(sc.panels)
    return InitialState(r_CN_N, v_CN_N, omega_BN_B=p["omega0_B"], hinge_theta=np.full(n_p, theta0),
                        hinge_theta_dot=np.zeros(n_p))


def wheel_mass_fraction(sc: Spacecraft) -> float:
    """Mass of the MuJoCo wheel bodies over the total mass [-] (the BSM wheels carry none)."""
    m_wheels = sum(w.mass for w in sc.wheels)
    return float(m_wheels / (sc.hub.mass + sum(p.mass for p in sc.panels) + m_wheels))


def inputs(p: dict[str, Any], sc: Spacecraft, *, wheel_torques: bool = True) -> Inputs:
    """The wheels' constant motor torques ``rw_torque`` (off with ``wheel_torques=False``)."""
    return Inputs.build(len(sc.wheels), len(sc.panels), wheel_torque=p["rw_torque"] if wheel_torques else None)


def multibody_case(p: dict[str, Any], with_panels: bool, grid: TimeGrid, r_CN_N=None, v_CN_N=None, gravity=None,
                   **case_fields: Any) -> Case:
    """The wheel-and-panel spacecraft of ``p`` (:func:`build_spacecraft`, panels when
    ``with_panels``) as a case on ``grid``: :func:`initial_state` with the system CoM at
    ``r_CN_N`` [m], ``v_CN_N`` [m/s] (default: at rest at the origin), ``gravity``, the wheel
    torques of :func:`inputs`; ``case_fields``: the other :class:`~dyncompare.case.Case` fields."""
    sc = build_spacecraft(p, with_panels)
    r, v = (np.zeros(3) if x is None else x for x in (r_CN_N, v_CN_N))
    return Case(sc, initial_state(p, sc, r, v), grid, gravity, inputs(p, sc), **case_fields)


# ---------------------------------------------------------------------- hinged-chain arrays
CHAIN_NAMES = ("array_px", "array_mx")  # order: chain hinged at +x, chain hinged at -x
#: parameters of the hub with two arrays, each a chain of N segments (scenarioCompareFlexPanels)
CHAIN_ARRAY_PARAMETERS: list[Param] = [
    Param("hub_mass", 600.0, "kg", "hub mass (CoM at B)", low=0.0, low_open=True),
    Param("hub_inertia", [400.0, 380.0, 360.0], "kg m^2", "hub principal inertia about its CoM", kind="list",
          length=3, low=0.0, low_open=True),
    Param("array_mass", 60.0, "kg", "mass of each array (segment mass array_mass / N)", low=0.0, low_open=True),
    Param("array_length", 3.0, "m", "length of each array (segment half-length array_length / 2N)", low=0.0,
          low_open=True),
    Param("hinge_x", 0.8, "m", "root hinges at (+hinge_x, 0, 0) and (-hinge_x, 0, 0)", low=0.0),
    Param("panel_k", 600.0, "N m/rad", "stiffness of every joint", low=0.0, low_open=True),
    Param("panel_c", 5.0, "N m s/rad", "damping of every joint", low=0.0),
    Param("theta0_deg", 8.0, "deg", "initial angle of each root joint (the others 0, all rates 0)", low=-90.0,
          high=90.0),
    Param("omega0_B", [0.010, -0.020, 0.015], "rad/s", "initial hub rate (attitude identity)", kind="list",
          length=3),
]


def array_chains(p: dict[str, Any], n: int) -> tuple[HingedChain, HingedChain]:
    """The two arrays with ``n`` segments each (root joints at ``theta0_deg``, the rest 0),
    placed by ``panel_layout`` (:func:`panel_root_dcm`)."""
    theta0 = np.zeros(n)
    theta0[0] = math.radians(p["theta0_deg"])  # = deg * (pi/180), Basilisk's conversion
    return tuple(
        HingedChain.from_array(name, n, p["array_mass"], p["array_length"], p["panel_k"], p["panel_c"],
                               (x, 0.0, 0.0), panel_root_dcm(x, p["panel_layout"]), theta0=theta0)
        for name, x in zip(CHAIN_NAMES, (p["hinge_x"], -p["hinge_x"]))
    )


def chain_spacecraft(p: dict[str, Any], n: int) -> Spacecraft:
    """Hub (CoM at B) and the two ``n``-segment arrays (:func:`array_chains`)."""
    return Spacecraft(Hub(p["hub_mass"], np.diag(p["hub_inertia"])), chains=array_chains(p, n))


def chain_case(p: dict[str, Any], n: int, grid: TimeGrid, **case_fields: Any) -> Case:
    """The spacecraft of :func:`chain_spacecraft` (``n`` segments per array) as a free-floating
    case on ``grid``: the system CoM at rest at the origin, attitude identity, ``omega0_B``;
    ``case_fields``: the other :class:`~dyncompare.case.Case` fields."""
    init = InitialState(np.zeros(3), np.zeros(3), omega_BN_B=p["omega0_B"])
    return Case(chain_spacecraft(p, n), init, grid, **case_fields)


def chain_natural_period(p: dict[str, Any], n: int) -> float:
    """``T_n = 2 pi sqrt((I_bar + m d^2) / k)`` [s] of one segment of an ``n``-segment array on one joint."""
    return HingedChain.from_array("a", n, p["array_mass"], p["array_length"], p["panel_k"], p["panel_c"]).natural_period()



#: steps per natural period of one segment in the step rule dt(N) = min(dt, T_n / CHAIN_PERIOD_STEPS)
CHAIN_PERIOD_STEPS = 200
#: smallest step the rule may give [s] (Basilisk's task period is whole nanoseconds)
MIN_STEP_S = 1e-9


def chain_step(p: dict[str, Any], n: int) -> float:
    """The step rule ``dt(N) = min(dt, T_n / 200)`` [s] (before Basilisk's nanosecond rounding):
    :data:`CHAIN_PERIOD_STEPS` steps per :func:`chain_natural_period`, at most ``dt``."""
    return min(p["dt"], chain_natural_period(p, n) / CHAIN_PERIOD_STEPS)


def check_chain_parameters(p: dict[str, Any], counts: list[int]) -> None:
    """Physical consistency beyond ranges: the hub inertia tensor, and a step rule
    (:func:`chain_step`) of at least :data:`MIN_STEP_S` at every segment count of ``counts``
    (``ValueError`` naming ``dt`` or ``panel_k``)."""
    check_inertia("hub_inertia", p["hub_inertia"])
    for n in counts:
        dt = chain_step(p, n)
        if not dt >= MIN_STEP_S:
            culprit = "dt" if p["dt"] < MIN_STEP_S else "panel_k"
            raise ValueError(
                f"parameter {culprit!r} = {p[culprit]!r} is invalid: the step rule dt(N) = min(dt, T_n/200) gives "
                f"{dt:.3g} s at N = {n} (array_mass {p['array_mass']!r} kg, array_length {p['array_length']!r} m, "
                f"panel_k {p['panel_k']!r} N m/rad); expected at least {MIN_STEP_S:g} s"
            )


def chain_dof(n: int) -> int:
    """The DOF axis of Basilisk's script, ``6 + 4 N`` (its definition; the mechanical
    degrees of freedom are 6 + 2 N: the hub and one joint per segment of two arrays)."""
    return 6 + 4 * n


def rigid_array_swing(p: dict[str, Any], t: float) -> float:
    """What a rigid array swings on its root joint from ``theta0_deg`` over ``t`` [s], at
    most: ``|theta0| min(1, (w t)^2 / 2)`` [rad] (``theta0 (1 - cos w t)`` bounded, ``w`` of the
    whole array on its root joint, :func:`chain_natural_period` at N = 1)."""
    w_t = 2.0 * math.pi / chain_natural_period(p, 1) * t
    return math.radians(abs(p["theta0_deg"])) * min(1.0, 0.5 * w_t**2)
