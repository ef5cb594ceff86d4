"""Rotor dynamics, ``[actuators]`` (a product extension, physics.md; docs/sensing.md).

Each rotor's speed Omega_i [rad/s] follows its commanded speed through a first-order lag,

    dOmega_i/dt = (Omega_c,i - Omega_i) / tau_motor,   Omega_c,i = sgn(T_c,i) sqrt(|T_c,i| / k_f),

advanced exactly over each step with the command held, its change limited to ``slew_max`` dt
and its value to [-Omega_max, Omega_max] (negative only for a reversible rotor); the rotor then
gives thrust T_i = k_f Omega_i |Omega_i| and reaction torque -s_i k_m Omega_i |Omega_i| about
+z_B. The command may reach the motors ``latency`` seconds late (a whole number of steps). The
ideal rotor (no ``[actuators]`` table) is the plant's default: the thrust is the command.
With ``tau_motor = 0`` and no slew limit or latency the rotor is ideal to rounding (tested).
Defaults: k_f = b and k_m = d b (the plant's rotor constants), Omega_max = sqrt(thrust_max / b).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit
from pydantic import BaseModel, ConfigDict, Field

from slung.layout import Layout
from slung.plant.layout import P_B, P_D, P_IR, P_SPIN, P_TLO, P_TMAX

__all__ = ["ACT_PARAMS", "ACT_STATE", "ActuatorsSpec", "actuate", "actuator_arrays", "reaction_torque_excess"]


class ActuatorsSpec(BaseModel):
    """``[actuators]``: rotor speed lag, rotor constants, speed and slew limits, command latency."""

    model_config = ConfigDict(frozen=True, extra="forbid", allow_inf_nan=True)  # slew_max = inf
    tau_motor: float = Field(0.03, ge=0, description="time constant of each rotor's speed lag [s]")
    k_f: float | None = Field(None, gt=0, description="thrust T = k_f Omega^2 [N s^2/rad^2] (default: b)")
    k_m: float | None = Field(
        None, ge=0, description="reaction torque k_m Omega^2 [N m s^2/rad^2] (default: d b)"
    )
    omega_max: float | None = Field(
        None, gt=0, description="largest rotor speed [rad/s] (default: sqrt(thrust_max / k_f))"
    )
    slew_max: float = Field(math.inf, gt=0, description="largest rate of change of rotor speed [rad/s^2]")
    latency: float = Field(0.0, ge=0, description="delay from command to motor [s], whole steps")


ACT_PARAMS = Layout("actuator params", [
    ("on", 1, "-"), ("tau_motor", 1, "s"), ("k_f", 1, "N s^2/rad^2"), ("k_m", 1, "N m s^2/rad^2"),
    ("omega_max", 1, "rad/s"), ("slew_max", 1, "rad/s^2"), ("n_latency", 1, "steps"),
    ("decay", 1, "-"),  # exp(-dt / tau_motor)
])  # fmt: skip
AC_ON, AC_TAU, AC_KF, AC_KM, AC_WMAX, AC_SLEW, AC_NLAT, AC_DECAY = ACT_PARAMS.at(
    "on", "tau_motor", "k_f", "k_m", "omega_max", "slew_max", "n_latency", "decay"
)
NACT = ACT_PARAMS.size

ACT_STATE = Layout("actuator state", [
    ("omega", 4, "rad/s"),  # rotor speeds
    ("head", 1, "-"),  # next slot of the latency ring
    ("started", 1, "-"),  # 1 once the speeds have been set from a first command
])  # fmt: skip
"""The actuators' state; the latency ring (4 thrust commands per step of latency) follows it."""
AS_OMEGA, AS_HEAD, AS_STARTED = ACT_STATE.at("omega", "head", "started")
NAS = ACT_STATE.size


def actuator_arrays(spec: ActuatorsSpec | None, p: np.ndarray, dt: float) -> tuple[np.ndarray, np.ndarray]:
    """(parameters, state) of the actuators for plant array ``p`` and step ``dt`` [s]; all
    zeros (``on`` = 0) for the ideal rotor. The speeds start where the first command puts them."""
    if spec is None:
        return np.zeros(NACT), np.zeros(NAS)
    k_f = spec.k_f if spec.k_f is not None else p[P_B]
    k_m = spec.k_m if spec.k_m is not None else p[P_D] * p[P_B]
    w_max = spec.omega_max if spec.omega_max is not None else math.sqrt(p[P_TMAX] / k_f)
    n_lat = round(spec.latency / dt)
    a = np.zeros(NACT)
    a[AC_ON] = 1.0
    a[AC_TAU] = spec.tau_motor
    a[AC_KF] = k_f
    a[AC_KM] = k_m
    a[AC_WMAX] = w_max
    a[AC_SLEW] = spec.slew_max
    a[AC_NLAT] = float(n_lat)
    a[AC_DECAY] = math.exp(-dt / spec.tau_motor) if spec.tau_motor > 0.0 else 0.0
    return a, np.zeros(NAS + 4 * n_lat)


@njit(cache=True, error_model="numpy")
def actuate(a: np.ndarray, s: np.ndarray, p: np.ndarray, dt: float, thrusts: np.ndarray) -> float:
    """Turn the commanded thrusts (in ``thrusts``) into the rotors' thrusts this step, in place;
    returns the net rotor angular momentum I_r sum s_i Omega_i [kg m^2/s] (the yaw-torque
    correction is :func:`reaction_torque_excess`). Only called with ``a[AC_ON] = 1``."""
    n_lat = int(a[AC_NLAT])
    if n_lat > 0:  # the ring holds the last n_lat commands; the oldest goes out, this one in
        j = NAS + 4 * int(s[AS_HEAD])
        for i in range(4):
            t_in = thrusts[i]
            thrusts[i] = s[j + i] if s[AS_STARTED] != 0.0 else t_in
            s[j + i] = t_in
        s[AS_HEAD] = float((int(s[AS_HEAD]) + 1) % n_lat)
        if s[AS_STARTED] == 0.0:  # before any command arrived, the motors see the first one
            for k in range(n_lat):
                for i in range(4):
                    s[NAS + 4 * k + i] = thrusts[i]
    k_f = a[AC_KF]
    w_max = a[AC_WMAX]
    h = 0.0
    for i in range(4):
        tc = thrusts[i]
        wc = math.sqrt(abs(tc) / k_f)
        if tc < 0.0:
            wc = -wc
        w_lo = -math.sqrt(-p[P_TLO + i] / k_f) if p[P_TLO + i] < 0.0 else 0.0
        wc = min(w_max, max(w_lo, wc))
        if s[AS_STARTED] == 0.0:
            w = wc  # the run starts with the rotors at their first commanded speed
        else:
            w0 = s[AS_OMEGA + i]
            w = wc + (w0 - wc) * a[AC_DECAY]  # exact first-order lag over dt
            dw = a[AC_SLEW] * dt
            w = min(w0 + dw, max(w0 - dw, w))
        s[AS_OMEGA + i] = w
        thrusts[i] = k_f * w * abs(w)
        h += p[P_SPIN + i] * w
    s[AS_STARTED] = 1.0
    return p[P_IR] * h


@njit(cache=True, error_model="numpy")
def reaction_torque_excess(a: np.ndarray, p: np.ndarray, thrusts: np.ndarray) -> float:
    """The yaw torque [N m] the rotors give beyond the mixer's -s_i d T_i when k_m != d k_f."""
    ratio = a[AC_KM] / a[AC_KF] - p[P_D]
    if ratio == 0.0:
        return 0.0
    e = 0.0
    for i in range(4):
        e -= p[P_SPIN + i] * ratio * thrusts[i]
    return e
