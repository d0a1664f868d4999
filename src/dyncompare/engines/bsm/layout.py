"""Named slots of the BSM kernel's packed arrays and workspace (:mod:`.kernel`).

Module-level integers, so numba freezes them into the machine code as constants: a slot
``x[HUB_MU]`` compiles to the same load as ``x[16]``. Vector quantities are named by their
first slot (``hub[HUB_R_BC : HUB_R_BC + 3]``).
"""

from __future__ import annotations

from .chain_kernel import CHAIN_SIZE

# state ------------------------------------------------------------------------------
Y_R = 0  # r_BN_N (3)
Y_V = 3  # v_BN_N (3)
Y_SIGMA = 6  # sigma_BN (3)
Y_OMEGA = 9  # omega_BN_B (3)
Y_EFFECTORS = 12  # wheel speeds (n_w), then (theta, theta_dot) per panel, then the chains

# hub row ----------------------------------------------------------------------------
HUB_MASS = 0  # m_hub [kg]
HUB_R_BC = 1  # r_BcB_B [m] (3)
HUB_INERTIA = 4  # hub inertia about B [kg m^2] (9, row-major)
HUB_MU = 16  # mu [m^3/s^2]
HUB_SIZE = 17

# wheel rows -------------------------------------------------------------------------
WHEEL_AXIS = 0  # spin axis g_hat in B (3)
WHEEL_JS = 3  # spin inertia js [kg m^2]
WHEEL_SIZE = 5

# panel rows -------------------------------------------------------------------------
P_MASS = 0  # m [kg]
P_INERTIA = 1  # principal inertia Is1, Is2, Is3 about the panel CoM [kg m^2] (3)
P_D = 4  # hinge-to-CoM distance d [m]
P_K = 5  # hinge stiffness k [N m/rad]
P_C = 6  # hinge damping c [N m s/rad]
P_R_H = 7  # hinge point r_HB_B [m] (3)
P_DCM = 10  # dcm_HB (9, row-major)
PANEL_SIZE = 19

# chain rows: pack_chain's parameters, then the state offset of theta_0 --------------------
CHAIN_OFFSET = CHAIN_SIZE
CHAIN_ROW = CHAIN_SIZE + 1

# flags ------------------------------------------------------------------------------
FLAG_HAS_FORCE = 0  # an external force at B
FLAG_FORCE_N = 1  # the force is given in N axes (else B)
FLAG_GG_MODE = 2  # gravity-gradient mode (:data:`.gravity_gradient.MODES`)

# inputs, after the n_w wheel and n_p hinge torques --------------------------------------
IN_FORCE = 0  # force (3)
IN_TORQUE = 3  # torque_B (3)

# workspace: 3x3 matrices --------------------------------------------------------------
M_INERTIA = 0  # [I] about B
M_INERTIA_P = 1  # [I'] (B-frame rate)
M_SB = 2  # [SB] of the current panel
M_BN = 3  # [BN]
M_A = 4  # hub system blocks A, B, C, D
M_B = 5
M_C = 6
M_D = 7
M_T1 = 8  # C A^-1
M_T2 = 9  # D - C A^-1 B
M_AINV = 10  # A^-1
M_SCHUR_INV = 11  # (D - C A^-1 B)^-1
N_MATS = 12

# workspace: 3-vectors -------------------------------------------------------------------
V_C = 0  # system CoM from B
V_CP = 1  # its B-frame rate c'
V_TR = 2  # v_tr
V_ROT = 3  # v_rot
V_G_N = 4  # gravity at the CoM, N axes
V_G_B = 5  # gravity at the CoM, B axes (then m g_B)
V_TMP = 6  # temporaries
V_TMP2 = 7
V_F = 8
V_RDDOT = 9  # rddot_B
V_WDOT = 10  # omega_dot
N_VECS = 16

# workspace: per-panel terms -----------------------------------------------------------
PAN_A_TH = 0  # a_theta (3)
PAN_B_TH = 3  # b_theta (3)
PAN_C_TH = 6  # c_theta
PAN_COLS = 7
