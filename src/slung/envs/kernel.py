"""The batch kernel behind the Gymnasium environments: many independent flights, one action each.

Every environment is a row of flat float64 arrays (state, plant parameters, FLC state, rotor
failure times, goal, action, scratch). One call advances every row not marked ``skip`` by one
agent action: ``substeps`` flight steps (``simulation.step.flight_step``: the engine's own
mixer, actuators, RK4 and ground rules), the action turned into a command at every step; then
the observation and the reward. :func:`step_envs` runs the rows in
parallel threads (``prange``), :func:`step_env` is the same body in one thread (a single env).
Nothing allocates inside; ``NUMBA_DISABLE_JIT=1`` runs the same code.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

from slung.control.base import NAUX
from slung.control.flc import flc_step
from slung.layout import Layout
from slung.plant import layout as ix
from slung.plant.coupled import deriv_h
from slung.sensing.ekf import E_ON, X_XH, ekf_correct, ekf_predict
from slung.sensing.sensors import imu_due, sense
from slung.simulation.step import NSTEP, STEP_SCRATCH, flight_step
from slung.status import SimStatus
from slung.trajectory.segments import (
    NREF,
    REF_AX,
    REF_AY,
    REF_AZ,
    REF_DDPSI,
    REF_DPSI,
    REF_PSI,
    REF_VX,
    REF_X,
    REF_Y,
    REF_Z,
)

__all__ = [
    "ACTION_MODES",
    "NG",
    "NOBS",
    "NSCR",
    "OBS_NAMES",
    "G",
    "observe_envs",
    "step_env",
    "step_envs",
]

ACTION_MODES = {"residual": 0, "rates": 1, "thrusts": 2}

CONFIG = Layout("env config", [
    ("mode", 1, "-"), ("substeps", 1, "-"), ("dt", 1, "s"), ("residual_acc", 1, "m/s^2"),
    ("residual_yaw", 1, "rad"), ("rate_rp", 1, "rad/s"), ("rate_yaw", 1, "rad/s"), ("rate_gain", 1, "rad/s"),
    ("Ixx", 1, "kg m^2"), ("Iyy", 1, "kg m^2"), ("Izz", 1, "kg m^2"),
    ("w_pos", 1, "1/m"), ("w_swing", 1, "1/rad"), ("w_swing_rate", 1, "s/rad"), ("w_action", 1, "-"),
    ("terminal_penalty", 1, "-"), ("arena", 1, "m"),
])  # fmt: skip
"""The configuration array g shared by every row."""
G = CONFIG.field_names
(G_MODE, G_NSUB, G_DT, G_RES_A, G_RES_YAW, G_RATE_RP, G_RATE_Y, G_KW) = CONFIG.at(*G[:8])
(G_IXX, G_IYY, G_IZZ, G_W0, G_W1, G_W2, G_W3, G_PEN, G_ARENA) = CONFIG.at(*G[8:])
NG = CONFIG.size

SCRATCH = Layout("env scratch", [
    ("step", NSTEP, "-"),  # the flight step's own (simulation.step.STEP_SCRATCH)
    ("ref", NREF, "-"), ("cmd", 4, "-"), ("aux", NAUX, "-"), ("thr", 4, "N"),
    ("xh", ix.NX, "-"),  # what the observation and the residual's FLC read: the estimate (EKF)
    ("xd", ix.NX, "-"), ("h_rot", 1, "kg m^2/s"),  # the accelerometer's derivative, the last h_rot
])  # fmt: skip
"""One row's scratch."""
_STEP, _REF, _CMD, _AUX, _THR, _XH, _XD, _HR = SCRATCH.at(
    "step", "ref", "cmd", "aux", "thr", "xh", "xd", "h_rot"
)
_FAILED = _STEP + STEP_SCRATCH.at("failed")
_SU, _SHR = STEP_SCRATCH.at("u", "h_rot")  # in the flight step's own scratch
NSCR = SCRATCH.size

OBS_NAMES = (
    "ex", "ey", "ez", "vx", "vy", "vz", "phi", "theta", "psi", "p", "q", "r",
    "phiL", "thetaL", "dphiL", "dthetaL", "failed1", "failed2", "failed3", "failed4",
)  # fmt: skip
"""Observation entries: goal minus CG position [m], velocity [m/s], ZYX Euler angles [rad] (yaw
wrapped to (-pi, pi]), body rates [rad/s], inertial load angles [rad] and their rates [rad/s],
1.0 for a failed rotor."""
NOBS = 20

_LOST = int(SimStatus.TRACKING_LOST)


@njit(cache=True, error_model="numpy")
def _observe(x: np.ndarray, goal: np.ndarray, failed: np.ndarray, hi: np.ndarray, obs: np.ndarray) -> None:
    """One row's observation, clipped to [-hi, hi]."""
    obs[0] = goal[0] - x[ix.X]
    obs[1] = goal[1] - x[ix.Y]
    obs[2] = goal[2] - x[ix.Z]
    obs[3] = x[ix.VX]
    obs[4] = x[ix.VY]
    obs[5] = x[ix.VZ]
    obs[6] = x[ix.PHI]
    obs[7] = x[ix.THETA]
    obs[8] = math.atan2(math.sin(x[ix.PSI]), math.cos(x[ix.PSI]))
    obs[9] = x[ix.P]
    obs[10] = x[ix.Q]
    obs[11] = x[ix.R]
    obs[12] = x[ix.PHIL]
    obs[13] = x[ix.THETAL]
    obs[14] = x[ix.DPHIL]
    obs[15] = x[ix.DTHETAL]
    for j in range(4):
        obs[16 + j] = failed[j]
    for j in range(NOBS):  # a diverged row is terminated; its observation stays in bounds
        v = obs[j]
        if v != v:
            v = hi[j]
        obs[j] = min(hi[j], max(-hi[j], v))


@njit(cache=True, error_model="numpy")
def _command(
    g: np.ndarray, c: np.ndarray, p: np.ndarray, cs: np.ndarray, t: float, x: np.ndarray,
    a: np.ndarray, mode: int, ref: np.ndarray, cmd: np.ndarray, aux: np.ndarray,
) -> None:  # fmt: skip
    """The command for action a at state x: rotor thrusts [N] (mode 2) or (u, tau) for the
    mixer (``ref``: the residual mode's reference, filled once per action)."""
    if mode == 2:  # the four rotor thrusts, [-1, 1] -> [T_lo, T_max]
        for j in range(4):
            lo = p[ix.P_TLO + j]
            cmd[j] = lo + 0.5 * (a[j] + 1.0) * (p[ix.P_TMAX] - lo)
    elif mode == 0:  # residual on the FLC's outer loop
        flc_step(c, cs, t, x, ref, cmd, aux)
    else:  # collective thrust [0, 4 T_max] and body rates through a rate loop
        wp = g[G_RATE_RP] * a[1]
        wq = g[G_RATE_RP] * a[2]
        wr = g[G_RATE_Y] * a[3]
        ixx, iyy, izz, kw = g[G_IXX], g[G_IYY], g[G_IZZ], g[G_KW]
        pp, qq, rr = x[ix.P], x[ix.Q], x[ix.R]
        cmd[0] = 0.5 * (a[0] + 1.0) * 4.0 * p[ix.P_TMAX]
        cmd[1] = ixx * kw * (wp - pp) + (izz - iyy) * qq * rr  # + w x (J w)
        cmd[2] = iyy * kw * (wq - qq) + (ixx - izz) * pp * rr
        cmd[3] = izz * kw * (wr - rr) + (iyy - ixx) * pp * qq


@njit(cache=True, error_model="numpy")
def _advance_row(
    g: np.ndarray, lim: np.ndarray, hi: np.ndarray, c: np.ndarray, x: np.ndarray, p: np.ndarray,
    cs: np.ndarray, fail_t: np.ndarray, t: np.ndarray, i: int, goal: np.ndarray, a: np.ndarray,
    s: np.ndarray, obs: np.ndarray, rew: np.ndarray, status: np.ndarray, act: np.ndarray,
    ast: np.ndarray, wind: np.ndarray, wind_table: np.ndarray, sp: np.ndarray, ss: np.ndarray,
    meas: np.ndarray, ep: np.ndarray, xe: np.ndarray,
) -> None:  # fmt: skip
    """One action of row i: substeps flight steps (``simulation.step``), then its observation,
    reward and status. With the EKF (ep[E_ON] = 1) each step first measures and corrects the
    estimate, which the command and the observation then read (the reward judges the truth)."""
    dt = g[G_DT]
    mode = int(g[G_MODE])
    ref, cmd, aux = s[_REF : _REF + NREF], s[_CMD : _CMD + 4], s[_AUX : _AUX + NAUX]
    step_s = s[_STEP : _STEP + NSTEP]
    if mode == 0:  # the residual's reference: a hold at the goal plus the action's accelerations
        ref[REF_X] = goal[0]
        ref[REF_Y] = goal[1]
        ref[REF_Z] = goal[2]
        ref[REF_PSI] = goal[3] + g[G_RES_YAW] * a[3]
        for j in range(REF_VX, REF_DPSI + 1):
            ref[j] = 0.0
        ref[REF_AX] = g[G_RES_A] * a[0]
        ref[REF_AY] = g[G_RES_A] * a[1]
        ref[REF_AZ] = g[G_RES_A] * a[2]
        ref[REF_DDPSI] = 0.0
    code = -1
    estimating = ep[E_ON] != 0.0
    xh = s[_XH : _XH + ix.NX]
    xc = xh if estimating else x
    for _ in range(int(g[G_NSUB])):
        ti = t[i]
        if estimating:
            k = round(ti / dt)
            if imu_due(sp, k):  # the accelerometer's: the acceleration under the inputs held now
                deriv_h(x, step_s[_SU : _SU + 4], s[_HR], p, s[_XD : _XD + ix.NX])
            sense(sp, ss, meas, k, x, s[_XD : _XD + ix.NX], p)
            ekf_correct(ep, xe, sp, meas, k)
            for j in range(ix.NX):
                xh[j] = xe[X_XH + j]
        _command(g, c, p, cs, ti, xc, a, mode, ref, cmd, aux)
        code, _clipped = flight_step(p, lim, act, ast, fail_t, wind, wind_table, ti, dt, cmd, mode == 2, x,
                                     goal[2], step_s)  # fmt: skip
        if estimating:
            s[_HR] = step_s[_SHR]
            ekf_predict(ep, xe, act, cmd, mode == 2)
        t[i] = ti + dt
        if code < 0:
            e2 = (goal[0] - x[ix.X]) ** 2 + (goal[1] - x[ix.Y]) ** 2 + (goal[2] - x[ix.Z]) ** 2
            if e2 > g[G_ARENA] * g[G_ARENA]:
                code = _LOST
        if code >= 0:
            break
    status[i] = code
    _observe(xc, goal, s[_FAILED : _FAILED + 4], hi, obs)
    e = math.sqrt((goal[0] - x[ix.X]) ** 2 + (goal[1] - x[ix.Y]) ** 2 + (goal[2] - x[ix.Z]) ** 2)
    sw = math.sqrt(x[ix.PHIL] ** 2 + x[ix.THETAL] ** 2)
    dsw = math.sqrt(x[ix.DPHIL] ** 2 + x[ix.DTHETAL] ** 2)
    a2 = a[0] * a[0] + a[1] * a[1] + a[2] * a[2] + a[3] * a[3]
    cost = g[G_W0] * e + g[G_W1] * sw + g[G_W2] * dsw + g[G_W3] * a2
    r = math.exp(-cost) if cost == cost else 0.0
    rew[i] = r - g[G_PEN] if code >= 0 else r


@njit(cache=True, parallel=True, error_model="numpy")
def step_envs(
    g: np.ndarray, lim: np.ndarray, hi: np.ndarray, c: np.ndarray, x: np.ndarray, p: np.ndarray,
    cs: np.ndarray, fail_t: np.ndarray, t: np.ndarray, goal: np.ndarray, a: np.ndarray,
    skip: np.ndarray, scr: np.ndarray, obs: np.ndarray, rew: np.ndarray, status: np.ndarray,
    act: np.ndarray, ast: np.ndarray, wind: np.ndarray, wind_table: np.ndarray, sp: np.ndarray,
    ss: np.ndarray, meas: np.ndarray, ep: np.ndarray, xe: np.ndarray,
) -> None:  # fmt: skip
    """Advance every row i with skip[i] == 0 by one action a[i], rows in parallel threads (act,
    ast[i]: the actuators' parameters and row i's state; wind, wind_table: ``wind.field``'s,
    still air with W_VARY = 0: a row's steady wind is in its plant array)."""
    for i in prange(x.shape[0]):
        if skip[i] == 0:
            _advance_row(g, lim, hi, c, x[i], p[i], cs[i], fail_t[i], t, i, goal[i], a[i], scr[i],
                         obs[i], rew, status, act, ast[i], wind, wind_table, sp, ss[i], meas[i], ep,
                         xe[i])  # fmt: skip


@njit(cache=True, error_model="numpy")
def step_env(
    g: np.ndarray, lim: np.ndarray, hi: np.ndarray, c: np.ndarray, x: np.ndarray, p: np.ndarray,
    cs: np.ndarray, fail_t: np.ndarray, t: np.ndarray, goal: np.ndarray, a: np.ndarray,
    skip: np.ndarray, scr: np.ndarray, obs: np.ndarray, rew: np.ndarray, status: np.ndarray,
    act: np.ndarray, ast: np.ndarray, wind: np.ndarray, wind_table: np.ndarray, sp: np.ndarray,
    ss: np.ndarray, meas: np.ndarray, ep: np.ndarray, xe: np.ndarray,
) -> None:  # fmt: skip
    """:func:`step_envs` in this thread (a single env: no thread pool to wake; numba caches a
    function once, so the two are separate definitions)."""
    for i in range(x.shape[0]):
        if skip[i] == 0:
            _advance_row(g, lim, hi, c, x[i], p[i], cs[i], fail_t[i], t, i, goal[i], a[i], scr[i],
                         obs[i], rew, status, act, ast[i], wind, wind_table, sp, ss[i], meas[i], ep,
                         xe[i])  # fmt: skip


@njit(cache=True, error_model="numpy")
def observe_envs(
    x: np.ndarray, goal: np.ndarray, fail_t: np.ndarray, t: np.ndarray, hi: np.ndarray, rows: np.ndarray,
    obs: np.ndarray,
) -> None:  # fmt: skip
    """The observation of each row in ``rows`` (after a reset)."""
    failed = np.zeros(4)
    for i in rows:
        for j in range(4):
            failed[j] = 1.0 if t[i] >= fail_t[i, j] else 0.0
        _observe(x[i], goal[i], failed, hi, obs[i])
