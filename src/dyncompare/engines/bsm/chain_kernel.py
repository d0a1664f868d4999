"""Compiled O(N) hinged-chain effector: the fast path of :mod:`.chain`.

Every joint axis of a chain is the same B-fixed axis ``y_hat`` and every hinge point and
segment CoM lies in the plane through the root hinge normal to it. With ``y_hat`` a
principal axis of every segment, each segment's Newton-Euler equations split into an
in-plane part (moment about ``y_hat``, force along ``x_H``, ``z_H``) that depends only on
the in-plane accelerations ``(alpha_y, a_x, a_z)`` of its hinge point, and an out-of-plane
part the joints cannot relieve. The chain's joint equations are therefore an
articulated-body recursion on 3-vectors and 3x3 matrices in the hinge plane
(docs/design/chain.md section 4):

1. root to tip: configuration, B-relative velocities and velocity-product accelerations;
2. tip to root: articulated inertia and bias of every outboard sub-chain (in-plane, at its
   hinge), eliminating one joint per segment, plus suffix sums for the hub coupling columns;
3. root to tip: every ``theta_ddot_i`` as an affine function of the hub accelerations
   (rows of ``A_th``, ``B_th`` and ``c_th``) and the contributions to the hub system.

Cost and memory are linear in N; nothing is allocated per call.

Packed data (:func:`pack_chain`):

* ``params`` (``CHAIN_SIZE``): ``[N, m, I1, I2, I3, d, k, c, r_HB_B (3), dcm_HB (9, row-major)]``
* ``work`` (``N, WORK_COLS``): per-segment scratch and results, columns named ``W_*``.
"""

from __future__ import annotations

import math

import numpy as np

from ...jit import jit

# params slots (``pack_chain``) ---------------------------------------------------------
C_N = 0  # number of segments N
C_MASS = 1  # segment mass m [kg]
C_INERTIA = 2  # principal inertia I1, I2, I3 about the segment CoM [kg m^2] (3)
C_D = 5  # hinge-to-CoM distance d [m]
C_K = 6  # joint stiffness k [N m/rad]
C_C = 7  # joint damping c [N m s/rad]
C_R_H = 8  # root hinge point r_HB_B [m] (3)
C_DCM = 11  # dcm_HB, row-major (9): rows x_hat, y_hat, z_hat
CHAIN_SIZE = 20

# work columns ----------------------------------------------------------------------
W_COS, W_SIN, W_PHID = 0, 1, 2  # cos, sin of phi_i; phi_dot_i
W_H = 3  # hinge point h_i (3)
W_R = 6  # CoM r_i (3)
W_RP = 9  # r_i' (3)
W_KAP = 12  # kappa_i (3)
W_ACC = 15  # in-plane centripetal acceleration of the CoM relative to the hinge (x_H, z_H) (2)
W_W13 = 17  # w1 * w3 (s1.omega) (s3.omega)
W_WW = 18  # w2'^2 + w3^2
W_U = 19  # articulated column U_i (3)
W_DINV = 22  # 1 / D_i
W_UU = 23  # u_i
W_ZETA = 24  # zeta_i in-plane (alpha_y, a_x, a_z) (3)
W_Q = 27  # coupling column Q_i (3)
W_RC = 30  # coupling column R_i (3)
W_ATH = 33  # row i of A_th (3)
W_BTH = 36  # row i of B_th (3)
W_CTH = 39  # c_th_i
WORK_COLS = 40


def pack_chain(chain) -> tuple[np.ndarray, np.ndarray]:
    """``(params, work)`` arrays of a :class:`~dyncompare.spacecraft.chain.HingedChain`."""
    p = np.zeros(CHAIN_SIZE)
    p[C_N] = chain.n_segments
    p[C_MASS] = chain.mass
    p[C_INERTIA : C_INERTIA + 3] = chain.inertia_S
    p[C_D] = chain.d
    p[C_K] = chain.k
    p[C_C] = chain.c
    p[C_R_H : C_R_H + 3] = chain.r_HB_B
    p[C_DCM : C_DCM + 9] = chain.dcm_HB.ravel()
    return p, np.zeros((chain.n_segments, WORK_COLS))


@jit(inline="always")
def _hinge_frame(p):
    """Rows x_hat, y_hat, z_hat of ``dcm_HB`` as nine scalars."""
    return (p[C_DCM], p[C_DCM + 1], p[C_DCM + 2], p[C_DCM + 3], p[C_DCM + 4], p[C_DCM + 5], p[C_DCM + 6],
            p[C_DCM + 7], p[C_DCM + 8])


@jit(nrt=False)
def chain_kinematics(p, theta, theta_dot, work):
    """Pass 1, root to tip: angles, hinge points, CoMs, ``r'`` and ``kappa`` into ``work``."""
    n = int(p[C_N])
    d = p[C_D]
    x0, x1, x2, _, _, _, z0, z1, z2 = _hinge_frame(p)
    h0, h1, h2 = p[C_R_H], p[C_R_H + 1], p[C_R_H + 2]
    hp0, hp1, hp2 = 0.0, 0.0, 0.0  # h_i'
    hk0, hk1, hk2 = 0.0, 0.0, 0.0  # velocity-product acceleration of h_i
    phi = 0.0
    phid = 0.0
    for i in range(n):
        phi += theta[i]
        phid += theta_dot[i]
        c = math.cos(phi)
        s = math.sin(phi)
        a0 = c * x0 - s * z0  # s1
        a1 = c * x1 - s * z1
        a2 = c * x2 - s * z2
        b0 = s * x0 + c * z0  # s3
        b1 = s * x1 + c * z1
        b2 = s * x2 + c * z2
        w = work[i]
        w[W_COS] = c
        w[W_SIN] = s
        w[W_PHID] = phid
        w[W_H] = h0
        w[W_H + 1] = h1
        w[W_H + 2] = h2
        w[W_R] = h0 - d * a0
        w[W_R + 1] = h1 - d * a1
        w[W_R + 2] = h2 - d * a2
        dp = d * phid
        w[W_RP] = hp0 + dp * b0
        w[W_RP + 1] = hp1 + dp * b1
        w[W_RP + 2] = hp2 + dp * b2
        dpp = d * phid * phid
        w[W_KAP] = hk0 + dpp * a0
        w[W_KAP + 1] = hk1 + dpp * a1
        w[W_KAP + 2] = hk2 + dpp * a2
        h0 -= 2.0 * d * a0
        h1 -= 2.0 * d * a1
        h2 -= 2.0 * d * a2
        hp0 += 2.0 * dp * b0
        hp1 += 2.0 * dp * b1
        hp2 += 2.0 * dp * b2
        hk0 += 2.0 * dpp * a0
        hk1 += 2.0 * dpp * a1
        hk2 += 2.0 * dpp * a2


@jit(nrt=False)
def chain_mass_properties(p, work, mc, mc_prime, inertia, inertia_prime):
    """Add the chain's ``m r``, ``m r'``, inertia about B and its B-frame rate (after
    :func:`chain_kinematics`); returns the chain mass [kg].

    Every segment's principal axes are ``s1 = c x - s z``, ``y``, ``s3 = s x + c z`` (``c, s``
    of its absolute angle), so the sums over segments reduce to scalar sums in the hinge
    plane: ``sum (I1 s1 s1^T + I3 s3 s3^T) = (I1 Scc + I3 Sss) x x^T + (I3 - I1) Scs (x z^T + z x^T)
    + (I1 Sss + I3 Scc) z z^T`` and, for the rate, ``(I3 - I1) [Pcs (x x^T - z z^T) + Pd (x z^T
    + z x^T)]`` with ``Pcs = sum phi_dot 2 c s``, ``Pd = sum phi_dot (c^2 - s^2)``; the parallel-axis
    parts need ``sum r r^T`` and ``sum (r' r^T + r r'^T)``. One pass, the 3x3 blocks formed once.
    """
    n = int(p[C_N])
    m = p[C_MASS]
    is1, is2, is3 = p[C_INERTIA], p[C_INERTIA + 1], p[C_INERTIA + 2]
    x0, x1, x2, y0, y1, y2, z0, z1, z2 = _hinge_frame(p)
    scc, scs, sss, pcs, pd = 0.0, 0.0, 0.0, 0.0, 0.0
    r0s, r1s, r2s, v0s, v1s, v2s = 0.0, 0.0, 0.0, 0.0, 0.0, 0.0  # sum r, sum r'
    o00, o01, o02, o11, o12, o22 = 0.0, 0.0, 0.0, 0.0, 0.0, 0.0  # sum r r^T
    q00, q01, q02, q11, q12, q22 = 0.0, 0.0, 0.0, 0.0, 0.0, 0.0  # sum r' r^T + r r'^T
    for i in range(n):
        w = work[i]
        c = w[W_COS]
        s = w[W_SIN]
        phid = w[W_PHID]
        cc = c * c
        cs = c * s
        ss = s * s
        scc += cc
        scs += cs
        sss += ss
        pcs += phid * (2.0 * cs)
        pd += phid * (cc - ss)
        r0, r1, r2 = w[W_R], w[W_R + 1], w[W_R + 2]
        v0, v1, v2 = w[W_RP], w[W_RP + 1], w[W_RP + 2]
        r0s += r0
        r1s += r1
        r2s += r2
        v0s += v0
        v1s += v1
        v2s += v2
        o00 += r0 * r0
        o01 += r0 * r1
        o02 += r0 * r2
        o11 += r1 * r1
        o12 += r1 * r2
        o22 += r2 * r2
        q00 += 2.0 * v0 * r0
        q01 += v0 * r1 + r0 * v1
        q02 += v0 * r2 + r0 * v2
        q11 += 2.0 * v1 * r1
        q12 += v1 * r2 + r1 * v2
        q22 += 2.0 * v2 * r2
    mc[0] += m * r0s
    mc[1] += m * r1s
    mc[2] += m * r2s
    mc_prime[0] += m * v0s
    mc_prime[1] += m * v1s
    mc_prime[2] += m * v2s
    kxx = is1 * scc + is3 * sss
    kzz = is1 * sss + is3 * scc
    kxz = (is3 - is1) * scs
    kyy = n * is2
    d31 = is3 - is1
    pxx = d31 * pcs
    pxz = d31 * pd
    tr_o = o00 + o11 + o22
    tr_q = q00 + q11 + q22
    x = (x0, x1, x2)
    y = (y0, y1, y2)
    z = (z0, z1, z2)
    o = ((o00, o01, o02), (o01, o11, o12), (o02, o12, o22))
    q = ((q00, q01, q02), (q01, q11, q12), (q02, q12, q22))
    for a in range(3):
        for b in range(3):
            xz = x[a] * z[b] + z[a] * x[b]
            val = kxx * x[a] * x[b] + kzz * z[a] * z[b] + kxz * xz + kyy * y[a] * y[b]
            val += m * ((tr_o if a == b else 0.0) - o[a][b])
            inertia[a, b] += val
            valp = pxx * (x[a] * x[b] - z[a] * z[b]) + pxz * xz
            valp -= m * (q[a][b] - (tr_q if a == b else 0.0))
            inertia_prime[a, b] += valp
    return n * m


@jit(nrt=False)
def chain_contributions(p, theta, theta_dot, omega, g_B, work, A, Bm, Cm, D, v_tr, v_rot):
    """Passes 2 and 3 (after :func:`chain_kinematics`): add the chain's blocks to the hub
    system ``A, Bm, Cm, D, v_tr, v_rot`` and leave the rows of ``A_th``, ``B_th``, ``c_th``
    in ``work`` for :func:`chain_derivatives`."""
    n = int(p[C_N])
    m = p[C_MASS]
    is1, is2, is3 = p[C_INERTIA], p[C_INERTIA + 1], p[C_INERTIA + 2]
    d = p[C_D]
    kk = p[C_K]
    cc = p[C_C]
    rh0, rh1, rh2 = p[C_R_H], p[C_R_H + 1], p[C_R_H + 2]
    x0, x1, x2, y0, y1, y2, z0, z1, z2 = _hinge_frame(p)
    w0, w1, w2 = omega[0], omega[1], omega[2]
    wy = w0 * y0 + w1 * y1 + w2 * y2
    gx = g_B[0] * x0 + g_B[1] * x1 + g_B[2] * x2
    gz = g_B[0] * z0 + g_B[1] * z1 + g_B[2] * z2
    # in-plane centripetal accelerations (CoM relative to its hinge), root to tip
    for i in range(n):
        w = work[i]
        c = w[W_COS]
        s = w[W_SIN]
        o1 = c * (w0 * x0 + w1 * x1 + w2 * x2) - s * (w0 * z0 + w1 * z1 + w2 * z2)  # s1 . omega
        o3 = s * (w0 * x0 + w1 * x1 + w2 * x2) + c * (w0 * z0 + w1 * z1 + w2 * z2)  # s3 . omega
        o2 = wy + w[W_PHID]
        ww = o2 * o2 + o3 * o3
        w13 = o1 * o3
        w[W_WW] = ww
        w[W_W13] = w13
        # d (ww s1 - w13 s3) in (x_H, z_H): s1 = (c, -s), s3 = (s, c)
        w[W_ACC] = d * (ww * c - w13 * s)
        w[W_ACC + 1] = -d * (ww * s + w13 * c)
    # zeta_i: velocity-product acceleration of h_i relative to its parent's motion
    t0 = w1 * rh2 - w2 * rh1  # omega x r_H
    t1 = w2 * rh0 - w0 * rh2
    t2 = w0 * rh1 - w1 * rh0
    u0 = w1 * t2 - w2 * t1  # omega x (omega x r_H)
    u1 = w2 * t0 - w0 * t2
    u2 = w0 * t1 - w1 * t0
    work[0, W_ZETA] = 0.0
    work[0, W_ZETA + 1] = u0 * x0 + u1 * x1 + u2 * x2
    work[0, W_ZETA + 2] = u0 * z0 + u1 * z1 + u2 * z2
    for i in range(1, n):
        work[i, W_ZETA] = 0.0
        work[i, W_ZETA + 1] = 2.0 * work[i - 1, W_ACC]
        work[i, W_ZETA + 2] = 2.0 * work[i - 1, W_ACC + 1]
    # ---------------------------------------------------------------- pass 2: tip to root
    # carried: the child's articulated inertia and bias shifted to this hinge (in-plane)
    c00, c01, c02, c11, c12, c22 = 0.0, 0.0, 0.0, 0.0, 0.0, 0.0
    q0, q1, q2 = 0.0, 0.0, 0.0
    S0, S1, S2 = 0.0, 0.0, 0.0  # suffix sum of m r_i
    Y0, Y1, Y2 = 0.0, 0.0, 0.0  # suffix sum of m (|r|^2 y - (r.y) r)
    for i in range(n - 1, -1, -1):
        w = work[i]
        c = w[W_COS]
        s = w[W_SIN]
        rx = -d * c  # CoM offset from the hinge, (x_H, z_H)
        rz = d * s
        ax = w[W_ACC] - gx
        az = w[W_ACC + 1] - gz
        # articulated inertia at h_i: segment + carried child
        I00 = is2 + m * d * d + c00
        I01 = m * rz + c01
        I02 = -m * rx + c02
        I11 = m + c11
        I12 = c12
        I22 = m + c22
        p0 = m * (rz * ax - rx * az) + (is1 - is3) * w[W_W13] + q0
        p1 = m * ax + q1
        p2 = m * az + q2
        tau = -kk * theta[i] - cc * theta_dot[i]
        uu = tau - p0
        w[W_U] = I00
        w[W_U + 1] = I01
        w[W_U + 2] = I02
        iD = 1.0 / I00
        w[W_DINV] = iD
        w[W_UU] = uu
        # joint i eliminated: Ia = IA - U U^T / D (only the linear 2x2 block survives)
        k11 = I11 - I01 * I01 * iD
        k12 = I12 - I01 * I02 * iD
        k22 = I22 - I02 * I02 * iD
        zx = w[W_ZETA + 1]
        zz = w[W_ZETA + 2]
        pa1 = p1 + k11 * zx + k12 * zz + I01 * uu * iD
        pa2 = p2 + k12 * zx + k22 * zz + I02 * uu * iD
        if i > 0:
            # shift to the parent's hinge: l = h_i - h_{i-1} = -2 d s1_{i-1}, w = (l_z, -l_x)
            wa = 2.0 * d * work[i - 1, W_SIN]
            wb = 2.0 * d * work[i - 1, W_COS]
            kw1 = k11 * wa + k12 * wb
            kw2 = k12 * wa + k22 * wb
            c00 = wa * kw1 + wb * kw2
            c01 = kw1
            c02 = kw2
            c11 = k11
            c12 = k12
            c22 = k22
            q0 = tau + wa * pa1 + wb * pa2
            q1 = pa1
            q2 = pa2
        # coupling columns Q_i = y x (S - M_i h_i), R_i = Y + M_i/m I2 y - S x (y x h_i)
        r0, r1, r2 = w[W_R], w[W_R + 1], w[W_R + 2]
        S0 += m * r0
        S1 += m * r1
        S2 += m * r2
        rr = r0 * r0 + r1 * r1 + r2 * r2
        ry = r0 * y0 + r1 * y1 + r2 * y2
        Y0 += m * (rr * y0 - ry * r0)
        Y1 += m * (rr * y1 - ry * r1)
        Y2 += m * (rr * y2 - ry * r2)
        cnt = n - i
        Mi = cnt * m
        e0 = S0 - Mi * w[W_H]
        e1 = S1 - Mi * w[W_H + 1]
        e2 = S2 - Mi * w[W_H + 2]
        w[W_Q] = y1 * e2 - y2 * e1
        w[W_Q + 1] = y2 * e0 - y0 * e2
        w[W_Q + 2] = y0 * e1 - y1 * e0
        f0 = y1 * w[W_H + 2] - y2 * w[W_H + 1]  # y x h_i
        f1 = y2 * w[W_H] - y0 * w[W_H + 2]
        f2 = y0 * w[W_H + 1] - y1 * w[W_H]
        w[W_RC] = Y0 + cnt * is2 * y0 - (S1 * f2 - S2 * f1)
        w[W_RC + 1] = Y1 + cnt * is2 * y1 - (S2 * f0 - S0 * f2)
        w[W_RC + 2] = Y2 + cnt * is2 * y2 - (S0 * f1 - S1 * f0)
    # ---------------------------------------------------------------- pass 3: root to tip
    # X_i (before joint i) = Gam (E x) + g, with E x = (y.wdot, x.(rdd + wdot x r_H), z.(...))
    G00, G01, G02 = 1.0, 0.0, 0.0
    G10, G11, G12 = 0.0, 1.0, 0.0
    G20, G21, G22 = 0.0, 0.0, 1.0
    g0 = work[0, W_ZETA]
    g1 = work[0, W_ZETA + 1]
    g2 = work[0, W_ZETA + 2]
    hth0, hth1, hth2 = 0.0, 0.0, 0.0  # R theta_dot
    qx0, qx1, qx2, qy0, qy1, qy2, qz0, qz1, qz2 = 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0
    px0, px1, px2, py0, py1, py2, pz0, pz1, pz2 = 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0
    for i in range(n):
        w = work[i]
        U0, U1, U2 = w[W_U], w[W_U + 1], w[W_U + 2]
        iD = w[W_DINV]
        l0 = -(G00 * U0 + G10 * U1 + G20 * U2) * iD
        l1 = -(G01 * U0 + G11 * U1 + G21 * U2) * iD
        l2 = -(G02 * U0 + G12 * U1 + G22 * U2) * iD
        cth = (w[W_UU] - (U0 * g0 + U1 * g1 + U2 * g2)) * iD
        at0 = l1 * x0 + l2 * z0
        at1 = l1 * x1 + l2 * z1
        at2 = l1 * x2 + l2 * z2
        bt0 = l0 * y0 + (rh1 * at2 - rh2 * at1)
        bt1 = l0 * y1 + (rh2 * at0 - rh0 * at2)
        bt2 = l0 * y2 + (rh0 * at1 - rh1 * at0)
        w[W_ATH] = at0
        w[W_ATH + 1] = at1
        w[W_ATH + 2] = at2
        w[W_BTH] = bt0
        w[W_BTH + 1] = bt1
        w[W_BTH + 2] = bt2
        w[W_CTH] = cth
        # hub blocks: A = sum Q_i A_th_i^T with A_th_i = l1 x + l2 z, so A = qx x^T + qz z^T,
        # B = sum Q_i B_th_i^T = qy y^T - A r_H~ (B_th_i = l0 y + r_H x A_th_i); same for C, D with R
        Q0, Q1, Q2 = w[W_Q], w[W_Q + 1], w[W_Q + 2]
        R0, R1, R2 = w[W_RC], w[W_RC + 1], w[W_RC + 2]
        qx0 += l1 * Q0
        qx1 += l1 * Q1
        qx2 += l1 * Q2
        qz0 += l2 * Q0
        qz1 += l2 * Q1
        qz2 += l2 * Q2
        qy0 += l0 * Q0
        qy1 += l0 * Q1
        qy2 += l0 * Q2
        px0 += l1 * R0
        px1 += l1 * R1
        px2 += l1 * R2
        pz0 += l2 * R0
        pz1 += l2 * R1
        pz2 += l2 * R2
        py0 += l0 * R0
        py1 += l0 * R1
        py2 += l0 * R2
        k0, k1, k2 = w[W_KAP], w[W_KAP + 1], w[W_KAP + 2]
        r0, r1, r2 = w[W_R], w[W_R + 1], w[W_R + 2]
        v_tr[0] -= Q0 * cth + m * k0
        v_tr[1] -= Q1 * cth + m * k1
        v_tr[2] -= Q2 * cth + m * k2
        v_rot[0] -= R0 * cth + m * (r1 * k2 - r2 * k1)
        v_rot[1] -= R1 * cth + m * (r2 * k0 - r0 * k2)
        v_rot[2] -= R2 * cth + m * (r0 * k1 - r1 * k0)
        td = theta_dot[i]
        hth0 += R0 * td
        hth1 += R1 * td
        hth2 += R2 * td
        if i + 1 < n:
            # joint i done: row 0 gains lambda, g gains c_th; then shift by l = -2 d s1_i
            G00 += l0
            G01 += l1
            G02 += l2
            g0 += cth
            lz = 2.0 * d * w[W_SIN]
            lx = -2.0 * d * w[W_COS]
            G10 += lz * G00
            G11 += lz * G01
            G12 += lz * G02
            G20 -= lx * G00
            G21 -= lx * G01
            G22 -= lx * G02
            g1 += lz * g0 + work[i + 1, W_ZETA + 1]
            g2 += -lx * g0 + work[i + 1, W_ZETA + 2]
    v_rot[0] -= w1 * hth2 - w2 * hth1
    v_rot[1] -= w2 * hth0 - w0 * hth2
    v_rot[2] -= w0 * hth1 - w1 * hth0
    _add_blocks(A, Bm, qx0, qx1, qx2, qy0, qy1, qy2, qz0, qz1, qz2, x0, x1, x2, y0, y1, y2, z0, z1, z2, rh0, rh1, rh2)
    _add_blocks(Cm, D, px0, px1, px2, py0, py1, py2, pz0, pz1, pz2, x0, x1, x2, y0, y1, y2, z0, z1, z2, rh0, rh1, rh2)


@jit(inline="always")
def _add_blocks(X, Y, qx0, qx1, qx2, qy0, qy1, qy2, qz0, qz1, qz2, x0, x1, x2, y0, y1, y2, z0, z1, z2, rh0, rh1, rh2):
    """``X += qx x^T + qz z^T`` and ``Y += qy y^T - (qx x^T + qz z^T) r_H~``: row ``a`` of
    ``Y`` gains ``qy_a y + r_H x e_a`` with ``e_a`` row ``a`` of the ``X`` increment."""
    q = ((qx0, qz0, qy0), (qx1, qz1, qy1), (qx2, qz2, qy2))
    for a in range(3):
        qa_x, qa_z, qa_y = q[a]
        e0 = qa_x * x0 + qa_z * z0  # row a of qx x^T + qz z^T
        e1 = qa_x * x1 + qa_z * z1
        e2 = qa_x * x2 + qa_z * z2
        X[a, 0] += e0
        X[a, 1] += e1
        X[a, 2] += e2
        Y[a, 0] += qa_y * y0 - (e1 * rh2 - e2 * rh1)
        Y[a, 1] += qa_y * y1 - (e2 * rh0 - e0 * rh2)
        Y[a, 2] += qa_y * y2 - (e0 * rh1 - e1 * rh0)


@jit(nrt=False)
def chain_derivatives(p, theta_dot, work, rddot_B, omega_dot, theta_out, theta_dot_out):
    """Back-substitution: ``theta' = theta_dot``, ``theta_dot' = A_th rddot_B + B_th omega_dot + c_th``."""
    n = int(p[C_N])
    for i in range(n):
        w = work[i]
        theta_out[i] = theta_dot[i]
        theta_dot_out[i] = (
            w[W_ATH] * rddot_B[0]
            + w[W_ATH + 1] * rddot_B[1]
            + w[W_ATH + 2] * rddot_B[2]
            + w[W_BTH] * omega_dot[0]
            + w[W_BTH + 1] * omega_dot[1]
            + w[W_BTH + 2] * omega_dot[2]
            + w[W_CTH]
        )
