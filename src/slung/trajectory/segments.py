"""Piecewise references for (x, y, z, psi), evaluated in a numba kernel.

A reference is a table, one row per segment: ``[t0, t1, kind, 24 coefficients]``, with
``tau = t - t0`` clamped to ``[0, t1 - t0]`` (before the first segment and after the last the
reference is held). Kinds:

* ``POLY`` (0): each channel x, y, z, psi is ``c0 + c1 tau + ... + c5 tau^5`` (coefficients
  in columns 3-8, 9-14, 15-20, 21-26). Rest-to-rest quintics (minimum jerk) keep position,
  velocity and acceleration continuous.
* ``EIGHT`` (1): a figure-eight (lemniscate of Gerono) ``x = cx + a sin th``,
  ``y = cy + b sin 2 th`` at altitude z and yaw psi, with the phase ``th(tau)`` a quintic
  (columns 3-8: cx, cy, z, a, b, psi; columns 9-14: phase coefficients). Phase segments whose
  rate and acceleration match at the joints keep the path C2.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

__all__ = [
    "EIGHT",
    "NREF",
    "POLY",
    "REF_NAMES",
    "ROW",
    "eight_row",
    "evaluate_into",
    "hold_row",
    "min_jerk_row",
]

REF_NAMES = (
    "x_ref", "y_ref", "z_ref", "psi_ref",
    "vx_ref", "vy_ref", "vz_ref", "dpsi_ref",
    "ax_ref", "ay_ref", "az_ref", "ddpsi_ref",
)  # fmt: skip
"""Reference outputs: position [m] and yaw [rad], their rates and accelerations."""

NREF = 12
ROW = 27
POLY = 0
EIGHT = 1


@njit(cache=True, error_model="numpy")
def _poly(row: np.ndarray, c: int, tau: float) -> tuple[float, float, float]:
    c0 = row[c]
    c1 = row[c + 1]
    c2 = row[c + 2]
    c3 = row[c + 3]
    c4 = row[c + 4]
    c5 = row[c + 5]
    p = c0 + tau * (c1 + tau * (c2 + tau * (c3 + tau * (c4 + tau * c5))))
    v = c1 + tau * (2.0 * c2 + tau * (3.0 * c3 + tau * (4.0 * c4 + tau * 5.0 * c5)))
    a = 2.0 * c2 + tau * (6.0 * c3 + tau * (12.0 * c4 + tau * 20.0 * c5))
    return p, v, a


@njit(cache=True, error_model="numpy")
def evaluate_into(table: np.ndarray, t: float, out: np.ndarray) -> None:
    """Reference at time t [s] into out (REF_NAMES order)."""
    n = table.shape[0]
    i = 0
    while i < n - 1 and t >= table[i, 1]:
        i += 1
    row = table[i]
    tau = t - row[0]
    dur = row[1] - row[0]
    if tau < 0.0:
        tau = 0.0
    if tau > dur:
        tau = dur
    if row[2] == POLY:
        for ch in range(4):
            p, v, a = _poly(row, 3 + 6 * ch, tau)
            out[ch] = p
            out[4 + ch] = v
            out[8 + ch] = a
    else:
        th, thd, thdd = _poly(row, 9, tau)
        a = row[6]
        b = row[7]
        s1 = math.sin(th)
        c1 = math.cos(th)
        s2 = math.sin(2.0 * th)
        c2 = math.cos(2.0 * th)
        out[0] = row[3] + a * s1
        out[1] = row[4] + b * s2
        out[2] = row[5]
        out[3] = row[8]
        out[4] = a * c1 * thd
        out[5] = 2.0 * b * c2 * thd
        out[6] = 0.0
        out[7] = 0.0
        out[8] = a * (c1 * thdd - s1 * thd * thd)
        out[9] = 2.0 * b * (c2 * thdd - 2.0 * s2 * thd * thd)
        out[10] = 0.0
        out[11] = 0.0


def min_jerk_row(t0: float, t1: float, start: np.ndarray, end: np.ndarray) -> np.ndarray:
    """A rest-to-rest minimum-jerk segment from ``start`` to ``end`` (x, y, z, psi) on [t0, t1]."""
    T = t1 - t0
    if not T > 0.0:
        raise ValueError(f"segment duration must be > 0 s (got {T})")
    row = np.zeros(ROW)
    row[0], row[1], row[2] = t0, t1, POLY
    start = np.asarray(start, dtype=float)
    delta = np.asarray(end, dtype=float) - start
    for ch in range(4):
        c = 3 + 6 * ch
        row[c] = start[ch]
        row[c + 3] = 10.0 * delta[ch] / T**3
        row[c + 4] = -15.0 * delta[ch] / T**4
        row[c + 5] = 6.0 * delta[ch] / T**5
    return row


def hold_row(t0: float, t1: float, point: np.ndarray) -> np.ndarray:
    """A segment holding ``point`` (x, y, z, psi) on [t0, t1]."""
    row = np.zeros(ROW)
    row[0], row[1], row[2] = t0, t1, POLY
    for ch in range(4):
        row[3 + 6 * ch] = float(point[ch])
    return row


def eight_row(
    t0: float, t1: float, centre: np.ndarray, a: float, b: float, psi: float, phase: np.ndarray
) -> np.ndarray:
    """A figure-eight segment on [t0, t1] with phase polynomial coefficients ``phase`` (6)."""
    row = np.zeros(ROW)
    row[0], row[1], row[2] = t0, t1, EIGHT
    row[3:6] = centre
    row[6], row[7], row[8] = a, b, psi
    row[9:15] = phase
    return row
