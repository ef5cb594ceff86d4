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

with the load acceleration a_L = A nu_dot + a0, A = [I3, -R S(R_H), L N]. The system is solved
exactly by block elimination (the translational block is (m + m_L) I3, the load block is
diagonal, what remains is a rank-one update of the body inertia): no iteration, no one-step
lag (L4). Everything is scalar code over flat float64 arrays.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from slung.plant import layout as ix
from slung.plant.rotors import net_rotor_momentum

__all__ = [
    "deriv",
    "deriv_h",
    "load_drag",
    "load_force_into",
    "load_height",
    "load_kinematics",
    "load_may_touch",
    "rotation_entries",
    "rotation_from_trig",
]


@njit(cache=True, error_model="numpy")
def rotation_from_trig(
    cph: float, sph: float, cth: float, sth: float, cps: float, sps: float
) -> tuple[float, ...]:  # fmt: skip
    """R = Rz(psi) Ry(theta) Rx(phi) row by row from the angles' cosines and sines (physics.md
    section 0). Pure arithmetic: its ``py_func`` also works elementwise on numpy arrays."""
    return (
        cps * cth, cps * sth * sph - sps * cph, cps * sth * cph + sps * sph,
        sps * cth, sps * sth * sph + cps * cph, sps * sth * cph - cps * sph,
        -sth, cth * sph, cth * cph,
    )  # fmt: skip


@njit(cache=True, error_model="numpy")
def rotation_entries(phi: float, theta: float, psi: float) -> tuple[float, ...]:
    """R = Rz(psi) Ry(theta) Rx(phi), body -> inertial (physics.md section 0), row by row."""
    return rotation_from_trig(
        math.cos(phi), math.sin(phi), math.cos(theta), math.sin(theta), math.cos(psi), math.sin(psi)
    )


@njit(cache=True, error_model="numpy")
def deriv(t: float, x: np.ndarray, u: np.ndarray, p: np.ndarray, out: np.ndarray) -> float:
    """State derivative of the coupled model: out[:] = f(t, x, u).

    x: 16 states (layout.STATE_NAMES), u: (u [N], tau_p, tau_q, tau_r [N m]),
    p: plant parameter array (layout.P_*, with the disturbance at P_DIST when P_DISTURBED).
    With the load detached (p[P_LOAD] == 0) the load angles are frozen. Returns the cable
    tension [N] (:func:`deriv_h`).
    """
    return deriv_h(x, u, net_rotor_momentum(p, u[0], u[1], u[2], u[3]), p, out)


@njit(cache=True, error_model="numpy")
def deriv_h(x: np.ndarray, u: np.ndarray, h_rot: float, p: np.ndarray, out: np.ndarray) -> float:
    """:func:`deriv` with the net rotor momentum h_rot [kg m^2/s] given (constant over a step);
    returns the cable tension T [N] the coupled model needs at x (negative: the rigid rod
    pushes; 0 with the load detached): T = n . (F_e - m_L (v_dot + Q w_dot)), from the load's
    equation m_L a_L = -m_L g e3 + D_L - T n with n . N = 0 (docs/physics.md, the hybrid cable).

    The disturbance (a product extension, like the extra input of python-control's pvtol
    example): the vehicle's drag acts on its air-relative velocity v - w_V, the load's on
    v_L - w_L (w: air velocity, world frame); an external force (world frame) and torque (body
    frame) act on the vehicle; it is read from p[P_DIST + D_*] when p[P_DISTURBED] != 0."""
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
    r11, r12, r13, r21, r22, r23, r31, r32, r33 = rotation_entries(phi, theta, psi)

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
    disturbed = p[ix.P_DISTURBED] != 0.0
    if disturbed:  # drag on v - w_V, external force (world) and torque (body): k_t w_V + F_ext
        fv0 += k_t * p[ix.P_DIST + ix.D_WV] + p[ix.P_DIST + ix.D_F]
        fv1 += k_t * p[ix.P_DIST + ix.D_WV + 1] + p[ix.P_DIST + ix.D_F + 1]
        fv2 += k_t * p[ix.P_DIST + ix.D_WV + 2] + p[ix.P_DIST + ix.D_F + 2]
        fw0 += p[ix.P_DIST + ix.D_TAU]
        fw1 += p[ix.P_DIST + ix.D_TAU + 1]
        fw2 += p[ix.P_DIST + ix.D_TAU + 2]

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
            fex, fey, fez = load_drag(p, vlx, vly, vlz)
        # Fe = -m_L g e3 + D_L - m_L a0
        fex -= m_L * a0x
        fey -= m_L * a0y
        fez -= m_L * (a0z + g)

    # f = [f_v ; f_w ; f_a] + A^T Fe with A = [I3, Q, L Na, L Nb]; the translational row is the
    # total force on vehicle + load.
    fv0 += fex
    fv1 += fey
    fv2 += fez
    if not attached:  # detached: the vehicle alone, eqs 3.15-3.17 and 3.21-3.23
        out[ix.VX] = fv0 / m
        out[ix.VY] = fv1 / m
        out[ix.VZ] = fv2 / m
        out[ix.P] = fw0 / Ixx
        out[ix.Q] = fw1 / Iyy
        out[ix.R] = fw2 / Izz
        out[ix.DPHIL] = 0.0
        out[ix.DTHETAL] = 0.0
        return 0.0

    # Exact block elimination of M_nu nu_dot = f (docs/physics-notes.md):
    # 1. the translational block is (m + m_L) I3: its Schur complement leaves, with the reduced
    #    mass mu = m m_L / (m + m_L), [[I + mu Q^T Q, mu L Q^T N], [., mu L^2 N^T N]] on (w, alpha);
    # 2. N^T N = diag(c_b^2, 1) is diagonal: eliminating alpha leaves (I + mu c c^T) w_dot = rhs,
    #    c = Q^T n = R_H x n_B, solved by Sherman-Morrison.
    mt = m + m_L
    ratio = m_L / mt
    mu = m * ratio
    bw0 = fw0 + q00 * (fex - ratio * fv0) + q10 * (fey - ratio * fv1) + q20 * (fez - ratio * fv2)
    bw1 = fw1 + q01 * (fex - ratio * fv0) + q11 * (fey - ratio * fv1) + q21 * (fez - ratio * fv2)
    bw2 = fw2 + q02 * (fex - ratio * fv0) + q12 * (fey - ratio * fv1) + q22 * (fez - ratio * fv2)
    gx = fex - ratio * fv0
    gy = fey - ratio * fv1
    gz = fez - ratio * fv2
    ba0 = L * (na0 * gx + na1 * gy + na2 * gz)
    ba1 = L * (nb0 * gx + nb1 * gy + nb2 * gz)
    cb2 = cb * cb
    t0 = ba0 / (cb2 * L)
    t1 = ba1 / L
    hx_ = na0 * t0 + nb0 * t1  # N diag(1/c_b^2, 1) b_a / L, inertial
    hy_ = na1 * t0 + nb1 * t1
    hz_ = na2 * t0 + nb2 * t1
    rhs0 = bw0 - (q00 * hx_ + q10 * hy_ + q20 * hz_)
    rhs1 = bw1 - (q01 * hx_ + q11 * hy_ + q21 * hz_)
    rhs2 = bw2 - (q02 * hx_ + q12 * hy_ + q22 * hz_)
    n0 = sa * cb
    n1 = sb
    n2 = -ca * cb
    cc0 = q00 * n0 + q10 * n1 + q20 * n2
    cc1 = q01 * n0 + q11 * n1 + q21 * n2
    cc2 = q02 * n0 + q12 * n1 + q22 * n2
    y0 = rhs0 / Ixx
    y1 = rhs1 / Iyy
    y2 = rhs2 / Izz
    z0 = cc0 / Ixx
    z1 = cc1 / Iyy
    z2 = cc2 / Izz
    coef = mu * (cc0 * y0 + cc1 * y1 + cc2 * y2) / (1.0 + mu * (cc0 * z0 + cc1 * z1 + cc2 * z2))
    dp = y0 - coef * z0
    dq = y1 - coef * z1
    dr = y2 - coef * z2
    # back-substitution: alpha_dd, then v_dot
    qw0 = q00 * dp + q01 * dq + q02 * dr  # Q w_dot, inertial
    qw1 = q10 * dp + q11 * dq + q12 * dr
    qw2 = q20 * dp + q21 * dq + q22 * dr
    mul = mu * L
    add = (ba0 - mul * (na0 * qw0 + na1 * qw1 + na2 * qw2)) / (mul * L * cb2)
    bdd = (ba1 - mul * (nb0 * qw0 + nb1 * qw1 + nb2 * qw2)) / (mul * L)
    dvx = (fv0 - m_L * (qw0 + L * (na0 * add + nb0 * bdd))) / mt
    dvy = (fv1 - m_L * (qw1 + L * (na1 * add + nb1 * bdd))) / mt
    dvz = (fv2 - m_L * (qw2 + L * (na2 * add + nb2 * bdd))) / mt
    out[ix.VX] = dvx
    out[ix.VY] = dvy
    out[ix.VZ] = dvz
    out[ix.P] = dp
    out[ix.Q] = dq
    out[ix.R] = dr
    out[ix.DPHIL] = add
    out[ix.DTHETAL] = bdd
    return n0 * (fex - m_L * (dvx + qw0)) + n1 * (fey - m_L * (dvy + qw1)) + n2 * (fez - m_L * (dvz + qw2))


@njit(cache=True, error_model="numpy")
def load_drag(p: np.ndarray, vlx: float, vly: float, vlz: float) -> tuple[float, float, float]:
    """Aerodynamic drag on the load [N], D_L = -1/2 rho S_L |v_r| v_r (physics.md L2, the
    thesis's sign corrected) on its air-relative velocity v_r = v_L - w_L (w_L from the plant
    array's disturbance slots when they are on)."""
    if p[ix.P_DISTURBED] != 0.0:
        vlx -= p[ix.P_DIST + ix.D_WL]
        vly -= p[ix.P_DIST + ix.D_WL + 1]
        vlz -= p[ix.P_DIST + ix.D_WL + 2]
    kd = -0.5 * p[ix.P_RHO] * p[ix.P_SL] * math.sqrt(vlx * vlx + vly * vly + vlz * vlz)
    return kd * vlx, kd * vly, kd * vlz


@njit(cache=True, error_model="numpy")
def load_may_touch(x: np.ndarray, p: np.ndarray) -> bool:
    """False when the load cannot be at the ground z = 0 whatever the angles: the CG higher than
    L plus a bound of the hook's offset (no trigonometry: :func:`load_height` is then skipped)."""
    return x[ix.Z] <= p[ix.P_L] + abs(p[ix.P_HX]) + abs(p[ix.P_HY]) + abs(p[ix.P_HZ])


@njit(cache=True, error_model="numpy")
def load_height(x: np.ndarray, p: np.ndarray) -> float:
    """Height z_L of the load [m]: the third entry of :func:`load_kinematics`'s r_L, computed
    alone (it is checked every step: the third row of R needs no yaw)."""
    sth = math.sin(x[ix.THETA])
    cth = math.cos(x[ix.THETA])
    hook_z = -sth * p[ix.P_HX] + cth * math.sin(x[ix.PHI]) * p[ix.P_HY]
    hook_z += cth * math.cos(x[ix.PHI]) * p[ix.P_HZ]
    return x[ix.Z] + hook_z - p[ix.P_L] * math.cos(x[ix.PHIL]) * math.cos(x[ix.THETAL])


@njit(cache=True, error_model="numpy")
def load_kinematics(x: np.ndarray, p: np.ndarray, out: np.ndarray) -> None:
    """Load position r_L [m] and velocity v_L [m/s] in inertial axes: out[0:3], out[3:6].

    r_L = xi + R R_H + L n(alpha), v_L = v + R (w x R_H) + L N alpha_dot (B.1).
    """
    phi = x[ix.PHI]
    theta = x[ix.THETA]
    psi = x[ix.PSI]
    r11, r12, r13, r21, r22, r23, r31, r32, r33 = rotation_entries(phi, theta, psi)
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


@njit(cache=True, error_model="numpy")
def load_force_into(
    x: np.ndarray, u: np.ndarray, p: np.ndarray, xdot: np.ndarray, w: np.ndarray, out: np.ndarray
) -> None:
    """Force of the load on the vehicle, inertial axes [N] (the thesis's R F_VL, eq. 3.31).

    F = D_L - m_L (a_L + g e3): the cable tension on the hook. The load acceleration comes
    from the simultaneous solve (L4); ``xdot`` (16) and scratch ``w`` (6) are filled on the way.
    Zero when the load is detached.
    """
    deriv(0.0, x, u, p, xdot)
    if p[ix.P_LOAD] == 0.0:
        out[0] = 0.0
        out[1] = 0.0
        out[2] = 0.0
        return
    # a_L = A nu_dot + a0 = v_dot + R (w_dot x R_H + w x (w x R_H)) + L (N alpha_dd + n_qq)
    phi = x[ix.PHI]
    theta = x[ix.THETA]
    psi = x[ix.PSI]
    r11, r12, r13, r21, r22, r23, r31, r32, r33 = rotation_entries(phi, theta, psi)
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
        dx, dy, dz = load_drag(p, w[3], w[4], w[5])
    out[0] = dx - m_L * alx
    out[1] = dy - m_L * aly
    out[2] = dz - m_L * (alz + p[ix.P_G])
