"""The batch kernel behind the Gymnasium environments: many independent flights, one action each.

Every environment is a row of flat float64 arrays (state, plant parameters, FLC state, rotor
failure times, goal, action, scratch). One call advances every row not marked ``skip`` by one
agent action: ``substeps`` RK4 steps of the plant (``simulation.loop.rk4_step``, the engine's
own integrator and mixer), the action turned into rotor thrusts at every step, the limits
checked after each; then the observation and the reward. :func:`step_envs` runs the rows in
parallel threads (``prange``), :func:`step_env` is the same body in one thread (a single env).
Nothing allocates inside; ``NUMBA_DISABLE_JIT=1`` runs the same code.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

from slung.control.flc import flc_step
from slung.plant import layout as ix
from slung.plant.rotors import mix_into, net_rotor_momentum, unmix_into
from slung.simulation.loop import check_limits, rk4_step
from slung.status import SimStatus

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

# configuration array g
(G_MODE, G_NSUB, G_DT, G_RES_A, G_RES_YAW, G_RATE_RP, G_RATE_Y, G_KW) = range(8)
(G_IXX, G_IYY, G_IZZ, G_W0, G_W1, G_W2, G_W3, G_PEN, G_ARENA) = range(8, 17)
NG = 17
G = ("mode", "substeps", "dt", "residual_acc", "residual_yaw", "rate_rp", "rate_yaw", "rate_gain",
     "Ixx", "Iyy", "Izz", "w_pos", "w_swing", "w_swing_rate", "w_action", "terminal_penalty",
     "arena")  # fmt: skip

# scratch row layout
_XN, _K1, _K2, _K3, _K4, _XT = 0, 16, 32, 48, 64, 80
_REF, _CMD, _AUX, _THR, _U, _FAILED, _KIN = 96, 108, 112, 132, 136, 140, 144
NSCR = 150

OBS_NAMES = (
    "ex", "ey", "ez", "vx", "vy", "vz", "phi", "theta", "psi", "p", "q", "r",
    "phiL", "thetaL", "dphiL", "dthetaL", "failed1", "failed2", "failed3", "failed4",
)  # fmt: skip
"""Observation entries: goal minus CG position [m], velocity [m/s], ZYX Euler angles [rad] (yaw
wrapped to (-pi, pi]), body rates [rad/s], inertial load angles [rad] and their rates [rad/s],
1.0 for a failed rotor."""
NOBS = 20

_CRASHED = int(SimStatus.CRASHED)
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
    a: np.ndarray, mode: int, ref: np.ndarray, cmd: np.ndarray, aux: np.ndarray, thr: np.ndarray,
    failed: np.ndarray, u: np.ndarray,
) -> None:  # fmt: skip
    """The rotor thrusts ``thr`` and plant inputs ``u`` for action a at state x (``ref``: the
    residual mode's reference, filled once per action)."""
    if mode == 2:  # the four rotor thrusts, [-1, 1] -> [T_lo, T_max]
        for j in range(4):
            lo = p[ix.P_TLO + j]
            thr[j] = 0.0 if failed[j] != 0.0 else lo + 0.5 * (a[j] + 1.0) * (p[ix.P_TMAX] - lo)
    else:
        if mode == 0:  # residual on the FLC's outer loop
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
        unmix_into(p, cmd, failed, thr)
    mix_into(p, thr, u)


@njit(cache=True, error_model="numpy")
def _advance_row(
    g: np.ndarray, lim: np.ndarray, hi: np.ndarray, c: np.ndarray, x: np.ndarray, p: np.ndarray,
    cs: np.ndarray, fail_t: np.ndarray, t: np.ndarray, i: int, goal: np.ndarray, a: np.ndarray,
    s: np.ndarray, obs: np.ndarray, rew: np.ndarray, status: np.ndarray,
) -> None:  # fmt: skip
    """One action of row i: substeps RK4 steps, then its observation, reward and status."""
    dt = g[G_DT]
    mode = int(g[G_MODE])
    xn, k1, k2, k3, k4 = (
        s[_XN : _XN + 16],
        s[_K1 : _K1 + 16],
        s[_K2 : _K2 + 16],
        s[_K3 : _K3 + 16],
        s[_K4 : _K4 + 16],
    )
    xt, kin, ref, cmd = s[_XT : _XT + 16], s[_KIN : _KIN + 6], s[_REF : _REF + 12], s[_CMD : _CMD + 4]
    aux, thr, u, failed = s[_AUX : _AUX + 20], s[_THR : _THR + 4], s[_U : _U + 4], s[_FAILED : _FAILED + 4]
    if mode == 0:  # the residual's reference: a hold at the goal plus the action's accelerations
        ref[0] = goal[0]
        ref[1] = goal[1]
        ref[2] = goal[2]
        ref[3] = goal[3] + g[G_RES_YAW] * a[3]
        for j in range(4, 8):
            ref[j] = 0.0
        ref[8] = g[G_RES_A] * a[0]
        ref[9] = g[G_RES_A] * a[1]
        ref[10] = g[G_RES_A] * a[2]
        ref[11] = 0.0
    code = -1
    for _ in range(int(g[G_NSUB])):
        ti = t[i]
        for j in range(4):
            failed[j] = 1.0 if ti >= fail_t[j] else 0.0
        _command(g, c, p, cs, ti, x, a, mode, ref, cmd, aux, thr, failed, u)
        h_rot = net_rotor_momentum(p, u[0], u[1], u[2], u[3])
        rk4_step(x, u, h_rot, p, dt, xn, k1, k2, k3, k4, xt)
        for j in range(ix.NX):
            x[j] = xn[j]
        t[i] = ti + dt
        if x[ix.Z] <= 0.0:
            code = _CRASHED
        else:
            code = check_limits(x, p, lim, kin)
            if code < 0:
                e2 = (goal[0] - x[ix.X]) ** 2 + (goal[1] - x[ix.Y]) ** 2 + (goal[2] - x[ix.Z]) ** 2
                if e2 > g[G_ARENA] * g[G_ARENA]:
                    code = _LOST
        if code >= 0:
            break
    status[i] = code
    _observe(x, goal, failed, hi, obs)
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
    cs: np.ndarray, fail_t: np.ndarray, t: np.ndarray, goal: np.ndarray, act: np.ndarray,
    skip: np.ndarray, scr: np.ndarray, obs: np.ndarray, rew: np.ndarray, status: np.ndarray,
) -> None:  # fmt: skip
    """Advance every row i with skip[i] == 0 by one action, rows in parallel threads."""
    for i in prange(x.shape[0]):
        if skip[i] == 0:
            _advance_row(g, lim, hi, c, x[i], p[i], cs[i], fail_t[i], t, i, goal[i], act[i], scr[i],
                         obs[i], rew, status)  # fmt: skip


@njit(cache=True, error_model="numpy")
def step_env(
    g: np.ndarray, lim: np.ndarray, hi: np.ndarray, c: np.ndarray, x: np.ndarray, p: np.ndarray,
    cs: np.ndarray, fail_t: np.ndarray, t: np.ndarray, goal: np.ndarray, act: np.ndarray,
    skip: np.ndarray, scr: np.ndarray, obs: np.ndarray, rew: np.ndarray, status: np.ndarray,
) -> None:  # fmt: skip
    """:func:`step_envs` in this thread (a single env: no thread pool to wake; numba caches a
    function once, so the two are separate definitions)."""
    for i in range(x.shape[0]):
        if skip[i] == 0:
            _advance_row(g, lim, hi, c, x[i], p[i], cs[i], fail_t[i], t, i, goal[i], act[i], scr[i],
                         obs[i], rew, status)  # fmt: skip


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
