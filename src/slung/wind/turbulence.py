"""Continuous turbulence: Dryden and von Karman shaping filters (MIL-F-8785C / MIL-HDBK-1797,
low altitude), discretized exactly, so that the intensity and the spectrum do not depend on
the step.

Low-altitude scales and intensities (h in feet, W20 the wind speed at 20 ft):
L_w = h, L_u = L_v = h / (0.177 + 0.000823 h)^1.2; sigma_w = 0.1 W20,
sigma_u = sigma_v = sigma_w / (0.177 + 0.000823 h)^0.4; W20 = 15 / 30 / 45 kt (light /
moderate / severe). Along Taylor's frozen field at airspeed V, the Dryden spectra (one-sided
in omega = 2 pi f, integrating to sigma^2 over omega in [0, inf)) are

    Phi_u = sigma_u^2 (2 L_u / (pi V)) / (1 + (L_u omega / V)^2)
    Phi_v = sigma_v^2 (L_v / (pi V)) (1 + 3 (L_v omega / V)^2) / (1 + (L_v omega / V)^2)^2

(w like v, with L_w, sigma_w). Each component is unit white noise through a rational filter,
written as a small state-space model (A, B, C) and discretized with the matrix exponential and
Van Loan's exact noise covariance: its samples have the continuous model's statistics at any dt.
The von Karman spectra are irrational; their components use the rational approximations of
the MIL-HDBK-1797 / MATLAB von Karman blocks (second order for u, third for v and w).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit
from scipy.linalg import expm

__all__ = ["KT", "SEVERITY_W20", "dryden_psd", "scales", "shaping_filter", "turbulence_series"]

KT = 0.514444
"""One knot [m/s]."""
FT = 0.3048
"""One foot [m]."""

SEVERITY_W20 = {"light": 15.0 * KT, "moderate": 30.0 * KT, "severe": 45.0 * KT}
"""Wind speed at 20 ft [m/s] of the standard's severities."""


def scales(altitude: float, w20: float) -> tuple[np.ndarray, np.ndarray]:
    """(L_u, L_v, L_w) [m] and (sigma_u, sigma_v, sigma_w) [m/s] at ``altitude`` [m] for the
    wind speed ``w20`` at 20 ft [m/s] (low-altitude model, 10 ft <= h <= 1000 ft)."""
    h = min(max(altitude / FT, 10.0), 1000.0)
    k = 0.177 + 0.000823 * h
    L = np.array([h / k**1.2, h / k**1.2, h]) * FT
    sw = 0.1 * w20
    su = sw / k**0.4
    return L, np.array([su, su, sw])


def dryden_psd(omega: np.ndarray, sigma: float, L: float, V: float, component: int) -> np.ndarray:
    """The Dryden spectrum of a component (0: u, else v or w) [(m/s)^2 / (rad/s)], one-sided."""
    x = (L * np.asarray(omega) / V) ** 2
    if component == 0:
        return sigma**2 * 2.0 * L / (math.pi * V) / (1.0 + x)
    return sigma**2 * L / (math.pi * V) * (1.0 + 3.0 * x) / (1.0 + x) ** 2


def shaping_filter(model: str, sigma: float, L: float, V: float, component: int) -> tuple[np.ndarray, ...]:
    """(A, B, C) of the filter whose output, driven by white noise of unit intensity
    (E[n(t) n(t')] = delta(t - t')), has the one-sided turbulence spectrum of ``component``
    (0: u, 1: v, 2: w): Phi(omega) = |H(j omega)|^2 / pi."""
    tau = L / V
    if model == "dryden":
        if component == 0:  # H = sigma sqrt(2 tau) / (1 + tau s) (Phi_u with omega one-sided)
            num, den = [sigma * math.sqrt(2.0 * tau)], [tau, 1.0]
        else:  # H = sigma sqrt(tau) (1 + sqrt(3) tau s) / (1 + tau s)^2
            g = sigma * math.sqrt(tau)
            num, den = [g * math.sqrt(3.0) * tau, g], [tau * tau, 2.0 * tau, 1.0]
    elif model == "von_karman":
        if component == 0:
            g = sigma * math.sqrt(2.0 * tau)
            num, den = [0.25 * g * tau, g], [0.1987 * tau * tau, 1.357 * tau, 1.0]
        else:  # the standard's scale for v, w is half the Dryden one: tau = 2 L_vK / V = L / V
            g = sigma * math.sqrt(tau)
            num = [0.3398 * g * tau * tau, 2.7478 * g * tau, g]
            den = [0.1539 * tau**3, 1.9754 * tau * tau, 2.9958 * tau, 1.0]
    else:  # pragma: no cover - the schema allows only these
        raise ValueError(f"unknown turbulence model {model!r}")
    return _canonical(np.array(num, dtype=float), np.array(den, dtype=float))


def _canonical(num: np.ndarray, den: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Controllable canonical form of num(s) / den(s) (strictly proper, den of degree n)."""
    d0 = den[0]
    den = den / d0
    num = num / d0
    n = den.size - 1
    num = np.concatenate([np.zeros(n - num.size), num]) if num.size < n else num[-n:]
    A = np.zeros((n, n))
    A[0, :] = -den[1:]
    if n > 1:
        A[1:, :-1] = np.eye(n - 1)
    B = np.zeros(n)
    B[0] = 1.0
    C = num.copy()
    return A, B, C


def _discretize(A: np.ndarray, B: np.ndarray, dt: float, q: float) -> tuple[np.ndarray, np.ndarray]:
    """(Ad, Qd) of dz = A z dt + B dW (intensity q): exact, Van Loan."""
    n = A.shape[0]
    M = np.zeros((2 * n, 2 * n))
    M[:n, :n] = -A
    M[:n, n:] = q * np.outer(B, B)
    M[n:, n:] = A.T
    E = expm(M * dt)
    Ad = E[n:, n:].T
    Qd = Ad @ E[:n, n:]
    return Ad, 0.5 * (Qd + Qd.T)


def turbulence_series(
    model: str,
    sigma: np.ndarray,
    L: np.ndarray,
    V: float,
    dt: float,
    n: int,
    rng: np.random.Generator,
    axes: np.ndarray | None = None,
    out: np.ndarray | None = None,
) -> np.ndarray:
    """n samples, dt [s] apart, of the three turbulence components (u along the mean wind, v
    across it, w vertical) [m/s], started in their stationary distribution. Returned as
    (n, 3) in (u, v, w); or, with ``axes`` (3, 3: the world direction of u, v, w in its rows),
    added into ``out`` (n, 3) in world axes and ``out`` returned."""
    if out is None:
        out = np.zeros((n, 3))
    if axes is None:
        axes = np.eye(3)
    for c in range(3):
        if sigma[c] <= 0.0:
            continue
        A, B, C = shaping_filter(model, float(sigma[c]), float(L[c]), V, c)
        Ad, Qd = _discretize(A, B, dt, 1.0)
        P = _stationary(A, B, 1.0)
        G = _psd_sqrt(Qd)
        z = _psd_sqrt(P) @ rng.standard_normal(A.shape[0])
        _run_lti(Ad, G, C, z, rng.standard_normal((n, A.shape[0])), out, np.ascontiguousarray(axes[c]))
    return out


def _psd_sqrt(Q: np.ndarray) -> np.ndarray:
    """A square root G G^T = Q of a covariance (eigen-decomposition: Q may be near singular)."""
    w, v = np.linalg.eigh(Q)
    return v * np.sqrt(np.clip(w, 0.0, None))


@njit(cache=True, error_model="numpy")
def _run_lti(
    Ad: np.ndarray, G: np.ndarray, C: np.ndarray, z: np.ndarray, noise: np.ndarray, out: np.ndarray,
    axis: np.ndarray,
) -> None:  # fmt: skip
    """out[k] += (C z_k) axis, z_{k+1} = Ad z_k + G noise[k] (z updated in place)."""
    n = z.shape[0]
    zn = np.empty(n)
    for k in range(out.shape[0]):
        y = 0.0
        for i in range(n):
            y += C[i] * z[i]
        for c in range(3):
            out[k, c] += y * axis[c]
        for i in range(n):
            s = 0.0
            for j in range(n):
                s += Ad[i, j] * z[j] + G[i, j] * noise[k, j]
            zn[i] = s
        for i in range(n):
            z[i] = zn[i]


def _stationary(A: np.ndarray, B: np.ndarray, q: float) -> np.ndarray:
    """The stationary covariance P of dz = A z dt + B dW: A P + P A^T + q B B^T = 0."""
    from scipy.linalg import solve_continuous_lyapunov

    return solve_continuous_lyapunov(A, -q * np.outer(B, B))
