"""The compiled loop of cooperative transport: reference, controllers, rotors, RK4 of the
several-body model with the cables' snaps located inside the step, ground, limits, log.

Per step (t = k dt): the payload's reference; at a control sample every vehicle's command (the
cooperative controller or the decentralized FLCs; a failed vehicle, from its detection on, the
thesis fault-tolerant law and its cables let go); each vehicle's command through the flight
step's mixer, thrust limits and failure mask (``simulation.step``); one RK4 step of
``plant.cooperative``; a slack cable that reaches its length within the step is located (Illinois
on the step fraction, to 1e-10 of the step), the state integrated to the instant, the snap's
impulses applied (``coop_snap``) and the rest of the step flown; then the ground and the limits.

Ends: the payload touching the ground (SET_DOWN at a sink rate within ``set_down_vz``, else
LOAD_GROUND_STRIKE), a working vehicle touching it (CRASHED) or two vehicles' rotor discs
overlapping (CRASHED), a state beyond ``bound`` or not finite (DIVERGED), a working vehicle's tilt
beyond ``att_max`` (ATTITUDE_LIMIT). A failed vehicle that reaches the ground rests there.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from slung.control.antiswing import A_SHAPER, shape_input
from slung.control.fault_tolerant import ftc_step
from slung.control.flc import flc_step
from slung.coop.control import CS_TDET, NW, cooperative_step
from slung.layout import Layout
from slung.plant import layout as ix
from slung.plant.cable import hook_kinematics
from slung.plant.cooperative import (
    C_L,
    C_ON,
    C_VEH,
    S_W,
    attachment_kinematics,
    coop_deriv,
    coop_rk4,
    coop_snap,
    payload_rotation,
)
from slung.simulation.illinois import illinois_point, illinois_update
from slung.simulation.step import command_rotors, ideal_rotors
from slung.status import SimStatus
from slung.trajectory.segments import NREF, REF_AX, REF_VX, REF_X, evaluate_into

__all__ = ["COOP_COUNTERS", "COOP_LIMITS", "NCL", "NES", "coop_loop"]

COOP_LIMITS = Layout("cooperative limits", [
    ("set_down_vz", 1, "m/s"), ("att_max", 1, "rad"), ("bound", 1, "-"), ("half", 3, "m"),
    ("rigid", 1, "-"), ("e", 1, "-"),
])  # fmt: skip
L_VZ, L_ATT, L_BOUND, L_HALF, L_RIGID, L_E = COOP_LIMITS.at(*COOP_LIMITS.field_names)
NCL = COOP_LIMITS.size

COOP_COUNTERS = Layout("cooperative counters", [
    ("status", 1, "-"), ("k", 1, "-"), ("nlog", 1, "-"), ("snaps", 1, "-"), ("J_max", 1, "N s"),
    ("sat_steps", 1, "-"), ("gap_min", 1, "m"), ("slack_steps", 1, "-"), ("released", 1, "-"),
    ("failed_landed", 1, "-"), ("t_end", 1, "s"), ("touch_vz", 1, "m/s"),
])  # fmt: skip
"""The loop's counters: status code, steps done, log rows, snaps and the largest impulse, steps
with a command not delivered, the least clearance between rotor discs [m], steps with an attached
cable slack, whether the failed vehicle let go, whether it came to rest on the ground, when the
run ended, the payload's sink rate at its touchdown."""
E_STATUS, E_K, E_NLOG, E_SNAPS, E_JMAX, E_SAT, E_GAP, E_SLACK, E_REL, E_FLAND, E_TEND, E_TVZ = (
    COOP_COUNTERS.at(*COOP_COUNTERS.field_names)
)
NES = COOP_COUNTERS.size

MAX_EVENTS = 8
EVENT_TOL = 1e-10
_SET_DOWN = int(SimStatus.LOAD_SET_DOWN)
_STRIKE = int(SimStatus.LOAD_GROUND_STRIKE)
_CRASHED = int(SimStatus.CRASHED)
_DIVERGED = int(SimStatus.DIVERGED)
_ATT = int(SimStatus.ATTITUDE_LIMIT)
_COMPLETED = int(SimStatus.COMPLETED)


@njit(cache=True, error_model="numpy")
def _excess(Z: np.ndarray, P: np.ndarray, C: np.ndarray, slack: np.ndarray) -> float:
    """The largest |d_k| - L_k [m] over the cables flagged slack (-inf if none)."""
    worst = -math.inf
    for k in range(C.shape[0]):
        if slack[k] != 0.0:
            worst = max(worst, _excess_one(Z, P, C, k))
    return worst


@njit(cache=True, error_model="numpy")
def _lowest(Z: np.ndarray, ip: int, lim: np.ndarray) -> tuple[float, float]:
    """The payload's lowest point's height [m] and its vertical velocity [m/s] (a box's lowest
    corner, or the point)."""
    if lim[L_RIGID] == 0.0:
        return Z[ip + 2], Z[ip + 5]
    r31, r32, r33 = payload_rotation(Z, ip)[6:]
    best, vz = math.inf, 0.0
    wx, wy, wz = Z[ip + S_W], Z[ip + S_W + 1], Z[ip + S_W + 2]
    for c in range(8):
        sx = lim[L_HALF] * (1.0 if c & 1 else -1.0)
        sy = lim[L_HALF + 1] * (1.0 if c & 2 else -1.0)
        sz = lim[L_HALF + 2] * (1.0 if c & 4 else -1.0)
        z = Z[ip + 2] + r31 * sx + r32 * sy + r33 * sz
        if z < best:
            ex, ey, ez = wy * sz - wz * sy, wz * sx - wx * sz, wx * sy - wy * sx
            best, vz = z, Z[ip + 5] + r31 * ex + r32 * ey + r33 * ez
    return best, vz


@njit(cache=True, nogil=True, error_model="numpy")
def coop_loop(
    Z: np.ndarray, P: np.ndarray, C: np.ndarray, pp: np.ndarray, pn: np.ndarray, dt: float, n_steps: int,
    ctrl_every: int, log_every: int, table: np.ndarray, offP: np.ndarray, offV: np.ndarray, kind: int,
    cc: np.ndarray, MU: np.ndarray, cs: np.ndarray, rd: np.ndarray, flc_c: np.ndarray, flc_s: np.ndarray,
    fail_time: np.ndarray, fail_vehicle: int, ftc_c: np.ndarray, ftc_s: np.ndarray, leave_at: np.ndarray,
    lim: np.ndarray, reach: np.ndarray, es: np.ndarray, lt: np.ndarray, lZ: np.ndarray, lT: np.ndarray,
    lmu: np.ndarray, lthr: np.ndarray, lref: np.ndarray, w: np.ndarray, shaper: np.ndarray,
) -> None:  # fmt: skip
    """Run from step es[E_K] to the end or a terminal event (module docstring). Logs every
    ``log_every`` steps: time, Z, the tensions, the asked cable forces |mu_k|, the rotor thrusts,
    the payload's nominal reference (position, velocity). With an input shaper (``shaper``,
    ``control.antiswing``) the controllers fly the shaped reference."""
    n = P.shape[0]
    m = C.shape[0]
    nz = Z.shape[0]
    ref = np.zeros(NREF)
    ref_n = np.zeros(NREF)
    tmp = np.zeros(NREF)
    cor = np.zeros(4)
    refv = np.zeros(NREF)
    aux = np.zeros(8)
    cmd = np.zeros((n, 4))
    U = np.zeros((n, 4))
    H = np.zeros(n)
    thrusts = np.zeros((n, 4))
    failed = np.zeros((n, 4))
    T = np.zeros(m)
    J = np.zeros(m)
    mu = np.zeros((m, 3))
    mu_nom = np.zeros((m, 3))
    wc = np.zeros(NW)
    Z0 = np.zeros(nz)
    slack = np.zeros(m)
    snapping = np.zeros(m)
    deriv = np.zeros(nz)
    rk = w
    k = int(es[E_K])
    status = -1
    t_detect = cs[CS_TDET]
    while k < n_steps:
        t = k * dt
        evaluate_into(table, t, ref)
        for j in range(3):
            ref[REF_X + j] += offP[j]
        for j in range(NREF):
            ref_n[j] = ref[j]
        if shaper[A_SHAPER] != 0.0:  # the controllers fly the shaped reference
            shape_input(shaper, table, t, ref, tmp, cor)
            ref[REF_X] += offP[0]
            ref[REF_X + 1] += offP[1]
        if k % ctrl_every == 0:
            if fail_vehicle >= 0 and t >= t_detect and es[E_REL] == 0.0:
                es[E_REL] = 1.0  # the failed vehicle lets go of its cables
                for kk in range(m):
                    if int(C[kk, C_VEH]) == fail_vehicle:
                        C[kk, C_ON] = 0.0
            skip = fail_vehicle if es[E_REL] != 0.0 else -1
            if kind == 0:
                cooperative_step(t, Z, ref, P, C, pn, cc, MU, cs, rd, skip, cmd, mu, mu_nom, wc)
            else:
                for i in range(n):
                    if i == skip:
                        continue
                    for j in range(NREF):
                        refv[j] = ref[j]
                    for j in range(3):
                        refv[REF_X + j] += offV[i, j] - offP[j]
                    flc_step(flc_c[i], flc_s[i], t, Z[i * ix.NX : (i + 1) * ix.NX], refv, cmd[i], aux)
            if skip >= 0:
                _leave(t, t_detect, ref, offP, offV[skip], leave_at, refv)
                ftc_step(ftc_c, ftc_s, t, Z[skip * ix.NX : (skip + 1) * ix.NX], refv, cmd[skip], aux)
        clipped = 0
        for i in range(n):
            clipped += command_rotors(P[i], fail_time[i], t, cmd[i], False, thrusts[i], failed[i])
            H[i] = ideal_rotors(P[i], thrusts[i], U[i])
        if clipped != 0:
            es[E_SAT] += 1.0
        # one RK4 step; a slack cable reaching its length inside it is a snap, located
        remaining = dt
        for ev in range(MAX_EVENTS):
            for j in range(nz):
                Z0[j] = Z[j]
            coop_rk4(Z, U, H, P, C, pp, False, remaining, 1, T, rk)  # T: the tensions at Z0
            if ev == 0 and k % log_every == 0:  # the state at t_k, the tensions there, the inputs held
                _log(es, t, Z0, P, C, mu, thrusts, ref_n, lt, lZ, lT, lmu, lthr, lref, T)
            if ev == 0:  # the cables slack at the step's start (rare: only those carrying nothing)
                any_slack = False
                for kk in range(m):
                    slack[kk] = 0.0
                    if C[kk, C_ON] != 0.0 and T[kk] == 0.0:
                        any_slack = True
                        if _excess_one(Z0, P, C, kk) < -1e-6 * C[kk, C_L]:
                            slack[kk] = 1.0
                if any_slack:
                    es[E_SLACK] += 1.0
            f_hi = -_excess(Z, P, C, slack)  # the event (a slack cable at its length) where <= 0
            if not any_slack or f_hi > 0.0:  # no snap within the step
                break
            lo, f_lo, hi = 0.0, -_excess(Z0, P, C, slack), 1.0
            side = 0
            for _it in range(60):  # Illinois on the step fraction (simulation.illinois)
                if hi - lo <= EVENT_TOL:
                    break
                tau = illinois_point(lo, f_lo, hi, f_hi)
                for j in range(nz):
                    Z[j] = Z0[j]
                coop_rk4(Z, U, H, P, C, pp, False, tau * remaining, 1, J, rk)
                lo, f_lo, hi, f_hi, side = illinois_update(
                    lo, f_lo, hi, f_hi, side, tau, -_excess(Z, P, C, slack)
                )
            for j in range(nz):  # the state at the snap (the cable just at its length)
                Z[j] = Z0[j]
            coop_rk4(Z, U, H, P, C, pp, False, hi * remaining, 1, J, rk)
            for kk in range(m):
                snapping[kk] = 0.0
                if slack[kk] != 0.0 and _excess_one(Z, P, C, kk) > -1e-9:
                    snapping[kk] = 1.0
                    slack[kk] = 0.0
            coop_snap(Z, P, C, pp, snapping, lim[L_E], J, rk)
            es[E_SNAPS] += 1.0
            for kk in range(m):
                es[E_JMAX] = max(es[E_JMAX], J[kk])
            remaining = (1.0 - hi) * remaining
            if remaining <= EVENT_TOL * dt:
                break
        k += 1
        status = _check(Z, P, lim, reach, es, fail_vehicle)
        if status >= 0 or k == n_steps:
            break
    es[E_K] = float(k)
    es[E_STATUS] = float(status if status >= 0 else _COMPLETED)
    es[E_TEND] = k * dt
    evaluate_into(table, k * dt, ref)
    for j in range(3):
        ref[REF_X + j] += offP[j]
    coop_deriv(Z, U, H, P, C, pp, False, deriv, T, rk[6 * nz + m :])  # the tensions at the end
    _log(es, k * dt, Z, P, C, mu, thrusts, ref, lt, lZ, lT, lmu, lthr, lref, T)


LEAVE_TIME = 6.0
LEAVE_DISTANCE = 3.0
LAND_SINK = 0.4


@njit(cache=True, error_model="numpy")
def _leave(
    t: float, t_detect: float, ref: np.ndarray, offP: np.ndarray, off: np.ndarray, hold: np.ndarray,
    out: np.ndarray,
) -> None:  # fmt: skip
    """The failed vehicle's reference: its slot in the formation moving out LEAVE_DISTANCE [m]
    (minimum jerk, away from the payload) over LEAVE_TIME [s] from the detection, then held
    there (``hold``: x, y, z, remembered) and lowered at LAND_SINK [m/s] to the ground."""
    for j in range(NREF):
        out[j] = ref[j]
    ox, oy = off[0], off[1]
    no = math.sqrt(ox * ox + oy * oy)
    ox, oy = (ox / no, oy / no) if no > 0.0 else (1.0, 0.0)
    tau = (t - t_detect) / LEAVE_TIME
    if tau < 1.0:
        s = tau * tau * tau * (10.0 - 15.0 * tau + 6.0 * tau * tau)
        ds = 30.0 * tau * tau * (1.0 - tau) * (1.0 - tau) / LEAVE_TIME
        dds = 60.0 * tau * (1.0 - tau) * (1.0 - 2.0 * tau) / (LEAVE_TIME * LEAVE_TIME)
        for j in range(3):
            out[REF_X + j] += off[j] - offP[j]
        out[REF_X] += LEAVE_DISTANCE * s * ox
        out[REF_X + 1] += LEAVE_DISTANCE * s * oy
        out[REF_VX] += LEAVE_DISTANCE * ds * ox
        out[REF_VX + 1] += LEAVE_DISTANCE * ds * oy
        out[REF_AX] += LEAVE_DISTANCE * dds * ox
        out[REF_AX + 1] += LEAVE_DISTANCE * dds * oy
        for j in range(3):
            hold[j] = out[REF_X + j]
        return
    z = hold[2] - LAND_SINK * (t - t_detect - LEAVE_TIME)
    out[REF_X], out[REF_X + 1], out[REF_X + 2] = hold[0], hold[1], max(z, -1.0)
    for j in range(3):
        out[REF_VX + j] = 0.0
        out[REF_AX + j] = 0.0
    out[REF_VX + 2] = -LAND_SINK if z > -1.0 else 0.0


@njit(cache=True, error_model="numpy")
def _excess_one(Z: np.ndarray, P: np.ndarray, C: np.ndarray, kk: int) -> float:
    n = P.shape[0]
    i = int(C[kk, C_VEH])
    hx, hy, hz = hook_kinematics(Z[i * ix.NX : (i + 1) * ix.NX], P[i])[:3]
    ax, ay, az = attachment_kinematics(Z, n * ix.NX, C, kk)[:3]
    return math.sqrt((ax - hx) ** 2 + (ay - hy) ** 2 + (az - hz) ** 2) - C[kk, C_L]


@njit(cache=True, error_model="numpy")
def _check(Z: np.ndarray, P: np.ndarray, lim: np.ndarray, reach: np.ndarray, es: np.ndarray, fv: int) -> int:
    """The status code of a terminal event at Z, or -1 (module docstring); the clearance
    record; a failed vehicle on the ground comes to rest."""
    n = P.shape[0]
    ip = n * ix.NX
    for j in range(Z.shape[0]):
        if not abs(Z[j]) <= lim[L_BOUND]:
            return _DIVERGED
    zl, vz = _lowest(Z, ip, lim)
    if zl <= 0.0:
        es[E_TVZ] = -vz
        return _SET_DOWN if -vz <= lim[L_VZ] else _STRIKE
    for i in range(n):
        o = i * ix.NX
        if i == fv and es[E_REL] != 0.0:
            if Z[o + ix.Z] <= 0.0:  # resting: held where it touched
                es[E_FLAND] = 1.0
                Z[o + ix.Z] = 0.0
                for j in range(ix.VX, ix.R + 1):
                    Z[o + j] = 0.0
            continue
        if Z[o + ix.Z] <= 0.0:
            return _CRASHED
        if abs(Z[o + ix.PHI]) > lim[L_ATT] or abs(Z[o + ix.THETA]) > lim[L_ATT]:
            return _ATT
    for i in range(n):
        for j in range(i + 1, n):
            if (fv == i or fv == j) and es[E_REL] != 0.0 and min(Z[i * ix.NX + 2], Z[j * ix.NX + 2]) <= 0.0:
                continue
            d = 0.0
            for a in range(3):
                d += (Z[i * ix.NX + a] - Z[j * ix.NX + a]) ** 2
            gap = math.sqrt(d) - reach[i] - reach[j]
            es[E_GAP] = min(es[E_GAP], gap)
            if gap < 0.0:
                return _CRASHED
    return -1


@njit(cache=True, error_model="numpy")
def _log(
    es: np.ndarray, t: float, Z: np.ndarray, P: np.ndarray, C: np.ndarray, mu: np.ndarray,
    thrusts: np.ndarray, ref: np.ndarray, lt: np.ndarray, lZ: np.ndarray, lT: np.ndarray, lmu: np.ndarray,
    lthr: np.ndarray, lref: np.ndarray, T: np.ndarray,
) -> None:  # fmt: skip
    """One log row: the state Z at t, the tensions T there, the asked forces, the thrusts held
    from t, the nominal reference."""
    j = int(es[E_NLOG])
    if j >= lt.shape[0]:
        return
    nz = Z.shape[0]
    m = C.shape[0]
    lt[j] = t
    for i in range(nz):
        lZ[j, i] = Z[i]
    for k in range(m):
        lT[j, k] = T[k]
        lmu[j, k] = math.sqrt(mu[k, 0] ** 2 + mu[k, 1] ** 2 + mu[k, 2] ** 2)
    for i in range(P.shape[0]):
        for r in range(4):
            lthr[j, i, r] = thrusts[i, r]
    for r in range(3):
        lref[j, r] = ref[REF_X + r]
        lref[j, 3 + r] = ref[REF_VX + r]
    es[E_NLOG] = j + 1.0
