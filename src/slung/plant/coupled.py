"""The coupled 8-DOF quadrotor + slung-load model (physics.md section B.3, Kane form).

Quadrotor: thesis eqs 3.12-3.23 (Euler kinematics, Euler's equations, translational
dynamics), with body-rate drag -k_r w (U2) and the gyroscopic rotor torque -w x (h e3)
with h = I_r sum s_i Omega_i (U5). Load: a point mass on a massless rigid cable from the hook
at R_H (body axes), described by *inertial* load angles (L5), with quadratic drag
D_L = -1/2 rho S_L |v_L| v_L (L2, sign corrected). Instead of the thesis's Newton-Euler
load force with its algebraic loop (3.26-3.32, L4), all eight accelerations are solved
together from

    M_nu nu_dot = f,   nu = (v, w, alpha_dot),
    M_nu = blockdiag(m I3, I, 0_2) + m_L A^T A,
    f    = [u R e3 - m g e3 - k_t v ; tau_B - w x I w ; 0_2] + A^T (-m_L g e3 + D_L - m_L a0),

with the load acceleration a_L = A nu_dot + a0, A = [I3, -R S(R_H), L N]. The translational
block of M_nu is (m + m_L) I3, so it is eliminated exactly (Schur complement) and a 5x5 SPD
system is solved by Cholesky. Everything is scalar code over flat float64 arrays.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from slung.plant import layout as ix
from slung.plant.rotors import net_rotor_momentum

__all__ = ["deriv", "deriv_h", "load_force_into", "load_kinematics"]


@njit(cache=True)
def _cholesky_solve5(a: np.ndarray, b: np.ndarray) -> None:
    """Solve a y = b in place for a 5x5 SPD matrix stored row-major in a[0:25]; y -> b."""
    n = 5
    for j in range(n):
        s = a[j * n + j]
        for k in range(j):
            s -= a[j * n + k] * a[j * n + k]
        d = math.sqrt(s)
        a[j * n + j] = d
        for i in range(j + 1, n):
            s = a[i * n + j]
            for k in range(j):
                s -= a[i * n + k] * a[j * n + k]
            a[i * n + j] = s / d
    for i in range(n):
        s = b[i]
        for k in range(i):
            s -= a[i * n + k] * b[k]
        b[i] = s / a[i * n + i]
    for i in range(n - 1, -1, -1):
        s = b[i]
        for k in range(i + 1, n):
            s -= a[k * n + i] * b[k]
        b[i] = s / a[i * n + i]


@njit(cache=True)
def deriv(t: float, x: np.ndarray, u: np.ndarray, p: np.ndarray, out: np.ndarray, w: np.ndarray) -> None:
    """State derivative of the coupled model: out[:] = f(t, x, u).

    x: 16 states (layout.STATE_NAMES), u: (u [N], tau_p, tau_q, tau_r [N m]),
    p: plant parameter array (layout.P_*), w: scratch array of layout.NWORK floats.
    With the load detached (p[P_LOAD] == 0) the load angles are frozen.
    """
    deriv_h(x, u, net_rotor_momentum(p, u[0], u[1], u[2], u[3]), p, out, w)


@njit(cache=True)
def deriv_h(
    x: np.ndarray, u: np.ndarray, h_rot: float, p: np.ndarray, out: np.ndarray, w: np.ndarray
) -> None:
    """:func:`deriv` with the net rotor momentum h_rot [kg m^2/s] given (constant over a step)."""
    m = p[ix.P_M]
    Ixx = p[ix.P_IXX]
    Iyy = p[ix.P_IYY]
    Izz = p[ix.P_IZZ]
    g = p[ix.P_G]
    k_t = p[ix.P_KT]
    k_r = p[ix.P_KR]
    attached = p[ix.P_LOAD] != 0.0
    m_L = p[ix.P_ML] if attached else 0.0
    L = p[ix.P_L]
    hx = p[ix.P_HX]
    hy = p[ix.P_HY]
    hz = p[ix.P_HZ]

    phi = x[ix.PHI]
    theta = x[ix.THETA]
    psi = x[ix.PSI]
    a = x[ix.PHIL]
    bb = x[ix.THETAL]
    vx = x[ix.VX]
    vy = x[ix.VY]
    vz = x[ix.VZ]
    wp = x[ix.P]
    wq = x[ix.Q]
    wr = x[ix.R]
    ad = x[ix.DPHIL]
    bd = x[ix.DTHETAL]

    cph = math.cos(phi)
    sph = math.sin(phi)
    cth = math.cos(theta)
    sth = math.sin(theta)
    cps = math.cos(psi)
    sps = math.sin(psi)

    # R = Rz(psi) Ry(theta) Rx(phi), body -> inertial (physics.md section 0)
    r11 = cps * cth
    r12 = cps * sth * sph - sps * cph
    r13 = cps * sth * cph + sps * sph
    r21 = sps * cth
    r22 = sps * sth * sph + cps * cph
    r23 = sps * sth * cph - cps * sph
    r31 = -sth
    r32 = cth * sph
    r33 = cth * cph

    # kinematics: eqs 3.18-3.20 and 3.12-3.14
    out[ix.X] = vx
    out[ix.Y] = vy
    out[ix.Z] = vz
    tth = sth / cth
    out[ix.PHI] = wp + wq * sph * tth + wr * cph * tth
    out[ix.THETA] = wq * cph - wr * sph
    out[ix.PSI] = (wq * sph + wr * cph) / cth
    out[ix.PHIL] = ad if attached else 0.0
    out[ix.THETAL] = bd if attached else 0.0

    # body torque: inputs, rotational drag on body rates (U2), gyroscopic torque (U5)
    fw0 = u[1] - k_r * wp - wq * h_rot - (Izz - Iyy) * wq * wr  # eq. 3.15 (gyro sign per U5)
    fw1 = u[2] - k_r * wq + wp * h_rot - (Ixx - Izz) * wp * wr  # eq. 3.16
    fw2 = u[3] - k_r * wr - (Iyy - Ixx) * wp * wq  # eq. 3.17

    # translational force without the load: u R e3 - m g e3 - k_t v (eqs 3.21-3.23)
    fv0 = u[0] * r13 - k_t * vx
    fv1 = u[0] * r23 - k_t * vy
    fv2 = u[0] * r33 - k_t * vz - m * g

    ca = math.cos(a)
    sa = math.sin(a)
    cb = math.cos(bb)
    sb = math.sin(bb)
    # cable tangents N = dn/dalpha (columns Na, Nb), B.1
    na0 = ca * cb
    na1 = 0.0
    na2 = sa * cb
    nb0 = -sa * sb
    nb1 = cb
    nb2 = ca * sb

    # Q = -R S(R_H): columns R (e_j x R_H)
    q00 = r12 * (-hz) + r13 * hy
    q10 = r22 * (-hz) + r23 * hy
    q20 = r32 * (-hz) + r33 * hy
    q01 = r11 * hz + r13 * (-hx)
    q11 = r21 * hz + r23 * (-hx)
    q21 = r31 * hz + r33 * (-hx)
    q02 = r11 * (-hy) + r12 * hx
    q12 = r21 * (-hy) + r22 * hx
    q22 = r31 * (-hy) + r32 * hx

    # a0 = R (w x (w x R_H)) + L n_qq
    c0 = wq * hz - wr * hy
    c1 = wr * hx - wp * hz
    c2 = wp * hy - wq * hx
    e0 = wq * c2 - wr * c1
    e1 = wr * c0 - wp * c2
    e2 = wp * c1 - wq * c0
    a0x = r11 * e0 + r12 * e1 + r13 * e2 + L * (-sa * cb * (ad * ad + bd * bd) - 2.0 * ca * sb * ad * bd)
    a0y = r21 * e0 + r22 * e1 + r23 * e2 + L * (-sb * bd * bd)
    a0z = r31 * e0 + r32 * e1 + r33 * e2 + L * (ca * cb * (ad * ad + bd * bd) - 2.0 * sa * sb * ad * bd)

    # load velocity v_L = v + R (w x R_H) + L N alpha_dot, and its drag (L2)
    fex = 0.0
    fey = 0.0
    fez = 0.0
    if attached:
        vlx = vx + r11 * c0 + r12 * c1 + r13 * c2 + L * (na0 * ad + nb0 * bd)
        vly = vy + r21 * c0 + r22 * c1 + r23 * c2 + L * (na1 * ad + nb1 * bd)
        vlz = vz + r31 * c0 + r32 * c1 + r33 * c2 + L * (na2 * ad + nb2 * bd)
        if p[ix.P_DRAG] != 0.0:
            kd = -0.5 * p[ix.P_RHO] * p[ix.P_SL] * math.sqrt(vlx * vlx + vly * vly + vlz * vlz)
            fex = kd * vlx
            fey = kd * vly
            fez = kd * vlz
        # Fe = -m_L g e3 + D_L - m_L a0
        fex -= m_L * a0x
        fey -= m_L * a0y
        fez -= m_L * (a0z + g)

    # f = [f_v ; f_w ; f_a] + A^T Fe, A = [I3, Q, L Na, L Nb]
    fv0 += fex
    fv1 += fey
    fv2 += fez
    b = w[25:30]
    b[0] = fw0 + q00 * fex + q10 * fey + q20 * fez
    b[1] = fw1 + q01 * fex + q11 * fey + q21 * fez
    b[2] = fw2 + q02 * fex + q12 * fey + q22 * fez
    b[3] = L * (na0 * fex + na1 * fey + na2 * fez)
    b[4] = L * (nb0 * fex + nb1 * fey + nb2 * fez)

    # K = m_L [Q, L Na, L Nb] (3x5): coupling of the translational block to the rest
    k = w[30:45]
    k[0] = m_L * q00
    k[1] = m_L * q01
    k[2] = m_L * q02
    k[3] = m_L * L * na0
    k[4] = m_L * L * nb0
    k[5] = m_L * q10
    k[6] = m_L * q11
    k[7] = m_L * q12
    k[8] = m_L * L * na1
    k[9] = m_L * L * nb1
    k[10] = m_L * q20
    k[11] = m_L * q21
    k[12] = m_L * q22
    k[13] = m_L * L * na2
    k[14] = m_L * L * nb2

    # M_rr = blockdiag(I + m_L S^T S, m_L L^2 N^T N) + m_L Q^T L N terms (rows: w, alpha)
    mr = w[0:25]
    h2 = hx * hx + hy * hy + hz * hz
    mr[0] = Ixx + m_L * (h2 - hx * hx)
    mr[1] = -m_L * hx * hy
    mr[2] = -m_L * hx * hz
    mr[6] = Iyy + m_L * (h2 - hy * hy)
    mr[7] = -m_L * hy * hz
    mr[12] = Izz + m_L * (h2 - hz * hz)
    if attached:
        mr[3] = m_L * L * (q00 * na0 + q10 * na1 + q20 * na2)
        mr[4] = m_L * L * (q00 * nb0 + q10 * nb1 + q20 * nb2)
        mr[8] = m_L * L * (q01 * na0 + q11 * na1 + q21 * na2)
        mr[9] = m_L * L * (q01 * nb0 + q11 * nb1 + q21 * nb2)
        mr[13] = m_L * L * (q02 * na0 + q12 * na1 + q22 * na2)
        mr[14] = m_L * L * (q02 * nb0 + q12 * nb1 + q22 * nb2)
        mr[18] = m_L * L * L * cb * cb
        mr[19] = 0.0
        mr[24] = m_L * L * L
    else:  # detached: alpha rows become alpha_dd = 0
        mr[3] = 0.0
        mr[4] = 0.0
        mr[8] = 0.0
        mr[9] = 0.0
        mr[13] = 0.0
        mr[14] = 0.0
        mr[18] = 1.0
        mr[19] = 0.0
        mr[24] = 1.0
        b[3] = 0.0
        b[4] = 0.0

    # Schur complement of the translational block (m + m_L) I3
    inv_mt = 1.0 / (m + m_L)
    for i in range(5):
        b[i] -= inv_mt * (k[i] * fv0 + k[5 + i] * fv1 + k[10 + i] * fv2)
        for j in range(i, 5):
            mr[5 * i + j] -= inv_mt * (k[i] * k[j] + k[5 + i] * k[5 + j] + k[10 + i] * k[10 + j])
            mr[5 * j + i] = mr[5 * i + j]
    _cholesky_solve5(mr, b)

    # v_dot = (f_v - K y) / (m + m_L)
    s0 = fv0
    s1 = fv1
    s2 = fv2
    for j in range(5):
        s0 -= k[j] * b[j]
        s1 -= k[5 + j] * b[j]
        s2 -= k[10 + j] * b[j]
    out[ix.VX] = s0 * inv_mt
    out[ix.VY] = s1 * inv_mt
    out[ix.VZ] = s2 * inv_mt
    out[ix.P] = b[0]
    out[ix.Q] = b[1]
    out[ix.R] = b[2]
    out[ix.DPHIL] = b[3]
    out[ix.DTHETAL] = b[4]


@njit(cache=True)
def load_kinematics(x: np.ndarray, p: np.ndarray, out: np.ndarray) -> None:
    """Load position r_L [m] and velocity v_L [m/s] in inertial axes: out[0:3], out[3:6].

    r_L = xi + R R_H + L n(alpha), v_L = v + R (w x R_H) + L N alpha_dot (B.1).
    """
    phi = x[ix.PHI]
    theta = x[ix.THETA]
    psi = x[ix.PSI]
    cph = math.cos(phi)
    sph = math.sin(phi)
    cth = math.cos(theta)
    sth = math.sin(theta)
    cps = math.cos(psi)
    sps = math.sin(psi)
    r11 = cps * cth
    r12 = cps * sth * sph - sps * cph
    r13 = cps * sth * cph + sps * sph
    r21 = sps * cth
    r22 = sps * sth * sph + cps * cph
    r23 = sps * sth * cph - cps * sph
    r31 = -sth
    r32 = cth * sph
    r33 = cth * cph
    hx = p[ix.P_HX]
    hy = p[ix.P_HY]
    hz = p[ix.P_HZ]
    L = p[ix.P_L]
    a = x[ix.PHIL]
    bb = x[ix.THETAL]
    ad = x[ix.DPHIL]
    bd = x[ix.DTHETAL]
    ca = math.cos(a)
    sa = math.sin(a)
    cb = math.cos(bb)
    sb = math.sin(bb)
    out[0] = x[ix.X] + r11 * hx + r12 * hy + r13 * hz + L * sa * cb
    out[1] = x[ix.Y] + r21 * hx + r22 * hy + r23 * hz + L * sb
    out[2] = x[ix.Z] + r31 * hx + r32 * hy + r33 * hz - L * ca * cb
    wp = x[ix.P]
    wq = x[ix.Q]
    wr = x[ix.R]
    c0 = wq * hz - wr * hy
    c1 = wr * hx - wp * hz
    c2 = wp * hy - wq * hx
    out[3] = x[ix.VX] + r11 * c0 + r12 * c1 + r13 * c2 + L * (ca * cb * ad - sa * sb * bd)
    out[4] = x[ix.VY] + r21 * c0 + r22 * c1 + r23 * c2 + L * (cb * bd)
    out[5] = x[ix.VZ] + r31 * c0 + r32 * c1 + r33 * c2 + L * (sa * cb * ad + ca * sb * bd)


@njit(cache=True)
def load_force_into(
    x: np.ndarray, u: np.ndarray, p: np.ndarray, xdot: np.ndarray, w: np.ndarray, out: np.ndarray
) -> None:
    """Force of the load on the vehicle, inertial axes [N] (the thesis's R F_VL, eq. 3.31).

    F = D_L - m_L (a_L + g e3): the cable tension on the hook. The load acceleration comes
    from the simultaneous solve (L4), so ``xdot`` and scratch ``w`` are filled as a side effect.
    Zero when the load is detached.
    """
    deriv(0.0, x, u, p, xdot, w)
    if p[ix.P_LOAD] == 0.0:
        out[0] = 0.0
        out[1] = 0.0
        out[2] = 0.0
        return
    # a_L = A nu_dot + a0 = v_dot + R (w_dot x R_H + w x (w x R_H)) + L (N alpha_dd + n_qq)
    phi = x[ix.PHI]
    theta = x[ix.THETA]
    psi = x[ix.PSI]
    cph = math.cos(phi)
    sph = math.sin(phi)
    cth = math.cos(theta)
    sth = math.sin(theta)
    cps = math.cos(psi)
    sps = math.sin(psi)
    r11 = cps * cth
    r12 = cps * sth * sph - sps * cph
    r13 = cps * sth * cph + sps * sph
    r21 = sps * cth
    r22 = sps * sth * sph + cps * cph
    r23 = sps * sth * cph - cps * sph
    r31 = -sth
    r32 = cth * sph
    r33 = cth * cph
    hx = p[ix.P_HX]
    hy = p[ix.P_HY]
    hz = p[ix.P_HZ]
    L = p[ix.P_L]
    m_L = p[ix.P_ML]
    wp = x[ix.P]
    wq = x[ix.Q]
    wr = x[ix.R]
    dp = xdot[ix.P]
    dq = xdot[ix.Q]
    dr = xdot[ix.R]
    a = x[ix.PHIL]
    bb = x[ix.THETAL]
    ad = x[ix.DPHIL]
    bd = x[ix.DTHETAL]
    add = xdot[ix.DPHIL]
    bdd = xdot[ix.DTHETAL]
    ca = math.cos(a)
    sa = math.sin(a)
    cb = math.cos(bb)
    sb = math.sin(bb)
    c0 = wq * hz - wr * hy
    c1 = wr * hx - wp * hz
    c2 = wp * hy - wq * hx
    # body-axis acceleration of the hook relative to the CG: w_dot x R_H + w x (w x R_H)
    e0 = dq * hz - dr * hy + wq * c2 - wr * c1
    e1 = dr * hx - dp * hz + wr * c0 - wp * c2
    e2 = dp * hy - dq * hx + wp * c1 - wq * c0
    s2 = ad * ad + bd * bd
    alx = xdot[ix.VX] + r11 * e0 + r12 * e1 + r13 * e2
    alx += L * (ca * cb * add - sa * sb * bdd - sa * cb * s2 - 2.0 * ca * sb * ad * bd)
    aly = xdot[ix.VY] + r21 * e0 + r22 * e1 + r23 * e2 + L * (cb * bdd - sb * bd * bd)
    alz = xdot[ix.VZ] + r31 * e0 + r32 * e1 + r33 * e2
    alz += L * (sa * cb * add + ca * sb * bdd + ca * cb * s2 - 2.0 * sa * sb * ad * bd)
    dx = 0.0
    dy = 0.0
    dz = 0.0
    if p[ix.P_DRAG] != 0.0:
        load_kinematics(x, p, w[0:6])
        vlx = w[3]
        vly = w[4]
        vlz = w[5]
        kd = -0.5 * p[ix.P_RHO] * p[ix.P_SL] * math.sqrt(vlx * vlx + vly * vly + vlz * vlz)
        dx = kd * vlx
        dy = kd * vly
        dz = kd * vlz
    out[0] = dx - m_L * alx
    out[1] = dy - m_L * aly
    out[2] = dz - m_L * (alz + p[ix.P_G])
