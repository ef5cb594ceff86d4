"""The extended Kalman filter that feeds the controllers (``[estimator] kind = "ekf"``).

State (22): the plant's 16 (position, Euler angles, inertial load angles, their rates) and the
IMU's gyroscope and accelerometer biases. The process model is the plant's own coupled
dynamics (``plant.coupled.deriv_h``, the cable included, so the swing is observable from the
vehicle's motion without an encoder) driven by the commanded thrusts through the estimator's
copy of the actuators, on the estimator's parameters (the controller's nominal model); the
biases are random walks. The mean is advanced every step by the engine's RK4; the covariance
and the measurement updates run every ``period``:

    P <- Phi P Phi^T + Q,  Phi = I + F T + (F T)^2 / 2,  F = d f / d x (forward differences),

then one scalar update per measured component (their noises are independent): the IMU's
samples since the last update averaged (variance / n), gyro h = w + b_g, accelerometer
h = R^T (dv/dt + g e3) + b_a (its Jacobian by forward differences), the position fix (position,
velocity, attitude when measured) and the encoder's hook angles. A late sample (latency) is
compared with the estimate stored when it was taken, and the correction applied now.
Angles in the innovation are wrapped to (-pi, pi].
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from slung.layout import Layout
from slung.plant import layout as ix
from slung.plant.actuators import AC_ON, actuate, reaction_torque_excess
from slung.plant.coupled import deriv_h
from slung.plant.integrate import rk4_step
from slung.plant.rotors import mix_into, net_rotor_momentum, unmix_into
from slung.sensing.noise import RNG_WIDTH, normal, seed_stream
from slung.sensing.sensors import (
    M_ACC,
    M_ATT,
    M_ENC,
    M_ENC_AGE,
    M_ENC_NEW,
    M_GYRO,
    M_IMU_AGE,
    M_IMU_NEW,
    M_POS,
    M_POS_AGE,
    M_POS_NEW,
    M_VEL,
    S_ACC_SD,
    S_ACC_WALK,
    S_ATT_SD,
    S_ENC_ON,
    S_ENC_SD,
    S_GYRO_SD,
    S_GYRO_WALK,
    S_IMU_EVERY,
    S_IMU_ON,
    S_POS_ON,
    S_POS_SD,
    S_VEL_SD,
    hook_angles,
    specific_force,
)
from slung.sensing.spec import EstimatorSpec

__all__ = ["ESTIMATOR_PARAMS", "ESTIMATOR_STATE", "NE", "ekf_correct", "ekf_predict", "estimator_arrays"]

NE = ix.NX + 6
"""Entries of the filter's state: the plant's 16, then gyroscope and accelerometer biases."""
E_BG, E_BA = ix.NX, ix.NX + 3
NB = ix.NX  # the plant block of the covariance

ESTIMATOR_PARAMS = Layout("estimator params", [
    ("on", 1, "-"), ("every", 1, "steps"), ("q_acc", 1, "m/s^2/sqrt(Hz)"), ("q_ang", 1, "rad/s^2/sqrt(Hz)"),
    ("q_swing", 1, "rad/s^2/sqrt(Hz)"), ("n_hist", 1, "steps"), ("dt", 1, "s"),
    ("p", ix.NP, "-"),  # the estimator's plant array (no disturbance: it does not know the wind)
])  # fmt: skip
E_ON, E_EVERY, E_QACC, E_QANG, E_QSW, E_NHIST, E_DT, E_P = ESTIMATOR_PARAMS.at(
    "on", "every", "q_acc", "q_ang", "q_swing", "n_hist", "dt", "p"
)
NEP = ESTIMATOR_PARAMS.size

ESTIMATOR_STATE = Layout("estimator state", [
    ("xh", NE, "-"),  # the estimate
    ("P", NE * NE, "-"),  # its covariance, row-major
    ("gsum", 3, "rad/s"), ("asum", 3, "m/s^2"), ("n_imu", 1, "-"),  # IMU samples since the last update
    ("gpred", 3, "rad/s"), ("apred", 3, "m/s^2"),  # and what the estimate predicted for each
    ("pos", 3, "m"), ("vel", 3, "m/s"), ("att", 3, "rad"),  # the last fix (as MEAS orders them)
    ("pos_k", 1, "steps"), ("pos_pending", 1, "-"),  # when it was taken, whether it is new
    ("enc", 2, "rad"), ("enc_k", 1, "steps"), ("enc_pending", 1, "-"),
    ("u", 4, "-"), ("h_rot", 1, "kg m^2/s"),  # the inputs it believes are held
    ("thr", 4, "N"),
    ("F", NB * NB, "-"), ("Phi", NB * NB, "-"), ("tmp", NE * NE, "-"), ("Hacc", 3 * NB, "-"),
    ("h", NE, "-"), ("pht", NE, "-"), ("xp", NB, "-"), ("d0", NB, "-"), ("d1", NB, "-"),
    ("xn", NB, "-"), ("k1", NB, "-"), ("k2", NB, "-"), ("k3", NB, "-"), ("k4", NB, "-"), ("xt", NB, "-"),
    ("zero", 4, "-"),  # no failed rotor: the estimator does not know of a failure
])  # fmt: skip
"""The filter's state and work; the history of estimates (n_hist x 16) and the estimator's copy
of the actuators' state follow it."""
(X_XH, X_P, X_GSUM, X_ASUM, X_NIMU, X_POS, X_POSK, X_POSP, X_ENC, X_ENCK, X_ENCP) = ESTIMATOR_STATE.at(
    "xh", "P", "gsum", "asum", "n_imu", "pos", "pos_k", "pos_pending", "enc", "enc_k", "enc_pending"
)
(X_U, X_HROT, X_THR, X_F, X_PHI, X_TMP, X_HACC, X_H, X_PHT, X_XP, X_D0, X_D1) = ESTIMATOR_STATE.at(
    "u", "h_rot", "thr", "F", "Phi", "tmp", "Hacc", "h", "pht", "xp", "d0", "d1"
)
X_GPRED, X_APRED = ESTIMATOR_STATE.at("gpred", "apred")
X_VELF, X_ATTF = ESTIMATOR_STATE.at("vel", "att")
X_XN, X_K1, X_K2, X_K3, X_K4, X_XT, X_ZERO = ESTIMATOR_STATE.at("xn", "k1", "k2", "k3", "k4", "xt", "zero")
X_HIST = ESTIMATOR_STATE.size
_ANGLES = (ix.PHI, ix.THETA, ix.PSI, ix.PHIL, ix.THETAL)
# the smallest measurement variances the filter assumes (a tenth of the default sensors' std per
# sample): noiseless or nearly noiseless sensors (noise_scale -> 0) would otherwise make the
# covariance collapse and the sequential updates overshoot. gyro 0.03 rad/s, accelerometer
# 0.12 m/s^2, position 5e-5 m, velocity 5e-4 m/s, angles 1e-4 rad
R_FLOOR_GYRO, R_FLOOR_ACC, R_FLOOR_POS, R_FLOOR_VEL, R_FLOOR_ANG = 9e-4, 1.44e-2, 2.5e-9, 2.5e-7, 1e-8


def estimator_arrays(
    spec: EstimatorSpec, p_est: np.ndarray, x0: np.ndarray, ast0: np.ndarray, sp: np.ndarray,
    latency_steps: int, dt: float,
) -> tuple[np.ndarray, np.ndarray]:  # fmt: skip
    """(parameters, state) of the estimator: ``p_est`` its plant array, x0 the true initial
    state (the estimate starts there plus an error drawn from the initial covariance, seeded),
    ast0 the actuators' initial state, sp the sensors' parameters (their noises set R).
    The initial error is drawn with ``spec.seed``."""
    if spec.kind != "ekf":
        return np.zeros(NEP), np.zeros(X_HIST)
    every = round(spec.period / dt)
    n_hist = latency_steps + every + 1
    ep = np.zeros(NEP)
    ep[E_ON], ep[E_EVERY], ep[E_NHIST], ep[E_DT] = 1.0, every, n_hist, dt
    ep[E_QACC], ep[E_QANG], ep[E_QSW] = spec.accel_process, spec.angular_process, spec.swing_process
    pe = p_est.copy()
    pe[ix.P_DISTURBED] = 0.0
    pe[ix.P_DIST : ix.P_DIST + ix.ND] = 0.0
    ep[E_P : E_P + ix.NP] = pe
    es = np.zeros(X_HIST + n_hist * ix.NX + ast0.size)
    s_pos, s_vel, s_att, s_rate, s_sw, s_swr = spec.initial_sigma
    sig = np.array([s_pos] * 3 + [s_att] * 3 + [s_sw] * 2 + [s_vel] * 3 + [s_rate] * 3 + [s_swr] * 2
                   + [spec.bias_sigma[0]] * 3 + [spec.bias_sigma[1]] * 3)  # fmt: skip
    if sp[S_IMU_ON] == 0.0:  # no IMU: the biases are not part of anything, keep them still
        sig[E_BG:] = 1e-9
    rng = np.zeros(RNG_WIDTH)
    seed_stream(spec.seed, rng)
    xh = np.zeros(NE)
    xh[: ix.NX] = x0
    for i in range(NE):
        xh[i] += sig[i] * normal(rng, 0)
    es[X_XH : X_XH + NE] = xh
    es[X_P : X_P + NE * NE] = np.diag(sig**2).ravel()
    es[X_POSP] = 0.0
    es[X_ENCP] = 0.0
    es[X_HIST + n_hist * ix.NX :] = ast0
    return ep, es


@njit(cache=True, error_model="numpy")
def ekf_predict(ep: np.ndarray, es: np.ndarray, act: np.ndarray, cmd: np.ndarray, direct: bool) -> None:
    """Advance the estimate's mean by one step under the command ``cmd`` now held (through the
    estimator's mixer and actuators), and remember the inputs for the covariance and the
    accelerometer model."""
    p = ep[E_P : E_P + ix.NP]
    dt = ep[E_DT]
    thr = es[X_THR : X_THR + 4]
    u = es[X_U : X_U + 4]
    if direct:
        for i in range(4):
            thr[i] = min(p[ix.P_TMAX], max(p[ix.P_TLO + i], cmd[i]))
    else:
        unmix_into(p, cmd, es[X_ZERO : X_ZERO + 4], thr)
    if act[AC_ON] != 0.0:
        n_hist = int(ep[E_NHIST])
        h_rot = actuate(act, es[X_HIST + n_hist * ix.NX :], p, dt, thr)
        mix_into(p, thr, u)
        u[3] += reaction_torque_excess(act, p, thr)
    else:
        mix_into(p, thr, u)
        h_rot = net_rotor_momentum(p, u[0], u[1], u[2], u[3])
    es[X_HROT] = h_rot
    x = es[X_XH : X_XH + ix.NX]
    xn = es[X_XN : X_XN + ix.NX]
    rk4_step(x, u, h_rot, p, dt, xn, es[X_K1 : X_K1 + ix.NX], es[X_K2 : X_K2 + ix.NX],
             es[X_K3 : X_K3 + ix.NX], es[X_K4 : X_K4 + ix.NX], es[X_XT : X_XT + ix.NX])  # fmt: skip
    for i in range(ix.NX):
        x[i] = xn[i]


@njit(cache=True, error_model="numpy")
def _wrap(a: float) -> float:
    return math.atan2(math.sin(a), math.cos(a))


@njit(cache=True, error_model="numpy")
def _scalar_update(es: np.ndarray, h: np.ndarray, y: float, r: float, pht: np.ndarray) -> None:
    """x += K y, P -= K (P h)^T for one scalar measurement z = h x + v, var(v) = r."""
    P0 = X_P
    for i in range(NE):
        s = 0.0
        for j in range(NE):
            hj = h[j]
            if hj != 0.0:
                s += es[P0 + i * NE + j] * hj
        pht[i] = s
    sv = r
    for i in range(NE):
        sv += h[i] * pht[i]
    if not sv > 0.0:
        return
    for i in range(NE):
        es[X_XH + i] += pht[i] / sv * y
    for i in range(NE):
        ki = pht[i] / sv
        for j in range(NE):
            es[P0 + i * NE + j] -= ki * pht[j]
    for i in range(NE):  # keep P symmetric against rounding
        for j in range(i + 1, NE):
            v = 0.5 * (es[P0 + i * NE + j] + es[P0 + j * NE + i])
            es[P0 + i * NE + j] = v
            es[P0 + j * NE + i] = v


@njit(cache=True, error_model="numpy")
def _select_update(es: np.ndarray, i: int, ib: int, y: float, r: float) -> None:
    """A measurement of state i (plus state ib when ib >= 0, a bias): h = e_i (+ e_ib)."""
    h = es[X_H : X_H + NE]
    for j in range(NE):
        h[j] = 0.0
    h[i] = 1.0
    if ib >= 0:
        h[ib] = 1.0
    _scalar_update(es, h, y, r, es[X_PHT : X_PHT + NE])


@njit(cache=True, error_model="numpy")
def _propagate_covariance(ep: np.ndarray, es: np.ndarray, sp: np.ndarray) -> None:
    """P <- Phi P Phi^T + Q over one period T, F and the accelerometer's Jacobian by forward
    differences at the estimate (Hacc left in the state for the update)."""
    p = ep[E_P : E_P + ix.NP]
    T = ep[E_EVERY] * ep[E_DT]
    x = es[X_XH : X_XH + ix.NX]
    u = es[X_U : X_U + 4]
    h_rot = es[X_HROT]
    xp = es[X_XP : X_XP + ix.NX]
    d0 = es[X_D0 : X_D0 + ix.NX]
    d1 = es[X_D1 : X_D1 + ix.NX]
    F = es[X_F : X_F + NB * NB]
    Phi = es[X_PHI : X_PHI + NB * NB]
    tmp = es[X_TMP : X_TMP + NE * NE]
    Hacc = es[X_HACC : X_HACC + 3 * NB]
    g = p[ix.P_G]
    deriv_h(x, u, h_rot, p, d0)
    f0, f1, f2 = specific_force(x, d0, g)
    for j in range(NB):
        for i in range(NB):
            xp[i] = x[i]
        hj = 1e-6 * max(1.0, abs(x[j]))
        xp[j] = x[j] + hj
        deriv_h(xp, u, h_rot, p, d1)
        for i in range(NB):
            F[i * NB + j] = (d1[i] - d0[i]) / hj
        s0, s1, s2 = specific_force(xp, d1, g)
        Hacc[j] = (s0 - f0) / hj
        Hacc[NB + j] = (s1 - f1) / hj
        Hacc[2 * NB + j] = (s2 - f2) / hj
    # Phi = I + F T + (F T)^2 / 2
    for i in range(NB):
        for j in range(NB):
            s = 0.0
            for k in range(NB):
                s += F[i * NB + k] * F[k * NB + j]
            Phi[i * NB + j] = F[i * NB + j] * T + 0.5 * T * T * s + (1.0 if i == j else 0.0)
    # tmp = Phi P (rows of the plant block; the bias rows are unchanged)
    P0 = X_P
    for i in range(NB):
        for j in range(NE):
            s = 0.0
            for k in range(NB):
                s += Phi[i * NB + k] * es[P0 + k * NE + j]
            tmp[i * NE + j] = s
    for i in range(NB, NE):
        for j in range(NE):
            tmp[i * NE + j] = es[P0 + i * NE + j]
    # P = tmp Phi^T (columns of the plant block)
    for i in range(NE):
        for j in range(NB):
            s = 0.0
            for k in range(NB):
                s += tmp[i * NE + k] * Phi[j * NB + k]
            es[P0 + i * NE + j] = s
        for j in range(NB, NE):
            es[P0 + i * NE + j] = tmp[i * NE + j]
    # Q: white accelerations on the velocities, body rates and load rates, integrated over T
    # (q T^3/3 on the integral, q T^2/2 across, q T on the rate); bias random walks
    for pos, vel, q in (
        (ix.X, ix.VX, ep[E_QACC]), (ix.Y, ix.VY, ep[E_QACC]), (ix.Z, ix.VZ, ep[E_QACC]),
        (ix.PHI, ix.P, ep[E_QANG]), (ix.THETA, ix.Q, ep[E_QANG]), (ix.PSI, ix.R, ep[E_QANG]),
        (ix.PHIL, ix.DPHIL, ep[E_QSW]), (ix.THETAL, ix.DTHETAL, ep[E_QSW]),
    ):  # fmt: skip
        q2 = q * q
        es[P0 + pos * NE + pos] += q2 * T * T * T / 3.0
        es[P0 + pos * NE + vel] += q2 * T * T / 2.0
        es[P0 + vel * NE + pos] += q2 * T * T / 2.0
        es[P0 + vel * NE + vel] += q2 * T
    if sp[S_IMU_ON] != 0.0:
        ts = sp[S_IMU_EVERY] * ep[E_DT]  # the walk per sample is N_b sqrt(ts): N_b^2 T over T
        wg = sp[S_GYRO_WALK] ** 2 / ts * T
        wa = sp[S_ACC_WALK] ** 2 / ts * T
        for i in range(3):
            es[P0 + (E_BG + i) * NE + E_BG + i] += wg
            es[P0 + (E_BA + i) * NE + E_BA + i] += wa


@njit(cache=True, error_model="numpy")
def ekf_correct(ep: np.ndarray, es: np.ndarray, sp: np.ndarray, meas: np.ndarray, k: int) -> None:
    """Take in what the sensors delivered at step k; every ``period`` propagate the covariance
    and apply the measurement updates."""
    n_hist = int(ep[E_NHIST])
    hist = X_HIST + ix.NX * (k % n_hist)
    for i in range(ix.NX):  # the estimate at t_k, for samples that arrive late
        es[hist + i] = es[X_XH + i]
    if meas[M_IMU_NEW] != 0.0:  # the sample, and what the estimate then says it should read
        p = ep[E_P : E_P + ix.NP]
        old = X_HIST + ix.NX * ((k - int(meas[M_IMU_AGE])) % n_hist)
        xo = es[old : old + ix.NX]
        d0 = es[X_D0 : X_D0 + ix.NX]
        deriv_h(xo, es[X_U : X_U + 4], es[X_HROT], p, d0)  # the inputs held then (no latency: now)
        f0, f1, f2 = specific_force(xo, d0, p[ix.P_G])
        for i in range(3):
            es[X_GSUM + i] += meas[M_GYRO + i]
            es[X_ASUM + i] += meas[M_ACC + i]
            es[X_GPRED + i] += xo[ix.P + i]
        es[X_APRED] += f0
        es[X_APRED + 1] += f1
        es[X_APRED + 2] += f2
        es[X_NIMU] += 1.0
    if meas[M_POS_NEW] != 0.0:
        for i in range(3):
            es[X_POS + i] = meas[M_POS + i]
            es[X_VELF + i] = meas[M_VEL + i]
            es[X_ATTF + i] = meas[M_ATT + i]
        es[X_POSK] = k - meas[M_POS_AGE]
        es[X_POSP] = 1.0
    if meas[M_ENC_NEW] != 0.0:
        es[X_ENC] = meas[M_ENC]
        es[X_ENC + 1] = meas[M_ENC + 1]
        es[X_ENCK] = k - meas[M_ENC_AGE]
        es[X_ENCP] = 1.0
    every = int(ep[E_EVERY])
    if k == 0 or k % every != 0:
        return
    _propagate_covariance(ep, es, sp)
    h = es[X_H : X_H + NE]
    pht = es[X_PHT : X_PHT + NE]
    xh = es[X_XH : X_XH + NE]
    n = es[X_NIMU]
    if n > 0.0:  # the samples' mean against the mean of the predictions (no averaging lag)
        rg = sp[S_GYRO_SD] ** 2 / n
        ra = sp[S_ACC_SD] ** 2 / n
        for i in range(3):
            y = (es[X_GSUM + i] - es[X_GPRED + i]) / n - xh[E_BG + i]
            _select_update(es, ix.P + i, E_BG + i, y, max(rg, R_FLOOR_GYRO))
        Hacc = es[X_HACC : X_HACC + 3 * NB]
        for i in range(3):
            y = (es[X_ASUM + i] - es[X_APRED + i]) / n - xh[E_BA + i]
            for j in range(NE):
                h[j] = 0.0
            for j in range(NB):
                h[j] = Hacc[i * NB + j]
            h[E_BA + i] = 1.0
            _scalar_update(es, h, y, max(ra, R_FLOOR_ACC), pht)
        for i in range(3):
            es[X_GSUM + i] = 0.0
            es[X_ASUM + i] = 0.0
            es[X_GPRED + i] = 0.0
            es[X_APRED + i] = 0.0
        es[X_NIMU] = 0.0
    if es[X_POSP] != 0.0 and sp[S_POS_ON] != 0.0:
        old = X_HIST + ix.NX * (int(es[X_POSK]) % n_hist)  # the estimate when the fix was taken
        for i in range(3):
            y = es[X_POS + i] - es[old + ix.X + i]
            _select_update(es, ix.X + i, -1, y, max(sp[S_POS_SD] ** 2, R_FLOOR_POS))
        for i in range(3):
            y = es[X_VELF + i] - es[old + ix.VX + i]
            _select_update(es, ix.VX + i, -1, y, max(sp[S_VEL_SD] ** 2, R_FLOOR_VEL))
        if sp[S_ATT_SD] > 0.0:
            for i in range(3):
                y = _wrap(es[X_ATTF + i] - es[old + ix.PHI + i])
                _select_update(es, ix.PHI + i, -1, y, max(sp[S_ATT_SD] ** 2, R_FLOOR_ANG))
        es[X_POSP] = 0.0
    if es[X_ENCP] != 0.0 and sp[S_ENC_ON] != 0.0:
        old = X_HIST + ix.NX * (int(es[X_ENCK]) % n_hist)
        xo = es[old : old + ix.NX]
        a0, b0 = hook_angles(xo)
        xp = es[X_XP : X_XP + ix.NX]
        Hacc = es[X_HACC : X_HACC + 3 * NB]  # reused as the encoder's two rows
        for j in range(3 * NB):
            Hacc[j] = 0.0
        for j in _ANGLES:
            for i in range(ix.NX):
                xp[i] = xo[i]
            hj = 1e-7
            xp[j] = xo[j] + hj
            a1, b1 = hook_angles(xp)
            Hacc[j] = (a1 - a0) / hj
            Hacc[NB + j] = (b1 - b0) / hj
        r = max(sp[S_ENC_SD] ** 2, R_FLOOR_ANG)
        for row, z, z0 in ((0, es[X_ENC], a0), (1, es[X_ENC + 1], b0)):
            for j in range(NE):
                h[j] = 0.0
            for j in range(NB):
                h[j] = Hacc[row * NB + j]
            _scalar_update(es, h, _wrap(z - z0), r, pht)
        es[X_ENCP] = 0.0
