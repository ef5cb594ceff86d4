"""The compiled simulation loop: fixed-step RK4, sampled controller, mixer, events, status.

Everything per step runs here over preallocated flat float64 arrays; nothing allocates inside
the loop. The loop can run to the end in one call (built-in controllers, dispatched by kind) or
stop at each control sample and hand back to Python (external controllers): both use this one
loop, so the semantics are identical.

Ground contact (docs/engine.md): the ground is the plane z = 0 for the vehicle's CG. A vehicle
resting there stays put (velocities and rates zero) until a step would lift it. An airborne
vehicle reaching z <= 0 has landed if |vz| <= land_vz, horizontal speed <= land_vh and tilt
<= land_tilt, else crashed; either ends the run. A load reaching z_L <= 0 ends the run.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from slung.control.antiswing import A_ON, shape_reference
from slung.control.dispatch import controller_step
from slung.plant import layout as ix
from slung.plant.coupled import deriv_h, load_force_into
from slung.plant.rotors import CLIP_TOL, mix_into, net_rotor_momentum, unmix_into
from slung.status import SimStatus
from slung.trajectory.segments import evaluate_into

__all__ = ["ES", "LIM", "NES", "NSCRATCH", "rk4_step", "run_loop"]

# limits array
LIM_ATT, LIM_CABLE, LIM_VZ, LIM_VH, LIM_TILT, LIM_BOUND, LIM_GROUND, LIM_LOAD_VZ, LIM_TRACK = range(9)
LIM = ("att_max", "cable_max", "land_vz", "land_vh", "land_tilt", "bound", "ground", "load_set_down_vz",
       "track_max")  # fmt: skip

# engine state (persists between calls of run_loop): step, samples logged, ground contact,
# status, done; then counters in steps: steps with the command not delivered (saturated), the
# current and the longest run of such steps, the current and the longest run of steps with the
# position error above track_max, steps with a working rotor at a thrust limit
ES_K, ES_NLOG, ES_ON_GROUND, ES_STATUS, ES_DONE = range(5)
ES_SAT_N, ES_SAT_RUN, ES_SAT_MAX, ES_TRK_RUN, ES_TRK_MAX, ES_LIM_N = range(5, 11)
ES = ("k", "n_logged", "on_ground", "status", "done", "sat_steps", "sat_run", "sat_longest",
      "track_run", "track_longest", "at_limit_steps")  # fmt: skip
NES = 11
AT_LIMIT_TOL = CLIP_TOL
"""A thrust within this fraction of thrust_max of a limit counts as at the limit."""
NSCRATCH = 157  # run_loop's scratch floats

_COMPLETED = int(SimStatus.COMPLETED)
_LANDED = int(SimStatus.LANDED)
_CRASHED = int(SimStatus.CRASHED)
_LOAD_GROUND = int(SimStatus.LOAD_GROUND_STRIKE)
_DIVERGED = int(SimStatus.DIVERGED)
_ATT = int(SimStatus.ATTITUDE_LIMIT)
_CABLE = int(SimStatus.CABLE_LIMIT)
_GROUNDED = int(SimStatus.GROUNDED)
_SET_DOWN = int(SimStatus.LOAD_SET_DOWN)
GROUNDED_REF_Z = 0.5
"""A slow touchdown with the reference altitude above this [m] is GROUNDED, not LANDED."""


@njit(cache=True, error_model="numpy")
def rk4_step(
    x: np.ndarray, u: np.ndarray, h_rot: float, p: np.ndarray, dt: float, xn: np.ndarray,
    k1: np.ndarray, k2: np.ndarray, k3: np.ndarray, k4: np.ndarray, xt: np.ndarray,
) -> None:  # fmt: skip
    """Classical RK4 over one step dt [s] with inputs held: xn = x(t + dt); k1..k4, xt scratch (16)."""
    deriv_h(x, u, h_rot, p, k1)
    for i in range(ix.NX):
        xt[i] = x[i] + 0.5 * dt * k1[i]
    deriv_h(xt, u, h_rot, p, k2)
    for i in range(ix.NX):
        xt[i] = x[i] + 0.5 * dt * k2[i]
    deriv_h(xt, u, h_rot, p, k3)
    for i in range(ix.NX):
        xt[i] = x[i] + dt * k3[i]
    deriv_h(xt, u, h_rot, p, k4)
    for i in range(ix.NX):
        xn[i] = x[i] + dt / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i])


@njit(cache=True, error_model="numpy")
def _load_z(x: np.ndarray, p: np.ndarray) -> float:
    sth = math.sin(x[ix.THETA])
    cth = math.cos(x[ix.THETA])
    hook_z = -sth * p[ix.P_HX] + cth * math.sin(x[ix.PHI]) * p[ix.P_HY]
    hook_z += cth * math.cos(x[ix.PHI]) * p[ix.P_HZ]
    return x[ix.Z] + hook_z - p[ix.P_L] * math.cos(x[ix.PHIL]) * math.cos(x[ix.THETAL])


@njit(cache=True, error_model="numpy")
def _load_vz(x: np.ndarray, p: np.ndarray) -> float:
    """Vertical velocity of the load [m/s]: d/dt of z + (R R_H)_z - L c_a c_b."""
    phi = x[ix.PHI]
    theta = x[ix.THETA]
    sph = math.sin(phi)
    cph = math.cos(phi)
    sth = math.sin(theta)
    cth = math.cos(theta)
    wp = x[ix.P]
    wq = x[ix.Q]
    wr = x[ix.R]
    hx = p[ix.P_HX]
    hy = p[ix.P_HY]
    hz = p[ix.P_HZ]
    # (R (w x R_H))_z with the third row of R = (-s_th, c_th s_ph, c_th c_ph)
    c0 = wq * hz - wr * hy
    c1 = wr * hx - wp * hz
    c2 = wp * hy - wq * hx
    hook = -sth * c0 + cth * sph * c1 + cth * cph * c2
    a = x[ix.PHIL]
    b = x[ix.THETAL]
    cable = p[ix.P_L] * (math.sin(a) * math.cos(b) * x[ix.DPHIL] + math.cos(a) * math.sin(b) * x[ix.DTHETAL])
    return x[ix.VZ] + hook + cable


@njit(cache=True, error_model="numpy")
def _check(x: np.ndarray, p: np.ndarray, lim: np.ndarray) -> int:
    """Status code of limit violations at state x, or -1 when all is well."""
    for i in range(ix.NX):
        if not (abs(x[i]) <= lim[LIM_BOUND]):  # catches NaN
            return _DIVERGED
    if abs(x[ix.PHI]) > lim[LIM_ATT] or abs(x[ix.THETA]) > lim[LIM_ATT]:
        return _ATT
    if p[ix.P_LOAD] != 0.0:
        if abs(x[ix.PHIL]) > lim[LIM_CABLE] or abs(x[ix.THETAL]) > lim[LIM_CABLE]:
            return _CABLE
        if lim[LIM_GROUND] != 0.0 and _load_z(x, p) <= 0.0:
            return _SET_DOWN if -_load_vz(x, p) <= lim[LIM_LOAD_VZ] else _LOAD_GROUND
    return -1


@njit(cache=True, error_model="numpy")
def run_loop(
    x: np.ndarray, p: np.ndarray, kind: int, c: np.ndarray, cstate: np.ndarray,
    ref_table: np.ndarray, dt: float, n_steps: int, ctrl_every: int, log_every: int,
    fail_time: np.ndarray, lim: np.ndarray, es: np.ndarray, cmd: np.ndarray, aux: np.ndarray,
    shaper: np.ndarray, shaper_state: np.ndarray, cor: np.ndarray,
    k_stop: int, k_end: int, scratch: np.ndarray,
    t_log: np.ndarray, x_log: np.ndarray, u_log: np.ndarray, T_log: np.ndarray,
    F_log: np.ndarray, ref_log: np.ndarray, aux_log: np.ndarray, cor_log: np.ndarray,
) -> None:  # fmt: skip
    """Advance the closed loop from step es[ES_K] to k_end (at most), the end, or a terminal event.

    x is updated in place. For kind >= 0 the built-in controller is sampled every ctrl_every
    steps; for kind < 0 the loop returns at the next control sample with es[ES_K] there, so
    that the caller can set cmd (and call again; it shapes the reference itself then).
    Before a built-in controller's sample the reference passes through the anti-swing shaper
    (``shaper``, ``shaper_state``; corrections in ``cor``). Logging every log_every steps
    records the state at t_k and the inputs held over [t_k, t_k+1).
    """
    # views into the caller's scratch, taken once (views inside the step loop cost ~0.1 us each)
    xn = scratch[0:16]
    k1 = scratch[16:32]
    k2 = scratch[32:48]
    k3 = scratch[48:64]
    k4 = scratch[64:80]
    xt = scratch[80:96]
    xd = scratch[96:112]
    ref = scratch[112:124]
    thrusts = scratch[124:128]
    u = scratch[128:132]
    failed = scratch[132:136]
    fl = scratch[136:139]
    w = scratch[139:145]
    ref_c = scratch[145:157]
    k = int(es[ES_K])
    while k < n_steps and k < k_end and es[ES_DONE] == 0.0:
        t = k * dt
        evaluate_into(ref_table, t, ref)
        if k % ctrl_every == 0:
            if kind < 0 and k != k_stop:
                break  # hand back to Python for an external controller sample
            if kind >= 0:
                if shaper[A_ON] != 0.0:  # anti-swing on: the controller sees the shaped reference
                    for i in range(12):
                        ref_c[i] = ref[i]
                    shape_reference(shaper, shaper_state, x, ref_c, cor)
                    controller_step(kind, c, cstate, t, x, ref_c, cmd, aux)
                else:
                    controller_step(kind, c, cstate, t, x, ref, cmd, aux)
        for i in range(4):
            failed[i] = 1.0 if t >= fail_time[i] else 0.0
        if unmix_into(p, cmd, failed, thrusts) != 0:  # thrust limits, yaw first, failed rotors
            es[ES_SAT_N] += 1.0
            es[ES_SAT_RUN] += 1.0
            es[ES_SAT_MAX] = max(es[ES_SAT_MAX], es[ES_SAT_RUN])
        else:
            es[ES_SAT_RUN] = 0.0
        tol = AT_LIMIT_TOL * p[ix.P_TMAX]
        for i in range(4):
            if failed[i] == 0.0 and (thrusts[i] >= p[ix.P_TMAX] - tol or thrusts[i] <= p[ix.P_TLO + i] + tol):
                es[ES_LIM_N] += 1.0
                break
        mix_into(p, thrusts, u)
        # tracking against the nominal reference (not the anti-swing's shaped one)
        e2 = (x[ix.X] - ref[0]) ** 2 + (x[ix.Y] - ref[1]) ** 2 + (x[ix.Z] - ref[2]) ** 2
        if e2 > lim[LIM_TRACK] * lim[LIM_TRACK]:
            es[ES_TRK_RUN] += 1.0
            es[ES_TRK_MAX] = max(es[ES_TRK_MAX], es[ES_TRK_RUN])
        else:
            es[ES_TRK_RUN] = 0.0
        if k % log_every == 0:
            _log(int(es[ES_NLOG]), t, x, u, thrusts, ref, aux, cor, p, fl, xd, w,
                 t_log, x_log, u_log, T_log, F_log, ref_log, aux_log, cor_log)  # fmt: skip
            es[ES_NLOG] += 1.0
        h_rot = net_rotor_momentum(p, u[0], u[1], u[2], u[3])
        rk4_step(x, u, h_rot, p, dt, xn, k1, k2, k3, k4, xt)
        k += 1
        status = -1
        if es[ES_ON_GROUND] != 0.0:
            if xn[ix.Z] > 0.0:  # lift-off
                es[ES_ON_GROUND] = 0.0
                for i in range(ix.NX):
                    x[i] = xn[i]
            else:  # keep resting: position and attitude held, no motion
                for i in range(ix.VX, ix.R + 1):
                    x[i] = 0.0
        else:
            if lim[LIM_GROUND] != 0.0 and xn[ix.Z] <= 0.0:
                vh = math.sqrt(xn[ix.VX] ** 2 + xn[ix.VY] ** 2)
                tilt = math.acos(max(-1.0, min(1.0, math.cos(xn[ix.PHI]) * math.cos(xn[ix.THETA]))))
                slow = -xn[ix.VZ] <= lim[LIM_VZ] and vh <= lim[LIM_VH]
                status = _LANDED if slow and tilt <= lim[LIM_TILT] else _CRASHED
                if status == _LANDED and ref[2] > GROUNDED_REF_Z:
                    status = _GROUNDED
            for i in range(ix.NX):
                x[i] = xn[i]
            if status < 0:
                status = _check(x, p, lim)
        if status >= 0 or k == n_steps:
            es[ES_STATUS] = float(status if status >= 0 else _COMPLETED)
            es[ES_DONE] = 1.0
            # final sample: the state where the run ended, inputs as last held
            evaluate_into(ref_table, k * dt, ref)
            _log(int(es[ES_NLOG]), k * dt, x, u, thrusts, ref, aux, cor, p, fl, xd, w,
                 t_log, x_log, u_log, T_log, F_log, ref_log, aux_log, cor_log)  # fmt: skip
            es[ES_NLOG] += 1.0
    es[ES_K] = float(k)


@njit(cache=True, error_model="numpy")
def _log(
    j: int, t: float, x: np.ndarray, u: np.ndarray, thrusts: np.ndarray, ref: np.ndarray,
    aux: np.ndarray, cor: np.ndarray, p: np.ndarray, fl: np.ndarray, xd: np.ndarray,
    w: np.ndarray, t_log: np.ndarray, x_log: np.ndarray, u_log: np.ndarray, T_log: np.ndarray,
    F_log: np.ndarray, ref_log: np.ndarray, aux_log: np.ndarray, cor_log: np.ndarray,
) -> None:  # fmt: skip
    if j >= t_log.shape[0]:
        return
    t_log[j] = t
    for i in range(ix.NX):
        x_log[j, i] = x[i]
    for i in range(4):
        u_log[j, i] = u[i]
        T_log[j, i] = thrusts[i]
    for i in range(aux.shape[0]):
        aux_log[j, i] = aux[i]
    cor_log[j, 0] = cor[0]
    cor_log[j, 1] = cor[1]
    for i in range(12):
        ref_log[j, i] = ref[i]
    load_force_into(x, u, p, xd, w, fl)
    for i in range(3):
        F_log[j, i] = fl[i]


@njit(cache=True, error_model="numpy")
def _integrate(x0: np.ndarray, u: np.ndarray, p: np.ndarray, dt: float, out: np.ndarray) -> None:
    h_rot = net_rotor_momentum(p, u[0], u[1], u[2], u[3])
    x = x0.copy()
    xn = np.zeros(ix.NX)
    k1 = np.zeros(ix.NX)
    k2 = np.zeros(ix.NX)
    k3 = np.zeros(ix.NX)
    k4 = np.zeros(ix.NX)
    xt = np.zeros(ix.NX)
    for i in range(ix.NX):
        out[0, i] = x[i]
    for k in range(out.shape[0] - 1):
        rk4_step(x, u, h_rot, p, dt, xn, k1, k2, k3, k4, xt)
        for i in range(ix.NX):
            x[i] = xn[i]
            out[k + 1, i] = xn[i]


def integrate_open_loop(x0: np.ndarray, u: np.ndarray, p: np.ndarray, dt: float, n_steps: int) -> np.ndarray:
    """RK4 with constant inputs u and no ground or limits: states at 0, dt, ..., shape (n+1, 16).

    p: plant parameter array (``slung.plant.params_array``). For analysis and tests.
    """
    out = np.empty((n_steps + 1, ix.NX))
    _integrate(np.asarray(x0, dtype=float), np.asarray(u, dtype=float), p, float(dt), out)
    return out
