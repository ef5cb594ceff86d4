"""Fault-tolerant control after the complete loss of one rotor (thesis section 4.4, per C6).

Until the fault is detected (failure time + ``detection_delay``) the nominal FLC keeps flying
on the three remaining rotors. From detection on, yaw is given up: the outputs are
(x, y, z, phi, theta) and the inputs (u, tau_p, tau_q), with the yaw torque fixed by the
remaining rotors. With rotor 2 dead the reduced mixer gives T4 = tau_p / l,
T1,3 = (u - T4 +- tau_q / l) / 2 and tau_r = d (u - 2 tau_p / l) (C6, eq. 4.45); in general
it is derived from the rotor geometry (the 3x3 block of the mixer without the dead column).

Inner loop: exact inversion of the phi, theta rows of eta_dd = W^-1 w_dot + (d/dt W^-1) w with
Euler's equations, keeping the (Iyy - Izz) q r coupling, the rotational drag and the
gyroscopic torque (estimated from the previous thrusts, U5), and the dependence of r_dot on
tau_p through tau_r: a 2x2 linear solve for (tau_p, tau_q). The altitude channel is the FLC's.
Outer loop: the FLC's (eq. 4.19), with the measured, fast-changing psi at every sample; the
commanded tilt is a fixed inertial vector seen from a spinning body, so its rates are
phi_d_dot = theta_d psi_dot, theta_d_dot = -phi_d psi_dot (and the second derivatives
-phi_d psi_dot^2, -theta_d psi_dot^2) instead of a command filter.

Rotors only push: with rotor 2 dead the only roll torque left is l T4 >= 0, so the strategy
needs rotor 4 to reverse (``Params.reversible``); without it the run ends with
``FAULT_UNRECOVERABLE`` and the reason (docs/fault.md).
"""

from __future__ import annotations

from typing import ClassVar, Literal

import numpy as np
from numba import njit

from slung.control import flc
from slung.control.base import RotorFailureInfo
from slung.control.fault import FaultController, FaultSpec, nominal_until_detection
from slung.control.flc import (
    F_IXX,
    F_IYY,
    F_IZZ,
    F_KR,
    F_KV,
    F_LAM,
    altitude_force,
    euler_rates,
    flc_parameters,
    gyro_momentum,
    outer_loop,
)
from slung.params import Params
from slung.plant import layout as ix
from slung.plant.rotors import mixer_matrix
from slung.status import SimStatus

__all__ = ["FTCSpec", "FaultTolerantController", "ftc_step", "reduced_mixer"]

FT_PARAMS = flc.FLC_PARAMS.extend(
    "ftc params",
    [
        ("dead", 1, "-"),  # 0-based index of the dead rotor
        ("detection_time", 1, "s"),
        # yaw row: tau_r = r_u u + r_p tau_p + r_q tau_q
        ("r_u", 1, "m"),
        ("r_p", 1, "-"),
        ("r_q", 1, "-"),
        ("sub", 9, "-"),  # 3x3 inverse: (u, tau_p, tau_q) -> thrusts of the live rotors
        ("live", 3, "-"),  # indices of the 3 live rotors
        ("T_lo", 4, "N"),  # lower thrust limits of rotors 1..4
    ],
)
"""The fault-tolerant controller's parameters: the FLC's (nominal model, gains, rotor spin
senses), then the reduced mixer's."""
(T_DEAD, T_DETECT, T_RU, T_RP, T_RQ) = FT_PARAMS.at("dead", "detection_time", "r_u", "r_p", "r_q")
T_SUB, T_LIVE, T_LO = FT_PARAMS.at("sub", "live", "T_lo")
NCP_FTC = FT_PARAMS.size

LATE_DETECTION_WINDOW = 2.0
"""A vehicle lost within this long after a late detection [s] was lost to the delay."""

# state: the FLC's (its previous-thrust slots serve the gyro estimate in both modes), then mode
FT_STATE = flc.FLC_STATE.extend("ftc state", [("mode", 1, "-")])  # mode: 0 nominal, 1 fault-tolerant
S_MODE = FT_STATE.at("mode")
S_TP = flc.S_TPREV
NS_FTC = FT_STATE.size


def reduced_mixer(l: float, d: float, dead: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(live rotor indices, 3x3 inverse (u, tau_p, tau_q) -> live thrusts, yaw row (r_u, r_p, r_q)).

    ``dead`` is the 0-based index of the failed rotor; tau_r = r_u u + r_p tau_p + r_q tau_q.
    """
    gamma = mixer_matrix(l, d)
    live = np.array([i for i in range(4) if i != dead])
    inv = np.linalg.inv(gamma[:3][:, live])
    yaw = gamma[3, live] @ inv
    return live, inv, yaw


@njit(cache=True, error_model="numpy")
def ftc_step(
    c: np.ndarray, s: np.ndarray, t: float, x: np.ndarray, ref: np.ndarray, cmd: np.ndarray,
    aux: np.ndarray,
) -> None:  # fmt: skip
    """One sample: nominal FLC before detection, the fault-tolerant law after.

    aux: phi_d, theta_d, mode (0 nominal, 1 fault-tolerant), thrust the attitude law demanded
    of the rotor opposite the dead one before it was clamped to its limits [N].
    """
    if nominal_until_detection(c, s, t, x, ref, cmd, aux, c[T_DETECT], 2):
        return
    s[S_MODE] = 1.0
    phi = x[ix.PHI]
    theta = x[ix.THETA]
    wp = x[ix.P]
    wq = x[ix.Q]
    wr = x[ix.R]
    sph, cph, sth, cth, dphi, dth, dpsi = euler_rates(x)  # eqs 3.12-3.14
    tth = sth / cth
    # altitude: the FLC's channel (U3)
    nu_z = altitude_force(c, x, ref, 1.0, 0.0)
    u = max(nu_z / (cph * cth), 0.0)
    # outer loop with the measured psi; the tilt command rotates at the yaw rate
    phi_d, theta_d = outer_loop(c, x, ref, u, nu_z, 0.0, 0.0)
    dphi_d = theta_d * dpsi
    dtheta_d = -phi_d * dpsi
    ddphi_d = -phi_d * dpsi * dpsi
    ddtheta_d = -theta_d * dpsi * dpsi
    lam0 = c[F_LAM]
    lam1 = c[F_LAM + 1]
    Ixx = c[F_IXX]
    Iyy = c[F_IYY]
    Izz = c[F_IZZ]
    kv0 = c[F_KV] / Ixx
    kv1 = c[F_KV + 1] / Iyy
    acc_phi = ddphi_d + (lam0 + kv0) * (dphi_d - dphi) + lam0 * kv0 * (phi_d - phi)
    acc_th = ddtheta_d + (lam1 + kv1) * (dtheta_d - dth) + lam1 * kv1 * (theta_d - theta)
    # body dynamics without the controlled torques (Euler's equations, drag, gyro)
    h = gyro_momentum(c, s)
    kr = c[F_KR]
    cp = -(Izz - Iyy) * wq * wr - kr * wp - wq * h
    cq = -(Ixx - Izz) * wp * wr - kr * wq + wp * h
    cr = -(Iyy - Ixx) * wp * wq - kr * wr
    # (d/dt W^-1) w, rows phi and theta
    n_phi = (cph * tth * dphi + sph * dth / (cth * cth)) * wq
    n_phi += (-sph * tth * dphi + cph * dth / (cth * cth)) * wr
    n_th = -sph * dphi * wq - cph * dphi * wr
    ru = c[T_RU]
    rp = c[T_RP]
    rq = c[T_RQ]
    # phi_dd = a11 tau_p + a12 tau_q + b1,  theta_dd = a21 tau_p + a22 tau_q + b2
    a11 = 1.0 / Ixx + cph * tth * rp / Izz
    a12 = sph * tth / Iyy + cph * tth * rq / Izz
    a21 = -sph * rp / Izz
    a22 = cph / Iyy - sph * rq / Izz
    b1 = cp / Ixx + sph * tth * cq / Iyy + cph * tth * (ru * u + cr) / Izz + n_phi
    b2 = cph * cq / Iyy - sph * (ru * u + cr) / Izz + n_th
    det = a11 * a22 - a12 * a21
    r1 = acc_phi - b1
    r2 = acc_th - b2
    tau_p = (a22 * r1 - a12 * r2) / det
    tau_q = (a11 * r2 - a21 * r1) / det
    # saturation-aware allocation: the rotor opposite the dead one alone makes one torque
    # component (tau_p = l T4 with rotor 2 dead); clamp that component to what the rotor can
    # give, so that the others keep the total thrust instead of saturating against it
    partner = (int(c[T_DEAD]) + 2) % 4
    row = 0
    for r in range(3):
        if int(c[T_LIVE + r]) == partner:
            row = r
    au = c[T_SUB + 3 * row]
    ap = c[T_SUB + 3 * row + 1]
    aq = c[T_SUB + 3 * row + 2]
    demand = au * u + ap * tau_p + aq * tau_q
    target = min(max(demand, c[T_LO + partner]), c[flc.F_TMAX])
    if target != demand:
        if abs(ap) >= abs(aq):
            tau_p += (target - demand) / ap
        else:
            tau_q += (target - demand) / aq
    cmd[0] = u
    cmd[1] = tau_p
    cmd[2] = tau_q
    cmd[3] = ru * u + rp * tau_p + rq * tau_q  # the yaw torque the live rotors produce (C6)
    # thrusts of the live rotors (reduced mixer), for the gyro estimate
    for i in range(4):
        s[S_TP + i] = 0.0
    for r in range(3):
        k = int(c[T_LIVE + r])
        tk = c[T_SUB + 3 * r] * u + c[T_SUB + 3 * r + 1] * tau_p + c[T_SUB + 3 * r + 2] * tau_q
        s[S_TP + k] = min(max(tk, c[T_LO + k]), c[flc.F_TMAX])
    aux[0] = phi_d
    aux[1] = theta_d
    aux[2] = 1.0
    aux[3] = demand


class FaultTolerantController(FaultController):
    """Nominal FLC until detection, then the yaw-free fault-tolerant law of section 4.4."""

    step_kernel = staticmethod(ftc_step)
    signals: ClassVar[dict[str, str]] = {
        "phi_d": "rad", "theta_d": "rad", "ftc_mode": "1", "T_partner_demand": "N",
    }  # fmt: skip

    @property
    def hover_feasible(self) -> bool:
        """Whether the two rotors beside the dead one can lift the weight (the third, on the
        dead rotor's axis, hovers near zero thrust)."""
        n = self.nominal
        return 2.0 * n.thrust_max > n.total_mass * n.g

    def parameters(self) -> np.ndarray:
        n = self.nominal
        c = np.zeros(NCP_FTC)
        c[: flc.NCP_FLC] = flc_parameters(n, self.gains, self.control_period)
        live, inv, yaw = reduced_mixer(n.l, n.d, self.dead)
        c[T_DEAD] = self.dead
        c[T_DETECT] = self.detection_time
        c[T_RU], c[T_RP], c[T_RQ] = yaw
        c[T_SUB : T_SUB + 9] = inv.ravel()
        c[T_LIVE : T_LIVE + 3] = live
        c[T_LO : T_LO + 4] = [-n.thrust_reverse_max if r else 0.0 for r in n.reversible]
        return c

    def init(self, params: Params) -> np.ndarray:
        return np.zeros(NS_FTC)

    def explain(self, status: SimStatus, t_end: float, t: np.ndarray, aux: np.ndarray) -> SimStatus:
        """A more specific status for a lost run.

        Lost before detection, or within 2 s of it: the detection came too late. Lost later
        while the law kept asking the push-only rotor opposite the dead one for negative
        thrust: the strategy is infeasible with push-only rotors.
        """
        if status.ok:
            return status
        if not self.hover_feasible and t_end > self.detection_time:
            return SimStatus.THRUST_INFEASIBLE
        if status is SimStatus.GROUNDED:
            return status
        if t_end < self.detection_time + LATE_DETECTION_WINDOW and self.detection_delay > 0.0:
            return SimStatus.LOST_BEFORE_DETECTION
        partner_reversible = self.nominal.reversible[(self.dead + 2) % 4]
        active = aux[:, 2] == 1.0
        if not partner_reversible and active.any() and np.mean(aux[active, 3] < -1e-9) > 0.2:
            return SimStatus.FAULT_UNRECOVERABLE
        return status


class FTCSpec(FaultSpec):
    """``[controller] kind = "ftc"``: nominal FLC until detection, then yaw-free (section 4.4)."""

    kind: Literal["ftc"] = "ftc"

    def build(
        self, nominal: Params, control_period: float, failure: RotorFailureInfo | None
    ) -> FaultTolerantController:
        assert failure is not None  # the scenario validates it (check_rotor_failure)
        rotor, time = failure
        return FaultTolerantController(nominal, self.gains, control_period, rotor, time, self.detection_delay)
