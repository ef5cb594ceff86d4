"""Several quadrotors and several cables carrying one payload (docs/cooperative.md, the model).

One model family for the three systems of cooperative transport: n quadrotors (1-6), each on its
own cable to a point-mass payload; n quadrotors on cables to attachment points of a rigid-body
payload; one quadrotor carrying a rigid body on a sling of several cables from its one hook.

Maximal coordinates, as the hybrid cable's free bodies (``plant.cable``): each vehicle i is the
coupled model's vehicle with its load detached (its 16-entry state; the load entries stay 0),
the payload a rigid body (position r_P, velocity v_P, attitude quaternion q_P, body rates W_P;
a point payload is the case with every attachment point at its centre). Cable k joins vehicle
v(k)'s hook h = xi + R R_H to the payload's attachment point a_k = r_P + R_P s_k:
d_k = a_k - h, n_k = d_k / |d_k|; its tension T_k >= 0 pulls the vehicle by +T_k n_k at the
hook and the payload by -T_k n_k at a_k. The taut cables keep n_k . d_k_dd + |d_k_dot|^2 / |d_k|
= 0 together, a linear system in the tensions (derived here; the thesis's single rigid cable,
eqs 3.24-3.32, is a product departure here as in plant.cable):

    sum_j A_kj T_j = n_k . a_k_dd0 - n_k . h_k_dd0 + |d_k_dot|^2 / |d_k|,
    A_kj = n_k . n_j / m_P + g_k . J_P^-1 g_j
           + [v(k) = v(j)] (n_k . n_j / m_v + c_k . I_v^-1 c_j),

with g_k = s_k x (R_P^T n_k) (the payload's lever, body axes), c_k = R_H x (R_v^T n_k) (the
vehicle's), and a_k_dd0, h_k_dd0 the points' accelerations without the cables. A = G M^-1 G^T
(G the cables' constraint rows, M the bodies' masses) is symmetric positive definite while the
cables' rows are independent: solved by Cholesky. One-sided (the default), a cable whose tension
comes out negative is dropped and the rest solved again (an active set); ``bilateral`` keeps
every cable (rods: the tests' conservation laws). A cable shorter than its length (slack) carries
nothing; the impulse of a snap (:func:`coop_snap`) solves the same matrix.

The payload: m_P [kg], principal inertia J_P [kg m^2] (body axes), quadratic drag
-1/2 rho S_P |v_P - w_P| (v_P - w_P) on the air w_P [m/s], a rotational damping -k_W W_P [N m s],
gravity; q_P_dot = 1/2 q_P (x) (0, W_P), J_P W_P_dot = -W_P x J_P W_P - k_W W_P + torques.

Arrays: Z = (x_1 [16], ..., x_n [16], r_P [3], v_P [3], q_P [4: w, x, y, z], W_P [3]);
P (n, NP) the vehicles' parameter arrays (``plant.params_array``, load detached, their hooks);
C (m, NC) the cables (``CABLE`` layout); U (n, 4) inputs; H (n,) net rotor momenta;
pp the payload (``PAYLOAD`` layout).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from slung.layout import Layout
from slung.plant import layout as ix
from slung.plant.coupled import deriv_h, rotation_entries

__all__ = [
    "CABLE",
    "MAX_CABLES",
    "MAX_VEHICLES",
    "NC",
    "NPAY",
    "NPP",
    "PAYLOAD",
    "PAYLOAD_STATE",
    "TAUT_TOL",
    "attachment_kinematics",
    "cholesky_solve",
    "coop_deriv",
    "coop_energy",
    "coop_rk4",
    "coop_snap",
    "euler_matrix",
    "payload_rotation",
    "payload_slot",
    "quaternion_matrix",
    "scratch_size",
]

MAX_VEHICLES = 6
MAX_CABLES = 6
TAUT_TOL = 1e-6
"""A one-sided cable within this fraction of its length counts as taut (the integration's drift
from the constraint is far below it)."""

CABLE = Layout("cooperative cable", [
    ("vehicle", 1, "-"), ("L", 1, "m"), ("attach", 3, "m"), ("on", 1, "-"),
])  # fmt: skip
"""A cable's row: the vehicle whose hook it hangs from (its index), its length, the attachment
point in the payload's body axes, 1.0 while attached (0: released, it carries nothing)."""
C_VEH, C_L, C_ATT, C_ON = CABLE.at("vehicle", "L", "attach", "on")
NC = CABLE.size

PAYLOAD = Layout("payload", [
    ("m", 1, "kg"), ("drag", 1, "kg/m"), ("g", 1, "m/s^2"), ("J", 3, "kg m^2"), ("k_W", 1, "N m s"),
    ("wind", 3, "m/s"),
])  # fmt: skip
"""The payload's parameters: mass, 1/2 rho S_P, gravity, principal inertia, rotational damping,
the air's velocity at it."""
PP_M, PP_DRAG, PP_G, PP_J, PP_KW, PP_WIND = PAYLOAD.at("m", "drag", "g", "J", "k_W", "wind")
NPP = PAYLOAD.size

PAYLOAD_STATE = Layout("payload state", [("r", 3, "m"), ("v", 3, "m/s"), ("q", 4, "-"), ("W", 3, "rad/s")])
"""The payload's entries in Z, from :func:`payload_slot`."""
S_R, S_V, S_Q, S_W = PAYLOAD_STATE.at("r", "v", "q", "W")
NPAY = PAYLOAD_STATE.size
_G = 16  # scratch entries per cable in coop_deriv


def payload_slot(n: int) -> int:
    """Where the payload's entries start in Z for n vehicles."""
    return n * ix.NX


def scratch_size(n: int, m: int) -> int:
    """Entries of the scratch ``w`` that :func:`coop_rk4` needs for n vehicles and m cables."""
    return 6 * (n * ix.NX + NPAY) + m + m * (m + _G + 2)


@njit(cache=True, error_model="numpy", inline="always")
def payload_rotation(Z: np.ndarray, ip: int) -> tuple[float, ...]:
    """R_P's nine entries (row-major) from the payload's quaternion at Z[ip + S_Q] (normalised)."""
    qw, qx, qy, qz = Z[ip + S_Q], Z[ip + S_Q + 1], Z[ip + S_Q + 2], Z[ip + S_Q + 3]
    s = 1.0 / math.sqrt(qw * qw + qx * qx + qy * qy + qz * qz)
    qw, qx, qy, qz = qw * s, qx * s, qy * s, qz * s
    return (
        1.0 - 2.0 * (qy * qy + qz * qz), 2.0 * (qx * qy - qw * qz), 2.0 * (qx * qz + qw * qy),
        2.0 * (qx * qy + qw * qz), 1.0 - 2.0 * (qx * qx + qz * qz), 2.0 * (qy * qz - qw * qx),
        2.0 * (qx * qz - qw * qy), 2.0 * (qy * qz + qw * qx), 1.0 - 2.0 * (qx * qx + qy * qy),
    )  # fmt: skip


@njit(cache=True, error_model="numpy", inline="always")
def attachment_kinematics(Z: np.ndarray, ip: int, C: np.ndarray, k: int) -> tuple[float, ...]:
    """Cable k's attachment point on the payload: position and velocity [m, m/s] (world)."""
    r11, r12, r13, r21, r22, r23, r31, r32, r33 = payload_rotation(Z, ip)
    sx, sy, sz = C[k, C_ATT], C[k, C_ATT + 1], C[k, C_ATT + 2]
    wx, wy, wz = Z[ip + S_W], Z[ip + S_W + 1], Z[ip + S_W + 2]
    ex, ey, ez = wy * sz - wz * sy, wz * sx - wx * sz, wx * sy - wy * sx  # W x s (body)
    return (
        Z[ip] + r11 * sx + r12 * sy + r13 * sz, Z[ip + 1] + r21 * sx + r22 * sy + r23 * sz,
        Z[ip + 2] + r31 * sx + r32 * sy + r33 * sz,
        Z[ip + 3] + r11 * ex + r12 * ey + r13 * ez, Z[ip + 4] + r21 * ex + r22 * ey + r23 * ez,
        Z[ip + 5] + r31 * ex + r32 * ey + r33 * ez,
    )  # fmt: skip


@njit(cache=True, error_model="numpy", inline="always")
def _geometry(
    Z: np.ndarray, out: np.ndarray, P: np.ndarray, C: np.ndarray, pp: np.ndarray, geo: np.ndarray
) -> None:
    """Per cable into geo (rows of _G): n (3), c (3), g (3), the right-hand side b, taut, |d|,
    the separating speed n . d_dot; the vehicles' own derivatives must be in ``out``. Indexed
    in place (no views: this runs at every derivative evaluation)."""
    n = P.shape[0]
    ip = n * ix.NX
    r11, r12, r13, r21, r22, r23, r31, r32, r33 = payload_rotation(Z, ip)
    m_P = pp[PP_M]
    vx, vy, vz = Z[ip + 3] - pp[PP_WIND], Z[ip + 4] - pp[PP_WIND + 1], Z[ip + 5] - pp[PP_WIND + 2]
    sp = math.sqrt(vx * vx + vy * vy + vz * vz)
    kd = pp[PP_DRAG]
    a0x, a0y, a0z = -kd * sp * vx / m_P, -kd * sp * vy / m_P, -kd * sp * vz / m_P - pp[PP_G]
    Jx, Jy, Jz = pp[PP_J], pp[PP_J + 1], pp[PP_J + 2]
    wx, wy, wz = Z[ip + S_W], Z[ip + S_W + 1], Z[ip + S_W + 2]
    kw = pp[PP_KW]
    d0x = ((Jy - Jz) * wy * wz - kw * wx) / Jx  # Euler's equations without the cables
    d0y = ((Jz - Jx) * wz * wx - kw * wy) / Jy
    d0z = ((Jx - Jy) * wx * wy - kw * wz) / Jz
    for k in range(C.shape[0]):
        b = _G * k
        if C[k, C_ON] == 0.0:
            geo[b + 10] = 0.0
            continue
        i = int(C[k, C_VEH])
        o = i * ix.NX
        # the vehicle's hook: h = xi + R R_H, h_dot = v + R (w x R_H)
        q11, q12, q13, q21, q22, q23, q31, q32, q33 = rotation_entries(
            Z[o + ix.PHI], Z[o + ix.THETA], Z[o + ix.PSI]
        )
        hx, hy, hz = P[i, ix.P_HX], P[i, ix.P_HY], P[i, ix.P_HZ]
        wp, wq, wr = Z[o + ix.P], Z[o + ix.Q], Z[o + ix.R]
        e0, e1, e2 = wq * hz - wr * hy, wr * hx - wp * hz, wp * hy - wq * hx
        sx, sy, sz = C[k, C_ATT], C[k, C_ATT + 1], C[k, C_ATT + 2]
        ex, ey, ez = wy * sz - wz * sy, wz * sx - wx * sz, wx * sy - wy * sx  # W x s (body)
        dx = Z[ip] + r11 * sx + r12 * sy + r13 * sz - (Z[o] + q11 * hx + q12 * hy + q13 * hz)
        dy = Z[ip + 1] + r21 * sx + r22 * sy + r23 * sz - (Z[o + 1] + q21 * hx + q22 * hy + q23 * hz)
        dz = Z[ip + 2] + r31 * sx + r32 * sy + r33 * sz - (Z[o + 2] + q31 * hx + q32 * hy + q33 * hz)
        ddx = Z[ip + 3] + r11 * ex + r12 * ey + r13 * ez - (Z[o + ix.VX] + q11 * e0 + q12 * e1 + q13 * e2)
        ddy = Z[ip + 4] + r21 * ex + r22 * ey + r23 * ez - (Z[o + ix.VY] + q21 * e0 + q22 * e1 + q23 * e2)
        ddz = Z[ip + 5] + r31 * ex + r32 * ey + r33 * ez - (Z[o + ix.VZ] + q31 * e0 + q32 * e1 + q33 * e2)
        dist = math.sqrt(dx * dx + dy * dy + dz * dz)
        inv = 1.0 / dist
        n0, n1, n2 = dx * inv, dy * inv, dz * inv
        nb0 = q11 * n0 + q21 * n1 + q31 * n2  # R^T n
        nb1 = q12 * n0 + q22 * n1 + q32 * n2
        nb2 = q13 * n0 + q23 * n1 + q33 * n2
        c0, c1, c2 = hy * nb2 - hz * nb1, hz * nb0 - hx * nb2, hx * nb1 - hy * nb0
        # n . h_dd0 = n . v_dot + c . w_dot + n_B . (w x (w x R_H))
        f0, f1, f2 = wq * e2 - wr * e1, wr * e0 - wp * e2, wp * e1 - wq * e0
        nh = n0 * out[o + ix.VX] + n1 * out[o + ix.VY] + n2 * out[o + ix.VZ]
        nh += c0 * out[o + ix.P] + c1 * out[o + ix.Q] + c2 * out[o + ix.R] + nb0 * f0 + nb1 * f1 + nb2 * f2
        # the attachment point's acceleration without the cables: a0 + R_P (W_dot0 x s + W x (W x s))
        fx = d0y * sz - d0z * sy + wy * ez - wz * ey
        fy = d0z * sx - d0x * sz + wz * ex - wx * ez
        fz = d0x * sy - d0y * sx + wx * ey - wy * ex
        pn0 = r11 * n0 + r21 * n1 + r31 * n2  # R_P^T n
        pn1 = r12 * n0 + r22 * n1 + r32 * n2
        pn2 = r13 * n0 + r23 * n1 + r33 * n2
        geo[b], geo[b + 1], geo[b + 2], geo[b + 3], geo[b + 4], geo[b + 5] = n0, n1, n2, c0, c1, c2
        geo[b + 6], geo[b + 7], geo[b + 8] = sy * pn2 - sz * pn1, sz * pn0 - sx * pn2, sx * pn1 - sy * pn0
        rhs = n0 * a0x + n1 * a0y + n2 * a0z + pn0 * fx + pn1 * fy + pn2 * fz - nh
        geo[b + 9] = rhs + (ddx * ddx + ddy * ddy + ddz * ddz) * inv
        geo[b + 10] = 1.0 if dist >= C[k, C_L] * (1.0 - TAUT_TOL) else 0.0
        geo[b + 11] = dist
        geo[b + 12] = n0 * ddx + n1 * ddy + n2 * ddz


@njit(cache=True, error_model="numpy", inline="always")
def _assemble(P: np.ndarray, C: np.ndarray, pp: np.ndarray, geo: np.ndarray, A: np.ndarray) -> None:
    """The matrix A (m x m, row-major) of the cables in geo (module docstring); a cable not
    active (geo[10] == 0) gets a unit row and column."""
    m = C.shape[0]
    im, ix_, iy, iz = 1.0 / pp[PP_M], 1.0 / pp[PP_J], 1.0 / pp[PP_J + 1], 1.0 / pp[PP_J + 2]
    for k in range(m):
        bk = _G * k
        for j in range(k, m):
            bj = _G * j
            if geo[bk + 10] != 0.0 and geo[bj + 10] != 0.0:
                dot = geo[bk] * geo[bj] + geo[bk + 1] * geo[bj + 1] + geo[bk + 2] * geo[bj + 2]
                a = dot * im + geo[bk + 6] * geo[bj + 6] * ix_ + geo[bk + 7] * geo[bj + 7] * iy
                a += geo[bk + 8] * geo[bj + 8] * iz
                if C[k, C_VEH] == C[j, C_VEH]:
                    i = int(C[k, C_VEH])
                    a += dot / P[i, ix.P_M] + geo[bk + 3] * geo[bj + 3] / P[i, ix.P_IXX]
                    a += (
                        geo[bk + 4] * geo[bj + 4] / P[i, ix.P_IYY]
                        + geo[bk + 5] * geo[bj + 5] / P[i, ix.P_IZZ]
                    )
            else:
                a = 1.0 if k == j else 0.0
            A[k * m + j] = a
            A[j * m + k] = a


@njit(cache=True, error_model="numpy", inline="always")
def _active_solve(
    P: np.ndarray, C: np.ndarray, pp: np.ndarray, geo: np.ndarray, rhs_at: int, one_sided: bool,
    A: np.ndarray, rhs: np.ndarray, T: np.ndarray,
) -> None:  # fmt: skip
    """Solve A T = geo[rhs_at] over the active cables (geo[10]); one-sided, drop the most
    negative and solve again until none is negative (an active set). Inactive cables get 0."""
    m = C.shape[0]
    for _ in range(m + 1):
        _assemble(P, C, pp, geo, A)
        for k in range(m):
            rhs[k] = geo[_G * k + rhs_at] if geo[_G * k + 10] != 0.0 else 0.0
        cholesky_solve(A, rhs, T, m)
        worst = -1
        for k in range(m):
            if one_sided and geo[_G * k + 10] != 0.0 and T[k] < 0.0 and (worst < 0 or T[k] < T[worst]):
                worst = k
        if worst < 0:
            return
        geo[_G * worst + 10] = 0.0


@njit(cache=True, error_model="numpy", inline="always")
def _apply(
    Z: np.ndarray, P: np.ndarray, C: np.ndarray, pp: np.ndarray, geo: np.ndarray, T: np.ndarray,
    out: np.ndarray, ip: int,
) -> None:  # fmt: skip
    """Add the cables' forces T to the derivative ``out`` (or impulses T to the velocities in
    ``out``): +T n at each hook (``plant.cable.pull_at_hook``), -T n at each attachment point."""
    m_P = pp[PP_M]
    Jx, Jy, Jz = pp[PP_J], pp[PP_J + 1], pp[PP_J + 2]
    iv = ip + S_V
    iw = ip + S_W
    for k in range(C.shape[0]):
        Tk = T[k]
        if Tk == 0.0:
            continue
        b = _G * k
        i = int(C[k, C_VEH])
        o = i * ix.NX
        m = P[i, ix.P_M]
        out[o + ix.VX] += Tk * geo[b] / m
        out[o + ix.VY] += Tk * geo[b + 1] / m
        out[o + ix.VZ] += Tk * geo[b + 2] / m
        out[o + ix.P] += Tk * geo[b + 3] / P[i, ix.P_IXX]
        out[o + ix.Q] += Tk * geo[b + 4] / P[i, ix.P_IYY]
        out[o + ix.R] += Tk * geo[b + 5] / P[i, ix.P_IZZ]
        out[iv] -= Tk * geo[b] / m_P
        out[iv + 1] -= Tk * geo[b + 1] / m_P
        out[iv + 2] -= Tk * geo[b + 2] / m_P
        out[iw] -= Tk * geo[b + 6] / Jx
        out[iw + 1] -= Tk * geo[b + 7] / Jy
        out[iw + 2] -= Tk * geo[b + 8] / Jz


@njit(cache=True, error_model="numpy")
def coop_deriv(
    Z: np.ndarray, U: np.ndarray, H: np.ndarray, P: np.ndarray, C: np.ndarray, pp: np.ndarray,
    bilateral: bool, out: np.ndarray, T: np.ndarray, w: np.ndarray,
) -> None:  # fmt: skip
    """dZ/dt into ``out`` and the cables' tensions [N] into ``T`` (m); w: scratch of at least
    m (m + 17) entries. Module docstring for the equations."""
    n = P.shape[0]
    m = C.shape[0]
    ip = n * ix.NX
    geo = w[: _G * m]
    A = w[_G * m : _G * m + m * m]
    rhs = w[_G * m + m * m : _G * m + m * m + m]
    for i in range(n):
        deriv_h(Z[i * ix.NX : (i + 1) * ix.NX], U[i], H[i], P[i], out[i * ix.NX : (i + 1) * ix.NX])
    _geometry(Z, out, P, C, pp, geo)
    if bilateral:
        for k in range(m):
            if C[k, C_ON] != 0.0:
                geo[_G * k + 10] = 1.0
    _active_solve(P, C, pp, geo, 9, not bilateral, A, rhs, T)
    # the payload without the cables
    m_P = pp[PP_M]
    vx, vy, vz = Z[ip + 3] - pp[PP_WIND], Z[ip + 4] - pp[PP_WIND + 1], Z[ip + 5] - pp[PP_WIND + 2]
    sp = math.sqrt(vx * vx + vy * vy + vz * vz)
    kd = pp[PP_DRAG]
    Jx, Jy, Jz = pp[PP_J], pp[PP_J + 1], pp[PP_J + 2]
    wx, wy, wz = Z[ip + S_W], Z[ip + S_W + 1], Z[ip + S_W + 2]
    kw = pp[PP_KW]
    out[ip], out[ip + 1], out[ip + 2] = Z[ip + 3], Z[ip + 4], Z[ip + 5]
    out[ip + 3] = -kd * sp * vx / m_P
    out[ip + 4] = -kd * sp * vy / m_P
    out[ip + 5] = -kd * sp * vz / m_P - pp[PP_G]
    qw, qx, qy, qz = Z[ip + S_Q], Z[ip + S_Q + 1], Z[ip + S_Q + 2], Z[ip + S_Q + 3]
    out[ip + S_Q] = -0.5 * (qx * wx + qy * wy + qz * wz)  # q_dot = 1/2 q (x) (0, W)
    out[ip + S_Q + 1] = 0.5 * (qw * wx + qy * wz - qz * wy)
    out[ip + S_Q + 2] = 0.5 * (qw * wy + qz * wx - qx * wz)
    out[ip + S_Q + 3] = 0.5 * (qw * wz + qx * wy - qy * wx)
    out[ip + S_W] = ((Jy - Jz) * wy * wz - kw * wx) / Jx
    out[ip + S_W + 1] = ((Jz - Jx) * wz * wx - kw * wy) / Jy
    out[ip + S_W + 2] = ((Jx - Jy) * wx * wy - kw * wz) / Jz
    _apply(Z, P, C, pp, geo, T, out, ip)


@njit(cache=True, error_model="numpy")
def coop_snap(
    Z: np.ndarray, P: np.ndarray, C: np.ndarray, pp: np.ndarray, snapping: np.ndarray, e: float,
    J: np.ndarray, w: np.ndarray,
) -> None:  # fmt: skip
    """The impulses [N s] into J (m) when the cables flagged in ``snapping`` reach their length
    separating, applied to Z's velocities: the taut cables and the snapping ones together
    (A J = (1 + e) n . d_dot for a snapping cable, n . d_dot for a taut one; one-sided, an
    active set), so that no taut cable is stretched by another's snap. With e = 0 every one of
    them ends with n . d_dot = 0 (a perfectly inelastic snap). w: scratch as coop_deriv's plus
    len(Z)."""
    n = P.shape[0]
    m = C.shape[0]
    ip = n * ix.NX
    nz = Z.shape[0]
    geo = w[: _G * m]
    A = w[_G * m : _G * m + m * m]
    rhs = w[_G * m + m * m : _G * m + m * m + m]
    dv = w[_G * m + m * m + m : _G * m + m * m + m + nz]
    for i in range(nz):
        dv[i] = 0.0
    _geometry(Z, dv, P, C, pp, geo)  # the accelerations do not enter: dv is zero
    for k in range(m):
        gk = geo[_G * k : _G * (k + 1)]
        if snapping[k] != 0.0:
            gk[10] = 1.0
            gk[13] = (1.0 + e) * gk[12]
        else:
            gk[13] = gk[12]
    _active_solve(P, C, pp, geo, 13, True, A, rhs, J)
    for i in range(nz):
        dv[i] = 0.0
    _apply(Z, P, C, pp, geo, J, dv, ip)
    for i in range(nz):
        Z[i] += dv[i]


@njit(cache=True, error_model="numpy")
def cholesky_solve(A: np.ndarray, b: np.ndarray, x: np.ndarray, n: int) -> None:
    """x = A^-1 b for a symmetric positive definite n x n A (row-major, overwritten by its
    Cholesky factor)."""
    for j in range(n):
        s = A[j * n + j]
        for k in range(j):
            s -= A[j * n + k] * A[j * n + k]
        d = math.sqrt(s)
        A[j * n + j] = d
        for i in range(j + 1, n):
            s = A[i * n + j]
            for k in range(j):
                s -= A[i * n + k] * A[j * n + k]
            A[i * n + j] = s / d
    for i in range(n):  # L y = b
        s = b[i]
        for k in range(i):
            s -= A[i * n + k] * x[k]
        x[i] = s / A[i * n + i]
    for i in range(n - 1, -1, -1):  # L^T x = y
        s = x[i]
        for k in range(i + 1, n):
            s -= A[k * n + i] * x[k]
        x[i] = s / A[i * n + i]


@njit(cache=True, error_model="numpy")
def coop_rk4(
    Z: np.ndarray, U: np.ndarray, H: np.ndarray, P: np.ndarray, C: np.ndarray, pp: np.ndarray,
    bilateral: bool, dt: float, steps: int, T: np.ndarray, w: np.ndarray,
) -> None:  # fmt: skip
    """Advance Z in place by ``steps`` classical RK4 steps of dt [s] with the inputs held (no
    ground, no events); T: the tensions at the last step's start. w: ``scratch_size`` entries."""
    nz = Z.shape[0]
    m = C.shape[0]
    k1, k2, k3, k4, zt = w[:nz], w[nz : 2 * nz], w[2 * nz : 3 * nz], w[3 * nz : 4 * nz], w[4 * nz : 5 * nz]
    Tt = w[6 * nz : 6 * nz + m]
    rest = w[6 * nz + m :]
    for _ in range(steps):
        coop_deriv(Z, U, H, P, C, pp, bilateral, k1, T, rest)
        for i in range(nz):
            zt[i] = Z[i] + 0.5 * dt * k1[i]
        coop_deriv(zt, U, H, P, C, pp, bilateral, k2, Tt, rest)
        for i in range(nz):
            zt[i] = Z[i] + 0.5 * dt * k2[i]
        coop_deriv(zt, U, H, P, C, pp, bilateral, k3, Tt, rest)
        for i in range(nz):
            zt[i] = Z[i] + dt * k3[i]
        coop_deriv(zt, U, H, P, C, pp, bilateral, k4, Tt, rest)
        for i in range(nz):
            Z[i] += dt / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i])


def quaternion_matrix(q: np.ndarray) -> np.ndarray:
    """R_P (..., 3, 3) from quaternions (..., 4) = (w, x, y, z), normalised: :func:`payload_rotation`
    for arrays of logged states (numpy, outside the kernels)."""
    q = np.asarray(q, dtype=float)
    qw, qx, qy, qz = np.moveaxis(q / np.linalg.norm(q, axis=-1, keepdims=True), -1, 0)
    rows = [
        [1 - 2 * (qy * qy + qz * qz), 2 * (qx * qy - qw * qz), 2 * (qx * qz + qw * qy)],
        [2 * (qx * qy + qw * qz), 1 - 2 * (qx * qx + qz * qz), 2 * (qy * qz - qw * qx)],
        [2 * (qx * qz - qw * qy), 2 * (qy * qz + qw * qx), 1 - 2 * (qx * qx + qy * qy)],
    ]
    return np.stack([np.stack(r, -1) for r in rows], -2)


def euler_matrix(phi: np.ndarray, theta: np.ndarray, psi: np.ndarray) -> np.ndarray:
    """R (..., 3, 3) of ZYX Euler angles [rad] (``plant.coupled.rotation_entries``) for arrays of
    logged states (numpy, outside the kernels)."""
    cf, sf, ct, st = np.cos(phi), np.sin(phi), np.cos(theta), np.sin(theta)
    cp, sp = np.cos(psi), np.sin(psi)
    rows = [
        [ct * cp, sf * st * cp - cf * sp, cf * st * cp + sf * sp],
        [ct * sp, sf * st * sp + cf * cp, cf * st * sp - sf * cp],
        [-st, sf * ct, cf * ct],
    ]
    return np.stack([np.stack(r, -1) for r in rows], -2)


def coop_energy(Z: np.ndarray, P: np.ndarray, pp: np.ndarray) -> float:
    """Total mechanical energy [J] of the vehicles and the payload (kinetic, rotational,
    gravitational; the rotors' own excluded)."""
    n = P.shape[0]
    g = pp[PP_G]
    e = 0.0
    for i in range(n):
        x, p = Z[i * ix.NX : (i + 1) * ix.NX], P[i]
        v, w = x[ix.VX : ix.VZ + 1], x[ix.P : ix.R + 1]
        e += (
            0.5 * p[ix.P_M] * v @ v
            + 0.5 * w @ (p[[ix.P_IXX, ix.P_IYY, ix.P_IZZ]] * w)
            + p[ix.P_M] * g * x[ix.Z]
        )
    ip = payload_slot(n)
    v, w = Z[ip + S_V : ip + S_V + 3], Z[ip + S_W : ip + S_W + 3]
    m_P = pp[PP_M]
    return float(e + 0.5 * m_P * v @ v + 0.5 * w @ (pp[PP_J : PP_J + 3] * w) + m_P * g * Z[ip + 2])
