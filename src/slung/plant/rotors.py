"""Rotor geometry, the mixer and its inverse (thesis eq. 4.12, corrected per physics.md U5/U6).

Rotor positions in body FLU axes: r1 = (-l, 0, 0) rear, r2 = (0, -l, 0) right,
r3 = (+l, 0, 0) front, r4 = (0, +l, 0) left. Rotors 1 and 3 spin about -z_B, rotors 2 and 4
about +z_B (U5: the yaw row of 4.12 requires it). Each rotor pushes T_i >= 0 along +z_B and
reacts with the yaw torque -s_i d T_i. The mixer matrix is derived from this geometry, never
typed in, and maps thrusts to (u, tau_p, tau_q, tau_r) (the order of INPUT_NAMES).
"""

from __future__ import annotations

import functools
import math

import numpy as np
from numba import njit

from slung.plant.layout import P_B, P_GAMMA, P_GINV, P_IR, P_SPIN, P_TLO, P_TMAX

__all__ = [
    "CLIP_TOL",
    "SPIN",
    "mix",
    "mixer_matrix",
    "rotor_momentum",
    "rotor_positions",
    "rotor_speeds",
    "unmix",
]

CLIP_TOL = 1e-9
"""A thrust demand beyond a limit by less than this fraction of thrust_max is rounding, not
saturation (it is clipped, but not counted)."""

SPIN = np.array([-1.0, 1.0, -1.0, 1.0])
"""Spin sense s_i of rotors 1..4: +1 spins about +z_B (physics.md U5)."""


def rotor_positions(l: float) -> np.ndarray:
    """Rotor hub positions r_i, shape (4, 3), body FLU axes [m] (physics.md U6)."""
    return np.array([[-l, 0.0, 0.0], [0.0, -l, 0.0], [l, 0.0, 0.0], [0.0, l, 0.0]])


def mixer_matrix(l: float, d: float) -> np.ndarray:
    """Gamma, shape (4, 4): thrusts [N] -> (u [N], tau_p, tau_q, tau_r [N m]).

    Column i is (1, r_i x e3, -s_i d): the force along +z_B, its moment about the CG and the
    rotor's reaction torque. Equals eq. 4.12 (rows reordered, columns as thrusts, U6).
    """
    return _mixer(float(l), float(d)).copy()


@functools.lru_cache(maxsize=64)
def _mixer(l: float, d: float) -> np.ndarray:
    r = rotor_positions(l)
    e3 = np.array([0.0, 0.0, 1.0])
    gamma = np.empty((4, 4))
    for i in range(4):
        gamma[0, i] = 1.0
        gamma[1:4, i] = np.cross(r[i], e3)
        gamma[3, i] += -SPIN[i] * d
    return gamma


@njit(cache=True, error_model="numpy")
def mix_into(p: np.ndarray, thrusts: np.ndarray, cmd: np.ndarray) -> None:
    """cmd[:] = Gamma @ thrusts, with Gamma from the plant parameter array ``p``."""
    for i in range(4):
        s = 0.0
        for j in range(4):
            s += p[P_GAMMA + 4 * i + j] * thrusts[j]
        cmd[i] = s


@njit(cache=True, error_model="numpy")
def unmix_into(p: np.ndarray, cmd: np.ndarray, failed: np.ndarray, thrusts: np.ndarray) -> int:
    """thrusts[:] = Gamma^-1 @ cmd within the limits [T_lo_i, thrust_max]; failed rotors give 0.

    T_lo_i is 0, or -thrust_reverse_max for a reversible rotor. With all four rotors working,
    yaw torque is given up first (desaturation, as flight stacks such as PX4 do): tau_r is
    scaled down until no rotor is pushed past a limit by it, so that the collective thrust and
    the roll and pitch torques are delivered whenever they are feasible without yaw; what is
    still out of range is then clipped. After a rotor failure the command is clipped as it is
    (the fault-tolerant laws allocate around the dead rotor themselves).
    Returns 1 when the command could not be delivered as asked (yaw reduced or a working
    rotor clipped by more than ``CLIP_TOL`` thrust_max: rounding is not saturation), else 0.
    """
    tmax = p[P_TMAX]
    tol = CLIP_TOL * tmax
    healthy = True
    for i in range(4):
        if failed[i] != 0.0:
            healthy = False
    scale = 1.0  # fraction of the yaw torque delivered
    if healthy:
        for i in range(4):
            t0 = p[P_GINV + 4 * i] * cmd[0] + p[P_GINV + 4 * i + 1] * cmd[1] + p[P_GINV + 4 * i + 2] * cmd[2]
            gy = p[P_GINV + 4 * i + 3] * cmd[3]
            lo = p[P_TLO + i]
            if gy > 0.0 and t0 + gy > tmax + tol:
                scale = min(scale, max(0.0, (tmax - t0) / gy))
            elif gy < 0.0 and t0 + gy < lo - tol:
                scale = min(scale, max(0.0, (lo - t0) / gy))
    clipped = 1 if scale < 1.0 else 0
    for i in range(4):
        s = (
            p[P_GINV + 4 * i] * cmd[0]
            + p[P_GINV + 4 * i + 1] * cmd[1]
            + p[P_GINV + 4 * i + 2] * cmd[2]
            + p[P_GINV + 4 * i + 3] * cmd[3] * scale
        )
        lo = p[P_TLO + i]
        if failed[i] != 0.0:
            s = 0.0
        elif s < lo:
            if s < lo - tol:
                clipped = 1
            s = lo
        elif s > tmax:
            if s > tmax + tol:
                clipped = 1
            s = tmax
        thrusts[i] = s
    return clipped


@njit(cache=True, error_model="numpy")
def net_rotor_momentum(p: np.ndarray, u: float, tau_p: float, tau_q: float, tau_r: float) -> float:
    """h = I_r sum_i s_i Omega_i [kg m^2/s] along +z_B, from the thrusts the inputs imply (U5).

    A negative thrust (a reversible rotor) spins the rotor backwards: Omega = -sqrt(-T / b).
    """
    if p[P_IR] == 0.0:
        return 0.0
    h = 0.0
    for i in range(4):
        t = (
            p[P_GINV + 4 * i] * u
            + p[P_GINV + 4 * i + 1] * tau_p
            + p[P_GINV + 4 * i + 2] * tau_q
            + p[P_GINV + 4 * i + 3] * tau_r
        )
        if t > 0.0:
            h += p[P_SPIN + i] * math.sqrt(t / p[P_B])
        elif t < 0.0:
            h -= p[P_SPIN + i] * math.sqrt(-t / p[P_B])
    return p[P_IR] * h


# --- Python-level conveniences (vectorised, allocate freely) ---


def mix(thrusts: np.ndarray, l: float, d: float) -> np.ndarray:
    """(u, tau_p, tau_q, tau_r) from rotor thrusts, shape (..., 4)."""
    return np.asarray(thrusts, dtype=float) @ mixer_matrix(l, d).T


def unmix(
    cmd: np.ndarray,
    l: float,
    d: float,
    thrust_max: float = math.inf,
    failed: np.ndarray | None = None,
    thrust_min: float | np.ndarray = 0.0,
) -> np.ndarray:
    """Rotor thrusts [N] from (u, tau_p, tau_q, tau_r), each clipped to [thrust_min, thrust_max].

    ``failed``: optional mask of 4 booleans; a failed rotor gives zero thrust. ``thrust_min``
    (default 0) may be an array of 4 lower limits (negative for reversible rotors).
    """
    t = np.asarray(cmd, dtype=float) @ np.linalg.inv(mixer_matrix(l, d)).T
    t = np.clip(t, thrust_min, thrust_max)
    if failed is not None:
        t = np.where(np.asarray(failed, dtype=bool), 0.0, t)
    return t


def rotor_speeds(thrusts: np.ndarray, b: float) -> np.ndarray:
    """Rotor speeds Omega_i = sqrt(T_i / b) [rad/s]; a negative thrust (reversible rotor) spins
    backwards, Omega = -sqrt(-T / b)."""
    t = np.asarray(thrusts, dtype=float)
    return np.sign(t) * np.sqrt(np.abs(t) / b)


def rotor_momentum(thrusts: np.ndarray, b: float, I_r: float) -> np.ndarray:
    """Net rotor angular momentum along +z_B, I_r sum s_i Omega_i [kg m^2/s] (U5)."""
    return I_r * rotor_speeds(thrusts, b) @ SPIN
