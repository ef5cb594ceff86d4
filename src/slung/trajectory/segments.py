"""Piecewise-quintic references for (x, y, z, psi), evaluated in a numba kernel.

A reference is a table, one row per segment: ``[t0, t1, c_x0..c_x5, c_y0..c_y5, c_z0..c_z5,
c_psi0..c_psi5]`` with each channel ``c0 + c1 tau + ... + c5 tau^5``, ``tau = t - t0`` clamped to
``[0, t1 - t0]``. Before the first segment and after the last the reference is held.
Rest-to-rest quintics (minimum jerk) keep position, velocity and acceleration continuous.
"""

from __future__ import annotations

import numpy as np
from numba import njit

__all__ = ["NREF", "REF_NAMES", "ROW", "evaluate_into", "hold_row", "min_jerk_row"]

REF_NAMES = (
    "x_ref", "y_ref", "z_ref", "psi_ref",
    "vx_ref", "vy_ref", "vz_ref", "dpsi_ref",
    "ax_ref", "ay_ref", "az_ref", "ddpsi_ref",
)  # fmt: skip
"""Reference outputs: position [m] and yaw [rad], their rates and accelerations."""

NREF = 12
ROW = 26


@njit(cache=True, error_model="numpy")
def evaluate_into(table: np.ndarray, t: float, out: np.ndarray) -> None:
    """Reference at time t [s] into out (REF_NAMES order)."""
    n = table.shape[0]
    i = 0
    while i < n - 1 and t >= table[i, 1]:
        i += 1
    tau = t - table[i, 0]
    dur = table[i, 1] - table[i, 0]
    if tau < 0.0:
        tau = 0.0
    if tau > dur:
        tau = dur
    for ch in range(4):
        c = 2 + 6 * ch
        c0 = table[i, c]
        c1 = table[i, c + 1]
        c2 = table[i, c + 2]
        c3 = table[i, c + 3]
        c4 = table[i, c + 4]
        c5 = table[i, c + 5]
        out[ch] = c0 + tau * (c1 + tau * (c2 + tau * (c3 + tau * (c4 + tau * c5))))
        out[4 + ch] = c1 + tau * (2.0 * c2 + tau * (3.0 * c3 + tau * (4.0 * c4 + tau * 5.0 * c5)))
        out[8 + ch] = 2.0 * c2 + tau * (6.0 * c3 + tau * (12.0 * c4 + tau * 20.0 * c5))


def min_jerk_row(t0: float, t1: float, start: np.ndarray, end: np.ndarray) -> np.ndarray:
    """A rest-to-rest minimum-jerk segment from ``start`` to ``end`` (x, y, z, psi) over [t0, t1]."""
    T = t1 - t0
    if not T > 0.0:
        raise ValueError(f"segment duration must be > 0 s (got {T})")
    row = np.zeros(ROW)
    row[0], row[1] = t0, t1
    start = np.asarray(start, dtype=float)
    delta = np.asarray(end, dtype=float) - start
    for ch in range(4):
        c = 2 + 6 * ch
        row[c] = start[ch]
        row[c + 3] = 10.0 * delta[ch] / T**3
        row[c + 4] = -15.0 * delta[ch] / T**4
        row[c + 5] = 6.0 * delta[ch] / T**5
    return row


def hold_row(t0: float, t1: float, point: np.ndarray) -> np.ndarray:
    """A segment holding ``point`` (x, y, z, psi) over [t0, t1]."""
    row = np.zeros(ROW)
    row[0], row[1] = t0, t1
    for ch in range(4):
        row[2 + 6 * ch] = float(point[ch])
    return row
