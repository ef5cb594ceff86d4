"""The sensors, sampled from the true state inside the compiled loop (docs/sensing.md).

- IMU at the CG, body axes: gyroscope  w_m = w + b_g + n_g,  accelerometer  f_m = R^T (dv/dt +
  g e3) + b_a + n_a, with dv/dt the plant's own acceleration (thrust, drag and the cable's pull:
  what a real accelerometer feels); the biases walk, b <- b + N_b sqrt(dt_s) n, the white noise
  has std N / sqrt(dt_s) per sample (Kalibr's discrete model, dt_s the sample interval).
- Position fix: position, velocity (and for motion capture the attitude), white noise per fix.
- Encoder: the cable's angles in hook (body-parallel) axes, n_H = R^T n_I, phiL_H =
  atan2(n_x, -n_z), thetaL_H = asin(n_y), white noise per sample.
Each sample is delivered ``latency`` steps after it is taken (a ring per sensor in the state);
what arrives at a step is written into the measurement array (``MEAS``) with its age.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from slung.layout import Layout
from slung.plant import layout as ix
from slung.plant.coupled import rotation_entries
from slung.sensing.noise import RNG_WIDTH, normal, seed_stream
from slung.sensing.spec import SensorsSpec

__all__ = [
    "MEAS", "SENSOR_PARAMS", "SENSOR_STATE", "hook_angles", "imu_due", "latency_steps", "sense",
    "sensor_arrays",
]  # fmt: skip

SENSOR_PARAMS = Layout("sensor params", [
    ("imu_on", 1, "-"), ("imu_every", 1, "steps"), ("gyro_sd", 1, "rad/s"), ("accel_sd", 1, "m/s^2"),
    ("gyro_walk_sd", 1, "rad/s"), ("accel_walk_sd", 1, "m/s^2"), ("imu_lat", 1, "steps"),
    ("pos_on", 1, "-"), ("pos_every", 1, "steps"), ("pos_sd", 1, "m"), ("vel_sd", 1, "m/s"),
    ("att_sd", 1, "rad"), ("pos_lat", 1, "steps"),
    ("enc_on", 1, "-"), ("enc_every", 1, "steps"), ("enc_sd", 1, "rad"), ("enc_lat", 1, "steps"),
    ("imu_ring", 1, "-"), ("pos_ring", 1, "-"), ("enc_ring", 1, "-"),  # offsets of the rings in the state
])  # fmt: skip
(S_IMU_ON, S_IMU_EVERY, S_GYRO_SD, S_ACC_SD, S_GYRO_WALK, S_ACC_WALK, S_IMU_LAT) = SENSOR_PARAMS.at(
    "imu_on", "imu_every", "gyro_sd", "accel_sd", "gyro_walk_sd", "accel_walk_sd", "imu_lat"
)
(S_POS_ON, S_POS_EVERY, S_POS_SD, S_VEL_SD, S_ATT_SD, S_POS_LAT) = SENSOR_PARAMS.at(
    "pos_on", "pos_every", "pos_sd", "vel_sd", "att_sd", "pos_lat"
)
S_ENC_ON, S_ENC_EVERY, S_ENC_SD, S_ENC_LAT = SENSOR_PARAMS.at("enc_on", "enc_every", "enc_sd", "enc_lat")
S_IMU_RING, S_POS_RING, S_ENC_RING = SENSOR_PARAMS.at("imu_ring", "pos_ring", "enc_ring")
NSP = SENSOR_PARAMS.size

SENSOR_STATE = Layout("sensor state", [
    ("rng_imu", RNG_WIDTH, "-"), ("rng_pos", RNG_WIDTH, "-"), ("rng_enc", RNG_WIDTH, "-"),
    ("b_g", 3, "rad/s"), ("b_a", 3, "m/s^2"),  # the IMU's biases now
])  # fmt: skip
"""The sensors' state; the delay rings follow it (slots: valid flag, then the sample)."""
SS_RNG_IMU, SS_RNG_POS, SS_RNG_ENC, SS_BG, SS_BA = SENSOR_STATE.at(
    "rng_imu", "rng_pos", "rng_enc", "b_g", "b_a"
)
NSS = SENSOR_STATE.size
IMU_SAMPLE = Layout("imu sample", [("valid", 1, "-"), ("gyro", 3, "rad/s"), ("accel", 3, "m/s^2")])
POS_SAMPLE = Layout(
    "position sample", [("valid", 1, "-"), ("pos", 3, "m"), ("vel", 3, "m/s"), ("att", 3, "rad")]
)
ENC_SAMPLE = Layout("encoder sample", [("valid", 1, "-"), ("enc", 2, "rad")])
"""One slot of a sensor's delay ring: a flag (a sample was taken at that step), then the sample,
in the order of its fields in ``MEAS``."""
IMU_SLOT, POS_SLOT, ENC_SLOT = IMU_SAMPLE.size, POS_SAMPLE.size, ENC_SAMPLE.size
Q_VALID = IMU_SAMPLE.at("valid")  # the same in every slot
Q_GYRO, Q_ACC = IMU_SAMPLE.at("gyro", "accel")
Q_POS, Q_VEL, Q_ATT = POS_SAMPLE.at("pos", "vel", "att")
(Q_ENC,) = (ENC_SAMPLE.at("enc"),)

MEAS = Layout("measurements", [
    ("imu_new", 1, "-"), ("gyro", 3, "rad/s"), ("accel", 3, "m/s^2"), ("imu_age", 1, "steps"),
    ("pos_new", 1, "-"), ("pos", 3, "m"), ("vel", 3, "m/s"), ("att", 3, "rad"), ("pos_age", 1, "steps"),
    ("enc_new", 1, "-"), ("enc", 2, "rad"), ("enc_age", 1, "steps"),
])  # fmt: skip
"""What the sensors deliver at a step (``*_new`` = 1: a sample arrived, taken ``*_age`` steps ago)."""
M_IMU_NEW, M_GYRO, M_ACC, M_IMU_AGE = MEAS.at("imu_new", "gyro", "accel", "imu_age")
M_POS_NEW, M_POS, M_VEL, M_ATT, M_POS_AGE = MEAS.at("pos_new", "pos", "vel", "att", "pos_age")
M_ENC_NEW, M_ENC, M_ENC_AGE = MEAS.at("enc_new", "enc", "enc_age")
NMEAS = MEAS.size


def latency_steps(sp: np.ndarray) -> int:
    """The longest of the sensors' latencies [steps] (the estimator keeps that much history)."""
    return int(max(sp[S_IMU_LAT], sp[S_POS_LAT], sp[S_ENC_LAT]))


@njit(cache=True, error_model="numpy")
def imu_due(sp: np.ndarray, k: int) -> bool:
    """Whether the IMU samples at step k (the caller then gives :func:`sense` the derivative)."""
    return sp[S_IMU_ON] != 0.0 and k % int(sp[S_IMU_EVERY]) == 0


def _steps(seconds: float, dt: float, what: str) -> int:
    n = seconds / dt
    if abs(n - round(n)) > 1e-9 * max(n, 1.0):
        raise ValueError(f"{what} must be a whole number of steps dt = {dt} s (got {seconds} s)")
    return round(n)


def sensor_arrays(spec: SensorsSpec | None, dt: float) -> tuple[np.ndarray, np.ndarray]:
    """(parameters, state) of the sensors for step ``dt`` [s]; all off for ``None``."""
    sp = np.zeros(NSP)
    if spec is None:
        return sp, np.zeros(NSS)
    ring = NSS
    lat = [0, 0, 0]
    k = spec.noise_scale
    if spec.imu is not None:
        imu = spec.imu
        every = _steps(1.0 / imu.rate, dt, "sensors.imu.rate: its period")
        ts = every * dt
        lat[0] = _steps(imu.latency, dt, "sensors.imu.latency")
        sp[S_IMU_ON], sp[S_IMU_EVERY], sp[S_IMU_LAT] = 1.0, every, lat[0]
        sp[S_GYRO_SD], sp[S_ACC_SD] = imu.gyro_noise / math.sqrt(ts), imu.accel_noise / math.sqrt(ts)
        sp[S_GYRO_WALK], sp[S_ACC_WALK] = (
            imu.gyro_bias_walk * math.sqrt(ts),
            imu.accel_bias_walk * math.sqrt(ts),
        )
    sp[S_IMU_RING] = ring
    ring += (lat[0] + 1) * IMU_SLOT
    if spec.position is not None:
        rate, pos_sd, vel_sd, att_sd, latency = spec.position.resolved()
        every = _steps(1.0 / rate, dt, "sensors.position.rate: its period")
        lat[1] = _steps(latency, dt, "sensors.position.latency")
        sp[S_POS_ON], sp[S_POS_EVERY], sp[S_POS_LAT] = 1.0, every, lat[1]
        sp[S_POS_SD], sp[S_VEL_SD] = k * pos_sd, k * vel_sd
        sp[S_ATT_SD] = k * att_sd if k > 0.0 else (1e-9 if att_sd > 0.0 else 0.0)  # still measured
    sp[S_POS_RING] = ring
    ring += (lat[1] + 1) * POS_SLOT
    if spec.encoder is not None:
        enc = spec.encoder
        every = _steps(1.0 / enc.rate, dt, "sensors.encoder.rate: its period")
        lat[2] = _steps(enc.latency, dt, "sensors.encoder.latency")
        sp[S_ENC_ON], sp[S_ENC_EVERY], sp[S_ENC_LAT], sp[S_ENC_SD] = 1.0, every, lat[2], k * enc.noise
    sp[S_ENC_RING] = ring
    ring += (lat[2] + 1) * ENC_SLOT
    ss = np.zeros(ring)
    for seed, off in (
        (spec.imu.seed if spec.imu else 0, SS_RNG_IMU),
        (spec.position.seed if spec.position else 0, SS_RNG_POS),
        (spec.encoder.seed if spec.encoder else 0, SS_RNG_ENC),
    ):
        seed_stream(seed, ss[off : off + RNG_WIDTH])
    if spec.imu is not None:
        ss[SS_BG : SS_BG + 3] = spec.imu.gyro_bias
        ss[SS_BA : SS_BA + 3] = spec.imu.accel_bias
    return sp, ss


@njit(cache=True, error_model="numpy")
def hook_angles(x: np.ndarray) -> tuple[float, float]:
    """The cable's angles in hook (body-parallel) axes (phiL_H, thetaL_H) [rad] at state x."""
    r11, r12, r13, r21, r22, r23, r31, r32, r33 = rotation_entries(x[ix.PHI], x[ix.THETA], x[ix.PSI])
    ca, sa = math.cos(x[ix.PHIL]), math.sin(x[ix.PHIL])
    cb, sb = math.cos(x[ix.THETAL]), math.sin(x[ix.THETAL])
    n0, n1, n2 = sa * cb, sb, -ca * cb
    h0 = r11 * n0 + r21 * n1 + r31 * n2  # n_H = R^T n_I
    h1 = r12 * n0 + r22 * n1 + r32 * n2
    h2 = r13 * n0 + r23 * n1 + r33 * n2
    return math.atan2(h0, -h2), math.asin(max(-1.0, min(1.0, h1)))


@njit(cache=True, error_model="numpy")
def specific_force(x: np.ndarray, xdot: np.ndarray, g: float) -> tuple[float, float, float]:
    """What an ideal accelerometer at the CG reads, R^T (dv/dt + g e3) [m/s^2, body axes]."""
    r11, r12, r13, r21, r22, r23, r31, r32, r33 = rotation_entries(x[ix.PHI], x[ix.THETA], x[ix.PSI])
    ax, ay, az = xdot[ix.VX], xdot[ix.VY], xdot[ix.VZ] + g
    return r11 * ax + r21 * ay + r31 * az, r12 * ax + r22 * ay + r32 * az, r13 * ax + r23 * ay + r33 * az


@njit(cache=True, error_model="numpy")
def _deliver(ss: np.ndarray, base: int, width: int, lat: int, k: int, meas: np.ndarray, mo: int) -> int:
    """Copy the sample taken lat steps ago (if one was) into meas[mo:]; returns 1 if one arrived."""
    j = base + width * ((k - lat) % (lat + 1))
    if ss[j + Q_VALID] == 0.0:
        return 0
    for i in range(width - 1):  # the sample follows the flag
        meas[mo + i] = ss[j + Q_VALID + 1 + i]
    return 1


@njit(cache=True, error_model="numpy")
def sense(sp: np.ndarray, ss: np.ndarray, meas: np.ndarray, k: int, x: np.ndarray, xdot: np.ndarray,
          p: np.ndarray) -> None:  # fmt: skip
    """Sample the sensors due at step k from the true state x (xdot: its derivative under the
    inputs now held, for the accelerometer) and deliver into ``meas`` what arrives at k."""
    if sp[S_IMU_ON] != 0.0:
        lat = int(sp[S_IMU_LAT])
        j = int(sp[S_IMU_RING]) + IMU_SLOT * (k % (lat + 1))
        if k % int(sp[S_IMU_EVERY]) == 0:
            o = SS_RNG_IMU
            for i in range(3):
                ss[SS_BG + i] += sp[S_GYRO_WALK] * normal(ss, o)
                ss[SS_BA + i] += sp[S_ACC_WALK] * normal(ss, o)
            f0, f1, f2 = specific_force(x, xdot, p[ix.P_G])
            ss[j + Q_VALID] = 1.0
            ss[j + Q_GYRO] = x[ix.P] + ss[SS_BG] + sp[S_GYRO_SD] * normal(ss, o)
            ss[j + Q_GYRO + 1] = x[ix.Q] + ss[SS_BG + 1] + sp[S_GYRO_SD] * normal(ss, o)
            ss[j + Q_GYRO + 2] = x[ix.R] + ss[SS_BG + 2] + sp[S_GYRO_SD] * normal(ss, o)
            ss[j + Q_ACC] = f0 + ss[SS_BA] + sp[S_ACC_SD] * normal(ss, o)
            ss[j + Q_ACC + 1] = f1 + ss[SS_BA + 1] + sp[S_ACC_SD] * normal(ss, o)
            ss[j + Q_ACC + 2] = f2 + ss[SS_BA + 2] + sp[S_ACC_SD] * normal(ss, o)
        else:
            ss[j + Q_VALID] = 0.0
        meas[M_IMU_NEW] = _deliver(ss, int(sp[S_IMU_RING]), IMU_SLOT, lat, k, meas, M_GYRO)
        meas[M_IMU_AGE] = lat
    if sp[S_POS_ON] != 0.0:
        lat = int(sp[S_POS_LAT])
        j = int(sp[S_POS_RING]) + POS_SLOT * (k % (lat + 1))
        if k % int(sp[S_POS_EVERY]) == 0:
            o = SS_RNG_POS
            ss[j + Q_VALID] = 1.0
            for i in range(3):
                ss[j + Q_POS + i] = x[ix.X + i] + sp[S_POS_SD] * normal(ss, o)
                ss[j + Q_VEL + i] = x[ix.VX + i] + sp[S_VEL_SD] * normal(ss, o)
                ss[j + Q_ATT + i] = x[ix.PHI + i] + (
                    sp[S_ATT_SD] * normal(ss, o) if sp[S_ATT_SD] > 0.0 else 0.0
                )
        else:
            ss[j + Q_VALID] = 0.0
        meas[M_POS_NEW] = _deliver(ss, int(sp[S_POS_RING]), POS_SLOT, lat, k, meas, M_POS)
        meas[M_POS_AGE] = lat
    if sp[S_ENC_ON] != 0.0:
        lat = int(sp[S_ENC_LAT])
        j = int(sp[S_ENC_RING]) + ENC_SLOT * (k % (lat + 1))
        if k % int(sp[S_ENC_EVERY]) == 0:
            o = SS_RNG_ENC
            a, b = hook_angles(x)
            ss[j + Q_VALID] = 1.0
            ss[j + Q_ENC] = a + sp[S_ENC_SD] * normal(ss, o)
            ss[j + Q_ENC + 1] = b + sp[S_ENC_SD] * normal(ss, o)
        else:
            ss[j + Q_VALID] = 0.0
        meas[M_ENC_NEW] = _deliver(ss, int(sp[S_ENC_RING]), ENC_SLOT, lat, k, meas, M_ENC)
        meas[M_ENC_AGE] = lat
