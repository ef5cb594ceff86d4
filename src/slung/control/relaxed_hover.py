"""Fault tolerance with push-only rotors: the spinning "relaxed hover" (Mueller & D'Andrea,
ICRA 2014 / IJRR 2016), for the thesis vehicle with rotor 2 (or 4) dead.

Equilibrium (``relaxed_hover``): rotors 1 and 3 push, rotor 4 is off (or runs at a fixed
fraction of their thrust), rotor 2 is dead. The body spins at a constant rate w = omega n about a
primary axis n fixed in the body and vertical in the inertial frame, with

    tau(T) - w x (I w) - k_r w - w x (h e3) = 0,     u n_3 = M g,

tau from the mixer, h = I_r sum s_i Omega_i the rotors' momentum (U5). The yaw reaction
d (T1 + T3) of the two co-rotating rotors is balanced by the rotational drag k_r omega: that
sets the spin. With rotor 4 off and Ixx = Iyy the primary axis is body z (no tilt).

Controller (``RelaxedHoverController``): the reduced attitude is the commanded thrust
direction n_d seen from the body, d = R^T n_d (from the rotation matrix: yaw grows without
bound). For a constant n_d, d_dot = d x w; linearized at d = e3, w = (0, 0, r) in the body frame
(which makes the linearization time-invariant):

    d1_dot = r d2 - q,   d2_dot = p - r d1,
    p_dot  = [-(Izz - Iyy) r - h] q / Ixx - k_r p / Ixx,
    q_dot  = [-(Ixx - Izz) r + h] p / Iyy - k_r q / Iyy + tau_q / Iyy,

with tau_q = l (T1 - T3) the only torque the pair 1-3 can vary. An LQR gain K(r) is computed
on a grid of spin rates and interpolated at the measured r (gain scheduling: the spin builds up
over about Izz / k_r = 24 s after a failure). The outer loop is a slow PD on x, y and PID on z
(integral action: the spin-up changes the trim) giving the force F = M (a + g e3) + k_t v, so
n_d = F / |F| (tilt-limited) and u = F . (R e3). Before the failure is detected the nominal FLC
flies; at detection the controller switches, as the fault-tolerant controller does. Thrusts
stay in [0, thrust_max]: no rotor reverses.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import ClassVar, Literal

import numpy as np
from numba import njit
from pydantic import BaseModel, ConfigDict, Field
from scipy.linalg import solve_continuous_are

from slung.control import flc
from slung.control.base import RotorFailureInfo
from slung.control.fault import FaultController, FaultSpec, nominal_until_detection
from slung.control.flc import FLCGains, flc_parameters
from slung.params import Params
from slung.plant import layout as ix
from slung.plant.coupled import rotation_entries
from slung.plant.rotors import SPIN, mixer_matrix
from slung.trajectory.segments import REF_AX, REF_AY, REF_AZ, REF_VX, REF_VY, REF_VZ, REF_X, REF_Y, REF_Z

__all__ = [
    "RelaxedGains",
    "RelaxedHover",
    "RelaxedHoverController",
    "RelaxedSpec",
    "linearization",
    "lqr_gain",
    "relaxed_hover",
    "relaxed_step",
]


@dataclass(frozen=True)
class RelaxedHover:
    """A relaxed-hover equilibrium."""

    omega: float
    """spin rate about the primary axis [rad/s]"""
    axis: np.ndarray
    """primary axis n in body axes (unit; vertical in the inertial frame)"""
    thrusts: np.ndarray
    """rotor thrusts T1..T4 [N]"""
    h: float
    """net rotor momentum along +z_B [kg m^2/s]"""

    @property
    def tilt(self) -> float:
        """Angle between the primary axis and the thrust axis body z [rad]."""
        return float(math.acos(min(1.0, abs(self.axis[2]))))

    @property
    def rates(self) -> np.ndarray:
        """Body rates w = omega n [rad/s]."""
        return self.omega * self.axis


def _pair(dead: int) -> tuple[int, int, int]:
    """(live pair a, live pair b, partner switched off) for a dead rotor (1-based)."""
    if dead not in (2, 4):
        raise ValueError(
            f"relaxed hover is implemented for rotor 2 or 4 dead (rotors 1 and 3 fly); got {dead}"
        )
    return 0, 2, (dead + 1) % 4  # partner of 2 is 4 (index 3), of 4 is 2 (index 1)


def _rotational_residual(w: np.ndarray, thrusts: np.ndarray, p: Params) -> np.ndarray:
    gamma = mixer_matrix(p.l, p.d)
    tau = (gamma @ thrusts)[1:]
    inertia = np.array([p.Ixx, p.Iyy, p.Izz])
    omega_r = np.sign(thrusts) * np.sqrt(np.abs(thrusts) / p.b)
    h = p.I_r * float(SPIN @ omega_r)
    return tau - np.cross(w, inertia * w) - p.k_r * w - np.cross(w, np.array([0.0, 0.0, h]))


def relaxed_hover(params: Params, dead: int = 2, partner_ratio: float = 0.0) -> RelaxedHover:
    """Solve for the relaxed-hover equilibrium with rotor ``dead`` lost.

    The partner rotor (on the dead one's axis) runs at ``partner_ratio`` times the thrust T of
    rotors 1 and 3 (0: switched off). Unknowns: omega, the axis (2 dof) and T.
    """
    a, b, partner = _pair(dead)
    M = params.total_mass

    def thrusts_of(T: float) -> np.ndarray:
        t = np.zeros(4)
        t[a] = t[b] = T
        t[partner] = partner_ratio * T
        return t

    def residual(z: np.ndarray) -> np.ndarray:
        omega, n1, n2, T = z
        n3 = math.sqrt(max(1.0 - n1 * n1 - n2 * n2, 1e-12))
        n = np.array([n1, n2, n3])
        thrusts = thrusts_of(T)
        rot = _rotational_residual(omega * n, thrusts, params)
        vertical = thrusts.sum() * n3 - M * params.g
        return np.array([*rot, vertical])

    T0 = M * params.g / (2.0 + partner_ratio)
    omega0 = params.d * 2.0 * T0 / params.k_r
    from scipy.optimize import fsolve  # here, not at import: 0.4 s of every start otherwise

    sol, info, ok, msg = fsolve(residual, [omega0, 0.0, 0.0, T0], full_output=True, xtol=1e-13)
    if ok != 1 or np.max(np.abs(info["fvec"])) > 1e-8:
        raise ValueError(f"relaxed hover: no equilibrium found ({msg})")
    omega, n1, n2, T = sol
    n = np.array([n1, n2, math.sqrt(1.0 - n1 * n1 - n2 * n2)])
    thrusts = thrusts_of(T)
    if np.any(thrusts < 0.0) or np.any(thrusts > params.thrust_max):
        raise ValueError(
            f"relaxed hover: the equilibrium needs thrusts {np.round(thrusts, 3)} N, outside "
            f"[0, {params.thrust_max}] N"
        )
    omega_r = np.sqrt(thrusts / params.b)
    return RelaxedHover(float(omega), n, thrusts, float(params.I_r * SPIN @ omega_r))


def linearization(params: Params, r: float, h: float) -> tuple[np.ndarray, np.ndarray]:
    """(A, B) of the reduced attitude and rates (d1, d2, p, q) at spin r [rad/s] and rotor
    momentum h [kg m^2/s], input tau_q [N m]."""
    Ixx, Iyy, Izz, kr = params.Ixx, params.Iyy, params.Izz, params.k_r
    A = np.array(
        [
            [0.0, r, 0.0, -1.0],
            [-r, 0.0, 1.0, 0.0],
            [0.0, 0.0, -kr / Ixx, (-(Izz - Iyy) * r - h) / Ixx],
            [0.0, 0.0, (-(Ixx - Izz) * r + h) / Iyy, -kr / Iyy],
        ]
    )
    B = np.array([[0.0], [0.0], [0.0], [1.0 / Iyy]])
    return A, B


def lqr_gain(A: np.ndarray, B: np.ndarray, Q: np.ndarray, R: float) -> np.ndarray:
    """K of u = -K z minimising the integral of z'Qz + R u^2."""
    P = solve_continuous_are(A, B, Q, np.array([[R]]))
    return (B.T @ P / R).ravel()


class RelaxedGains(BaseModel):
    """Gains of the relaxed-hover controller."""

    model_config = ConfigDict(frozen=True, extra="forbid", allow_inf_nan=False)

    q_axis: float = Field(40.0, gt=0, description="LQR weight on the reduced-attitude error")
    q_rate: float = Field(1.0, gt=0, description="LQR weight on p, q [s^2]")
    r_torque: float = Field(1.0, gt=0, description="LQR weight on tau_q [1/(N m)^2]")
    kp_xy: float = Field(0.16, gt=0, description="horizontal position gain [1/s^2] (0.4 rad/s)")
    kd_xy: float = Field(0.8, gt=0, description="horizontal velocity gain [1/s]")
    kp_z: float = Field(1.0, gt=0, description="altitude gain [1/s^2]")
    kd_z: float = Field(2.0, gt=0, description="vertical velocity gain [1/s]")
    ki_z: float = Field(0.3, ge=0, description="altitude integral gain [1/s^3]")
    tilt_max: float = Field(math.radians(15.0), gt=0, lt=math.pi / 2, description="axis tilt limit [rad]")
    r_grid_max: float = Field(4.0, gt=0, description="largest spin rate in the gain schedule [rad/s]")


N_GRID = 33
RELAXED_PARAMS = flc.FLC_PARAMS.extend(
    "relaxed params",
    [
        ("rh_detection_time", 1, "s"),
        ("rh_M", 1, "kg"),  # total mass
        ("rh_g", 1, "m/s^2"),
        ("rh_k_t", 1, "N s/m"),
        ("rh_kp_xy", 1, "1/s^2"),
        ("rh_kd_xy", 1, "1/s"),
        ("rh_kp_z", 1, "1/s^2"),
        ("rh_kd_z", 1, "1/s"),
        ("rh_ki_z", 1, "1/s^3"),
        ("rh_tilt_max", 1, "rad"),
        ("rh_l", 1, "m"),  # arm length
        ("rh_thrust_max", 1, "N"),
        ("rh_r_max", 1, "rad/s"),  # largest spin rate of the gain schedule
        ("rh_Gamma_1", 4, "-"),  # column 0 (rotor 1) of the mixer
        ("rh_Gamma_3", 4, "-"),  # column 2 (rotor 3) of the mixer
        ("rh_K", 4 * N_GRID, "N m"),  # N_GRID x 4 LQR gains on (d1, d2, p, q); on p, q: N m s/rad
    ],
)
"""The relaxed-hover controller's parameters: the FLC's, then its own (``rh_``: some repeat
the FLC's names, for the relaxed hover's own copy)."""
R_DETECT, R_M, R_G, R_KT = RELAXED_PARAMS.at("rh_detection_time", "rh_M", "rh_g", "rh_k_t")
(R_KPXY, R_KDXY, R_KPZ, R_KDZ, R_KIZ) = RELAXED_PARAMS.at(
    "rh_kp_xy", "rh_kd_xy", "rh_kp_z", "rh_kd_z", "rh_ki_z"
)
R_TILT, R_L, R_TMAX, R_RMAX = RELAXED_PARAMS.at("rh_tilt_max", "rh_l", "rh_thrust_max", "rh_r_max")
R_GAMMA, R_GAMMA3, R_K = RELAXED_PARAMS.at("rh_Gamma_1", "rh_Gamma_3", "rh_K")  # R_GAMMA3 = R_GAMMA + 4
NCP_RELAXED = RELAXED_PARAMS.size
# state: the FLC's, then the altitude integral and the mode
RELAXED_STATE = flc.FLC_STATE.extend(
    "relaxed state",
    [
        ("z_int", 1, "m s"),  # integral of the altitude error
        ("mode", 1, "-"),  # 0 nominal, 1 relaxed hover
    ],
)
S_ZINT, S_MODE = RELAXED_STATE.at("z_int", "mode")
NS_RELAXED = RELAXED_STATE.size


@njit(cache=True, error_model="numpy")
def relaxed_step(
    c: np.ndarray, s: np.ndarray, t: float, x: np.ndarray, ref: np.ndarray, cmd: np.ndarray,
    aux: np.ndarray,
) -> None:  # fmt: skip
    """One sample: nominal FLC before detection, then relaxed hover on rotors 1 and 3.

    aux: n_d tilt [rad], mode (0 nominal, 1 relaxed), d1, d2 (reduced-attitude error).
    """
    if nominal_until_detection(c, s, t, x, ref, cmd, aux, c[R_DETECT], 0):
        return
    s[S_MODE] = 1.0
    M = c[R_M]
    g = c[R_G]
    ts = c[flc.F_TS]
    # outer loop: PD on x, y; PID on z
    ax = ref[REF_AX] + c[R_KDXY] * (ref[REF_VX] - x[ix.VX]) + c[R_KPXY] * (ref[REF_X] - x[ix.X])
    ay = ref[REF_AY] + c[R_KDXY] * (ref[REF_VY] - x[ix.VY]) + c[R_KPXY] * (ref[REF_Y] - x[ix.Y])
    ez = ref[REF_Z] - x[ix.Z]
    s[S_ZINT] += ts * ez
    az = ref[REF_AZ] + c[R_KDZ] * (ref[REF_VZ] - x[ix.VZ]) + c[R_KPZ] * ez + c[R_KIZ] * s[S_ZINT]
    fx = M * ax + c[R_KT] * x[ix.VX]
    fy = M * ay + c[R_KT] * x[ix.VY]
    fz = max(M * (az + g) + c[R_KT] * x[ix.VZ], 0.2 * M * g)
    fh = math.sqrt(fx * fx + fy * fy)
    lim = fz * math.tan(c[R_TILT])
    if fh > lim:
        fx *= lim / fh
        fy *= lim / fh
    fn = math.sqrt(fx * fx + fy * fy + fz * fz)
    # R^T n_d: the commanded direction in body axes
    r11, r12, r13, r21, r22, r23, r31, r32, r33 = rotation_entries(x[ix.PHI], x[ix.THETA], x[ix.PSI])
    nx = fx / fn
    ny = fy / fn
    nz = fz / fn
    d1 = r11 * nx + r21 * ny + r31 * nz
    d2 = r12 * nx + r22 * ny + r32 * nz
    u = max(fx * r13 + fy * r23 + fz * r33, 0.0)
    # gain schedule on the measured spin rate
    rr = min(max(x[ix.R], 0.0), c[R_RMAX])
    pos = rr / c[R_RMAX] * (N_GRID - 1)
    i0 = min(int(pos), N_GRID - 2)
    f = pos - i0
    tau_q = 0.0
    z0 = d1
    z1 = d2
    z2 = x[ix.P]
    z3 = x[ix.Q]
    for j in range(4):
        kj = (1.0 - f) * c[R_K + 4 * i0 + j] + f * c[R_K + 4 * (i0 + 1) + j]
        zj = z0 if j == 0 else (z1 if j == 1 else (z2 if j == 2 else z3))
        tau_q -= kj * zj
    # rotors 1 and 3 only: T1, T3 = (u +- tau_q / l) / 2 within [0, thrust_max], thrust first
    tmax = c[R_TMAX]
    u = min(u, 2.0 * tmax)
    dmax = min(u, 2.0 * tmax - u)
    dt13 = max(-dmax, min(dmax, tau_q / c[R_L]))
    t1 = 0.5 * (u + dt13)
    t3 = 0.5 * (u - dt13)
    for i in range(4):
        cmd[i] = c[R_GAMMA + i] * t1 + c[R_GAMMA3 + i] * t3
    aux[0] = math.acos(min(1.0, nz))
    aux[1] = 1.0
    aux[2] = d1
    aux[3] = d2


class RelaxedHoverController(FaultController):
    """Nominal FLC until detection, then the spinning relaxed hover on rotors 1 and 3."""

    step_kernel = staticmethod(relaxed_step)
    signals: ClassVar[dict[str, str]] = {"axis_tilt_cmd": "rad", "relaxed_mode": "1", "d1": "1", "d2": "1"}

    def __init__(
        self,
        nominal: Params,
        flc_gains: FLCGains | None,
        gains: RelaxedGains | None,
        control_period: float,
        dead_rotor: int,
        fail_time: float,
        detection_delay: float = 0.0,
    ) -> None:
        _pair(dead_rotor)
        if not nominal.k_r > 0.0:
            raise ValueError(
                "relaxed hover: needs rotational drag (params.k_r > 0): the spin settles where "
                "k_r r balances the yaw torque of the two working rotors"
            )
        super().__init__(nominal, flc_gains, control_period, dead_rotor, fail_time, detection_delay)
        self.relaxed_gains = gains or RelaxedGains()
        self.equilibrium = relaxed_hover(nominal, dead_rotor)
        A, B = linearization(nominal, self.equilibrium.omega, self.equilibrium.h)
        ctrb = np.hstack([np.linalg.matrix_power(A, k) @ B for k in range(4)])
        if np.linalg.matrix_rank(ctrb, tol=1e-9) < 4:  # feasibility rests on the parameters
            raise ValueError(
                "relaxed hover: the spinning vehicle is not controllable with these parameters "
                "(the reduced attitude cannot be steered by tau_q alone)"
            )
        self._schedule = self._gain_schedule()

    def gain_schedule(self) -> tuple[np.ndarray, np.ndarray]:
        """(spin-rate grid [rad/s], LQR gains (N_GRID, 4)) at the equilibrium's rotor momentum."""
        return self._schedule

    def _gain_schedule(self) -> tuple[np.ndarray, np.ndarray]:
        g = self.relaxed_gains
        grid = np.linspace(0.0, g.r_grid_max, N_GRID)
        Q = np.diag([g.q_axis, g.q_axis, g.q_rate, g.q_rate])
        gains = np.empty((N_GRID, 4))
        for i, r in enumerate(grid):
            try:
                gains[i] = lqr_gain(*linearization(self.nominal, r, self.equilibrium.h), Q, g.r_torque)
            except (ValueError, np.linalg.LinAlgError):
                raise ValueError(
                    f"relaxed hover: no stabilising LQR gain at spin rate {r:.3g} rad/s of the gain "
                    f"schedule (rotor momentum h = {self.equilibrium.h:.3g} kg m^2/s): the reduced "
                    "attitude is not controllable there; the product's gains need params.I_r > 0"
                ) from None
        return grid, gains

    def parameters(self) -> np.ndarray:
        n, g = self.nominal, self.relaxed_gains
        c = np.zeros(NCP_RELAXED)
        c[: flc.NCP_FLC] = flc_parameters(n, self.gains, self.control_period)
        c[R_DETECT] = self.detection_time
        c[R_M], c[R_G], c[R_KT] = n.total_mass, n.g, n.k_t
        c[R_KPXY], c[R_KDXY], c[R_KPZ], c[R_KDZ], c[R_KIZ] = g.kp_xy, g.kd_xy, g.kp_z, g.kd_z, g.ki_z
        c[R_TILT], c[R_L], c[R_TMAX], c[R_RMAX] = g.tilt_max, n.l, n.thrust_max, g.r_grid_max
        gamma = mixer_matrix(n.l, n.d)
        c[R_GAMMA : R_GAMMA + 4] = gamma[:, 0]
        c[R_GAMMA3 : R_GAMMA3 + 4] = gamma[:, 2]
        c[R_K : R_K + 4 * N_GRID] = self.gain_schedule()[1].ravel()
        return c

    def init(self, params: Params) -> np.ndarray:
        return np.zeros(NS_RELAXED)


class RelaxedSpec(FaultSpec):
    """``[controller] kind = "relaxed"``: fault tolerance with push-only rotors: the nominal FLC
    until detection, then the spinning relaxed hover on the two rotors beside the dead one."""

    kind: Literal["relaxed"] = "relaxed"
    relaxed: RelaxedGains = Field(default_factory=RelaxedGains, description="the relaxed hover's")

    def check_rotor_failure(self, failure: RotorFailureInfo | None) -> None:
        super().check_rotor_failure(failure)
        if failure is not None and failure[0] not in (2, 4):
            raise ValueError("controller: the relaxed hover flies on rotors 1 and 3: rotor 2 or 4 must fail")

    def build(
        self, nominal: Params, control_period: float, failure: RotorFailureInfo | None
    ) -> RelaxedHoverController:
        assert failure is not None  # the scenario validates it (check_rotor_failure)
        rotor, time = failure
        return RelaxedHoverController(nominal, self.gains, self.relaxed, control_period, rotor, time,
                                      self.detection_delay)  # fmt: skip
