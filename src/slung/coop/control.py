"""Controllers of cooperative transport (docs/cooperative.md, "The controllers").

**Cooperative** (a cascade after Lee, Sreenath and Kumar, "Geometric control of cooperating
multiple quadrotor UAVs with a suspended payload", CDC 2013, and Lee, "Geometric control of
quadrotor UAVs transporting a cable-suspended rigid body", IEEE TCST 2018; simplified here: the
vehicles track the cable directions through their hook positions, not a separate q-loop):

1. payload loop: F_d = m_P (a_r + k_p e_x + k_d e_v + k_i int e_x + g e3) + D_P(v_P) (its drag
   fed forward); for a rigid payload flown by several vehicles also the moment
   M_d = J_P (-k_R e_R - k_W W) + W x J_P W (body), e_R = 1/2 (R_r^T R - R^T R_r)^v, R_r level
   at the reference yaw;
2. tension distribution: the cable forces on the payload mu_k (from its attachment point toward
   the hook) with sum_k mu_k = F_d and sum_k rho_k x mu_k = R_P M_d (rho_k = R_P s_k): the
   minimum-norm solution mu = B^T (B B^T)^-1 W plus the internal forces lambda N mu_nom, N the
   projector on B's null space and mu_nom the start's static forces (the chosen spread); lambda
   grows (x 1.5, at most 3 times) until every |mu_k| is above the floor;
3. each vehicle: its hook's target h_d = mean_k (a_k + L_k mu_k / |mu_k|) (a_k the attachment
   points as measured), the force F_i = m_i (a_r + k_pv (h_d - h) + k_dv (a_dot - h_dot) + g e3)
   + sum_k mu_k + k_t v (the cables' pull and the vehicle's drag fed forward), tilted at most
   tilt_max; thrust u = F_i . R e3, attitude R_d from b3 = F_i / |F_i| and the reference yaw,
   torque tau = -k_R e_R - k_w (w - R^T R_d w_d) + w x I w + k_r w + R_H x (R^T sum mu_k) (the
   cables' moment about the CG fed forward), w_d from the change of R_d over a sample.

**Decentralized** (the baseline): each vehicle flies the thesis FLC (section 4.1) with its share
of the payload in its mass (M = m + m_P / n) on the payload's reference offset by its start's
offset; nothing is shared between vehicles.

After a rotor loss is detected the failed vehicle lets go of its cable(s) and flies the thesis
fault-tolerant law (section 4.4) to a landing outside the formation; under the cooperative
controller the others' internal forces blend over ``regroup_time`` to the static forces of the
formation without it (computed at the start), which spaces them again around the payload.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from slung.coop.schema import CoopGains
from slung.layout import Layout
from slung.plant import layout as ix
from slung.plant.cable import hook_kinematics
from slung.plant.cooperative import (
    C_ATT,
    C_L,
    C_ON,
    C_VEH,
    PP_DRAG,
    PP_G,
    PP_J,
    PP_M,
    S_W,
    attachment_kinematics,
    cholesky_solve,
    payload_rotation,
)
from slung.trajectory.segments import REF_AX, REF_PSI, REF_VX, REF_X

__all__ = [
    "COOP_GAINS",
    "COOP_STATE",
    "NCC",
    "NCS",
    "NRD",
    "NW",
    "coop_gains_array",
    "cooperative_step",
    "distribute",
]

COOP_GAINS = Layout("cooperative controller", [
    ("kp", 1, "1/s^2"), ("kd", 1, "1/s"), ("ki", 1, "1/s^3"), ("imax", 1, "m s"), ("kR", 1, "1/s^2"),
    ("kW", 1, "1/s"), ("attitude", 1, "-"), ("kpv", 1, "1/s^2"), ("kdv", 1, "1/s"), ("wi", 1, "rad/s"),
    ("zi", 1, "-"), ("tilt", 1, "rad"), ("floor", 1, "N"), ("ts", 1, "s"), ("regroup", 1, "s"),
    ("delay", 1, "s"),
])  # fmt: skip
"""The cooperative controller's parameters (``CoopGains``, derived)."""
K_P, K_D, K_I, K_IMAX, K_R, K_W, K_ATT, K_PV, K_DV, K_WI, K_ZI, K_TILT, K_FLOOR, K_TS, K_REGROUP, K_DELAY = (
    COOP_GAINS.at(*COOP_GAINS.field_names)
)
NCC = COOP_GAINS.size

COOP_STATE = Layout("cooperative controller state", [
    ("integral", 3, "m s"), ("init", 1, "-"), ("t_detect", 1, "s"), ("lam", 1, "-"),
])  # fmt: skip
"""Its memory: the payload's position-error integral, whether the previous R_d are set, when a
rotor loss was detected (inf: none), the last internal-force scale."""
CS_INT, CS_INIT, CS_TDET, CS_LAM = COOP_STATE.at("integral", "init", "t_detect", "lam")
NCS = COOP_STATE.size
NRD = 9
NW = 112
"""Entries of the scratch of :func:`cooperative_step`."""
"""Per vehicle, the previous sample's R_d (row-major) in ``rd``."""


def coop_gains_array(g: CoopGains, control_period: float, attitude: bool, floor: float) -> np.ndarray:
    """The flat parameters of :func:`cooperative_step` from the gains."""
    c = np.zeros(NCC)
    w, z = g.payload_omega, g.payload_zeta
    c[K_P], c[K_D], c[K_I] = w * w, 2.0 * z * w, g.payload_ki
    c[K_IMAX] = 0.5 * w * w / g.payload_ki if g.payload_ki > 0 else 0.0  # the integral adds <= 0.5 m worth
    c[K_R], c[K_W] = g.attitude_omega**2, 2.0 * g.attitude_omega
    c[K_ATT] = 1.0 if attitude else 0.0
    c[K_PV], c[K_DV] = g.vehicle_omega**2, 2.0 * g.vehicle_zeta * g.vehicle_omega
    c[K_WI], c[K_ZI], c[K_TILT], c[K_FLOOR] = g.inner_omega, g.inner_zeta, g.tilt_max, floor
    c[K_TS], c[K_REGROUP], c[K_DELAY] = control_period, g.regroup_time, g.regroup_delay
    return c


@njit(cache=True, error_model="numpy", inline="always")
def _lever(
    C: np.ndarray, k: int, r11: float, r12: float, r13: float, r21: float, r22: float, r23: float, r31: float,
    r32: float, r33: float,
) -> tuple[float, float, float]:  # fmt: skip
    """rho_k = R_P s_k [m]: cable k's attachment point from the payload's centre, world axes."""
    sx, sy, sz = C[k, C_ATT], C[k, C_ATT + 1], C[k, C_ATT + 2]
    return r11 * sx + r12 * sy + r13 * sz, r21 * sx + r22 * sy + r23 * sz, r31 * sx + r32 * sy + r33 * sz


@njit(cache=True, error_model="numpy")
def distribute(
    Z: np.ndarray, ip: int, C: np.ndarray, F: np.ndarray, M: np.ndarray, attitude: bool, mu_nom: np.ndarray,
    floor: float, mu: np.ndarray, w: np.ndarray,
) -> float:  # fmt: skip
    """The cable forces mu (m, 3) [N] on the payload (from each attachment point toward its hook)
    that make the wrench (F, M) [N, N m world] (M only with ``attitude``), with the internal
    forces of mu_nom (m, 3, world) in the null space, scaled until every attached cable's force
    is at least ``floor`` [N]; returns the scale. w: scratch of 90."""
    m = C.shape[0]
    r = 6 if attitude else 3
    G = w[:36]
    y = w[36:42]
    b = w[42:48]
    yn = w[48:54]
    r11, r12, r13, r21, r22, r23, r31, r32, r33 = payload_rotation(Z, ip)
    for i in range(r * r):
        G[i] = 0.0
    sF0 = sF1 = sF2 = sM0 = sM1 = sM2 = 0.0
    for k in range(m):
        if C[k, C_ON] == 0.0:
            continue
        px, py, pz = _lever(C, k, r11, r12, r13, r21, r22, r23, r31, r32, r33)
        G[0] += 1.0
        G[r + 1] += 1.0
        G[2 * r + 2] += 1.0
        if attitude:  # B_k B_k^T = [[I, -hat(rho)], [hat(rho), |rho|^2 I - rho rho^T]]
            # row 0..2, col 3..5: hat(rho)^T = -hat(rho)
            G[0 * r + 4] += pz
            G[0 * r + 5] -= py
            G[1 * r + 3] -= pz
            G[1 * r + 5] += px
            G[2 * r + 3] += py
            G[2 * r + 4] -= px
            G[4 * r + 0] += pz
            G[5 * r + 0] -= py
            G[3 * r + 1] -= pz
            G[5 * r + 1] += px
            G[3 * r + 2] += py
            G[4 * r + 2] -= px
            rr = px * px + py * py + pz * pz
            G[3 * r + 3] += rr - px * px
            G[4 * r + 4] += rr - py * py
            G[5 * r + 5] += rr - pz * pz
            G[3 * r + 4] -= px * py
            G[4 * r + 3] -= px * py
            G[3 * r + 5] -= px * pz
            G[5 * r + 3] -= px * pz
            G[4 * r + 5] -= py * pz
            G[5 * r + 4] -= py * pz
        nx, ny, nz = mu_nom[k, 0], mu_nom[k, 1], mu_nom[k, 2]
        sF0 += nx
        sF1 += ny
        sF2 += nz
        sM0 += py * nz - pz * ny
        sM1 += pz * nx - px * nz
        sM2 += px * ny - py * nx
    if G[0] == 0.0:  # no cable attached
        for k in range(m):
            mu[k, 0] = mu[k, 1] = mu[k, 2] = 0.0
        return 0.0
    # the minimum-norm part and the projection of mu_nom onto B's range, both through G^-1
    b[0], b[1], b[2] = F[0], F[1], F[2]
    if attitude:
        b[3], b[4], b[5] = M[0], M[1], M[2]
    Gc = w[54:90] if r == 6 else w[54:63]
    for i in range(r * r):
        Gc[i] = G[i]
    cholesky_solve(Gc, b, y, r)
    b[0], b[1], b[2] = sF0, sF1, sF2
    if attitude:
        b[3], b[4], b[5] = sM0, sM1, sM2
    for i in range(r * r):
        Gc[i] = G[i]
    cholesky_solve(Gc, b, yn, r)
    lam = 1.0
    for _ in range(4):
        least = math.inf
        for k in range(m):
            if C[k, C_ON] == 0.0:
                mu[k, 0] = mu[k, 1] = mu[k, 2] = 0.0
                continue
            px, py, pz = _lever(C, k, r11, r12, r13, r21, r22, r23, r31, r32, r33)
            # B_k^T y = y_F + y_M x rho
            m0, m1, m2 = y[0], y[1], y[2]
            q0, q1, q2 = yn[0], yn[1], yn[2]
            if attitude:
                m0 += y[4] * pz - y[5] * py
                m1 += y[5] * px - y[3] * pz
                m2 += y[3] * py - y[4] * px
                q0 += yn[4] * pz - yn[5] * py
                q1 += yn[5] * px - yn[3] * pz
                q2 += yn[3] * py - yn[4] * px
            mu[k, 0] = m0 + lam * (mu_nom[k, 0] - q0)
            mu[k, 1] = m1 + lam * (mu_nom[k, 1] - q1)
            mu[k, 2] = m2 + lam * (mu_nom[k, 2] - q2)
            least = min(least, math.sqrt(mu[k, 0] ** 2 + mu[k, 1] ** 2 + mu[k, 2] ** 2))
        if least >= floor:
            break
        lam *= 1.5
    return lam


@njit(cache=True, error_model="numpy")
def cooperative_step(
    t: float, Z: np.ndarray, ref: np.ndarray, P: np.ndarray, C: np.ndarray, pn: np.ndarray,
    cc: np.ndarray, MU: np.ndarray, cs: np.ndarray, rd: np.ndarray, skip: int, cmd: np.ndarray,
    mu: np.ndarray, mu_nom: np.ndarray, w: np.ndarray,
) -> None:  # fmt: skip
    """One sample of the cooperative controller: cmd (n, 4) = (u, tau) for every vehicle but
    ``skip`` (the failed one after detection, or -1). pn: the payload's nominal parameters
    (``PAYLOAD``); MU (2, m, 3): the static cable forces with every vehicle and without the failed
    one (payload body axes for a rigid payload flown with its attitude, else world); rd (n, 9)
    the previous R_d; mu, mu_nom (m, 3) and w (NW) scratch."""
    n = P.shape[0]
    m = C.shape[0]
    ip = n * ix.NX
    ts = cc[K_TS]
    attitude = cc[K_ATT] != 0.0
    m_P = pn[PP_M]
    g = pn[PP_G]
    vx, vy, vz = Z[ip + 3], Z[ip + 4], Z[ip + 5]
    ex, ey, ez = ref[REF_X] - Z[ip], ref[REF_X + 1] - Z[ip + 1], ref[REF_X + 2] - Z[ip + 2]
    evx, evy, evz = ref[REF_VX] - vx, ref[REF_VX + 1] - vy, ref[REF_VX + 2] - vz
    if cc[K_I] != 0.0:
        lim = cc[K_IMAX]
        cs[CS_INT] = max(-lim, min(lim, cs[CS_INT] + ts * ex))
        cs[CS_INT + 1] = max(-lim, min(lim, cs[CS_INT + 1] + ts * ey))
        cs[CS_INT + 2] = max(-lim, min(lim, cs[CS_INT + 2] + ts * ez))
    sp = math.sqrt(vx * vx + vy * vy + vz * vz)
    kd = pn[PP_DRAG]
    F = w[96:99]
    M = w[99:102]
    F[0] = m_P * (ref[REF_AX] + cc[K_P] * ex + cc[K_D] * evx + cc[K_I] * cs[CS_INT]) + kd * sp * vx
    F[1] = m_P * (ref[REF_AX + 1] + cc[K_P] * ey + cc[K_D] * evy + cc[K_I] * cs[CS_INT + 1]) + kd * sp * vy
    F[2] = (
        m_P * (ref[REF_AX + 2] + cc[K_P] * ez + cc[K_D] * evz + cc[K_I] * cs[CS_INT + 2] + g) + kd * sp * vz
    )
    r11, r12, r13, r21, r22, r23, r31, r32, r33 = payload_rotation(Z, ip)
    M[0] = M[1] = M[2] = 0.0
    if attitude:
        cp, sp_ = math.cos(ref[REF_PSI]), math.sin(ref[REF_PSI])
        # R_r^T R - R^T R_r with R_r = Rz(psi); its vee / 2
        a12, a13 = cp * r12 + sp_ * r22, cp * r13 + sp_ * r23
        a21, a23 = -sp_ * r11 + cp * r21, -sp_ * r13 + cp * r23
        a31, a32 = r31, r32
        eR0 = 0.5 * (a32 - a23)
        eR1 = 0.5 * (a13 - a31)
        eR2 = 0.5 * (a21 - a12)
        Jx, Jy, Jz = pn[PP_J], pn[PP_J + 1], pn[PP_J + 2]
        W0, W1, W2 = Z[ip + S_W], Z[ip + S_W + 1], Z[ip + S_W + 2]
        mb0 = Jx * (-cc[K_R] * eR0 - cc[K_W] * W0) + (W1 * Jz * W2 - W2 * Jy * W1)
        mb1 = Jy * (-cc[K_R] * eR1 - cc[K_W] * W1) + (W2 * Jx * W0 - W0 * Jz * W2)
        mb2 = Jz * (-cc[K_R] * eR2 - cc[K_W] * W2) + (W0 * Jy * W1 - W1 * Jx * W0)
        M[0] = r11 * mb0 + r12 * mb1 + r13 * mb2
        M[1] = r21 * mb0 + r22 * mb1 + r23 * mb2
        M[2] = r31 * mb0 + r32 * mb1 + r33 * mb2
    beta = 0.0
    if t >= cs[CS_TDET]:
        beta = min(1.0, max(0.0, (t - cs[CS_TDET] - cc[K_DELAY]) / cc[K_REGROUP]))
    for k in range(m):
        for j in range(3):
            v = (1.0 - beta) * MU[0, k, j] + beta * MU[1, k, j]
            w[102 + j] = v
        if attitude:
            mu_nom[k, 0] = r11 * w[102] + r12 * w[103] + r13 * w[104]
            mu_nom[k, 1] = r21 * w[102] + r22 * w[103] + r23 * w[104]
            mu_nom[k, 2] = r31 * w[102] + r32 * w[103] + r33 * w[104]
        else:
            mu_nom[k, 0], mu_nom[k, 1], mu_nom[k, 2] = w[102], w[103], w[104]
    cs[CS_LAM] = distribute(Z, ip, C, F, M, attitude, mu_nom, cc[K_FLOOR], mu, w)
    first = cs[CS_INIT] == 0.0
    cs[CS_INIT] = 1.0
    for i in range(n):
        if i == skip:
            continue
        x = Z[i * ix.NX : (i + 1) * ix.NX]
        p = P[i]
        hx, hy, hz, hvx, hvy, hvz, R11, R12, R13, R21, R22, R23, R31, R32, R33 = hook_kinematics(x, p)
        tx = ty = tz = tvx = tvy = tvz = 0.0
        fcx = fcy = fcz = 0.0
        cnt = 0
        for k in range(m):
            if C[k, C_ON] == 0.0 or int(C[k, C_VEH]) != i:
                continue
            ax, ay, az, avx, avy, avz = attachment_kinematics(Z, ip, C, k)
            nm = math.sqrt(mu[k, 0] ** 2 + mu[k, 1] ** 2 + mu[k, 2] ** 2)
            L = C[k, C_L]
            tx += ax + L * mu[k, 0] / nm
            ty += ay + L * mu[k, 1] / nm
            tz += az + L * mu[k, 2] / nm
            tvx += avx
            tvy += avy
            tvz += avz
            fcx += mu[k, 0]
            fcy += mu[k, 1]
            fcz += mu[k, 2]
            cnt += 1
        mi = p[ix.P_M]
        Ax, Ay, Az = ref[REF_AX], ref[REF_AX + 1], ref[REF_AX + 2] + g
        if cnt > 0:
            tx, ty, tz, tvx, tvy, tvz = tx / cnt, ty / cnt, tz / cnt, tvx / cnt, tvy / cnt, tvz / cnt
            Ax += cc[K_PV] * (tx - hx) + cc[K_DV] * (tvx - hvx)
            Ay += cc[K_PV] * (ty - hy) + cc[K_DV] * (tvy - hvy)
            Az += cc[K_PV] * (tz - hz) + cc[K_DV] * (tvz - hvz)
        kt = p[ix.P_KT]
        Fx = mi * Ax + fcx + kt * x[ix.VX]
        Fy = mi * Ay + fcy + kt * x[ix.VY]
        Fz = max(mi * Az + fcz + kt * x[ix.VZ], 0.1 * mi * g)
        fh = math.sqrt(Fx * Fx + Fy * Fy)
        tmax = math.tan(cc[K_TILT])
        if fh > tmax * Fz:
            Fx *= tmax * Fz / fh
            Fy *= tmax * Fz / fh
        fn = math.sqrt(Fx * Fx + Fy * Fy + Fz * Fz)
        b3x, b3y, b3z = Fx / fn, Fy / fn, Fz / fn
        cpsi, spsi = math.cos(ref[REF_PSI]), math.sin(ref[REF_PSI])
        b2x, b2y, b2z = b3y * 0.0 - b3z * spsi, b3z * cpsi - b3x * 0.0, b3x * spsi - b3y * cpsi
        nb = math.sqrt(b2x * b2x + b2y * b2y + b2z * b2z)
        b2x, b2y, b2z = b2x / nb, b2y / nb, b2z / nb
        b1x, b1y, b1z = b2y * b3z - b2z * b3y, b2z * b3x - b2x * b3z, b2x * b3y - b2y * b3x
        # R_d = [b1 b2 b3] (columns); e_R = 1/2 (R_d^T R - R^T R_d)^v
        q11 = b1x * R11 + b1y * R21 + b1z * R31
        q12 = b1x * R12 + b1y * R22 + b1z * R32
        q13 = b1x * R13 + b1y * R23 + b1z * R33
        q21 = b2x * R11 + b2y * R21 + b2z * R31
        q23 = b2x * R13 + b2y * R23 + b2z * R33
        q31 = b3x * R11 + b3y * R21 + b3z * R31
        q32 = b3x * R12 + b3y * R22 + b3z * R32
        eR0 = 0.5 * (q32 - q23)
        eR1 = 0.5 * (q13 - q31)
        eR2 = 0.5 * (q21 - q12)
        # w_d: the change of R_d over the sample, (R_d,prev^T R_d - its transpose)^v / (2 ts)
        r_ = rd[i]
        wd0 = wd1 = wd2 = 0.0
        if not first:
            s12 = r_[0] * b2x + r_[3] * b2y + r_[6] * b2z  # (R_prev^T R_d)_12 = prev col1 . b2
            s21 = r_[1] * b1x + r_[4] * b1y + r_[7] * b1z
            s13 = r_[0] * b3x + r_[3] * b3y + r_[6] * b3z
            s31 = r_[2] * b1x + r_[5] * b1y + r_[8] * b1z
            s23 = r_[1] * b3x + r_[4] * b3y + r_[7] * b3z
            s32 = r_[2] * b2x + r_[5] * b2y + r_[8] * b2z
            wd0 = 0.5 * (s32 - s23) / ts
            wd1 = 0.5 * (s13 - s31) / ts
            wd2 = 0.5 * (s21 - s12) / ts
        r_[0], r_[1], r_[2] = b1x, b2x, b3x
        r_[3], r_[4], r_[5] = b1y, b2y, b3y
        r_[6], r_[7], r_[8] = b1z, b2z, b3z
        # R^T R_d w_d
        q22 = b2x * R12 + b2y * R22 + b2z * R32
        q33 = b3x * R13 + b3y * R23 + b3z * R33
        wr0 = q11 * wd0 + q21 * wd1 + q31 * wd2
        wr1 = q12 * wd0 + q22 * wd1 + q32 * wd2
        wr2 = q13 * wd0 + q23 * wd1 + q33 * wd2
        wp, wq, wr = x[ix.P], x[ix.Q], x[ix.R]
        Ix, Iy, Iz = p[ix.P_IXX], p[ix.P_IYY], p[ix.P_IZZ]
        wi, zi = cc[K_WI], cc[K_ZI]
        # the cables' pull -sum mu at the hook: its moment about the CG, body axes, fed forward
        fbx = R11 * fcx + R21 * fcy + R31 * fcz
        fby = R12 * fcx + R22 * fcy + R32 * fcz
        fbz = R13 * fcx + R23 * fcy + R33 * fcz
        Hx, Hy, Hz = p[ix.P_HX], p[ix.P_HY], p[ix.P_HZ]
        kr = p[ix.P_KR]
        cmd[i, 0] = Fx * R13 + Fy * R23 + Fz * R33
        cmd[i, 1] = Ix * (-wi * wi * eR0 - 2 * zi * wi * (wp - wr0)) + (Iz - Iy) * wq * wr + kr * wp
        cmd[i, 1] += Hy * fbz - Hz * fby
        cmd[i, 2] = Iy * (-wi * wi * eR1 - 2 * zi * wi * (wq - wr1)) + (Ix - Iz) * wp * wr + kr * wq
        cmd[i, 2] += Hz * fbx - Hx * fbz
        cmd[i, 3] = Iz * (-wi * wi * eR2 - 2 * zi * wi * (wr - wr2)) + (Iy - Ix) * wp * wq + kr * wr
        cmd[i, 3] += Hx * fby - Hy * fbx
