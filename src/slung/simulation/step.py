"""The flight step: what happens to the vehicle over one RK4 step, the same for every loop.

rotor-failure mask -> mixer and thrust limits (or the thrusts as given) -> actuators (rotor lag,
``plant.actuators``) -> inputs -> disturbance (wind at the vehicle and the load) -> RK4 ->
ground contact and limits. The simulation loop (``simulation.loop``), the sweeps (through it)
and the Gymnasium kernel (``envs.kernel``) all call these kernels; there is no other copy of
the RK4, the mixer or the ground rules.

It comes as stages, so that the loop can count and log what a step holds between them:
:func:`command_rotors` (failure mask, mixer, thrust limits), :func:`lagged_rotors` or
:func:`ideal_rotors` (the actuators and the inputs), :func:`disturb` (when the air varies),
``rk4_step`` and :func:`settle` (ground rules and limits); :func:`flight_step` is them in a row
(the Gymnasium kernel) and the loop calls the same ones. They are compiled as functions of
their own, not inlined at numba's level: the loop is compiled without reference counting, so
passing them its arrays costs nothing, and LLVM inlines what pays (docs/engine.md, "The loop
without reference counting").

Ground rules (docs/engine.md): the ground is the plane z = 0 for the vehicle's CG. A vehicle
resting there stays put (velocities and rates zero) until a step would lift it. An airborne
vehicle reaching z <= 0 has landed if |vz| <= land_vz, horizontal speed <= land_vh and tilt
<= land_tilt (GROUNDED when its reference altitude is above ``GROUNDED_REF_Z``), else crashed;
either ends the flight. With the legacy rod cable (``[cable] model = "rod"``; the Gymnasium
kernel's) a load reaching z_L <= 0 ends it too (set down gently or struck); the hybrid cable
(``simulation.hybrid``) lets it rest on the ground.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from slung.layout import Layout
from slung.plant import layout as ix
from slung.plant.actuators import AC_ON, actuate, reaction_torque_excess
from slung.plant.cable import CS_RL
from slung.plant.coupled import load_height, load_kinematics, load_may_touch
from slung.plant.integrate import rk4_step
from slung.plant.rotors import mix_into, net_rotor_momentum, unmix_into
from slung.status import SimStatus
from slung.wind.field import W_VARY, write_wind

__all__ = [
    "GROUNDED_REF_Z",
    "LIMITS",
    "NLIM",
    "NSTEP",
    "STEP_SCRATCH",
    "check_limits",
    "command_rotors",
    "disturb",
    "flight_step",
    "ideal_rotors",
    "integrate",
    "lagged_rotors",
    "rk4_step",
    "settle",
]

LIMITS = Layout("limits", [
    ("att_max", 1, "rad"), ("cable_max", 1, "rad"), ("land_vz", 1, "m/s"), ("land_vh", 1, "m/s"),
    ("land_tilt", 1, "rad"), ("bound", 1, "-"), ("ground", 1, "-"), ("load_set_down_vz", 1, "m/s"),
    ("track_max", 1, "m"),
])  # fmt: skip
"""The limits array (``scenarios.schema.Limits``, same names)."""
LIM_ATT, LIM_CABLE, LIM_VZ, LIM_VH, LIM_TILT, LIM_BOUND, LIM_GROUND, LIM_LOAD_VZ, LIM_TRACK = LIMITS.at(
    *LIMITS.field_names
)
NLIM = LIMITS.size

STEP_SCRATCH = Layout("step scratch", [
    ("xn", ix.NX, "-"), ("k1", ix.NX, "-"), ("k2", ix.NX, "-"), ("k3", ix.NX, "-"), ("k4", ix.NX, "-"),
    ("xt", ix.NX, "-"), ("kin", 6, "-"), ("thrusts", 4, "N"), ("u", 4, "-"), ("failed", 4, "-"),
    ("h_rot", 1, "kg m^2/s"), ("on_ground", 1, "-"),
])  # fmt: skip
"""A flat scratch row for :func:`flight_step` (the Gymnasium kernel's rows)."""
_XN, _K1, _K2, _K3, _K4, _XT, _KIN = STEP_SCRATCH.at("xn", "k1", "k2", "k3", "k4", "xt", "kin")
_THR, _U, _FAILED, _HROT, _GROUND = STEP_SCRATCH.at("thrusts", "u", "failed", "h_rot", "on_ground")
NSTEP = STEP_SCRATCH.size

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
        rod = p[ix.P_CABLE] == 0.0
        if lim[LIM_GROUND] != 0.0 and rod and load_may_touch(x, p) and load_height(x, p) <= 0.0:
            load_kinematics(x, p, kin)  # load position kin[0:3], velocity kin[3:6]
            return _SET_DOWN if -kin[5] <= lim[LIM_LOAD_VZ] else _LOAD_GROUND
    return -1


@njit(cache=True, error_model="numpy")
def lagged_rotors(
    act: np.ndarray, ast: np.ndarray, p: np.ndarray, dt: float, thrusts: np.ndarray, failed: np.ndarray,
    u: np.ndarray,
) -> float:  # fmt: skip
    """The actuators' stage with ``[actuators]``: the commanded ``thrusts`` through the rotors'
    lag (``plant.actuators``), a failed rotor's thrust 0, the inputs u (with the reaction
    torque of k_m); returns the net rotor momentum h_rot [kg m^2/s]. Compiled on its own (not
    inlined): the ideal path does not pay for it."""
    h_rot = actuate(act, ast, p, dt, thrusts)
    for i in range(4):
        if failed[i] != 0.0:
            thrusts[i] = 0.0
    mix_into(p, thrusts, u)
    u[3] += reaction_torque_excess(act, p, thrusts)
    return h_rot


@njit(cache=True, error_model="numpy")
def command_rotors(
    p: np.ndarray, fail_time: np.ndarray, t: float, cmd: np.ndarray, direct: bool, thrusts: np.ndarray,
    failed: np.ndarray,
) -> int:  # fmt: skip
    """The rotors' commanded thrusts [N] for the step from t [s] into ``thrusts``: cmd (u [N],
    tau_p, tau_q, tau_r [N m]) through the mixer and thrust limits (yaw given up first), or with
    ``direct`` the four rotor thrusts as they are (clipped to the limits); a rotor failed by
    ``fail_time`` [s] gives none (``failed``: the mask). Returns 1 if the command could not be
    delivered as asked, else 0."""
    for i in range(4):
        failed[i] = 1.0 if t >= fail_time[i] else 0.0
    clipped = 0
    if direct:
        for i in range(4):
            lo = p[ix.P_TLO + i]
            thrusts[i] = 0.0 if failed[i] != 0.0 else min(p[ix.P_TMAX], max(lo, cmd[i]))
    else:
        clipped = unmix_into(p, cmd, failed, thrusts)  # thrust limits, yaw first, failed rotors
    return clipped


@njit(cache=True, error_model="numpy")
def ideal_rotors(p: np.ndarray, thrusts: np.ndarray, u: np.ndarray) -> float:
    """Ideal rotors: the thrusts are the commanded ones; fills the inputs u, returns h_rot."""
    mix_into(p, thrusts, u)
    return net_rotor_momentum(p, u[0], u[1], u[2], u[3])


@njit(cache=True, error_model="numpy")
def disturb(
    wind: np.ndarray, wind_table: np.ndarray, t: float, x: np.ndarray, p: np.ndarray, kin: np.ndarray,
    load: np.ndarray,
) -> None:  # fmt: skip
    """The disturbance stage when the air varies (``wind[W_VARY] != 0``: gusts, turbulence):
    the air at the vehicle and at the load at t into p's disturbance slots (``wind.field``).
    Called only then (a steady wind is already in p). ``load``: the load's position [m] while
    the cable is slack (the hybrid cable's state ``plant.cable.CABLE_STATE``), else not read."""
    if p[ix.P_LOAD] != 0.0:
        load_kinematics(x, p, kin)
    elif p[ix.P_CABLE] != 0.0:
        for i in range(3):
            kin[i] = load[CS_RL + i]
    else:
        for i in range(3):
            kin[i] = x[i]
    write_wind(wind, wind_table, t, x, kin, p)


@njit(cache=True, error_model="numpy")
def settle(
    p: np.ndarray, lim: np.ndarray, x: np.ndarray, xn: np.ndarray, ground: np.ndarray, ig: int,
    ref_z: float, kin: np.ndarray,
) -> int:  # fmt: skip
    """Take the RK4 step's new state ``xn`` into x under the ground rules; returns the status code
    of a terminal event at the new state (landed, crashed, a limit), or -1. ``ground[ig]``: 1.0
    while the vehicle rests on the ground (updated); ``ref_z``: the reference altitude [m]."""
    status = -1
    if ground[ig] != 0.0:
        if xn[ix.Z] > 0.0:  # lift-off
            ground[ig] = 0.0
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
            if status == _LANDED and ref_z > GROUNDED_REF_Z:
                status = _GROUNDED
        for i in range(ix.NX):
            x[i] = xn[i]
        if status < 0:
            status = check_limits(x, p, lim, kin)
    return status


@njit(cache=True, error_model="numpy")
def integrate(
    p: np.ndarray, lim: np.ndarray, x: np.ndarray, u: np.ndarray, h_rot: float, dt: float,
    ground: np.ndarray, ig: int, ref_z: float, xn: np.ndarray, k1: np.ndarray, k2: np.ndarray,
    k3: np.ndarray, k4: np.ndarray, xt: np.ndarray, kin: np.ndarray,
) -> int:  # fmt: skip
    """Advance x in place by one RK4 step with u held, then :func:`settle`: returns the status
    code of a terminal event, or -1. (The simulation loop calls the two itself, with its log
    in between the halves.)"""
    rk4_step(x, u, h_rot, p, dt, xn, k1, k2, k3, k4, xt)
    return settle(p, lim, x, xn, ground, ig, ref_z, kin)


@njit(cache=True, error_model="numpy")
def flight_step(
    p: np.ndarray, lim: np.ndarray, act: np.ndarray, ast: np.ndarray, fail_time: np.ndarray,
    wind: np.ndarray, wind_table: np.ndarray, t: float, dt: float, cmd: np.ndarray, direct: bool,
    x: np.ndarray, ref_z: float, s: np.ndarray,
) -> tuple[int, int]:  # fmt: skip
    """The stages in a row (the Gymnasium kernel) over the flat scratch row ``s``
    (``STEP_SCRATCH``): returns (status code or -1, 1 if the command was not delivered)."""
    thrusts, u, failed, kin = s[_THR : _THR + 4], s[_U : _U + 4], s[_FAILED : _FAILED + 4], s[_KIN : _KIN + 6]
    clipped = command_rotors(p, fail_time, t, cmd, direct, thrusts, failed)
    if act[AC_ON] != 0.0:
        h_rot = lagged_rotors(act, ast, p, dt, thrusts, failed, u)
    else:
        h_rot = ideal_rotors(p, thrusts, u)
    if wind[W_VARY] != 0.0:
        disturb(wind, wind_table, t, x, p, kin, kin)
    s[_HROT] = h_rot
    status = integrate(
        p, lim, x, u, h_rot, dt, s, _GROUND, ref_z, s[_XN : _XN + ix.NX], s[_K1 : _K1 + ix.NX],
        s[_K2 : _K2 + ix.NX], s[_K3 : _K3 + ix.NX], s[_K4 : _K4 + ix.NX], s[_XT : _XT + ix.NX], kin,
    )  # fmt: skip
    return status, clipped
