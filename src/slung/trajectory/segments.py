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
* ``C4`` (2): a rest-to-rest leg from ``a`` (columns 3-6: x, y, z, psi) to ``b`` (7-10) along
  ``a + (b - a) s(tau / T)``, ``s`` the **C4 plateau** shape: its acceleration rises to a
  plateau over the first 15 % of the leg through the quintic smoothstep, crosses to the
  opposite plateau over the middle 30 % and returns over the last 15 % (``C4_RAMP``), so jerk
  and snap are continuous and zero at both ends (what a load path needs for the vehicle's
  reference from flatness, ``trajectory.load_plan``) and the peak acceleration is 5.61 D/T^2,
  below a minimum-jerk leg's 5.77 (a 9th-order polynomial leg peaks at 9.4).
* ``LINEAR`` (3): each of the 12 outputs is ``c0 + c1 tau`` (columns 3-26 in pairs): a sampled
  reference (the vehicle's, planned from the load's path), linear between samples.

The row is found by bisection, so sampled references of many rows cost O(log n) a step.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from slung.layout import Layout

__all__ = [
    "C4",
    "C4_BREAKS",
    "C4_COEF",
    "C4_RAMP",
    "EIGHT",
    "LINEAR",
    "NREF",
    "POLY",
    "REF",
    "REF_NAMES",
    "ROW",
    "c4_row",
    "c4_shape",
    "eight_row",
    "evaluate_into",
    "hold_row",
    "linear_rows",
    "min_jerk_row",
]

REF = Layout("reference", [
    ("x_ref", 1, "m"), ("y_ref", 1, "m"), ("z_ref", 1, "m"), ("psi_ref", 1, "rad"),
    ("vx_ref", 1, "m/s"), ("vy_ref", 1, "m/s"), ("vz_ref", 1, "m/s"), ("dpsi_ref", 1, "rad/s"),
    ("ax_ref", 1, "m/s^2"), ("ay_ref", 1, "m/s^2"), ("az_ref", 1, "m/s^2"), ("ddpsi_ref", 1, "rad/s^2"),
])  # fmt: skip
"""The reference array every controller reads: position [m] and yaw [rad], their rates and
accelerations (``REF_*`` offsets)."""
REF_NAMES = REF.names
(REF_X, REF_Y, REF_Z, REF_PSI, REF_VX, REF_VY, REF_VZ, REF_DPSI, REF_AX, REF_AY, REF_AZ, REF_DDPSI) = REF.at(
    *REF.field_names
)
NREF = REF.size
ROW = 27
POLY = 0
EIGHT = 1
C4 = 2
LINEAR = 3

C4_RAMP = 0.15
"""Fraction of a C4 leg over which its acceleration ramps up (and down, and back)."""


def _c4_shape(r: float) -> tuple[np.ndarray, np.ndarray]:
    """Breaks (6) and, per piece k, the ascending coefficients (5, 8) of s(b_k + x), x = u - b_k
    (local coordinates keep them well conditioned)."""
    from numpy.polynomial import Polynomial

    smooth = Polynomial([0.0, 0.0, 0.0, 10.0, -15.0, 6.0])  # quintic smoothstep on [0, 1]

    def at(b: float, w: float) -> Polynomial:
        return Polynomial([-b / w, 1.0 / w])

    breaks = [0.0, r, 0.5 - r, 0.5 + r, 1.0 - r, 1.0]
    one = Polynomial([1.0])
    acc = [
        smooth(at(0.0, r)),
        one,
        1.0 - 2.0 * smooth(at(0.5 - r, 2.0 * r)),
        -one,
        smooth(at(1.0 - r, r)) - 1.0,
    ]
    v0 = s0 = 0.0
    pos = []
    for k, a in enumerate(acc):
        v = a.integ(lbnd=breaks[k], k=v0)
        s = v.integ(lbnd=breaks[k], k=s0)
        pos.append(s)
        v0, s0 = v(breaks[k + 1]), s(breaks[k + 1])
    coef = np.zeros((5, 8))
    for k, s in enumerate(pos):
        local = s(Polynomial([breaks[k], 1.0])) / s0  # normalised: s(1) = 1
        coef[k, : local.coef.size] = local.coef
    return np.array(breaks), coef


C4_BREAKS, C4_COEF = _c4_shape(C4_RAMP)
"""The C4 plateau shape: s(u) = C4_COEF[k] . x^(0..7), x = u - C4_BREAKS[k], on piece k."""


@njit(cache=True, error_model="numpy")
def c4_shape(u: float) -> tuple[float, float, float]:
    """s(u), s'(u), s''(u) of the C4 plateau shape (u in [0, 1])."""
    k = 0
    while k < 4 and u > C4_BREAKS[k + 1]:
        k += 1
    c = C4_COEF[k]
    x = u - C4_BREAKS[k]
    s = 0.0
    s1 = 0.0
    s2 = 0.0
    for i in range(7, -1, -1):  # Horner with the first two derivatives
        s2 = s2 * x + 2.0 * s1
        s1 = s1 * x + s
        s = s * x + c[i]
    return s, s1, s2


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
    lo = 0
    hi = n - 1
    while lo < hi:  # the first row whose end is after t (the last row if none)
        mid = (lo + hi) // 2
        if t >= table[mid, 1]:
            lo = mid + 1
        else:
            hi = mid
    row = table[lo]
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
    elif row[2] == LINEAR:
        for j in range(NREF):
            out[j] = row[3 + 2 * j] + row[4 + 2 * j] * tau
    elif row[2] == C4:
        s, s1, s2 = c4_shape(tau / dur)
        for ch in range(4):
            d = row[7 + ch] - row[3 + ch]
            out[ch] = row[3 + ch] + d * s
            out[4 + ch] = d * s1 / dur
            out[8 + ch] = d * s2 / (dur * dur)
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


def c4_row(t0: float, t1: float, start: np.ndarray, end: np.ndarray) -> np.ndarray:
    """A rest-to-rest C4 segment (zero derivatives up to snap at both ends) on [t0, t1]."""
    if not t1 - t0 > 0.0:
        raise ValueError(f"segment duration must be > 0 s (got {t1 - t0})")
    row = np.zeros(ROW)
    row[0], row[1], row[2] = t0, t1, C4
    row[3:7] = np.asarray(start, dtype=float)
    row[7:11] = np.asarray(end, dtype=float)
    return row


def linear_rows(t: np.ndarray, values: np.ndarray) -> np.ndarray:
    """Rows of a sampled reference: ``values`` (n, 12) at times ``t`` (n), linear between."""
    n = t.size - 1
    rows = np.zeros((n, ROW))
    rows[:, 0], rows[:, 1], rows[:, 2] = t[:-1], t[1:], LINEAR
    slope = np.diff(values, axis=0) / np.diff(t)[:, None]
    rows[:, 3::2] = values[:-1]
    rows[:, 4::2] = slope
    return rows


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
