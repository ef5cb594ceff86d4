"""Several quadrotors carrying one point-mass payload, each on its own cable (the first piece of
cooperative transport, docs/cooperative.md: the model, not yet a scenario).

Maximal coordinates, as the hybrid cable's free bodies (``plant.cable``): each vehicle i is the
coupled model's vehicle with its load detached (its 16-entry state, the load entries then the
direction of its cable), the payload a point mass m_P at r_P with quadratic drag. Cable i joins
vehicle i's hook h_i = xi_i + R_i R_H,i to the payload, d_i = r_P - h_i, n_i = d_i / |d_i|; its
tension T_i >= 0 pulls the vehicle by +T_i n_i at the hook and the payload by -T_i n_i. The taut
cables' tensions keep d_i . d_i_dd + |d_i_dot|^2 = 0 together, a linear system (derived here; the
thesis's single rigid cable, eqs 3.24-3.32, is a product departure here as in plant.cable):

    sum_j (n_i . n_j / m_P) T_j + T_i / m_eff,i = n_i . a_P0 - n_i . h_i_dd0 + |d_i_dot|^2 / |d_i|,

with 1/m_eff,i = 1/m_i + c_i^T I_i^-1 c_i (c_i = R_H,i x n_B,i), a_P0 the payload's acceleration
without the cables and h_i_dd0 the hook's without its cable. The matrix is symmetric positive
definite (a Gram matrix plus a positive diagonal): solved by Cholesky. One-sided (the default), a
cable whose tension comes out negative is dropped and the rest solved again (an active set);
``bilateral`` keeps every cable (rods: the tests' conservation laws). Cables already slack
(|d_i| < L_i) carry nothing; the events that join and part them (snaps) are the next piece.

Arrays: Z = (x_1 [16], ..., x_n [16], r_P [3], v_P [3]); P (n, NP) the vehicles' parameter
arrays (``plant.params_array``, load detached, L and the hook their cable's); U (n, 4) inputs;
H (n,) net rotor momenta; pp = (m_P [kg], 1/2 rho S_P [kg/m], g [m/s^2]) the payload.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from slung.plant import layout as ix
from slung.plant.cable import cable_to, hook_acceleration_along, inverse_mass_at_hook, pull_at_hook
from slung.plant.coupled import deriv_h

__all__ = ["MAX_VEHICLES", "TAUT_TOL", "coop_deriv", "coop_rk4", "payload_slot"]

MAX_VEHICLES = 6
TAUT_TOL = 1e-6
"""A one-sided cable within this fraction of its length counts as taut (the integration's drift
from the constraint is far below it; the events that part and join cables are the next piece)."""


def payload_slot(n: int) -> int:
    """Where the payload's position starts in Z for n vehicles (its velocity 3 further)."""
    return n * ix.NX


@njit(cache=True, error_model="numpy")
def coop_deriv(
    Z: np.ndarray, U: np.ndarray, H: np.ndarray, P: np.ndarray, pp: np.ndarray, bilateral: bool,
    out: np.ndarray, T: np.ndarray, w: np.ndarray,
) -> None:  # fmt: skip
    """dZ/dt into ``out`` and the cables' tensions [N] into ``T`` (n); w: scratch of at least
    n (n + 20) entries. Module docstring for the equations."""
    n = P.shape[0]
    ip = n * ix.NX
    m_P, kd, g = pp[0], pp[1], pp[2]
    vpx, vpy, vpz = Z[ip + 3], Z[ip + 4], Z[ip + 5]
    sp = math.sqrt(vpx * vpx + vpy * vpy + vpz * vpz)
    a0x, a0y, a0z = -kd * sp * vpx / m_P, -kd * sp * vpy / m_P, -kd * sp * vpz / m_P - g
    # per cable: n (3), c (3), b, 1/m_eff, active
    geo = w[: 9 * n]
    A = w[9 * n : 9 * n + n * n]
    rhs = w[9 * n + n * n : 9 * n + n * n + n]
    for i in range(n):
        zi = Z[i * ix.NX : (i + 1) * ix.NX]
        oi = out[i * ix.NX : (i + 1) * ix.NX]
        p = P[i]
        deriv_h(zi, U[i], H[i], p, oi)  # the vehicle alone
        dist, n0, n1, n2, ddx, ddy, ddz, nb0, nb1, nb2, c0, c1, c2 = cable_to(
            zi, p, Z[ip], Z[ip + 1], Z[ip + 2], vpx, vpy, vpz
        )
        nh = hook_acceleration_along(zi, oi, p, n0, n1, n2, nb0, nb1, nb2, c0, c1, c2)
        g9 = geo[9 * i : 9 * i + 9]
        g9[0], g9[1], g9[2], g9[3], g9[4], g9[5] = n0, n1, n2, c0, c1, c2
        g9[6] = n0 * a0x + n1 * a0y + n2 * a0z - nh + (ddx * ddx + ddy * ddy + ddz * ddz) / dist
        g9[7] = inverse_mass_at_hook(p, c0, c1, c2)
        g9[8] = 1.0 if bilateral or dist >= p[ix.P_L] * (1.0 - TAUT_TOL) else 0.0  # taut
    for _ in range(n + 1):  # the active set: solve, drop the most negative one-sided tension
        for i in range(n):
            for j in range(n):
                if geo[9 * i + 8] != 0.0 and geo[9 * j + 8] != 0.0:
                    dot = (
                        geo[9 * i] * geo[9 * j]
                        + geo[9 * i + 1] * geo[9 * j + 1]
                        + geo[9 * i + 2] * geo[9 * j + 2]
                    )
                    A[i * n + j] = dot / m_P + (geo[9 * i + 7] if i == j else 0.0)
                else:
                    A[i * n + j] = 1.0 if i == j else 0.0
            rhs[i] = geo[9 * i + 6] if geo[9 * i + 8] != 0.0 else 0.0
        _cholesky_solve(A, rhs, T, n)
        worst = -1
        for i in range(n):
            if not bilateral and geo[9 * i + 8] != 0.0 and T[i] < 0.0 and (worst < 0 or T[i] < T[worst]):
                worst = i
        if worst < 0:
            break
        geo[9 * worst + 8] = 0.0
    # the cables' forces: +T n at each hook, -T n on the payload
    ax, ay, az = a0x, a0y, a0z
    for i in range(n):
        Ti = T[i]
        oi = out[i * ix.NX : (i + 1) * ix.NX]
        p = P[i]
        n0, n1, n2, c0, c1, c2 = (
            geo[9 * i],
            geo[9 * i + 1],
            geo[9 * i + 2],
            geo[9 * i + 3],
            geo[9 * i + 4],
            geo[9 * i + 5],
        )
        pull_at_hook(oi, p, Ti, n0, n1, n2, c0, c1, c2)
        ax -= Ti * n0 / m_P
        ay -= Ti * n1 / m_P
        az -= Ti * n2 / m_P
    out[ip], out[ip + 1], out[ip + 2] = vpx, vpy, vpz
    out[ip + 3], out[ip + 4], out[ip + 5] = ax, ay, az


@njit(cache=True, error_model="numpy")
def _cholesky_solve(A: np.ndarray, b: np.ndarray, x: np.ndarray, n: int) -> None:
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
    Z: np.ndarray, U: np.ndarray, H: np.ndarray, P: np.ndarray, pp: np.ndarray, bilateral: bool, dt: float,
    steps: int, T: np.ndarray, w: np.ndarray,
) -> None:  # fmt: skip
    """Advance Z in place by ``steps`` classical RK4 steps of dt [s] with the inputs held (no
    ground, no events); T: the tensions at the last step's start. w: scratch of at least
    6 len(Z) + n (n + 20)."""
    nz = Z.shape[0]
    k1, k2, k3, k4, zt = w[:nz], w[nz : 2 * nz], w[2 * nz : 3 * nz], w[3 * nz : 4 * nz], w[4 * nz : 5 * nz]
    rest = w[6 * nz :]
    Tt = w[5 * nz : 5 * nz + T.shape[0]]
    for _ in range(steps):
        coop_deriv(Z, U, H, P, pp, bilateral, k1, T, rest)
        for i in range(nz):
            zt[i] = Z[i] + 0.5 * dt * k1[i]
        coop_deriv(zt, U, H, P, pp, bilateral, k2, Tt, rest)
        for i in range(nz):
            zt[i] = Z[i] + 0.5 * dt * k2[i]
        coop_deriv(zt, U, H, P, pp, bilateral, k3, Tt, rest)
        for i in range(nz):
            zt[i] = Z[i] + dt * k3[i]
        coop_deriv(zt, U, H, P, pp, bilateral, k4, Tt, rest)
        for i in range(nz):
            Z[i] += dt / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i])
