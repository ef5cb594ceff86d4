"""The hybrid cable's step: taut and slack phases, the events between them located inside the
step (docs/physics.md, "The hybrid cable"; the physics is ``plant.cable``).

The loop calls :func:`hybrid_step` for a step that is not simply taut: when the cable is slack
or the load is on the ground, or when the taut step it has just taken needed a pull below zero
(the cable goes slack) or put the load under the ground (it touches down). The step is then
taken again from its start, phase by phase: each phase is integrated (RK4, the coupled model
while taut, the free bodies otherwise) to its end; if an event happened within it, its time is
found by the Illinois method on the event's function (the tension, the load's height, the
cable's gap |d| - L, the ground's normal force), the state is integrated to that instant, the
transition applied (a snap impulse, a touchdown, a lift-off), and the rest of the step follows
in the new phase. Up to ``MAX_EVENTS`` events a step; a located event time is accurate to
``EVENT_TOL`` of the step, so results converge with the step size.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from slung.layout import Layout
from slung.plant import layout as ix
from slung.plant.cable import (
    C_E,
    C_FEED,
    C_MFREE,
    C_MODEL,
    C_MTAUT,
    C_MU,
    C_RELEASE,
    CS_EVENTS,
    CS_GROUND,
    CS_JMAX,
    CS_LIFT,
    CS_LIFT_TMAX,
    CS_MODE,
    CS_PUSH,
    CS_RL,
    CS_SLACK,
    CS_SNAP_J,
    CS_SNAP_MEFF,
    CS_SNAP_T,
    CS_SNAP_VREL,
    CS_SNAPS,
    CS_T,
    CS_TMAX,
    CS_TMIN,
    CS_TOUCH_T,
    CS_TOUCH_VZ,
    CS_TOUCH_X,
    CS_TOUCH_Y,
    ELASTIC,
    NZ,
    RELEASED,
    SLACK,
    TAUT,
    TETHER,
    Z_RL,
    Z_VL,
    cable_geometry,
    direction_angles,
    free_deriv,
    snap,
    to_coupled,
    to_free,
)
from slung.plant.coupled import deriv_h, load_drag, load_height
from slung.plant.integrate import rk4_step
from slung.simulation.illinois import illinois_point, illinois_update
from slung.simulation.step import LIM_GROUND, LIM_LOAD_VZ, settle
from slung.status import SimStatus

__all__ = ["CABLE_WORK", "EVENT_TOL", "MAX_EVENTS", "NCW", "free_rk4", "hybrid_step", "track"]

MAX_EVENTS = 16
"""Events handled within one step; a snap among the last two is inelastic (bounces faster
than this have converged), and the rest of a step after that is taken without events."""
EVENT_TOL = 1e-10
"""An event's time is located to this fraction of the step."""
ZENO_SPEED = 1e-3
"""The cut-off of the endless chains of ever smaller bounces that rigid bodies make [m/s]: a
snap that would lift a resting load slower than this tethers it instead, and one whose bounce
(e v_rel) would be slower than this is inelastic (the cable stays taut)."""
LIFT_WINDOW = 2.0
"""The lift-off's peak tension is the largest within this long after the lift-off [s]."""

CABLE_WORK = Layout("cable work", [
    ("xa", ix.NX, "-"), ("xb", ix.NX, "-"), ("k", 5 * ix.NX, "-"),
    ("za", NZ, "-"), ("zb", NZ, "-"), ("kz", 5 * NZ, "-"),
])  # fmt: skip
"""Scratch of the hybrid step."""
_XA, _XB, _K, _ZA, _ZB, _KZ = CABLE_WORK.at("xa", "xb", "k", "za", "zb", "kz")
NCW = CABLE_WORK.size

_STRIKE = int(SimStatus.LOAD_GROUND_STRIKE)
# event kinds
_EV_SLACK, _EV_TOUCH, _EV_SNAP, _EV_LIFT, _EV_TETHER_SLACK = 1, 2, 3, 4, 5


@njit(cache=True, error_model="numpy")
def free_rk4(
    z: np.ndarray, u: np.ndarray, h_rot: float, p: np.ndarray, cp: np.ndarray, mode: int, grounded: bool,
    h: float, zn: np.ndarray, kz: np.ndarray,
) -> None:  # fmt: skip
    """Classical RK4 of the free bodies over h [s] into zn (kz: scratch of 5 NZ)."""
    k1, k2, k3, k4, zt = kz[0:NZ], kz[NZ : 2 * NZ], kz[2 * NZ : 3 * NZ], kz[3 * NZ : 4 * NZ], kz[4 * NZ :]
    free_deriv(z, u, h_rot, p, cp, mode, grounded, k1)
    for i in range(NZ):
        zt[i] = z[i] + 0.5 * h * k1[i]
    free_deriv(zt, u, h_rot, p, cp, mode, grounded, k2)
    for i in range(NZ):
        zt[i] = z[i] + 0.5 * h * k2[i]
    free_deriv(zt, u, h_rot, p, cp, mode, grounded, k3)
    for i in range(NZ):
        zt[i] = z[i] + h * k3[i]
    free_deriv(zt, u, h_rot, p, cp, mode, grounded, k4)
    for i in range(NZ):
        zn[i] = z[i] + h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i])
    if grounded:
        zn[Z_RL + 2] = 0.0
        zn[Z_VL + 2] = 0.0


@njit(cache=True, error_model="numpy")
def _rk4(
    x: np.ndarray, u: np.ndarray, h_rot: float, p: np.ndarray, h: float, xb: np.ndarray, k: np.ndarray
) -> None:
    """The coupled model's RK4 over h [s] from x into xb (k: scratch of 5 NX)."""
    n = ix.NX
    rk4_step(
        x, u, h_rot, p, h, xb, k[0:n], k[n : 2 * n], k[2 * n : 3 * n], k[3 * n : 4 * n], k[4 * n : 5 * n]
    )


@njit(cache=True, error_model="numpy")
def _gap(z: np.ndarray, p: np.ndarray) -> float:
    """|d| - L [m]: the cable's slack (negative) or stretch."""
    return cable_geometry(z, p)[0] - p[ix.P_L]


@njit(cache=True, error_model="numpy")
def _normal(z: np.ndarray, p: np.ndarray, T: float) -> float:
    """The ground's normal force on a resting load under tension T [N]: m_L g - D_z + T n_z."""
    nz = cable_geometry(z, p)[3]
    Dz = 0.0
    if p[ix.P_DRAG] != 0.0:
        Dz = load_drag(p, z[Z_VL], z[Z_VL + 1], z[Z_VL + 2])[2]
    return p[ix.P_ML] * p[ix.P_G] - Dz + T * nz


@njit(cache=True, error_model="numpy")
def _taut_value(
    kind: int, x: np.ndarray, u: np.ndarray, h_rot: float, p: np.ndarray, s: float, xb: np.ndarray,
    k: np.ndarray,
) -> float:  # fmt: skip
    """The event function of a taut phase integrated over s from x (into xb): the tension [N]
    (slack event) or the load's height [m] (touchdown); the event is where it is <= 0 (< 0 for T)."""
    if s > 0.0:
        _rk4(x, u, h_rot, p, s, xb, k)
    else:
        for i in range(ix.NX):
            xb[i] = x[i]
    if kind == _EV_SLACK:
        return deriv_h(xb, u, h_rot, p, k[: ix.NX])
    return load_height(xb, p)


@njit(cache=True, error_model="numpy")
def _free_value_at(
    kind: int, zb: np.ndarray, u: np.ndarray, h_rot: float, p: np.ndarray, cp: np.ndarray, mode: int,
    grounded: bool, kz: np.ndarray,
) -> float:  # fmt: skip
    """The event function of a free phase at state zb, signed so that the event is where it is
    <= 0: -(|d| - L) (snap), z_L (touchdown), T (a tethered cable goes slack), N (lift-off)."""
    if kind == _EV_SNAP:
        return -_gap(zb, p)
    if kind == _EV_TOUCH:
        return zb[Z_RL + 2]
    T = free_deriv(zb, u, h_rot, p, cp, mode, grounded, kz[0:NZ])
    if kind == _EV_TETHER_SLACK:
        return T
    return _normal(zb, p, T)


@njit(cache=True, error_model="numpy")
def _free_value(
    kind: int, z: np.ndarray, u: np.ndarray, h_rot: float, p: np.ndarray, cp: np.ndarray, mode: int,
    grounded: bool, s: float, zb: np.ndarray, kz: np.ndarray,
) -> float:  # fmt: skip
    """:func:`_free_value_at` of the free phase integrated over s [s] from z (into zb)."""
    free_rk4(z, u, h_rot, p, cp, mode, grounded, s, zb, kz)
    return _free_value_at(kind, zb, u, h_rot, p, cp, mode, grounded, kz)


@njit(cache=True, error_model="numpy")
def _locate(
    taut: bool, kind: int, x: np.ndarray, z: np.ndarray, u: np.ndarray, h_rot: float, p: np.ndarray,
    cp: np.ndarray, mode: int, grounded: bool, h: float, f0: float, fh: float, w: np.ndarray,
    a0: float = 0.0,
) -> float:  # fmt: skip
    """The first time s in (a0, h] where the event function (f0 > 0 at a0, fh <= 0 at h) reaches
    the event side, by the Illinois method to EVENT_TOL h; returns s - a0, on the event side."""
    a, fa, b, fb = a0, f0, h, fh
    side = 0
    for _ in range(100):
        if b - a <= EVENT_TOL * h:
            break
        s = illinois_point(a, fa, b, fb)
        if taut:
            fs = _taut_value(kind, x, u, h_rot, p, s, w[_XB : _XB + ix.NX], w[_K : _K + 5 * ix.NX])
        else:
            fs = _free_value(
                kind, z, u, h_rot, p, cp, mode, grounded, s, w[_ZB : _ZB + NZ], w[_KZ : _KZ + 5 * NZ]
            )
        a, fa, b, fb, side = illinois_update(a, fa, b, fb, side, s, fs)
    return b - a0


@njit(cache=True, error_model="numpy")
def _set_feed(cp: np.ndarray, c: np.ndarray, mode: int, T: float, nz: float, g: float) -> None:
    """The built-in controller's mass (its c[0]) after the cable's state: the load's while taut,
    none while slack, the tension's vertical pull while the load is tethered (a hook load cell)."""
    if cp[C_FEED] == 0.0:
        return
    if mode == TAUT:
        c[0] = cp[C_MTAUT]
    elif mode == TETHER:
        c[0] = cp[C_MFREE] + min(cp[C_MTAUT] - cp[C_MFREE], max(0.0, -T * nz / g))
    else:
        c[0] = cp[C_MFREE]


@njit(cache=True, error_model="numpy")
def _direction_z(z: np.ndarray, p: np.ndarray) -> float:
    """n_z of the direction from the hook to the load."""
    return cable_geometry(z, p)[3]


@njit(cache=True, error_model="numpy")
def track(cs: np.ndarray, T: float, t: float) -> None:
    """Count a step's tension [N] at time t [s]: its extremes, the rod's pushes (T < 0), and the
    peak after the lift-off (the loop's taut steps call it too)."""
    cs[CS_TMAX] = max(cs[CS_TMAX], T)
    if T < 0.0:
        cs[CS_PUSH] += 1.0
    cs[CS_TMIN] = min(cs[CS_TMIN], T)
    if cs[CS_LIFT] >= 0.0 and t - cs[CS_LIFT] <= LIFT_WINDOW:
        cs[CS_LIFT_TMAX] = max(cs[CS_LIFT_TMAX], T)


@njit(cache=True, error_model="numpy")
def _touchdown(z: np.ndarray, cs: np.ndarray, lim: np.ndarray, t: float) -> bool:
    """The load reaches the ground at t [s]: recorded; True if it struck (faster than
    limits.load_set_down_vz), else it rests (its vertical motion stopped: inelastic ground)."""
    vz = z[Z_VL + 2]
    cs[CS_TOUCH_T] = t
    cs[CS_TOUCH_VZ] = -vz
    cs[CS_TOUCH_X] = z[Z_RL]
    cs[CS_TOUCH_Y] = z[Z_RL + 1]
    if -vz > lim[LIM_LOAD_VZ]:
        return True
    z[Z_RL + 2] = 0.0
    z[Z_VL + 2] = 0.0
    cs[CS_GROUND] = 1.0
    return False


@njit(cache=True, error_model="numpy")
def hybrid_step(
    p: np.ndarray, cp: np.ndarray, cs: np.ndarray, w: np.ndarray, c: np.ndarray, lim: np.ndarray,
    x: np.ndarray, u: np.ndarray, h_rot: float, dt: float, t: float, ground: np.ndarray, ig: int,
    ref_z: float, xn: np.ndarray, kin: np.ndarray,
) -> int:  # fmt: skip
    """One step of the hybrid cable from state x at t [s] (module docstring): the phases and the
    events between them; then the vehicle's ground rules (``simulation.step.settle``). Updates
    the cable state cs, p[P_LOAD] (1 while the coupled model carries the load), the controller's
    mass c[0] (``_set_feed``). Returns the status code of a terminal event, or -1."""
    xa, xb, k = w[_XA : _XA + ix.NX], w[_XB : _XB + ix.NX], w[_K : _K + 5 * ix.NX]
    za, zb, kz = w[_ZA : _ZA + NZ], w[_ZB : _ZB + NZ], w[_KZ : _KZ + 5 * NZ]
    elastic = cp[C_MODEL] == ELASTIC
    ground_on = lim[LIM_GROUND] != 0.0
    mode = int(cs[CS_MODE])
    if mode != RELEASED and t >= cp[C_RELEASE]:  # the hook lets go (at the first step from then)
        if mode == TAUT:
            to_free(x, p, w[_ZA : _ZA + NZ])
            for i in range(6):
                cs[CS_RL + i] = w[_ZA + Z_RL + i]
        mode = RELEASED
        cs[CS_MODE] = float(RELEASED)
        cs[CS_EVENTS] += 1.0
    if mode == TAUT:
        for i in range(ix.NX):
            xa[i] = x[i]
    else:
        for i in range(ix.NX):
            za[i] = x[i]
        for i in range(6):
            za[Z_RL + i] = cs[CS_RL + i]
    tt = t
    left = dt
    status = -1
    T_end = 0.0
    for n_ev in range(MAX_EVENTS + 1):
        last = n_ev == MAX_EVENTS or left <= 0.0
        mode = int(cs[CS_MODE])
        grounded = cs[CS_GROUND] != 0.0
        if mode == TAUT:
            p[ix.P_LOAD] = 1.0
            T0 = deriv_h(xa, u, h_rot, p, k[: ix.NX])
            if T0 < 0.0 and not last:  # slack at once
                to_free(xa, p, za)
                cs[CS_MODE] = SLACK
                p[ix.P_LOAD] = 0.0
                cs[CS_EVENTS] += 1.0
                continue
            _rk4(xa, u, h_rot, p, left, xb, k)
            T_end = deriv_h(xb, u, h_rot, p, k[: ix.NX])
            zl = load_height(xb, p) if ground_on else 1.0
            if last or (T_end >= 0.0 and zl > 0.0):
                for i in range(ix.NX):
                    xa[i] = xb[i]
                break
            s_slack = left + 1.0
            s_touch = left + 1.0
            if T_end < 0.0:
                s_slack = _locate(  # (np.bool_, np.int64, a0 given: one compilation of _locate)
                    np.bool_(True), np.int64(_EV_SLACK), xa, za, u, h_rot, p, cp, mode, grounded, left, T0,
                    T_end, w, 0.0,
                )  # fmt: skip
            if zl <= 0.0:
                z0 = load_height(xa, p)
                s_touch = _locate(
                    np.bool_(True), np.int64(_EV_TOUCH), xa, za, u, h_rot, p, cp, mode, grounded, left, z0,
                    zl, w, 0.0,
                )  # fmt: skip
            s = min(s_slack, s_touch)
            _rk4(xa, u, h_rot, p, s, xb, k)
            to_free(xb, p, za)
            p[ix.P_LOAD] = 0.0
            cs[CS_MODE] = SLACK
            cs[CS_EVENTS] += 1.0
            tt += s
            left -= s
            if s_touch <= s_slack:
                if _touchdown(za, cs, lim, tt):
                    status = _STRIKE
                    break
                # the load stopped on the ground: tethered if the hook still pulls away from it
                if _gap_rate(za, p) > 0.0:
                    cs[CS_MODE] = TETHER
            continue
        # free bodies: slack, tethered, or an elastic cable
        p[ix.P_LOAD] = 0.0
        free_rk4(za, u, h_rot, p, cp, mode, grounded, left, zb, kz)
        s_best = left + 1.0
        kind_best = 0
        clobbered = False  # zb no longer holds the whole step (a search integrated into it)
        if not last:
            for kind in (_EV_SNAP, _EV_TOUCH, _EV_TETHER_SLACK, _EV_LIFT):
                if kind == _EV_SNAP and (elastic or mode != SLACK):
                    continue
                if kind == _EV_TOUCH and (grounded or not ground_on):
                    continue
                if kind == _EV_TETHER_SLACK and mode != TETHER:
                    continue
                if kind == _EV_LIFT and not (grounded and (mode == TETHER or elastic)):
                    continue
                fh = _free_value_at(kind, zb, u, h_rot, p, cp, mode, grounded, kz)
                if fh > 0.0:
                    continue
                f0 = _free_value_at(kind, za, u, h_rot, p, cp, mode, grounded, kz)
                a = 0.0
                if kind == _EV_SNAP and f0 <= 0.0 and _gap_rate(za, p) <= 0.0:
                    # just bounced (e > 0): they approach, and may come taut again later in the
                    # step; start the search where the cable is slack
                    clobbered = True
                    for j in range(1, 60):
                        a = left * 0.5**j
                        f0 = _free_value(kind, za, u, h_rot, p, cp, mode, grounded, a, zb, kz)
                        if f0 > 0.0:
                            break
                    if not f0 > 0.0:
                        continue
                if f0 <= 0.0:
                    s = 0.0
                else:
                    clobbered = True
                    s = a + _locate(
                        np.bool_(False), kind, xa, za, u, h_rot, p, cp, mode, grounded, left, f0, fh, w, a
                    )
                if s < s_best:
                    s_best = s
                    kind_best = kind
        if kind_best == 0:
            rx0, ry0, vx0, vy0 = za[Z_RL], za[Z_RL + 1], za[Z_VL], za[Z_VL + 1]
            # friction alone on the load over the step: slack, let go, or an elastic cable unstretched
            alone = (mode == SLACK and not elastic) or mode == RELEASED
            if grounded and elastic and mode == SLACK:
                alone = free_deriv(za, u, h_rot, p, cp, mode, grounded, kz[0:NZ]) <= 0.0
            if clobbered:
                free_rk4(za, u, h_rot, p, cp, mode, grounded, left, zb, kz)
            for i in range(NZ):
                za[i] = zb[i]
            if grounded and alone and elastic:
                alone = free_deriv(za, u, h_rot, p, cp, mode, grounded, kz[0:NZ]) <= 0.0
            if grounded and alone:
                _slide(za, rx0, ry0, vx0, vy0, cp[C_MU] * p[ix.P_G], left)
            elif grounded and za[Z_VL] * vx0 + za[Z_VL + 1] * vy0 < 0.0:
                za[Z_VL], za[Z_VL + 1] = 0.0, 0.0  # friction stops a sliding load; it does not reverse it
            break
        s = min(s_best, left)
        if s > 0.0:
            free_rk4(za, u, h_rot, p, cp, mode, grounded, s, zb, kz)
            for i in range(NZ):
                za[i] = zb[i]
        tt += s
        left -= s
        cs[CS_EVENTS] += 1.0
        if kind_best == _EV_SNAP:
            e = cp[C_E]
            v_rel = _gap_rate(za, p)
            if e * v_rel <= ZENO_SPEED or n_ev >= MAX_EVENTS - 2:
                e = 0.0  # a bounce too slow to matter, or too many in one step: it stays taut
            # a resting load that the snap would lift slower than ZENO_SPEED stays: tethered
            held = grounded and e == 0.0 and _lift_speed(za, p, v_rel) <= ZENO_SPEED
            J = snap_event(za, p, e, held, cs, tt)
            if e == 0.0 and J > 0.0:
                if held:
                    za[Z_VL], za[Z_VL + 1], za[Z_VL + 2] = 0.0, 0.0, 0.0
                    cs[CS_MODE] = TETHER
                else:
                    if grounded:
                        cs[CS_GROUND] = 0.0
                        _lifted(cs, tt)
                    to_coupled(za, p, xa)
                    cs[CS_MODE] = TAUT
        elif kind_best == _EV_TOUCH:
            if _touchdown(za, cs, lim, tt):
                status = _STRIKE
                break
        elif kind_best == _EV_TETHER_SLACK:
            cs[CS_MODE] = SLACK
        elif kind_best == _EV_LIFT:
            cs[CS_GROUND] = 0.0
            _lifted(cs, tt)
            if not elastic:
                to_coupled(za, p, xa)
                cs[CS_MODE] = TAUT
    # the step's end state, the cable's record, the vehicle's ground rules
    mode = int(cs[CS_MODE])
    if mode == TAUT:
        p[ix.P_LOAD] = 1.0
        for i in range(ix.NX):
            xn[i] = xa[i]
        T_end = deriv_h(xa, u, h_rot, p, k[: ix.NX])
        _set_feed(cp, c, mode, T_end, -1.0, p[ix.P_G])
    else:
        p[ix.P_LOAD] = 0.0
        direction_angles(za, p)
        for i in range(ix.NX):
            xn[i] = za[i]
        for i in range(6):
            cs[CS_RL + i] = za[Z_RL + i]
        T_end = free_deriv(za, u, h_rot, p, cp, mode, cs[CS_GROUND] != 0.0, kz[0:NZ])
        if T_end <= 0.0 and mode != RELEASED:
            cs[CS_SLACK] += 1.0
        carrying = mode
        if elastic and T_end > 0.0:  # an elastic cable carries while stretched
            carrying = TETHER if cs[CS_GROUND] != 0.0 else TAUT
        _set_feed(cp, c, carrying, T_end, _direction_z(za, p), p[ix.P_G])
    cs[CS_T] = T_end
    track(cs, T_end, t + dt)
    if status >= 0:
        for i in range(ix.NX):
            x[i] = xn[i]
        return status
    return settle(p, lim, x, xn, ground, ig, ref_z, kin)


@njit(cache=True, error_model="numpy")
def _slide(z: np.ndarray, rx: float, ry: float, vx: float, vy: float, a: float, h: float) -> None:
    """A load sliding on the ground under friction alone (a slack cable) over h [s] from (rx, ry)
    at (vx, vy), in closed form: it decelerates at a = mu g [m/s^2] along its direction of motion
    and stops (RK4 would flip the friction's direction inside the step where it stops)."""
    speed = math.sqrt(vx * vx + vy * vy)
    if speed == 0.0:
        z[Z_RL], z[Z_RL + 1], z[Z_VL], z[Z_VL + 1] = rx, ry, 0.0, 0.0
        return
    ux, uy = vx / speed, vy / speed
    stop = speed / a if a > 0.0 else h + 1.0
    tt = min(h, stop)
    d = speed * tt - 0.5 * a * tt * tt
    v = speed - a * tt if tt < stop else 0.0
    z[Z_RL], z[Z_RL + 1] = rx + ux * d, ry + uy * d
    z[Z_VL], z[Z_VL + 1] = ux * v, uy * v


@njit(cache=True, error_model="numpy")
def _gap_rate(z: np.ndarray, p: np.ndarray) -> float:
    """d/dt |d| [m/s]: the load's velocity relative to the hook along the cable."""
    g = cable_geometry(z, p)
    return g[1] * g[4] + g[2] * g[5] + g[3] * g[6]


@njit(cache=True, error_model="numpy")
def _lift_speed(z: np.ndarray, p: np.ndarray, v_rel: float) -> float:
    """The upward speed [m/s] an inelastic snap at relative speed v_rel would give a free load:
    mu v_rel (-n_z) / m_L."""
    m, m_L = p[ix.P_M], p[ix.P_ML]
    return m * v_rel * (-_direction_z(z, p)) / (m + m_L)


@njit(cache=True, error_model="numpy")
def _lifted(cs: np.ndarray, t: float) -> None:
    if cs[CS_LIFT] < 0.0:
        cs[CS_LIFT] = t


@njit(cache=True, error_model="numpy")
def snap_event(z: np.ndarray, p: np.ndarray, e: float, held: bool, cs: np.ndarray, t: float) -> float:
    """A snap at t [s] with restitution e: the impulse J [N s] (``plant.cable.snap``; ``held``:
    the load stays on the ground), counted and recorded."""
    J, v_rel, m_eff = snap(z, p, e, held)
    if J > 0.0:
        cs[CS_SNAPS] += 1.0
        cs[CS_JMAX] = max(cs[CS_JMAX], J)
        cs[CS_SNAP_T] = t
        cs[CS_SNAP_J] = J
        cs[CS_SNAP_VREL] = v_rel
        cs[CS_SNAP_MEFF] = m_eff
    return J
