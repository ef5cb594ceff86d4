"""The compiled simulation loop: fixed-step RK4, sampled controller, mixer, events, status.

Everything per step runs here over preallocated flat float64 arrays, passed as named bundles
(NamedTuples of arrays, which numba compiles and caches like plain arguments); nothing allocates
inside the loop. The loop can run to the end in one call (compiled controllers) or stop at each
control sample and hand back to Python (``Timing.kind < 0``: a Python controller): both use this
one loop, so the semantics are identical.

One body, compiled three ways: :data:`run_loop` with every path (the dispatch of
``control/dispatch.py`` baked in, cached on disk), :func:`loop_variant` with only the paths of
one kind of run (cached on disk; :func:`loop_for_run` says which a run gets), and
:func:`loop_for` around a user's compiled step (compiled once per process: numba cannot cache a
kernel specialised on a function).

Ground contact (docs/engine.md): the ground is the plane z = 0 for the vehicle's CG. A vehicle
resting there stays put (velocities and rates zero) until a step would lift it. An airborne
vehicle reaching z <= 0 has landed if |vz| <= land_vz, horizontal speed <= land_vh and tilt
<= land_tilt, else crashed; either ends the run. A load reaching z_L <= 0 ends the run.
"""

from __future__ import annotations

import os
import threading
import types
from collections.abc import Callable
from typing import NamedTuple

import numpy as np
from numba import njit

from slung.control.antiswing import A_ON, A_SHAPER, hold_reference, shape_input, shape_reference
from slung.control.dispatch import KERNELS, SIGNALS, controller_signals, controller_step
from slung.layout import Layout
from slung.plant import layout as ix
from slung.plant.actuators import AC_ON, AS_OMEGA
from slung.plant.cable import (
    C_MODEL,
    C_RELEASE,
    CS_MODE,
    ELASTIC,
    TAUT,
    cable_log,
    carries,
)
from slung.plant.coupled import deriv_h, load_force_into, load_height, load_may_touch
from slung.plant.rotors import CLIP_TOL, net_rotor_momentum
from slung.sensing.ekf import E_ON, NE, X_P, X_XH, ekf_correct, ekf_predict
from slung.sensing.sensors import imu_due, sense
from slung.simulation.hybrid import NCW, hybrid_step, track
from slung.simulation.step import (
    LIM_GROUND,
    LIM_TRACK,
    LIMITS,
    check_limits,
    command_rotors,
    disturb,
    ideal_rotors,
    lagged_rotors,
    rk4_step,
    settle,
)
from slung.status import SimStatus
from slung.trajectory.segments import NREF, REF_X, REF_Y, REF_Z, evaluate_into
from slung.wind.field import W_VARY

__all__ = [
    "ES",
    "LIM",
    "NES",
    "PYTHON",
    "Logs",
    "LoopState",
    "Model",
    "Scratch",
    "Timing",
    "check_limits",
    "general_only",
    "integrate_open_loop",
    "loop_for",
    "loop_for_run",
    "loop_variant",
    "new_logs",
    "new_scratch",
    "rk4_step",
    "run_loop",
]

LIM = LIMITS.field_names
"""Names of the limits array's entries (``simulation.step.LIMITS``)."""

ENGINE = Layout("engine state", [
    ("k", 1, "steps"), ("n_logged", 1, "-"), ("on_ground", 1, "-"), ("status", 1, "-"), ("done", 1, "-"),
    ("sat_steps", 1, "steps"),  # steps with the command not delivered (saturated)
    ("sat_run", 1, "steps"), ("sat_longest", 1, "steps"),  # the current and the longest such run
    ("track_run", 1, "steps"), ("track_longest", 1, "steps"),  # runs with the error above track_max
    ("at_limit_steps", 1, "steps"),  # steps with a working rotor at a thrust limit
    ("sensed", 1, "steps"),  # 1 + the last step whose measurements were taken (0: none yet)
    ("h_rot", 1, "kg m^2/s"),  # the rotors' net momentum over the last step (the accelerometer's)
])  # fmt: skip
"""The engine's own memory (persists between calls of the loop) and its counters."""
ES_K, ES_NLOG, ES_ON_GROUND, ES_STATUS, ES_DONE = ENGINE.at("k", "n_logged", "on_ground", "status", "done")
ES_SAT_N, ES_SAT_RUN, ES_SAT_MAX, ES_TRK_RUN, ES_TRK_MAX, ES_LIM_N = ENGINE.at(
    "sat_steps", "sat_run", "sat_longest", "track_run", "track_longest", "at_limit_steps"
)
ES_SENSED, ES_HROT = ENGINE.at("sensed", "h_rot")
ES = ENGINE.field_names
NES = ENGINE.size
AT_LIMIT_TOL = CLIP_TOL
"""A thrust within this fraction of thrust_max of a limit counts as at the limit."""

_COMPLETED = int(SimStatus.COMPLETED)


class Model(NamedTuple):
    """What one run flies, read-only in the loop (flat float64 arrays)."""

    p: np.ndarray  # plant parameters (plant.layout.P_*; the disturbance in its P_DIST slots)
    c: np.ndarray  # controller parameters (the controller's own layout)
    ref_table: np.ndarray  # reference segments (trajectory.segments)
    fail_time: np.ndarray  # (4,) failure time of each rotor [s], inf: never
    lim: np.ndarray  # limits (simulation.step.LIMITS)
    shaper: np.ndarray  # anti-swing parameters (control.antiswing)
    wind: np.ndarray  # wind parameters (wind.field)
    wind_table: np.ndarray  # (n, 3) gusts and turbulence on the run's step [m/s]
    act: np.ndarray  # actuator parameters (plant.actuators.ACT_PARAMS; on = 0: ideal rotors)
    sens: np.ndarray  # sensor parameters (sensing.sensors.SENSOR_PARAMS; all off: none)
    est: np.ndarray  # estimator parameters (sensing.ekf.ESTIMATOR_PARAMS; on = 0: the truth)
    cable: np.ndarray  # the cable's parameters (plant.cable.CABLE_PARAMS)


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
    es: np.ndarray  # engine state and counters (ENGINE)
    cmd: np.ndarray  # (4,) command held since the last control sample
    aux: np.ndarray  # (NAUX,) controller signals
    shaper_state: np.ndarray  # anti-swing delay line
    cor: np.ndarray  # (4,) anti-swing corrections x, y, vx, vy
    ast: np.ndarray  # actuator state (plant.actuators.ACT_STATE, then the latency ring)
    ss: np.ndarray  # sensor state (sensing.sensors.SENSOR_STATE, then the delay rings)
    meas: np.ndarray  # what the sensors delivered this step (sensing.sensors.MEAS)
    xe: np.ndarray  # the estimator's state (sensing.ekf.ESTIMATOR_STATE, ...)
    xh: np.ndarray  # (16,) what the controller is fed: the estimate (or a copy of nothing: truth)
    cs: np.ndarray  # the hybrid cable's state and record (plant.cable.CABLE_STATE)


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
    cw: np.ndarray  # the hybrid step's scratch (simulation.hybrid.CABLE_WORK)
    xz: np.ndarray  # (16,) the controller's input with the load entries zeroed (cable not carrying)
    cl: np.ndarray  # (5,) the cable's logged values


LOGS = Layout("log sample", [
    ("t", 1, "s"), ("x", ix.NX, "-"), ("u", 4, "-"), ("T", 4, "N"), ("F", 3, "N"), ("ref", NREF, "-"),
    ("aux", 1, "-"), ("cor", 2, "m"), ("wind", 6, "m/s"), ("omega", 4, "rad/s"),
    ("xh", ix.NX, "-"), ("pdiag", NE, "-"), ("cable", 5, "-"),
])  # fmt: skip
"""What one logged sample holds, one field per ``Logs`` array (``aux``: the controller's
signals, as many as it has; ``omega``: rotor speeds, with ``[actuators]`` only; ``xh``,
``pdiag``: the estimate and its covariance's diagonal, with the EKF only; ``cable``: tension
[N], cable state, load position [m], ``plant.cable.cable_log``)."""


class Logs(NamedTuple):
    """The logged samples: time, state, inputs, thrusts, load force, reference, signals,
    corrections, air, rotor speeds (units: ``Result``)."""

    t: np.ndarray
    x: np.ndarray
    u: np.ndarray
    T: np.ndarray
    F: np.ndarray
    ref: np.ndarray
    aux: np.ndarray
    cor: np.ndarray
    wind: np.ndarray  # air at the vehicle, then at the load [m/s]
    omega: np.ndarray  # (n, 4) rotor speeds [rad/s], (n, 0) with ideal rotors
    xh: np.ndarray  # (n, 16) the estimate, (n, 0) without an estimator
    pdiag: np.ndarray  # (n, 22) its covariance's diagonal, (n, 0) without
    cable: np.ndarray  # (n, 5) tension [N], cable state, load position [m]


def new_scratch() -> Scratch:
    """Fresh work arrays for one run."""
    nx = ix.NX
    return Scratch(
        *(np.zeros(n) for n in (nx, nx, nx, nx, nx, nx, nx, NREF, NREF, 4, 4, 4, 3, 6, 6, NCW, nx, 5))
    )


def new_logs(n_log: int, n_aux: int, rotors: bool = False, estimate: bool = False) -> Logs:
    """Zeroed logs for ``n_log`` samples and ``n_aux`` controller signals (``rotors``: log the
    rotor speeds; ``estimate``: the estimate and its covariance's diagonal)."""
    f = LOGS.fields
    return Logs(
        np.zeros(n_log), *(np.zeros((n_log, f[n].width)) for n in ("x", "u", "T", "F", "ref")),
        np.zeros((n_log, n_aux)), np.zeros((n_log, f["cor"].width)), np.zeros((n_log, f["wind"].width)),
        np.zeros((n_log, 4 if rotors else 0)), np.zeros((n_log, ix.NX if estimate else 0)),
        np.zeros((n_log, NE if estimate else 0)), np.zeros((n_log, f["cable"].width)),
    )  # fmt: skip


def _advance(m: Model, tm: Timing, st: LoopState, s: Scratch, logs: Logs, k_stop: int, k_end: int) -> None:
    """Advance the closed loop from step es[ES_K] to k_end (at most), the end, or a terminal event.

    ``_STEP(kind, c, cstate, t, x, ref, cmd, aux)`` is the controller kernel: for the built-ins
    the dispatch; :func:`loop_for` compiles this body again with a user's. For kind >= 0 it is
    sampled every ctrl_every steps; for kind < 0 the loop returns at the next control sample
    with es[ES_K] there (except at k_stop), so that the caller can set cmd and call again (it
    shapes the reference itself then). Before a compiled controller's sample the reference
    passes through the anti-swing shaper (corrections in ``cor``). Each step is the flight step
    of ``simulation.step`` (its two halves, with the log between them): logging every log_every
    steps records the state at t_k and the inputs held over [t_k, t_k+1). The loop itself only
    orchestrates: reference, controller sample, flight step, counters, log.
    """
    x = st.x
    es = st.es
    cmd = st.cmd
    aux = st.aux
    p = m.p
    lim = m.lim
    ref = s.ref
    ref_c = s.ref_c
    thrusts = s.thrusts
    u = s.u
    kin = s.kin
    failed = s.failed
    xn, k1, k2, k3, k4, xt = s.xn, s.k1, s.k2, s.k3, s.k4, s.xt
    act, ast, fail_time, wind, wind_table = m.act, st.ast, m.fail_time, m.wind, m.wind_table
    c = m.c
    cstate = st.cstate
    ref_table = m.ref_table
    shaper = m.shaper
    shaper_state = st.shaper_state
    cor = st.cor
    kind = tm.kind
    dt = tm.dt
    n_steps = tm.n_steps
    ctrl_every = tm.ctrl_every
    log_every = tm.log_every
    tol = AT_LIMIT_TOL * p[ix.P_TMAX]
    sens, est, ss, meas, xe, xh = m.sens, m.est, st.ss, st.meas, st.xe, st.xh
    estimating = est[E_ON] != 0.0
    xc = xh if estimating else x  # what the controller and the anti-swing are fed
    cp, cs, cw = m.cable, st.cs, s.cw
    hybrid = p[ix.P_CABLE] != 0.0  # the hybrid cable (plant.cable), else the rod
    free = hybrid and cp[C_MODEL] == ELASTIC  # always the free bodies
    ground_on = lim[LIM_GROUND] != 0.0
    if (_KIND != _ANY and kind != _KIND) or (not _EST and estimating) or (not _HYB and hybrid):
        raise ValueError("this loop variant was compiled without a path the run takes (loop_variant)")
    k = int(es[ES_K])
    while k < n_steps and k < k_end and es[ES_DONE] == 0.0:
        t = k * dt
        if _EST and estimating and es[ES_SENSED] != k + 1:  # measure, then correct the estimate
            es[ES_SENSED] = k + 1
            if imu_due(sens, k):  # the acceleration under the inputs held now (the accelerometer's)
                deriv_h(x, u, es[ES_HROT], p, s.xd)
            sense(sens, ss, meas, k, x, s.xd, p)
            ekf_correct(est, xe, sens, meas, k)
            for i in range(ix.NX):
                xh[i] = xe[X_XH + i]
        evaluate_into(ref_table, t, ref)
        if shaper[A_SHAPER] != 0.0:  # an input shaper: the shaped route is the run's reference
            shape_input(shaper, ref_table, t, ref, ref_c, cor)
        if k % ctrl_every == 0:
            if kind < 0 and k != k_stop:
                break  # hand back to Python for an external controller sample
            if kind >= 0:
                xs = xc
                carried = carries(p, cp, cs)
                if not carried:  # the cable carries nothing: the load inputs say so (zero)
                    for i in range(ix.NX):
                        s.xz[i] = xc[i]
                    for i in (ix.PHIL, ix.THETAL, ix.DPHIL, ix.DTHETAL):
                        s.xz[i] = 0.0
                    xs = s.xz
                r = ref
                if shaper[A_ON] != 0.0 and shaper[A_SHAPER] == 0.0:  # the feedback: shape a copy
                    for i in range(NREF):
                        ref_c[i] = ref[i]
                    if carried:
                        shape_reference(shaper, shaper_state, xc, ref_c, cor)
                    else:  # held while the cable does not carry the load
                        hold_reference(cor, ref_c)
                    r = ref_c
                if _KIND == _ANY:  # the dispatch (or a user's step)
                    _STEP(kind, c, cstate, t, xs, r, cmd, aux)
                elif _KIND != PYTHON:  # a variant's own controller kernel (loop_variant)
                    _STEP(c, cstate, t, xs, r, cmd, aux)
        clipped = command_rotors(p, fail_time, t, cmd, False, thrusts, failed)
        if act[AC_ON] != 0.0:  # the actuators' stage: rotor lag (or the ideal rotors)
            h_rot = lagged_rotors(act, ast, p, dt, thrusts, failed, u)
        else:
            h_rot = ideal_rotors(p, thrusts, u)
        if wind[W_VARY] != 0.0:  # the disturbance stage: gusts, turbulence at the vehicle and the load
            disturb(wind, wind_table, t, x, p, kin, cs)
        if clipped != 0:  # thrust limits, yaw first, failed rotors
            es[ES_SAT_N] += 1.0
            es[ES_SAT_RUN] += 1.0
            es[ES_SAT_MAX] = max(es[ES_SAT_MAX], es[ES_SAT_RUN])
        else:
            es[ES_SAT_RUN] = 0.0
        for i in range(4):
            if s.failed[i] == 0.0 and (
                thrusts[i] >= p[ix.P_TMAX] - tol or thrusts[i] <= p[ix.P_TLO + i] + tol
            ):
                es[ES_LIM_N] += 1.0
                break
        # tracking against the nominal reference (not the anti-swing's shaped one)
        e2 = (x[ix.X] - ref[REF_X]) ** 2 + (x[ix.Y] - ref[REF_Y]) ** 2 + (x[ix.Z] - ref[REF_Z]) ** 2
        if e2 > lim[LIM_TRACK] * lim[LIM_TRACK]:
            es[ES_TRK_RUN] += 1.0
            es[ES_TRK_MAX] = max(es[ES_TRK_MAX], es[ES_TRK_RUN])
        else:
            es[ES_TRK_RUN] = 0.0
        if k % log_every == 0:
            if _KIND == _ANY:  # the signals only logged (the NN-FLC's weight norms)
                _SIGNALS(kind, c, cstate, aux)
            elif _KIND != PYTHON:
                _SIGNALS(c, cstate, aux)
            _log(int(es[ES_NLOG]), t, st, s, p, logs)
            es[ES_NLOG] += 1.0
        if _EST and estimating:
            es[ES_HROT] = h_rot
            ekf_predict(est, xe, act, cmd, False)
        # the hybrid cable's own step while slack, grounded or let go
        if _HYB and (free or (hybrid and (cs[CS_MODE] != TAUT or t >= cp[C_RELEASE]))):
            status = hybrid_step(
                p, cp, cs, cw, c, lim, x, u, h_rot, dt, t, es, ES_ON_GROUND, ref[REF_Z], xn, kin
            )
        else:  # the flight step's RK4 (the coupled model), then its ground rules
            t_min = rk4_step(x, u, h_rot, p, dt, xn, k1, k2, k3, k4, xt)
            redo = False  # an event within the step: slack, or the load at the ground
            if _HYB and hybrid:
                redo = t_min < 0.0 or (ground_on and load_may_touch(xn, p) and load_height(xn, p) <= 0.0)
            if _HYB and redo:
                status = hybrid_step(
                    p, cp, cs, cw, c, lim, x, u, h_rot, dt, t, es, ES_ON_GROUND, ref[REF_Z], xn, kin
                )
            else:
                if p[ix.P_LOAD] != 0.0:  # the tension's record (the rod counts its pushes)
                    track(cs, t_min, t)
                status = settle(p, lim, x, xn, es, ES_ON_GROUND, ref[REF_Z], kin)
        k += 1
        if status >= 0 or k == n_steps:
            es[ES_STATUS] = float(status if status >= 0 else _COMPLETED)
            es[ES_DONE] = 1.0
            # final sample: the state where the run ended, inputs as last held
            evaluate_into(ref_table, k * dt, ref)
            if shaper[A_SHAPER] != 0.0:
                shape_input(shaper, ref_table, k * dt, ref, ref_c, cor)
            if _KIND == _ANY:
                _SIGNALS(kind, c, cstate, aux)
            elif _KIND != PYTHON:
                _SIGNALS(c, cstate, aux)
            _log(int(es[ES_NLOG]), k * dt, st, s, p, logs)
            es[ES_NLOG] += 1.0
    es[ES_K] = float(k)


_ANY = -2
"""``_KIND`` of a loop that dispatches on ``Timing.kind`` at run time (through ``_STEP``)."""
PYTHON = -1
"""``_KIND`` of a loop whose controller is Python's (it never calls a compiled one)."""
_STEP = controller_step
_SIGNALS = controller_signals  # (kind, c, cstate, aux); a variant's: (c, cstate, aux)
_KIND = _ANY  # what this module's own compilation of the body holds: every path
_EST = True
_HYB = True
_LOOP_JIT = {"nogil": True, "error_model": "numpy", "_nrt": False}
"""How the loop is compiled: without the GIL, and without numba's reference counting (``_nrt``):
it allocates nothing and holds no array beyond the call, and with the counting off its callees
need no inlining at numba's level for speed (LLVM inlines them): less to compile and a
faster step (docs/engine.md, "The loop without reference counting")."""
run_loop = njit(cache=True, **_LOOP_JIT)(_advance)
"""The loop with every path: the built-in controllers (``Timing.kind`` their registry index, or
< 0 for a Python controller), the sensors and estimator, the hybrid cable; cached on disk; see
``_advance``. It releases the GIL, so runs in threads advance in parallel (``slung.sweep``).
:func:`loop_variant` gives the same loop with only the paths that one run takes."""


@njit(cache=True)
def _no_signals(kind: int, c: np.ndarray, cstate: np.ndarray, aux: np.ndarray) -> None:
    """A user's compiled controller writes its signals in its step."""


def _body(
    name: str, step: Callable[..., None], kind: int, estimator: bool, hybrid: bool,
    signals: Callable[..., None] = controller_signals,
) -> Callable:  # fmt: skip
    """``_advance`` with its switches bound: numba reads module constants as compile-time
    constants and prunes the branches they close before typing them, so a variant compiles
    only the paths its runs take (docs/engine.md, "The loop's variants")."""
    glb = {
        **_advance.__globals__, "_STEP": step, "_SIGNALS": signals, "_KIND": kind, "_EST": estimator,
        "_HYB": hybrid,
    }  # fmt: skip
    body = types.FunctionType(_advance.__code__, glb, name)
    body.__qualname__ = name  # numba's cache is filed by name: one index per variant
    return body


_VARIANTS: dict[tuple[int, bool, bool], Callable[..., None]] = {}
_VARIANTS_LOCK = threading.Lock()


def loop_variant(kind: int, estimator: bool, hybrid: bool) -> Callable[..., None]:
    """The loop compiled with only built-in controller ``kind`` (or :data:`PYTHON`: none), with
    or without the sensors and estimator's stage, with or without the hybrid cable's; the same
    numbers as :data:`run_loop` for a run it covers (one body). Cached on disk per variant,
    compiled on first use. A run it does not cover (another controller, ``est[E_ON] != 0``
    without ``estimator``, ``p[P_CABLE] != 0`` without ``hybrid``) raises ValueError."""
    key = (int(kind), bool(estimator), bool(hybrid))
    with _VARIANTS_LOCK:
        loop = _VARIANTS.get(key)
        if loop is None:
            name = f"run_loop_k{key[0] + 2}_e{int(key[1])}_h{int(key[2])}"
            step, signals = controller_step, controller_signals  # (PYTHON: neither is called)
            if key[0] >= 0:
                step, signals = KERNELS[key[0]], SIGNALS[key[0]]
            loop = _VARIANTS[key] = njit(cache=True, **_LOOP_JIT)(_body(name, step, *key, signals=signals))
        return loop


_FIRST: list[tuple[int, bool, bool]] = []


def _general_ready() -> bool:
    """Whether :data:`run_loop` is compiled in this process or on disk (numba's cache index)."""
    overloads = getattr(run_loop, "overloads", None)
    if overloads is None or overloads:  # (None: NUMBA_DISABLE_JIT, nothing to compile)
        return True
    try:  # numba's private cache layout; if it moves, the answer is "not on disk"
        return os.path.exists(run_loop._cache._cache_file._index_path)
    except AttributeError:
        return False


def loop_for_run(kind: int, estimator: bool, hybrid: bool) -> Callable[..., None]:
    """The loop a run flies in (the same numbers either way): :data:`run_loop` when it is
    compiled already (here or on disk); else the first run's own variant (:func:`loop_variant`:
    a hover's cold compile halved on the AMD machine, docs/engine.md), used again for runs of
    the same key, and :data:`run_loop` for any other, so a process compiles at most one
    variant besides it."""
    key = (int(kind), bool(estimator), bool(hybrid))
    with _VARIANTS_LOCK:
        if not _FIRST and not _general_ready():
            _FIRST.append(key)
        own = bool(_FIRST) and _FIRST[0] == key
    return loop_variant(*key) if own else run_loop


def general_only() -> None:
    """From now on every run of this process flies :data:`run_loop` (a process that will fly
    many kinds of run, such as ``slung reproduce``, so that it compiles one loop, not two)."""
    with _VARIANTS_LOCK:
        if not _FIRST:
            _FIRST.append((_ANY, True, True))


def loop_for(step, estimator: bool = True, hybrid: bool = True) -> Callable[..., None]:
    """The same loop compiled around a user's ``step(kind, c, cstate, t, x, ref, cmd, aux)``
    (numba resolves ``_STEP`` when it compiles: one body, no function-typed argument, no copy),
    with or without the estimator's and the hybrid cable's paths (as :func:`loop_variant`).
    Compiled on first use in each process, not cached."""
    body = _body("run_loop_user", step, _ANY, estimator, hybrid, signals=_no_signals)
    return njit(**_LOOP_JIT)(body)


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
    for i in range(logs.omega.shape[1]):
        logs.omega[j, i] = st.ast[AS_OMEGA + i]
    for i in range(logs.xh.shape[1]):
        logs.xh[j, i] = st.xh[i]
    for i in range(logs.pdiag.shape[1]):
        logs.pdiag[j, i] = st.xe[X_P + i * NE + i]
    cable_log(st.cs, st.x, p, s.fl, s.kin, s.cl)  # (sets the load force while the cable is free)
    for i in range(3):
        logs.F[j, i] = s.fl[i]
    for i in range(5):
        logs.cable[j, i] = s.cl[i]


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
