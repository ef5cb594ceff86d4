"""Input shapers for the reference (ZV, ZVD, ZVDD, EI): impulse sequences convolved with the route,
r_s(t) = sum_i A_i r(t - t_i), which cancel the residual swing of a mode of damped period T_d
and damping ratio zeta (Singer & Seering 1990; Singhose et al. 1997 for EI).

With K = exp(-zeta pi / sqrt(1 - zeta^2)) and impulses every half damped period:
ZV  A = (1, K) / (1 + K),                    t = (0, T_d / 2)
ZVD A = (1, 2K, K^2) / (1 + K)^2,            t = (0, T_d / 2, T_d)
ZVDD A = (1, 3K, 3K^2, K^3) / (1 + K)^3,     t = (0, T_d / 2, T_d, 3 T_d / 2)   (one more
    derivative of the residual zero at the mode: a wider band, half a period longer)
EI  A = ((1+V)/4, (1-V)/2 K, (1+V)/4 K^2)/S,  t = (0, T_d / 2, T_d)   (V: the tolerated residual)
The EI form is exact for zeta = 0 (it leaves V at the modelled frequency and a hump there, zero
residual either side) and, weighted by K like ZVD, keeps V at the modelled frequency for any zeta.
"""

from __future__ import annotations

import math

import numpy as np

__all__ = ["SHAPERS", "impulses", "residual_vibration"]

SHAPERS = ("zv", "zvd", "zvdd", "ei")


def impulses(method: str, period: float, zeta: float, v_tol: float = 0.05) -> tuple[np.ndarray, np.ndarray]:
    """(times [s], amplitudes) of a shaper for a mode of damped period ``period`` [s] and
    damping ``zeta``; the amplitudes sum to 1."""
    if not period > 0.0:
        raise ValueError(f"period must be > 0 (got {period})")
    if not 0.0 <= zeta < 1.0:
        raise ValueError(f"zeta must lie in [0, 1) (got {zeta})")
    K = math.exp(-zeta * math.pi / math.sqrt(1.0 - zeta * zeta))
    half = 0.5 * period
    if method == "zv":
        a = np.array([1.0, K])
    elif method == "zvd":
        a = np.array([1.0, 2.0 * K, K * K])
    elif method == "zvdd":
        a = np.array([1.0, 3.0 * K, 3.0 * K * K, K**3])
    elif method == "ei":
        a = np.array([(1.0 + v_tol) / 4.0, (1.0 - v_tol) / 2.0 * K, (1.0 + v_tol) / 4.0 * K * K])
    else:
        raise ValueError(f"unknown shaper {method!r}: one of {', '.join(SHAPERS)}")
    return half * np.arange(a.size), a / a.sum()


def residual_vibration(
    times: np.ndarray, amps: np.ndarray, omega_n: float | np.ndarray, zeta: float
) -> np.ndarray:
    """Residual vibration of a mode (natural frequency ``omega_n`` [rad/s], damping ``zeta``)
    after the shaped command, as a fraction of the unshaped command's (1: no reduction)."""
    w = np.atleast_1d(np.asarray(omega_n, dtype=float))[:, None]
    wd = w * math.sqrt(1.0 - zeta * zeta)
    e = np.exp(zeta * w * times[None, :])
    c = np.sum(amps * e * np.cos(wd * times[None, :]), axis=1)
    s = np.sum(amps * e * np.sin(wd * times[None, :]), axis=1)
    return np.exp(-zeta * w[:, 0] * times[-1]) * np.hypot(c, s)
