"""The compiled simulation loop: fixed-step RK4, sampled controller, mixer, events, status.

Everything per step runs here over preallocated flat float64 arrays, passed as named bundles
(NamedTuples of arrays, which numba compiles and caches like plain arguments); nothing allocates
inside the loop. The loop can run to the end in one call (compiled controllers) or stop at each
control sample and hand back to Python (``Timing.kind < 0``: a Python controller): both use this
one loop, so the semantics are identical.

One body, two compilations: :func:`run_loop` for the built-ins (the dispatch of
``control/dispatch.py`` baked in, cached on disk) and :func:`loop_for` for a user's compiled
step (compiled once per process: numba cannot cache a kernel specialised on a function).

Ground contact (docs/engine.md): the ground is the plane z = 0 for the vehicle's CG. A vehicle
resting there stays put (velocities and rates zero) until a step would lift it. An airborne
vehicle reaching z <= 0 has landed if |vz| <= land_vz, horizontal speed <= land_vh and tilt
<= land_tilt, else crashed; either ends the run. A load reaching z_L <= 0 ends the run.
"""

from __future__ import annotations

import math
import types
from collections.abc import Callable
from typing import NamedTuple

import numpy as np
from numba import njit

from slung.control.antiswing import A_ON, A_SHAPER, shape_input, shape_reference
from slung.control.dispatch import controller_step
from slung.plant import layout as ix
from slung.plant.coupled import deriv_h, load_force_into, load_height, load_kinematics
from slung.plant.rotors import CLIP_TOL, mix_into, net_rotor_momentum, unmix_into
from slung.status import SimStatus
from slung.trajectory.segments import NREF, evaluate_into
from slung.wind.field import W_VARY, write_wind

__all__ = [
    "ES",
    "LIM",
    "NES",
    "Logs",
    "LoopState",
    "Model",
    "Scratch",
    "Timing",
    "check_limits",
    "integrate_open_loop",
    "loop_for",
    "new_logs",
    "new_scratch",
    "rk4_step",
    "run_loop",
]

# limits array
LIM_ATT, LIM_CABLE, LIM_VZ, LIM_VH, LIM_TILT, LIM_BOUND, LIM_GROUND, LIM_LOAD_VZ, LIM_TRACK = range(9)
LIM = ("att_max", "cable_max", "land_vz", "land_vh", "land_tilt", "bound", "ground", "load_set_down_vz",
       "track_max")  # fmt: skip

# engine state (persists between calls of the loop): step, samples logged, ground contact,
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


class Model(NamedTuple):
    """What one run flies, read-only in the loop (flat float64 arrays)."""

    p: np.ndarray  # plant parameters (plant.layout.P_*; the disturbance in its P_DIST slots)
    c: np.ndarray  # controller parameters (the controller's own layout)
    ref_table: np.ndarray  # reference segments (trajectory.segments)
    fail_time: np.ndarray  # (4,) failure time of each rotor [s], inf: never
    lim: np.ndarray  # limits (LIM)
    shaper: np.ndarray  # anti-swing parameters (control.antiswing)
    wind: np.ndarray  # wind parameters (wind.field)
    wind_table: np.ndarray  # (n, 3) gusts and turbulence on the run's step [m/s]


class Timing(NamedTuple):
    """The controller's dispatch integer and the step counts of one run."""

    kind: int  # built-in controller, or < 0: hand back to Python at each control sample
    dt: float  # RK4 step [s]
    n_steps: int
    ctrl_every: int  # control period in steps
    log_every: int  # logging period in steps


class LoopState(NamedTuple):
    """What the loop advances in place."""

    x: np.ndarray  # (16,) plant state
    cstate: np.ndarray  # controller state
    es: np.ndarray  # engine state and counters (ES)
    cmd: np.ndarray  # (4,) command held since the last control sample
    aux: np.ndarray  # (NAUX,) controller signals
    shaper_state: np.ndarray  # anti-swing delay line
    cor: np.ndarray  # (4,) anti-swing corrections x, y, vx, vy


class Scratch(NamedTuple):
    """Per-step work arrays (allocated once)."""

    xn: np.ndarray
    k1: np.ndarray
    k2: np.ndarray
    k3: np.ndarray
    k4: np.ndarray
    xt: np.ndarray
    xd: np.ndarray
    ref: np.ndarray
    ref_c: np.ndarray
    thrusts: np.ndarray
    u: np.ndarray
    failed: np.ndarray
    fl: np.ndarray
    w: np.ndarray
    kin: np.ndarray


class Logs(NamedTuple):
    """The logged samples: time, state, inputs, thrusts, load force, reference, signals, corrections."""

    t: np.ndarray
    x: np.ndarray
    u: np.ndarray
    T: np.ndarray
    F: np.ndarray
    ref: np.ndarray
    aux: np.ndarray
    cor: np.ndarray
    wind: np.ndarray  # air at the vehicle, then at the load [m/s]


def new_scratch() -> Scratch:
    """Fresh work arrays for one run."""
    nx = ix.NX
    return Scratch(*(np.zeros(n) for n in (nx, nx, nx, nx, nx, nx, nx, NREF, NREF, 4, 4, 4, 3, 6, 6)))


def new_logs(n_log: int, n_aux: int) -> Logs:
    """Zeroed logs for ``n_log`` samples and ``n_aux`` controller signals."""
    return Logs(
        np.zeros(n_log), np.zeros((n_log, ix.NX)), np.zeros((n_log, 4)), np.zeros((n_log, 4)),
        np.zeros((n_log, 3)), np.zeros((n_log, NREF)), np.zeros((n_log, n_aux)), np.zeros((n_log, 2)),
        np.zeros((n_log, 6)),
    )  # fmt: skip


@njit(cache=True, error_model="numpy")
def rk4_step(
    x: np.ndarray, u: np.ndarray, h_rot: float, p: np.ndarray, dt: float, xn: np.ndarray,
    k1: np.ndarray, k2: np.ndarray, k3: np.ndarray, k4: np.ndarray, xt: np.ndarray,
) -> None:  # fmt: skip
    """Classical RK4 over one step dt [s] with inputs (and p's disturbance) held: xn = x(t + dt);
    k1..k4, xt scratch (16)."""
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
def check_limits(x: np.ndarray, p: np.ndarray, lim: np.ndarray, kin: np.ndarray) -> int:
    """Status code of limit violations at state x, or -1 when all is well (kin: scratch of 6)."""
    for i in range(ix.NX):
        if not (abs(x[i]) <= lim[LIM_BOUND]):  # catches NaN
            return _DIVERGED
    if abs(x[ix.PHI]) > lim[LIM_ATT] or abs(x[ix.THETA]) > lim[LIM_ATT]:
        return _ATT
    if p[ix.P_LOAD] != 0.0:
        if abs(x[ix.PHIL]) > lim[LIM_CABLE] or abs(x[ix.THETAL]) > lim[LIM_CABLE]:
            return _CABLE
        if lim[LIM_GROUND] != 0.0 and load_height(x, p) <= 0.0:
            load_kinematics(x, p, kin)  # load position kin[0:3], velocity kin[3:6]
            return _SET_DOWN if -kin[5] <= lim[LIM_LOAD_VZ] else _LOAD_GROUND
    return -1


def _advance(m: Model, tm: Timing, st: LoopState, s: Scratch, logs: Logs, k_stop: int, k_end: int) -> None:
    """Advance the closed loop from step es[ES_K] to k_end (at most), the end, or a terminal event.

    ``_STEP(kind, c, cstate, t, x, ref, cmd, aux)`` is the controller kernel: for the built-ins
    the dispatch; :func:`loop_for` compiles this body again with a user's. For kind >= 0 it is
    sampled every ctrl_every steps; for kind < 0 the loop returns at the next control sample
    with es[ES_K] there (except at k_stop), so that the caller can set cmd and call again (it
    shapes the reference itself then). Before a compiled controller's sample the reference
    passes through the anti-swing shaper (corrections in ``cor``). Logging every log_every steps
    records the state at t_k and the inputs held over [t_k, t_k+1).
    """
    x = st.x
    es = st.es
    cmd = st.cmd
    aux = st.aux
    p = m.p
    lim = m.lim
    ref = s.ref
    ref_c = s.ref_c
    xn = s.xn
    thrusts = s.thrusts
    u = s.u
    failed = s.failed
    k1 = s.k1
    k2 = s.k2
    k3 = s.k3
    k4 = s.k4
    xt = s.xt
    kin = s.kin
    c = m.c
    cstate = st.cstate
    ref_table = m.ref_table
    fail_time = m.fail_time
    shaper = m.shaper
    shaper_state = st.shaper_state
    cor = st.cor
    wind = m.wind
    wind_table = m.wind_table
    kind = tm.kind
    dt = tm.dt
    n_steps = tm.n_steps
    ctrl_every = tm.ctrl_every
    log_every = tm.log_every
    tol = AT_LIMIT_TOL * p[ix.P_TMAX]
    k = int(es[ES_K])
    while k < n_steps and k < k_end and es[ES_DONE] == 0.0:
        t = k * dt
        evaluate_into(ref_table, t, ref)
        if shaper[A_SHAPER] != 0.0:  # an input shaper: the shaped route is the run's reference
            shape_input(shaper, ref_table, t, ref, ref_c, cor)
        if k % ctrl_every == 0:
            if kind < 0 and k != k_stop:
                break  # hand back to Python for an external controller sample
            if kind >= 0:
                if shaper[A_ON] != 0.0 and shaper[A_SHAPER] == 0.0:  # the feedback: shape a copy
                    for i in range(NREF):
                        ref_c[i] = ref[i]
                    shape_reference(shaper, shaper_state, x, ref_c, cor)
                    _STEP(kind, c, cstate, t, x, ref_c, cmd, aux)
                else:
                    _STEP(kind, c, cstate, t, x, ref, cmd, aux)
        for i in range(4):
            failed[i] = 1.0 if t >= fail_time[i] else 0.0
        if unmix_into(p, cmd, failed, thrusts) != 0:  # thrust limits, yaw first, failed rotors
            es[ES_SAT_N] += 1.0
            es[ES_SAT_RUN] += 1.0
            es[ES_SAT_MAX] = max(es[ES_SAT_MAX], es[ES_SAT_RUN])
        else:
            es[ES_SAT_RUN] = 0.0
        for i in range(4):
            if failed[i] == 0.0 and (thrusts[i] >= p[ix.P_TMAX] - tol or thrusts[i] <= p[ix.P_TLO + i] + tol):
                es[ES_LIM_N] += 1.0
                break
        mix_into(p, thrusts, u)
        if wind[W_VARY] != 0.0:  # gusts, turbulence: the air at the vehicle and at the load now
            if p[ix.P_LOAD] != 0.0:
                load_kinematics(x, p, kin)
            else:
                for i in range(3):
                    kin[i] = x[i]
            write_wind(wind, wind_table, t, x, kin, p)
        # tracking against the nominal reference (not the anti-swing's shaped one)
        e2 = (x[ix.X] - ref[0]) ** 2 + (x[ix.Y] - ref[1]) ** 2 + (x[ix.Z] - ref[2]) ** 2
        if e2 > lim[LIM_TRACK] * lim[LIM_TRACK]:
            es[ES_TRK_RUN] += 1.0
            es[ES_TRK_MAX] = max(es[ES_TRK_MAX], es[ES_TRK_RUN])
        else:
            es[ES_TRK_RUN] = 0.0
        if k % log_every == 0:
            _log(int(es[ES_NLOG]), t, st, s, p, logs)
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
                status = check_limits(x, p, lim, kin)
        if status >= 0 or k == n_steps:
            es[ES_STATUS] = float(status if status >= 0 else _COMPLETED)
            es[ES_DONE] = 1.0
            # final sample: the state where the run ended, inputs as last held
            evaluate_into(ref_table, k * dt, ref)
            if shaper[A_SHAPER] != 0.0:
                shape_input(shaper, ref_table, k * dt, ref, ref_c, cor)
            _log(int(es[ES_NLOG]), k * dt, st, s, p, logs)
            es[ES_NLOG] += 1.0
    es[ES_K] = float(k)


_STEP = controller_step
run_loop = njit(cache=True, nogil=True, error_model="numpy")(_advance)
"""The loop with the built-in controllers (``Timing.kind`` their registry index, or < 0 for a
Python controller), cached on disk; see ``_advance``. It releases the GIL, so runs in
threads advance in parallel (``slung.sweep``)."""


def loop_for(step) -> Callable[..., None]:
    """The same loop compiled around a user's ``step(kind, c, cstate, t, x, ref, cmd, aux)``
    (numba resolves ``_STEP`` when it compiles: one body, no function-typed argument, no copy).
    Compiled on first use in each process, not cached."""
    body = types.FunctionType(_advance.__code__, {**_advance.__globals__, "_STEP": step}, "run_loop_user")
    return njit(nogil=True, error_model="numpy")(body)


@njit(cache=True, error_model="numpy")
def _log(j: int, t: float, st: LoopState, s: Scratch, p: np.ndarray, logs: Logs) -> None:
    if j >= logs.t.shape[0]:
        return
    logs.t[j] = t
    for i in range(ix.NX):
        logs.x[j, i] = st.x[i]
    for i in range(4):
        logs.u[j, i] = s.u[i]
        logs.T[j, i] = s.thrusts[i]
    for i in range(st.aux.shape[0]):
        logs.aux[j, i] = st.aux[i]
    logs.cor[j, 0] = st.cor[0]
    logs.cor[j, 1] = st.cor[1]
    for i in range(NREF):
        logs.ref[j, i] = s.ref[i]
    load_force_into(st.x, s.u, p, s.xd, s.w, s.fl)
    for i in range(3):
        logs.F[j, i] = s.fl[i]
    for i in range(6):
        logs.wind[j, i] = p[ix.P_DIST + i]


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

    p: plant parameter array (``slung.plant.params_array``, ``with_disturbance`` for wind or an
    external force). For analysis and tests.
    """
    out = np.empty((n_steps + 1, ix.NX))
    _integrate(np.asarray(x0, dtype=float), np.asarray(u, dtype=float), p, float(dt), out)
    return out
