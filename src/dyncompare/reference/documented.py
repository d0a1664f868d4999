"""The figures Basilisk's scenario documentation states, recorded once (bsk 2.12.1).

Plain data, no imports: the book reads them without loading Basilisk, the scenarios check
against them (``scenarioCompareVariableMass``), the validation chapter sets them beside
Basilisk's live runs (:mod:`.basilisk_scenarios`, :mod:`.validation`, :mod:`.validation_varmass`).
"""

from __future__ import annotations

#: Basilisk's documented figures of the variable-mass burn (bsk 2.12.1, the defaults of
#: scenarioCompareVariableMass), as rounded there: metric -> (value, half a unit of its last
#: digit). Every key is a burn metric of :func:`dyncompare.varmass_metrics.burn_metrics`.
VARIABLE_MASS_FIGURES: dict[str, tuple[float, float]] = {
    "propellant_depleted_fraction": (0.116351, 5e-7),
    "wet_mass_change_fraction": (0.0581756, 5e-8),
    "mass_final_kg": (2825.4733, 5e-5),
    "semi_major_axis_rise_m": (243180.09, 5e-3),
    "speed_change_m_s": (78.5907, 5e-5),
    "rocket_delta_v_m_s": (137.54, 5e-3),
    "angle_to_velocity_frame_rad": (0.7268, 5e-5),
    "pitch_rate_retention": (0.710, 5e-4),
    "max_abs_phi_rad": (0.0269, 5e-5),
    "max_abs_theta_rad": (0.0276, 5e-5),
}
#: the same documentation's CoM shift along body z and damper amplitudes (the components of
#: the burn metrics ``com_shift_B_m`` and ``max_abs_rho_m``): metric -> (value, half a unit)
VARIABLE_MASS_COMPONENT_FIGURES: dict[str, tuple[float, float]] = {
    "com_shift_z_m": (0.02856, 5e-6),
    "max_abs_rho_x_m": (0.0279, 5e-5),
    "max_abs_rho_y_m": (0.0269, 5e-5),
}

#: The figures Basilisk's scenario documentation states (bsk 2.12.1, 2-core machine; runtimes in s).
BASILISK_REFERENCE_FIGURES = {
    "scenarioCompareOrbit": {
        "n_samples": 195,
        "tf_s": 11640.0,
        "bsm_vs_kepler_max_m": 3.0468e-2,
        "mujoco_vs_kepler_max_m": 3.0468e-2,
        "cross_engine_position_max_m": 5.2e-8,
        "bsm_energy_drift": 5.08e-11,
        "mujoco_energy_drift": 5.08e-11,
        "runtime_bsm_s": 0.0120,
        "runtime_mujoco_s": 0.0163,
    },
    # Basilisk's series documentation: nHingedRigidBodyStateEffector vs MJScene over the 8 s window, per N (case label) and the
    # largest over N = 1 ... 32 (at N = 1); NDOF vs nHinged <= 3.6e-14 at every N
    "scenarioCompareFlexPanels": {
        "cross_engine_attitude_max_rad": 4.15e-13,
        "N=1": {"cross_engine_attitude_max_rad": 4.15e-13},
        "N=2": {"cross_engine_attitude_max_rad": 5.04e-14},
        "N=4": {"cross_engine_attitude_max_rad": 1.51e-15},
        "N=8": {"cross_engine_attitude_max_rad": 3.28e-15},
        "N=16": {"cross_engine_attitude_max_rad": 1.24e-14},
        "N=32": {"cross_engine_attitude_max_rad": 3.72e-14},
    },
    # Basilisk's series documentation, its BSM (its MuJoCo side is a scaffold): the 900 s burn
    "scenarioCompareVariableMass": {k: VARIABLE_MASS_FIGURES[k][0] for k in (
        "angle_to_velocity_frame_rad", "mass_final_kg", "semi_major_axis_rise_m")},
    "scenarioCompareOrbitMultibody": {
        "compact": {
            "n_samples": 98,
            "bsm_vs_kepler_max_m": 9.78e-8,
            "mujoco_vs_kepler_max_m": 1.10e-7,
            "cross_engine_orbit_max_m": 3.9e-8,
            "cross_engine_attitude_max_rad": 3.1e-5,
            "cross_engine_wheel_speed_max_radps": 5.3e-8,
            "runtime_bsm_s": 1.14,
            "runtime_mujoco_s": 1.91,
        },
        "extended": {
            "n_samples": 98,
            "bsm_vs_kepler_max_m": 1.66e-6,
            "mujoco_vs_kepler_max_m": 5.36e-7,
            "cross_engine_orbit_max_m": 1.29e-6,
            "cross_engine_attitude_max_rad": 0.7944,
            "cross_engine_wheel_speed_max_radps": 4.1e-4,
            "runtime_bsm_s": 1.76,
            "runtime_mujoco_s": 1.98,
        },
    },
}
