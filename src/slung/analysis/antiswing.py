"""Linear analysis of the delayed-feedback anti-swing (physics.md C5, C5b).

Two models, each with its rightmost characteristic root (stable when its real part is < 0;
the real part is the swing's decay rate [1/s]) and a direct simulation of the same linear
model, so the two can be checked against each other:

(a) ``pendulum_root``: ideal tracking of the corrected reference. The hook follows
    x_h = k L phi(t - tau), so phi_dd + (g/L) phi + k phi_dd(t - tau) = 0, a neutral delay
    equation with characteristic function s^2 + g/L + k s^2 e^{-s tau}.

(b) ``closed_loop_root``: the planar (x, pitch) closed loop linearized about hover: vehicle
    m x_dd = M g theta - k_t x_dot + m_L g phi and load x_dd + L phi_dd = -g phi (inertial
    cable angle, hook at the CG); the FLC outer loop theta_d = (M a_c + k_t x_dot) / (M g) with
    a_c = Kd_o (x_r_dot - x_dot) + Kp_o (x_r - x) (eq. 4.19 linearized); the command filter
    (critically damped at filter_omega); the inner attitude loop as its closed-loop error
    dynamics e_dd + (Lambda + kv) e_dot + Lambda kv e = 0 with kv = K_v / Iyy; and the delayed
    correction x_r = k L phi(t - tau), x_r_dot = k L phi_dot(t - tau) (velocity term optional).
    Its characteristic equation det(s I - A0 - A1 e^{-s tau}) = 0 is solved by a Chebyshev
    discretization of the infinitesimal generator, refined by Newton's method.

Both use the inertial load angle; k is dimensionless and tau in seconds.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence

import numpy as np

from slung.control.flc import FLCGains
from slung.params import Params

__all__ = [
    "closed_loop_matrices",
    "closed_loop_response",
    "closed_loop_root",
    "closed_loop_roots",
    "decay_rate",
    "pendulum_response",
    "pendulum_root",
    "stability_map",
    "swing_mode",
]


# --- (a) the ideal-tracking delayed pendulum ---


def _newton(f_df: Callable[[complex], tuple[complex, complex]], s: complex, iterations: int) -> complex:
    """Newton's method on f from s: f_df(z) gives (f(z), f'(z))."""
    for _ in range(iterations):
        f, df = f_df(s)
        if df == 0:
            break
        step = f / df
        s -= step
        if abs(step) < 1e-12 * max(1.0, abs(s)):
            break
    return s


def _pendulum_f(s: complex, k: float, tau: float, w2: float) -> tuple[complex, complex]:
    e = np.exp(-s * tau)
    f = s * s + w2 + k * s * s * e
    df = 2 * s + k * e * (2 * s - tau * s * s)
    return f, df


def pendulum_root(k: float, tau: float, L: float, g: float = 9.81) -> complex:
    """Rightmost root of s^2 + g/L + k s^2 e^{-s tau} = 0 (ideal tracking) [1/s]."""
    w2 = g / L
    w = math.sqrt(w2)
    if tau == 0.0 or k == 0.0:
        return complex(0.0, w / math.sqrt(1.0 + k)) if 1.0 + k > 0 else complex(math.inf, 0.0)
    roots = []
    for re in np.linspace(-4.0 * w, 2.0 * w, 13):
        for im in np.linspace(0.05 * w, 12.0 * w + 40.0 / tau, 60):
            s = _newton(lambda z: _pendulum_f(z, k, tau, w2), complex(re, im), 60)
            f, _ = _pendulum_f(s, k, tau, w2)
            if abs(f) < 1e-8 * max(1.0, abs(s) ** 2) and s.imag >= -1e-9:
                roots.append(s)
    if not roots:  # pragma: no cover - the grid always finds the pendulum pair
        raise RuntimeError("pendulum_root: no root found")
    return max(roots, key=lambda r: r.real)


def pendulum_response(
    k: float, tau: float, L: float, g: float = 9.81, phi0: float = 0.05, t_end: float = 30.0,
    dt: float = 2e-4,
) -> tuple[np.ndarray, np.ndarray]:  # fmt: skip
    """Simulate phi_dd = -(g/L) phi - k phi_dd(t - tau) from phi(0) = phi0 (history at rest)."""
    n = round(t_end / dt)
    nd = round(tau / dt)
    phi = np.zeros(n + 1)
    dphi = 0.0
    acc = np.zeros(n + 1)
    phi[0] = phi0
    w2 = g / L
    for i in range(n):
        delayed = acc[i - nd] if i >= nd else 0.0
        acc[i] = -w2 * phi[i] - k * delayed
        dphi += dt * acc[i]
        phi[i + 1] = phi[i] + dt * dphi
    return np.arange(n + 1) * dt, phi


# --- (b) the planar closed loop with the FLC ---


def closed_loop_matrices(
    k: float, velocity: bool, params: Params, gains: FLCGains | None = None
) -> tuple[np.ndarray, np.ndarray]:
    """(A0, A1) of z_dot = A0 z + A1 z(t - tau).

    z = (x, x_dot, theta, q, theta_f, theta_f_dot, phi, phi_dot), and with the outer loop's
    integral action (``gains.Ki > 0``) a ninth state, xi = int(-x) dt, adding Ki xi / g to theta_d.
    """
    gains = gains or FLCGains()
    m, m_L, L, g, k_t = params.m, params.m_L, params.L, params.g, params.k_t
    M = m + m_L
    kp, kd = gains.Kp_o, gains.Kd_o
    lam, kv = gains.Lambda[1], gains.K_v[1] / params.Iyy
    wf = gains.filter_omega
    n = 9 if gains.Ki > 0.0 else 8
    A0 = np.zeros((n, n))
    A1 = np.zeros((n, n))
    # theta_d = cx x + cv x_dot + cp phi(t - tau) + cq phi_dot(t - tau)
    cx, cv = -kp / g, (-kd + k_t / M) / g
    cp, cq = kp * k * L / g, (kd * k * L / g if velocity else 0.0)
    # x_dd = (M g theta - k_t x_dot + m_L g phi) / m
    xdd = np.zeros(n)
    xdd[2], xdd[1], xdd[6] = M * g / m, -k_t / m, m_L * g / m
    A0[0, 1] = 1.0
    A0[1] = xdd
    # theta_f_dd = wf^2 (theta_d - theta_f) - 2 wf theta_f_dot
    tfdd0 = np.zeros(n)
    tfdd0[0], tfdd0[1], tfdd0[4], tfdd0[5] = wf**2 * cx, wf**2 * cv, -(wf**2), -2 * wf
    if n == 9:  # integral action: xi_dot = -x, theta_d += Ki xi / g
        A0[8, 0] = -1.0
        tfdd0[8] = wf**2 * gains.Ki / g
    tfdd1 = np.zeros(n)
    tfdd1[6], tfdd1[7] = wf**2 * cp, wf**2 * cq
    A0[4, 5] = 1.0
    A0[5] = tfdd0
    A1[5] = tfdd1
    # theta_dd = theta_f_dd + (lam + kv)(theta_f_dot - q) + lam kv (theta_f - theta)
    A0[2, 3] = 1.0
    A0[3] = tfdd0.copy()
    A0[3, 5] += lam + kv
    A0[3, 3] += -(lam + kv)
    A0[3, 4] += lam * kv
    A0[3, 2] += -lam * kv
    A1[3] = tfdd1
    # phi_dd = (-g phi - x_dd) / L
    A0[6, 7] = 1.0
    A0[7] = -xdd / L
    A0[7, 6] += -g / L
    return A0, A1


def swing_mode(params: Params, gains: FLCGains | None = None) -> tuple[float, float]:
    """(omega_n [rad/s], zeta) of model (b)'s swing mode without anti-swing (for comparison
    with the mode the shapers are tuned on, ``simulation.run.identify_swing_mode``): of its
    eigenvalues, the oscillatory pair whose eigenvector moves the load angle most
    relative to the vehicle's position."""
    A0, _ = closed_loop_matrices(0.0, False, params, gains)
    w, v = np.linalg.eig(A0)
    best, score = None, -1.0
    for lam, vec in zip(w, v.T, strict=True):
        if lam.imag <= 1e-9:
            continue
        s = abs(vec[6]) * params.L / (abs(vec[0]) + 1e-12)
        if s > score:
            best, score = lam, s
    if best is None:
        raise ValueError("the closed loop has no oscillatory swing mode to shape")
    omega_n = abs(best)
    return float(omega_n), float(-best.real / omega_n)


def _cheb(n: int) -> tuple[np.ndarray, np.ndarray]:
    """Chebyshev differentiation matrix and points x_j = cos(j pi / n) (Trefethen)."""
    x = np.cos(np.pi * np.arange(n + 1) / n)
    c = np.ones(n + 1)
    c[0] = c[-1] = 2.0
    c *= (-1.0) ** np.arange(n + 1)
    X = np.tile(x, (n + 1, 1)).T
    dX = X - X.T
    D = np.outer(c, 1.0 / c) / (dX + np.eye(n + 1))
    D -= np.diag(D.sum(axis=1))
    return D, x


def _delay_roots(A0: np.ndarray, A1: np.ndarray, tau: float, n_cheb: int = 24) -> np.ndarray:
    """Approximate characteristic roots (Chebyshev discretization of the generator)."""
    n = A0.shape[0]
    if tau == 0.0:
        return np.linalg.eigvals(A0 + A1)
    D, _ = _cheb(n_cheb)
    D = D * (2.0 / tau)  # nodes theta_j = tau (x_j - 1) / 2 in [-tau, 0]
    big = np.zeros((n * (n_cheb + 1), n * (n_cheb + 1)))
    big[:n, :n] = A0
    big[:n, n * n_cheb :] = A1
    big[n:, :] = np.kron(D[1:, :], np.eye(n))
    return np.linalg.eigvals(big)


def _refine(A0: np.ndarray, A1: np.ndarray, tau: float, s: complex) -> complex:
    """Newton on det(s I - A0 - A1 e^{-s tau}) with a finite-difference derivative."""
    eye = np.eye(A0.shape[0])

    def det(z: complex) -> complex:
        return np.linalg.det(z * eye - A0 - A1 * np.exp(-z * tau))

    def f_df(z: complex) -> tuple[complex, complex]:
        h = 1e-7 * max(1.0, abs(z))
        return det(z), (det(z + h) - det(z - h)) / (2 * h)

    return _newton(f_df, s, 30)


ROOT_CHEB = 12
"""Chebyshev nodes of the discretization that seeds :func:`closed_loop_root`'s Newton refinement.
The seeds need only lie in the right root's basin: over the stability chart's whole grid (k and
tau / T_L in 0..0.6, 16 x 16, both settings) the refined rightmost root with 12 nodes equals the
one with 24 to 1e-15, at a quarter of the cost (an eigenvalue problem of 104 instead of 200
unknowns; tested)."""


def closed_loop_root(
    k: float, tau: float, velocity: bool, params: Params | None = None, gains: FLCGains | None = None
) -> complex:
    """Rightmost characteristic root of the linearized planar closed loop (b) [1/s]."""
    return closed_loop_roots(k, tau, velocity, params, gains, count=4, n_cheb=ROOT_CHEB)[0]


def closed_loop_roots(
    k: float, tau: float, velocity: bool, params: Params | None = None, gains: FLCGains | None = None,
    count: int = 8, n_cheb: int = 24,
) -> list[complex]:  # fmt: skip
    """The ``count`` rightmost characteristic roots of (b), refined, rightmost first [1/s];
    ``n_cheb``: nodes of the delay's discretization that seeds the refinement."""
    params = params or Params()
    A0, A1 = closed_loop_matrices(k, velocity, params, gains)
    best = sorted(_delay_roots(A0, A1, tau, n_cheb), key=lambda r: -r.real)[:count]
    refined = [complex(_refine(A0, A1, tau, r)) if tau > 0 else complex(r) for r in best]
    return sorted(refined, key=lambda r: -r.real)


def closed_loop_response(
    k: float, tau: float, velocity: bool, params: Params | None = None,
    gains: FLCGains | None = None, phi0: float = 0.05, t_end: float = 30.0, dt: float = 5e-4,
) -> tuple[np.ndarray, np.ndarray]:  # fmt: skip
    """Simulate the linear model (b) from a load angle phi0 (history at rest): (t, states)."""
    params = params or Params()
    A0, A1 = closed_loop_matrices(k, velocity, params, gains)
    n = round(t_end / dt)
    nd = round(tau / dt)
    z = np.zeros((n + 1, A0.shape[0]))
    z[0, 6] = phi0
    rest = np.zeros(A0.shape[0])
    for i in range(n):  # RK4 with the delayed state frozen over the step (linear interpolation-free)
        zd = z[i - nd] if i >= nd else rest
        zd1 = z[i + 1 - nd] if i + 1 >= nd else rest
        zdm = 0.5 * (zd + zd1)
        k1 = A0 @ z[i] + A1 @ zd
        k2 = A0 @ (z[i] + 0.5 * dt * k1) + A1 @ zdm
        k3 = A0 @ (z[i] + 0.5 * dt * k2) + A1 @ zdm
        k4 = A0 @ (z[i] + dt * k3) + A1 @ zd1
        z[i + 1] = z[i] + dt / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4)
    return np.arange(n + 1) * dt, z


def decay_rate(t: np.ndarray, signal: np.ndarray, t_from: float = 5.0) -> float:
    """Exponential decay rate [1/s] of an oscillation: a line fit of log|peaks| after t_from
    (negative: decaying)."""
    a = np.abs(signal)
    idx = np.where((a[1:-1] > a[:-2]) & (a[1:-1] >= a[2:]))[0] + 1
    idx = idx[t[idx] >= t_from]
    if idx.size < 3:
        raise ValueError("decay_rate: fewer than 3 peaks after t_from")
    slope, _ = np.polyfit(t[idx], np.log(a[idx]), 1)
    return float(slope)


def stability_map(
    ks: Sequence[float], tau_fracs: Sequence[float], velocity: bool, params: Params | None = None,
    gains: FLCGains | None = None,
) -> np.ndarray:  # fmt: skip
    """Re of the rightmost root of (b) over k (rows) and tau / T_L (columns) [1/s]."""
    params = params or Params()
    out = np.empty((len(ks), len(tau_fracs)))
    for i, k in enumerate(ks):
        for j, f in enumerate(tau_fracs):
            out[i, j] = closed_loop_root(k, f * params.T_L, velocity, params, gains).real
    return out
