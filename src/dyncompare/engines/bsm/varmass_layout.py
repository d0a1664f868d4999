"""Named slots of the variable-mass BSM kernel's packed arrays (:mod:`.varmass_kernel`).

Module-level integers, so numba freezes them into the machine code as constants. State
offsets are stored as floats in the rows and read back with ``int()`` (as the chain rows of
:mod:`.layout` do). Vector quantities are named by their first slot.
"""

from __future__ import annotations

# state (the layout of :class:`.varmass.VarMassBsm`) ---------------------------------------
Y_R = 0  # r_BN_N (3)
Y_V = 3  # v_BN_N (3)
Y_SIGMA = 6  # sigma_BN (3)
Y_OMEGA = 9  # omega_BN_B (3)

# hub row: hub, thruster, options -----------------------------------------------------------
H_MASS = 0  # dry hub mass [kg]
H_INERTIA = 1  # dry hub inertia about B [kg m^2] (9, row-major)
H_MU = 10  # mu [m^3/s^2]
H_F_B = 11  # thrust force in B [N] (3), 0 when the thrust is off
H_TAU_B = 14  # thrust torque about B [N m] (3)
H_THRUSTER_FLOW = 17  # the thruster's mass flow F / (g0 Isp) [kg/s]
H_LEAK = 18  # leak flow [kg/s] (incl. the thruster's flow when use_thruster is False)
H_THRUST_ON = 19  # 1: the thruster pushes and draws its flow
H_LAG = 20  # 1: first_stage_zero_flow
H_UPDATE_ONLY = 21  # 1: update_only
H_FULL_RATE = 22  # 1: tank_inertia_rate == "full"
H_HAS_TANK = 23  # 1: a tank
HUB_SIZE = 24

# tank row ---------------------------------------------------------------------------------
T_OFFSET = 0  # state index of m_T
T_RADIUS = 1  # R [m]
T_R = 2  # r_TB_B [m] (3)
TANK_SIZE = 5

# pendulum row -----------------------------------------------------------------------------
P_OFFSET = 0  # state index of phi (then theta, phi_dot, theta_dot, m_P)
P_LENGTH = 1  # L [m]
P_DAMPING = 2  # d [N s/m]
P_D = 3  # pivot from B, d [m] (3)
P_DCM = 6  # [B P0] (columns p01, p02, p03), row-major (9)
PEND_SIZE = 15

# spring-mass-damper rows ------------------------------------------------------------------
S_OFFSET = 0  # state index of rho (then rho_dot, m)
S_AXIS = 1  # p_hat in B (3)
S_R_P = 4  # the line's point r_PB_B [m] (3)
S_K = 7  # k [N/m]
S_C = 8  # c [N s/m]
SMD_SIZE = 9

# workspace: 3x3 matrices ------------------------------------------------------------------
M_BN = 0
M_INERTIA = 1  # [I] about B
M_INERTIA_P = 2  # [I'] (B-frame rate)
M_A = 3
M_B = 4
M_C = 5
M_D = 6
M_T1 = 7  # C A^-1
M_T2 = 8  # D - C A^-1 B
M_AINV = 9
M_SCHUR_INV = 10
N_MATS = 11

# workspace: 3-vectors ---------------------------------------------------------------------
V_C = 0  # system CoM from B (first m c, then c)
V_CP = 1  # c' (first m c')
V_TR = 2
V_ROT = 3
V_G_N = 4
V_G_B = 5  # gravity at the CoM in B
V_TMP = 6
V_TMP2 = 7
V_TMP3 = 8
V_RDDOT = 9  # rddot_B (after the solve: passed back through N)
V_WDOT = 10
V_L = 11  # pendulum: l (left by the mass properties for the pendulum's terms)
V_LP = 12  # pendulum: l'
V_R = 13  # effector point r_j
V_RP = 14  # its rate r_j'
V_Q = 15  # pendulum: q
V_E_PHI = 16
V_E_TH = 17
V_P02P = 18
V_LT = 19  # pendulum: L_T
V_WWD = 20  # omega x (omega x d)
V_INNER = 21
N_VECS = 22

# workspace: pendulum terms (one row per pendulum) ------------------------------------------
PW_A_PHI = 0  # a_phi (3)
PW_B_PHI = 3  # b_phi (3)
PW_C_PHI = 6
PW_A_TH = 7  # a_theta (3)
PW_B_TH = 10  # b_theta (3)
PW_C_TH = 13
PW_MDOT = 14  # the pendulum's mass rate [kg/s]
PW_TRIG = 15  # cos phi, sin phi, cos theta, sin theta of the current evaluation (4)
PEND_WORK = 19

# workspace: spring-mass-damper terms (one row each) ----------------------------------------
SW_B = 0  # b = p x r (3); a = -p
SW_C = 3
SW_MDOT = 4
SMD_WORK = 5

# workspace: scalars -----------------------------------------------------------------------
W_N_EVAL = 0  # derivative evaluations so far (the first-stage flow lag)
W_TANK_MDOT = 1  # the tank load's mass rate [kg/s]
N_SCALARS = 2
