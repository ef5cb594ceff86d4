"""Two-loop feedback-linearization controller (thesis section 4.1, corrected per physics.md C1-C3).

Outer loop (eq. 4.19, C3): from the x, y errors a desired acceleration
``a = x_dd_d - Kd_o (x_dot - x_dot_d) - Kp_o (x - x_d)``, inverted at small angles with the
measured yaw psi, the total mass M = m + m_L and the current thrust u (floored at
``u_floor`` M g, never 0 at start-up) into (phi_d, theta_d), saturated at ``tilt_max``;
optionally the exact large-angle form of C3.

Inner loop (eq. 4.18 with the fixes of C1/C2/U3): on the outputs x_a = (phi, theta, psi, z)
with e = x_ad - x_a, filtered error gamma = e_dot + Lambda e, and the unscaled model
M_a x_a_dd + C_a x_a_dot + D_a x_a_dot + G_a = nu, nu = (W^T tau_B, c_phi c_theta u):

    nu = K_v gamma + M_a (x_ad_dd + Lambda e_dot) + C_a (x_ad_dot + Lambda e) + D_a x_a_dot + G_a.

The attitude part is applied in body axes, tau_B = W^-T nu_eta, with C_a v computed as
W^T [I (W_dot v) - (I w) x (W v)] (a factorization with C_a eta_dot exact and M_dot - 2C skew,
physics.md U4), plus the rotational drag and the gyroscopic torque estimated from the previous
command's rotor speeds (eqs 4.12-4.13, sign per U5). The z part uses M and k_t, and
u = nu_z / (c_phi c_theta) (U3). phi_d and theta_d pass through a critically damped
second-order command filter (rate- and acceleration-limited, semi-implicit Euler) that also
supplies their first and second derivatives; the yaw reference passes through the same filter
with the yaw limits (a product departure: the thesis feeds psi_d straight in, and a large yaw
step then saturates the rotors).

The controller uses its own nominal copy of the parameters. All memory (filter states,
previous thrusts) is in its explicit state array.
"""

from __future__ import annotations

import math
from typing import ClassVar, Literal

import numpy as np
from numba import njit
from pydantic import BaseModel, ConfigDict, Field, field_validator, model_validator

from slung.control.base import NOMINAL_FIELDS, ControllerSpec
from slung.control.kernel import KernelController
from slung.layout import Layout
from slung.params import Params
from slung.plant import layout as ix
from slung.plant.rotors import SPIN, mixer_matrix
from slung.trajectory.segments import (
    REF_AX,
    REF_AY,
    REF_AZ,
    REF_PSI,
    REF_VX,
    REF_VY,
    REF_VZ,
    REF_X,
    REF_Y,
    REF_Z,
)

__all__ = [
    "WIND_GAINS",
    "FLCController",
    "FLCGains",
    "FLCSpec",
    "command_filter",
    "euler_rates",
    "flc_step",
    "outer_loop",
    "rate_limited_filter",
    "velocity_demand",
    "yaw_filter",
]

FLC_PARAMS = Layout(
    "flc params",
    [
        *NOMINAL_FIELDS,  # the nominal model
        ("I_r", 1, "kg m^2"),
        ("b", 1, "N s^2/rad^2"),
        ("thrust_max", 1, "N"),
        ("Ginv", 16, "-"),  # 4x4 row-major inverse mixer: (u, tau_p, tau_q, tau_r) -> thrusts
        ("spin", 4, "-"),  # rotor spin senses s_i
        # the gains, channels (phi, theta, psi, z)
        ("Lambda", 4, "1/s"),
        ("K_v", 4, "N m s/rad"),  # z channel: N s/m
        ("Kp_o", 1, "1/s^2"),
        ("Kd_o", 1, "1/s"),
        ("tilt_max", 1, "rad"),
        ("u_floor", 1, "-"),  # fraction of M g
        ("exact_tilt", 1, "-"),  # flag
        ("sign", 1, "-"),  # -1: the literal thesis error sign (C1), else +1
        ("v_max", 1, "m/s"),
        ("vz_max", 1, "m/s"),
        ("filter_omega", 1, "rad/s"),
        ("tilt_rate_max", 1, "rad/s"),
        ("tilt_acc_max", 1, "rad/s^2"),
        ("ts", 1, "s"),  # control period
        ("mass_free_outer", 1, "-"),  # flag
        ("yaw_rate_max", 1, "rad/s"),
        ("yaw_acc_max", 1, "rad/s^2"),
        ("Ki", 1, "1/s^3"),
        ("Ki_z", 1, "1/s^3"),
        ("integral_max", 1, "m/s^2"),
        ("u_min", 1, "N"),  # least total thrust: -4 thrust_reverse_max with four reversible rotors, else 0
        ("m_vehicle", 1, "kg"),  # the nominal vehicle alone (M - m_vehicle: the load carried now)
        ("cable_ff", 1, "-"),  # share of the swing's pull on the vehicle compensated (0: none)
    ],
)
"""The FLC's parameter array (nominal model + gains); other controllers extend it."""
(F_M, F_G, F_IXX, F_IYY, F_IZZ, F_KT, F_KR, F_IR, F_B, F_TMAX) = FLC_PARAMS.at(
    "M", "g", "Ixx", "Iyy", "Izz", "k_t", "k_r", "I_r", "b", "thrust_max"
)
F_GINV, F_SPIN, F_LAM, F_KV = FLC_PARAMS.at("Ginv", "spin", "Lambda", "K_v")
(F_KPO, F_KDO, F_TILT, F_UFLOOR, F_EXACT, F_SIGN) = FLC_PARAMS.at(
    "Kp_o", "Kd_o", "tilt_max", "u_floor", "exact_tilt", "sign"
)
(F_VMAX, F_VZMAX, F_WF, F_RATE, F_ACC, F_TS, F_MASSFREE) = FLC_PARAMS.at(
    "v_max", "vz_max", "filter_omega", "tilt_rate_max", "tilt_acc_max", "ts", "mass_free_outer"
)
(F_YRATE, F_YACC) = FLC_PARAMS.at("yaw_rate_max", "yaw_acc_max")
(F_KI, F_KIZ, F_IMAX, F_UMIN) = FLC_PARAMS.at("Ki", "Ki_z", "integral_max", "u_min")
(F_MV, F_CFF) = FLC_PARAMS.at("m_vehicle", "cable_ff")
NCP_FLC = FLC_PARAMS.size

YAW_AUTHORITY_SHARE = 0.4
"""Share of the hover yaw torque d M g that the yaw reference's acceleration may ask for by
default; the rest is left to the yaw feedback and the rotational drag (docs/controllers.md)."""

FILTER_FIELDS = (
    ("init", 1, "-"),  # 1 once the command filters are initialised
    ("phi_f", 1, "rad"),  # command filter of phi_d: value, rate
    ("dphi_f", 1, "rad/s"),
    ("theta_f", 1, "rad"),  # command filter of theta_d
    ("dtheta_f", 1, "rad/s"),
)
"""The tilt command filters' memory, first in the FLC's state and the NN-FLC's."""

FLC_STATE = Layout(
    "flc state",
    [
        *FILTER_FIELDS,
        ("T_prev", 4, "N"),  # previous thrusts, for the gyro estimate
        ("psi_f", 1, "rad"),  # yaw filter
        ("dpsi_f", 1, "rad/s"),
        ("int_x", 1, "m s"),  # outer-loop integrals of the position errors
        ("int_y", 1, "m s"),
        ("int_z", 1, "m s"),
    ],
)
"""The FLC's explicit state; the fault controllers extend it."""
S_INIT, S_PHIF, S_DPHIF, S_THF, S_DTHF = FLC_STATE.at("init", "phi_f", "dphi_f", "theta_f", "dtheta_f")
S_TPREV = FLC_STATE.at("T_prev")
S_PSIF, S_DPSIF = FLC_STATE.at("psi_f", "dpsi_f")
S_IX, S_IY, S_IZ = FLC_STATE.at("int_x", "int_y", "int_z")
NS_FLC = FLC_STATE.size


WIND_GAINS = {
    "Kp_o": 4.0,
    "Kd_o": 4.0,
    "Ki": 1.5,
    "tilt_max": 0.6981,
    "tilt_rate_max": 2.0,
    "tilt_acc_max": 2.0,
}
"""The FLC's wind gains (docs/wind.md): a stiffer outer loop with integral action, room to
tilt (40 deg) and a command filter as fast as the rotors' roll/pitch torque allows."""


class FLCGains(BaseModel):
    """FLC gains. Channel order (phi, theta, psi, z). Defaults: docs/controllers.md."""

    model_config = ConfigDict(frozen=True, extra="forbid", allow_inf_nan=False)

    Lambda: tuple[float, float, float, float] = Field(
        (8.0, 8.0, 2.0, 3.0), description="filtered-error gains Lambda [1/s] (eq. 4.17)"
    )
    K_v: tuple[float, float, float, float] = Field(
        (10.0, 10.0, 5.0, 9.0),
        description="feedback gains K_v [N m s/rad] for phi, theta, psi; [N s/m] for z (eq. 4.18)",
    )
    Kp_o: float = Field(1.0, gt=0, description="outer-loop position gain [1/s^2] (eq. 4.19)")
    Kd_o: float = Field(2.0, gt=0, description="outer-loop velocity gain [1/s] (eq. 4.19)")
    tilt_max: float = Field(
        math.radians(20.0), gt=0, lt=math.pi / 2, description="saturation of phi_d, theta_d [rad]"
    )
    u_floor: float = Field(
        0.5, gt=0, le=1.0, description="thrust floor of the outer loop, fraction of M g (C3)"
    )
    exact_tilt: bool = Field(False, description="use the exact large-angle inversion of C3")
    v_max: float = Field(2.0, gt=0, description="horizontal speed the position error may demand [m/s]")
    vz_max: float = Field(1.5, gt=0, description="vertical speed the altitude error may demand [m/s]")
    filter_omega: float = Field(
        20.0, gt=0, description="natural frequency of the phi_d/theta_d command filter [rad/s]"
    )
    tilt_rate_max: float = Field(1.0, gt=0, description="rate limit of the filtered phi_d, theta_d [rad/s]")
    tilt_acc_max: float = Field(
        1.2, gt=0, description="acceleration limit of the filtered phi_d, theta_d [rad/s^2]"
    )
    Ki: float = Field(
        0.0,
        ge=0,
        description=(
            "outer-loop integral gain on x, y [1/s^3] (0: the thesis's PD); the loop "
            "s^3 + Kd_o s^2 + Kp_o s + Ki is stable for Ki < Kp_o Kd_o"
        ),
    )
    Ki_z: float = Field(0.0, ge=0, description="integral gain on altitude [1/s^3] (0: none)")
    integral_max: float = Field(
        3.0, gt=0, description="anti-windup: largest acceleration an integral may demand [m/s^2]"
    )
    cable_ff: float = Field(
        0.0, ge=0, le=1, description="share of the swinging load's pull the outer loop compensates (0-1)"
    )
    yaw_rate_max: float = Field(0.5, gt=0, description="rate limit of the filtered yaw reference [rad/s]")
    yaw_acc_max: float | None = Field(
        None,
        gt=0,
        description=(
            "acceleration limit of the filtered yaw reference [rad/s^2]; default: 40 % of what "
            "the rotors' yaw torque at hover can give, 0.4 d M g / Izz"
        ),
    )
    mass_free_outer: bool = Field(
        False,
        description=(
            "outer loop takes the mass from the thrust (M = u / g near hover) instead of the "
            "nominal M of eq. 4.19"
        ),
    )
    thesis_error_sign: bool = Field(
        False,
        description=(
            "reproduce eq. 4.18 literally (e = x - x_d with +K_v gamma): positive feedback, "
            "diverges (physics.md C1); for demonstration only"
        ),
    )

    @model_validator(mode="after")
    def _stable_integral(self) -> FLCGains:
        if self.Ki >= self.Kp_o * self.Kd_o:
            raise ValueError(
                f"Ki = {self.Ki}: the outer loop s^3 + Kd_o s^2 + Kp_o s + Ki is unstable for "
                f"Ki >= Kp_o Kd_o = {self.Kp_o * self.Kd_o:g}"
            )
        return self

    @field_validator("Lambda", "K_v")
    @classmethod
    def _positive(cls, v: tuple[float, ...]) -> tuple[float, ...]:
        if any(g <= 0 for g in v):
            raise ValueError(f"must be > 0 in every channel (got {list(v)})")
        return v


@njit(cache=True, error_model="numpy")
def _limit2(a: float, b: float, limit: float) -> tuple[float, float]:
    n = math.sqrt(a * a + b * b)
    if n > limit:
        return a * limit / n, b * limit / n
    return a, b


@njit(cache=True, error_model="numpy")
def velocity_demand(c: np.ndarray, x: np.ndarray, ref: np.ndarray) -> tuple[float, float]:
    """The outer loop's position term as a velocity demand [m/s]: a = x_dd_d - Kd_o e_dot -
    Kp_o e (eq. 4.19) written as Kd_o (x_dot_d + v - x_dot) with v = -(Kp_o / Kd_o) e limited to
    v_max: identical for small errors, no overshoot on steps."""
    kp = c[F_KPO]
    kd = c[F_KDO]
    return _limit2(-kp / kd * (x[ix.X] - ref[REF_X]), -kp / kd * (x[ix.Y] - ref[REF_Y]), c[F_VMAX])


@njit(cache=True, error_model="numpy")
def outer_loop(
    c: np.ndarray, x: np.ndarray, ref: np.ndarray, u: float, nu_z: float, ai_x: float, ai_y: float
) -> tuple[float, float]:  # fmt: skip
    """(phi_d, theta_d) [rad] from the x, y errors (eq. 4.19 or the exact form of C3); (ai_x,
    ai_y) an acceleration added to the demand [m/s^2] (the FLC's integral action, else 0)."""
    M = c[F_M]
    kd = c[F_KDO]
    vx, vy = velocity_demand(c, x, ref)
    ax = ref[REF_AX] + kd * (ref[REF_VX] + vx - x[ix.VX]) + ai_x
    ay = ref[REF_AY] + kd * (ref[REF_VY] + vy - x[ix.VY]) + ai_y
    if c[F_MASSFREE] != 0.0:
        # the mass the thrust accelerates, estimated from the thrust itself: near hover
        # u = M g, so M / u = 1 / g whatever the true mass (used by the NN-FLC)
        M = max(u, c[F_UFLOOR] * M * c[F_G]) / c[F_G]
    fx = M * ax + c[F_KT] * x[ix.VX]
    fy = M * ay + c[F_KT] * x[ix.VY]
    if c[F_CFF] != 0.0:
        # product departure from eq. 4.19 (docs/controllers.md, "Swing-pull compensation"):
        # the cable's quasi-static pull m_L g tan(angle) toward the load beside the -m_L a it
        # would be had the load followed the demand (zero when it does)
        mL = c[F_M] - c[F_MV]
        cc = math.cos(x[ix.PHIL]) * math.cos(x[ix.THETAL])
        if mL > 0.0 and cc > 0.1:  # carried, and not near horizontal (the limit is 80 deg)
            px = mL * c[F_G] * math.sin(x[ix.PHIL]) * math.cos(x[ix.THETAL]) / cc
            py = mL * c[F_G] * math.sin(x[ix.THETAL]) / cc
            fx -= c[F_CFF] * (mL * ax + px)
            fy -= c[F_CFF] * (mL * ay + py)
    psi = x[ix.PSI]  # the measured yaw (C6: it may change fast)
    sps = math.sin(psi)
    cps = math.cos(psi)
    if c[F_EXACT] != 0.0:
        fz = max(nu_z, c[F_UFLOOR] * M * c[F_G])
        fn = math.sqrt(fx * fx + fy * fy + fz * fz)
        phi_d = math.asin(max(-1.0, min(1.0, (fx * sps - fy * cps) / fn)))
        theta_d = math.atan2(fx * cps + fy * sps, fz)
    else:
        uu = max(u, c[F_UFLOOR] * M * c[F_G])  # thrust floor at start-up (C3)
        phi_d = (fx * sps - fy * cps) / uu  # eq. 4.19 with m -> m + m_L
        theta_d = (fx * cps + fy * sps) / uu
    tilt = c[F_TILT]
    return max(-tilt, min(tilt, phi_d)), max(-tilt, min(tilt, theta_d))


@njit(cache=True, error_model="numpy")
def rate_limited_filter(
    state: np.ndarray, i: int, cmd: float, w: float, rate_max: float, acc_max: float, ts: float, wrap: bool
) -> tuple[float, float, float]:
    """A commanded angle through the command filter: (value, rate, acceleration) [rad, rad/s, rad/s^2].

    In its linear range it is the critically damped v_dd + 2 w v_d + w^2 v = w^2 cmd; the rate
    it aims for, (w / 2)(cmd - v), is capped by ``rate_max`` and by the braking law
    sqrt(2 acc_max |cmd - v|), and the acceleration by ``acc_max``, so large commands are
    followed without overshoot and within the vehicle's torque authority (docs/controllers.md).
    ``wrap``: the error cmd - v is wrapped to [-pi, pi) (yaw). state[i], state[i+1] hold value
    and rate; advanced by one control period ts with semi-implicit Euler (rate first).
    """
    v = state[i]
    dv = state[i + 1]
    e = cmd - v
    if wrap:
        e = (e + math.pi) % (2.0 * math.pi) - math.pi
    target = 0.5 * w * e
    brake = math.sqrt(2.0 * acc_max * abs(e))
    limit = min(rate_max, brake)
    target = max(-limit, min(limit, target))
    ddv = max(-acc_max, min(acc_max, 2.0 * w * (target - dv)))
    state[i + 1] = dv + ts * ddv
    state[i] = v + ts * state[i + 1]
    return v, dv, ddv


@njit(cache=True, error_model="numpy")
def command_filter(c: np.ndarray, state: np.ndarray, i: int, cmd: float) -> tuple[float, float, float]:
    """:func:`rate_limited_filter` of phi_d or theta_d with the tilt limits of ``c``."""
    return rate_limited_filter(state, i, cmd, c[F_WF], c[F_RATE], c[F_ACC], c[F_TS], np.bool_(False))


@njit(cache=True, error_model="numpy")
def yaw_filter(c: np.ndarray, state: np.ndarray, i: int, psi_ref: float) -> tuple[float, float, float]:
    """The yaw reference through the command filter with the yaw limits (state[i], state[i+1]):
    a yaw step is flown within the little yaw torque the rotors have (d = 0.011 m) instead of
    saturating them."""
    return rate_limited_filter(state, i, psi_ref, c[F_WF], c[F_YRATE], c[F_YACC], c[F_TS], np.bool_(True))


@njit(cache=True, error_model="numpy")
def gyro_momentum(c: np.ndarray, state: np.ndarray, i0: int = S_TPREV) -> float:
    """Net rotor momentum h [kg m^2/s] from the previous thrusts (eqs 4.12-4.13, U5), stored from
    ``state[i0]``; a negative thrust (reversible rotor) spins backwards."""
    h = 0.0
    for i in range(4):
        t = state[i0 + i]
        if t > 0.0:
            h += c[F_SPIN + i] * math.sqrt(t / c[F_B])
        elif t < 0.0:
            h -= c[F_SPIN + i] * math.sqrt(-t / c[F_B])
    return c[F_IR] * h


@njit(cache=True, error_model="numpy")
def euler_rates(x: np.ndarray) -> tuple[float, float, float, float, float, float, float]:
    """(sin phi, cos phi, sin theta, cos theta, phi_dot, theta_dot, psi_dot), eqs 3.12-3.14."""
    sph = math.sin(x[ix.PHI])
    cph = math.cos(x[ix.PHI])
    sth = math.sin(x[ix.THETA])
    cth = math.cos(x[ix.THETA])
    tth = sth / cth
    wp = x[ix.P]
    wq = x[ix.Q]
    wr = x[ix.R]
    dphi = wp + wq * sph * tth + wr * cph * tth
    dth = wq * cph - wr * sph
    dpsi = (wq * sph + wr * cph) / cth
    return sph, cph, sth, cth, dphi, dth, dpsi


@njit(cache=True, error_model="numpy")
def remember_thrusts(c: np.ndarray, state: np.ndarray, cmd: np.ndarray, i0: int = S_TPREV) -> None:
    """Store the thrusts the command implies (clipped like the mixer) for the gyro estimate,
    from ``state[i0]``."""
    for i in range(4):
        t = 0.0
        for j in range(4):
            t += c[F_GINV + 4 * i + j] * cmd[j]
        state[i0 + i] = min(max(t, 0.0), c[F_TMAX])


@njit(cache=True, error_model="numpy")
def attitude_torque(
    c: np.ndarray, x: np.ndarray,
    phi_d: float, theta_d: float, psi_d: float, dphi_d: float, dtheta_d: float, dpsi_d: float,
    ddphi_d: float, ddtheta_d: float, ddpsi_d: float,
    h: float, sign: float, ex0: float, ex1: float, ex2: float,
) -> tuple[float, float, float]:  # fmt: skip
    """Body torques (tau_p, tau_q, tau_r) of the inner attitude loop (eq. 4.18 corrected).

    The desired angles with their rates and accelerations; h the rotor momentum estimate;
    (ex0, ex1, ex2) a generalized torque added before the W^-T map (zero for the FLC).
    """
    phi = x[ix.PHI]
    theta = x[ix.THETA]
    wp = x[ix.P]
    wq = x[ix.Q]
    wr = x[ix.R]
    sph, cph, sth, cth, dphi, dth, dpsi = euler_rates(x)  # eta_dot = W^-1 w
    tth = sth / cth
    e0 = phi_d - phi
    e1 = theta_d - theta
    e2 = psi_d - x[ix.PSI]
    e2 = (e2 + math.pi) % (2.0 * math.pi) - math.pi
    de0 = dphi_d - dphi
    de1 = dtheta_d - dth
    de2 = dpsi_d - dpsi
    # the literal thesis sign flips e (physics.md C1)
    e0 *= sign
    e1 *= sign
    e2 *= sign
    de0 *= sign
    de1 *= sign
    de2 *= sign
    l0 = c[F_LAM]
    l1 = c[F_LAM + 1]
    l2 = c[F_LAM + 2]
    g0 = c[F_KV] * (de0 + l0 * e0) + ex0  # K_v gamma (eq. 4.17)
    g1 = c[F_KV + 1] * (de1 + l1 * e1) + ex1
    g2 = c[F_KV + 2] * (de2 + l2 * e2) + ex2
    vr0 = dphi_d + l0 * e0  # x_ad_dot + Lambda e
    vr1 = dtheta_d + l1 * e1
    vr2 = dpsi_d + l2 * e2
    ar0 = ddphi_d + l0 * de0  # x_ad_dd + Lambda e_dot
    ar1 = ddtheta_d + l1 * de1
    ar2 = ddpsi_d + l2 * de2
    # W v and W_dot v for W = [[1,0,-s_th],[0,c_ph,s_ph c_th],[0,-s_ph,c_ph c_th]]
    wa0 = ar0 - sth * ar2
    wa1 = cph * ar1 + sph * cth * ar2
    wa2 = -sph * ar1 + cph * cth * ar2
    wd0 = -cth * dth * vr2
    wd1 = -sph * dphi * vr1 + (cph * cth * dphi - sph * sth * dth) * vr2
    wd2 = -cph * dphi * vr1 + (-sph * cth * dphi - cph * sth * dth) * vr2
    wv0 = vr0 - sth * vr2
    wv1 = cph * vr1 + sph * cth * vr2
    wv2 = -sph * vr1 + cph * cth * vr2
    Ixx = c[F_IXX]
    Iyy = c[F_IYY]
    Izz = c[F_IZZ]
    iw0 = Ixx * wp
    iw1 = Iyy * wq
    iw2 = Izz * wr
    # W^-T g: solve W^T y = g. W^-1 = [[1, s tan, c tan], [0, c, -s], [0, s/c_th, c/c_th]]
    y0 = g0
    y1 = sph * tth * g0 + cph * g1 + sph / cth * g2
    y2 = cph * tth * g0 - sph * g1 + cph / cth * g2
    kr = c[F_KR]
    # tau = I (W a_r + W_dot v_r) - (I w) x (W v_r) + W^-T (K_v gamma) + k_r w + w x (h e3)
    tau0 = Ixx * (wa0 + wd0) - (iw1 * wv2 - iw2 * wv1) + y0 + kr * wp + wq * h
    tau1 = Iyy * (wa1 + wd1) - (iw2 * wv0 - iw0 * wv2) + y1 + kr * wq - wp * h
    tau2 = Izz * (wa2 + wd2) - (iw0 * wv1 - iw1 * wv0) + y2 + kr * wr
    return tau0, tau1, tau2


@njit(cache=True, error_model="numpy")
def altitude_force(c: np.ndarray, x: np.ndarray, ref: np.ndarray, sign: float, extra: float) -> float:
    """nu_z = K_v gamma_z + M (z_dd_d + Lambda e_dot) + k_t z_dot + M g + extra [N] (C2)."""
    lam = c[F_LAM + 3]
    # Lambda e is a velocity demand: limit it to vz_max (identical for small errors)
    e = sign * max(-c[F_VZMAX] / lam, min(c[F_VZMAX] / lam, ref[REF_Z] - x[ix.Z]))
    de = sign * (ref[REF_VZ] - x[ix.VZ])
    M = c[F_M]
    return (
        c[F_KV + 3] * (de + lam * e) + M * (ref[REF_AZ] + lam * de) + c[F_KT] * x[ix.VZ] + M * c[F_G] + extra
    )


@njit(cache=True, error_model="numpy")
def integrate_errors(c: np.ndarray, state: np.ndarray, x: np.ndarray, ref: np.ndarray) -> None:
    """Advance the outer loop's integrals of the position errors e = reference - position by one
    control period (a product extension, off by default), each clamped so that its demand,
    Ki int(e) [m/s^2], stays within integral_max (anti-windup)."""
    ts = c[F_TS]
    if c[F_KI] != 0.0:
        lim = c[F_IMAX] / c[F_KI]
        state[S_IX] = max(-lim, min(lim, state[S_IX] + ts * (ref[REF_X] - x[ix.X])))
        state[S_IY] = max(-lim, min(lim, state[S_IY] + ts * (ref[REF_Y] - x[ix.Y])))
    if c[F_KIZ] != 0.0:
        lim = c[F_IMAX] / c[F_KIZ]
        state[S_IZ] = max(-lim, min(lim, state[S_IZ] + ts * (ref[REF_Z] - x[ix.Z])))


@njit(cache=True, error_model="numpy")
def flc_step(
    c: np.ndarray, state: np.ndarray, t: float, x: np.ndarray, ref: np.ndarray, cmd: np.ndarray,
    aux: np.ndarray,
) -> None:  # fmt: skip
    """One FLC sample: cmd = (u, tau_p, tau_q, tau_r); aux[0:2] = (phi_d, theta_d)."""
    sign = c[F_SIGN]
    cphcth = math.cos(x[ix.PHI]) * math.cos(x[ix.THETA])
    ai_x = c[F_KI] * state[S_IX]  # the integral action [m/s^2] (0 by default)
    ai_y = c[F_KI] * state[S_IY]
    ai_z = c[F_KIZ] * state[S_IZ]
    nu_z = altitude_force(c, x, ref, sign, c[F_M] * ai_z)
    u = max(nu_z / cphcth, c[F_UMIN])  # U3: u = F_z / (c_phi c_theta); < 0 on reversible rotors only
    phi_d, theta_d = outer_loop(c, x, ref, u, nu_z, ai_x, ai_y)
    if state[S_INIT] == 0.0:
        state[S_INIT] = 1.0
        state[S_PHIF] = phi_d
        state[S_THF] = theta_d
        state[S_PSIF] = x[ix.PSI]  # a yaw step from the initial heading is rate-limited too
    # the offsets as np.int64, not literals: one compilation of the filters for every offset
    pf, dpf, ddpf = command_filter(c, state, np.int64(S_PHIF), phi_d)
    tf, dtf, ddtf = command_filter(c, state, np.int64(S_THF), theta_d)
    psf, dpsf, ddpsf = yaw_filter(c, state, np.int64(S_PSIF), ref[REF_PSI])
    h = gyro_momentum(c, state)
    tau0, tau1, tau2 = attitude_torque(
        c, x, pf, tf, psf, dpf, dtf, dpsf, ddpf, ddtf, ddpsf, h, sign, 0.0, 0.0, 0.0
    )
    cmd[0] = u
    cmd[1] = tau0
    cmd[2] = tau1
    cmd[3] = tau2
    remember_thrusts(c, state, cmd)
    aux[0] = phi_d
    aux[1] = theta_d
    if c[F_KI] != 0.0 or c[F_KIZ] != 0.0:  # off by default (the integrals then stay 0)
        integrate_errors(c, state, x, ref)  # for the next sample


def flc_parameters(nominal: Params, gains: FLCGains, control_period: float) -> np.ndarray:
    """The flat parameter array of :func:`flc_step` (nominal model + gains)."""
    c = np.zeros(NCP_FLC)
    c[F_M] = nominal.total_mass
    c[F_G] = nominal.g
    c[F_IXX], c[F_IYY], c[F_IZZ] = nominal.Ixx, nominal.Iyy, nominal.Izz
    c[F_KT], c[F_KR], c[F_IR], c[F_B] = nominal.k_t, nominal.k_r, nominal.I_r, nominal.b
    c[F_TMAX] = nominal.thrust_max
    c[F_GINV : F_GINV + 16] = np.linalg.inv(mixer_matrix(nominal.l, nominal.d)).ravel()
    c[F_SPIN : F_SPIN + 4] = SPIN
    c[F_LAM : F_LAM + 4] = gains.Lambda
    c[F_KV : F_KV + 4] = gains.K_v
    c[F_KPO], c[F_KDO], c[F_TILT], c[F_UFLOOR] = gains.Kp_o, gains.Kd_o, gains.tilt_max, gains.u_floor
    c[F_EXACT] = 1.0 if gains.exact_tilt else 0.0
    c[F_SIGN] = -1.0 if gains.thesis_error_sign else 1.0
    c[F_VMAX], c[F_VZMAX] = gains.v_max, gains.vz_max
    c[F_WF], c[F_RATE], c[F_ACC] = gains.filter_omega, gains.tilt_rate_max, gains.tilt_acc_max
    c[F_TS] = control_period
    c[F_MASSFREE] = 1.0 if gains.mass_free_outer else 0.0
    c[F_YRATE] = gains.yaw_rate_max
    yaw_acc = gains.yaw_acc_max
    if yaw_acc is None:  # of the yaw torque at hover, d (T1 + T3 - T2 - T4) at most d M g, 40 %
        yaw_acc = YAW_AUTHORITY_SHARE * nominal.d * nominal.total_mass * nominal.g / nominal.Izz
    c[F_YACC] = yaw_acc
    c[F_KI], c[F_KIZ], c[F_IMAX] = gains.Ki, gains.Ki_z, gains.integral_max
    c[F_UMIN] = -4.0 * nominal.thrust_reverse_max if all(nominal.reversible) else 0.0
    c[F_MV] = nominal.m
    c[F_CFF] = gains.cable_ff
    return c


class FLCController(KernelController):
    """The two-loop FLC on the controller's nominal parameters."""

    step_kernel = staticmethod(flc_step)
    signals: ClassVar[dict[str, str]] = {"phi_d": "rad", "theta_d": "rad"}

    def __init__(self, nominal: Params, gains: FLCGains | None = None, control_period: float = 1e-3):
        self.nominal = nominal
        self.gains = gains or FLCGains()
        self.control_period = control_period

    def parameters(self) -> np.ndarray:
        return flc_parameters(self.nominal, self.gains, self.control_period)

    def init(self, params: Params) -> np.ndarray:
        """Explicit state: filter not yet initialised, no previous thrusts."""
        return np.zeros(NS_FLC)


class FLCSpec(ControllerSpec):
    """``[controller] kind = "flc"``: the thesis's two-loop FLC (section 4.1)."""

    controller = FLCController
    kind: Literal["flc"] = "flc"
    gains: FLCGains = Field(default_factory=FLCGains)
