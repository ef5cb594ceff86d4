"""Independent reference checks of the sensor and rotor-actuator kernels.

Everything the kernels compute is recomputed here from first principles (own rotation matrix,
own specific force, own hook-frame cable angles, own closed-form rotor lag), written from the
model's conventions only:

* state x = [x, y, z, phi, theta, psi, phiL, thetaL, vx, vy, vz, p, q, r, dphiL, dthetaL],
  z up, body axes FLU, R = Rz(psi) Ry(theta) Rx(phi) maps body to world;
* the cable's unit vector from hook to load, world frame,
  n_I = (sin phiL cos thetaL, sin thetaL, -cos phiL cos thetaL);
* an ideal accelerometer reads the specific force R^T (dv/dt + g e3), a gyroscope (p, q, r);
* a rotor's thrust is k_f Omega^2 and its speed lags the command with time constant tau_motor.
"""

from __future__ import annotations

import math

import numpy as np

from slung import Params
from slung.plant import dynamics, params_array
from slung.plant.actuators import ActuatorsSpec, actuate, actuator_arrays
from slung.sensing.sensors import MEAS, hook_angles, sense, sensor_arrays, specific_force
from slung.sensing.spec import EncoderSpec, IMUSpec, PositionSpec, SensorsSpec

DT = 1e-3
SPIN = np.array([-1.0, 1.0, -1.0, 1.0])


# ----------------------------------------------------------------------------- reference model
def _rot(phi: float, theta: float, psi: float) -> np.ndarray:
    """R = Rz(psi) Ry(theta) Rx(phi), body FLU -> world (built from the elementary rotations)."""
    cf, sf = math.cos(phi), math.sin(phi)
    ct, st = math.cos(theta), math.sin(theta)
    cs, ss = math.cos(psi), math.sin(psi)
    rx = np.array([[1.0, 0.0, 0.0], [0.0, cf, -sf], [0.0, sf, cf]])
    ry = np.array([[ct, 0.0, st], [0.0, 1.0, 0.0], [-st, 0.0, ct]])
    rz = np.array([[cs, -ss, 0.0], [ss, cs, 0.0], [0.0, 0.0, 1.0]])
    return rz @ ry @ rx


def _ref_specific_force(x: np.ndarray, xdot: np.ndarray, g: float) -> np.ndarray:
    """R^T (dv/dt + g e3): what an ideal accelerometer at the CG reads, body axes."""
    r = _rot(x[3], x[4], x[5])
    return r.T @ (xdot[8:11] + np.array([0.0, 0.0, g]))


def _ref_hook_angles(x: np.ndarray) -> np.ndarray:
    """The cable's angles in hook axes parallel to the body: n_H = R^T n_I,
    phiL_H = atan2(n_H,x, -n_H,z), thetaL_H = asin(n_H,y)."""
    phil, thetal = x[6], x[7]
    n_i = np.array(
        [
            math.sin(phil) * math.cos(thetal),
            math.sin(thetal),
            -math.cos(phil) * math.cos(thetal),
        ]
    )
    n_h = _rot(x[3], x[4], x[5]).T @ n_i
    return np.array([math.atan2(n_h[0], -n_h[2]), math.asin(n_h[1])])


def _random_state(rng: np.random.Generator) -> np.ndarray:
    x = np.empty(16)
    x[0:2] = rng.uniform(-5.0, 5.0, 2)
    x[2] = rng.uniform(2.0, 10.0)
    x[3:6] = rng.uniform(-0.5, 0.5, 3)
    x[6:8] = rng.uniform(-0.6, 0.6, 2)
    x[8:11] = rng.uniform(-2.0, 2.0, 3)
    x[11:14] = rng.uniform(-1.0, 1.0, 3)
    x[14:16] = rng.uniform(-1.0, 1.0, 2)
    return x


def _hover_input(params: Params, rng: np.random.Generator | None = None) -> np.ndarray:
    u = np.array([(params.m + params.m_L) * params.g, 0.0, 0.0, 0.0])
    if rng is not None:
        u[0] *= 1.0 + rng.uniform(-0.1, 0.1)
        u[1:] = rng.uniform(-0.05, 0.05, 3)
    return u


def _ideal_spec(gyro_bias=(0.0, 0.0, 0.0), accel_bias=(0.0, 0.0, 0.0)) -> SensorsSpec:
    return SensorsSpec(
        imu=IMUSpec(
            gyro_noise=0.0,
            accel_noise=0.0,
            gyro_bias_walk=0.0,
            accel_bias_walk=0.0,
            gyro_bias=gyro_bias,
            accel_bias=accel_bias,
        ),
        position=PositionSpec(position_noise=0.0, velocity_noise=0.0, attitude_noise=0.0),
        encoder=EncoderSpec(noise=0.0),
    )


def _close(actual, expected, rtol=1e-9, atol=1e-12, what=""):
    np.testing.assert_allclose(np.asarray(actual), np.asarray(expected), rtol=rtol, atol=atol, err_msg=what)


# ----------------------------------------------------------------------------- 1. ideal sensors
def test_noiseless_sensors_read_the_true_kinematics():
    """Without noise, the gyro reads the body rates plus its bias, the accelerometer the specific
    force R^T (dv/dt + g e3) plus its bias, the position fix the true position, velocity and
    Euler angles, and the encoder the cable's angles in body-parallel hook axes."""
    params = Params()
    p = params_array(params)
    rng = np.random.default_rng(20240611)
    gb = (0.011, -0.007, 0.003)
    ab = (0.12, -0.05, 0.08)
    for i in range(20):
        x = _random_state(rng)
        u = _hover_input(params, rng)
        xdot = dynamics(0.0, x, u, p)
        sp, ss = sensor_arrays(_ideal_spec(gb, ab), dt=DT)
        meas = np.zeros(MEAS.size)
        sense(sp, ss, meas, 0, x, xdot, p)

        f_ref = _ref_specific_force(x, xdot, params.g)
        enc_ref = _ref_hook_angles(x)
        tag = f"state {i}: x={x.tolist()}, u={u.tolist()}"
        _close(meas[MEAS["gyro"]], x[11:14] + np.array(gb), what="gyro " + tag)
        _close(meas[MEAS["accel"]], f_ref + np.array(ab), what="accel " + tag)
        _close(meas[MEAS["pos"]], x[0:3], what="pos " + tag)
        _close(meas[MEAS["vel"]], x[8:11], what="vel " + tag)
        _close(meas[MEAS["att"]], x[3:6], what="att " + tag)
        _close(meas[MEAS["enc"]], enc_ref, what="enc " + tag)
        # the helper kernels agree with the same references
        _close(specific_force(x, xdot, params.g), f_ref, what="specific_force " + tag)
        _close(hook_angles(x), enc_ref, what="hook_angles " + tag)


def test_hover_equilibrium_reads_gravity_and_a_vertical_cable():
    """At rest with the load hanging straight down under hover thrust (m + m_L) g, the
    accelerometer reads (0, 0, g) (it feels the thrust, not gravity) and the encoder (0, 0)."""
    params = Params()
    p = params_array(params)
    x = np.zeros(16)
    x[2] = 5.0
    xdot = dynamics(0.0, x, _hover_input(params), p)
    sp, ss = sensor_arrays(_ideal_spec(), dt=DT)
    meas = np.zeros(MEAS.size)
    sense(sp, ss, meas, 0, x, xdot, p)
    np.testing.assert_allclose(meas[MEAS["accel"]], [0.0, 0.0, params.g], rtol=0, atol=1e-9)
    np.testing.assert_allclose(meas[MEAS["enc"]], [0.0, 0.0], rtol=0, atol=1e-12)
    np.testing.assert_allclose(meas[MEAS["gyro"]], [0.0, 0.0, 0.0], rtol=0, atol=1e-12)


# ----------------------------------------------------------------------------- 2. noise
def _imu_run(imu: IMUSpec, x: np.ndarray, xdot: np.ndarray, p: np.ndarray, n: int) -> np.ndarray:
    """Gyro and accelerometer readings (n, 6) at a fixed state, one sample per step."""
    sp, ss = sensor_arrays(SensorsSpec(imu=imu), dt=DT)
    meas = np.zeros(MEAS.size)
    out = np.empty((n, 6))
    new = MEAS.fields["imu_new"].offset
    for k in range(n):
        sense(sp, ss, meas, k, x, xdot, p)
        assert meas[new] == 1.0, f"no IMU sample at step {k} at 1000 Hz with dt = 1 ms"
        out[k, :3] = meas[MEAS["gyro"]]
        out[k, 3:] = meas[MEAS["accel"]]
    return out


def _fixed_state(params: Params):
    p = params_array(params)
    x = _random_state(np.random.default_rng(7))
    xdot = dynamics(0.0, x, _hover_input(params), p)
    return x, xdot, p


def test_white_noise_density_gives_per_sample_std_n_over_sqrt_dt():
    """White noise of density N sampled every dt has per-sample std N / sqrt(dt), zero mean and
    no correlation between consecutive samples (Kalibr's discrete noise model)."""
    params = Params()
    x, xdot, p = _fixed_state(params)
    n = 200_000
    imu = IMUSpec(gyro_noise=0.01, accel_noise=0.038, gyro_bias_walk=0.0, accel_bias_walk=0.0)
    out = _imu_run(imu, x, xdot, p, n)
    truth = np.concatenate([x[11:14], _ref_specific_force(x, xdot, params.g)])
    err = out - truth
    sigma = np.array([0.01] * 3 + [0.038] * 3) / math.sqrt(DT)
    rms = np.sqrt(np.mean(err**2, axis=0))
    assert np.all(np.abs(rms / sigma - 1.0) < 0.03), f"per-sample std {rms} vs expected {sigma}"
    assert np.all(np.abs(err.mean(axis=0)) < 5.0 * sigma / math.sqrt(n)), err.mean(axis=0)
    lag1 = np.sum(err[1:] * err[:-1], axis=0) / np.sum(err**2, axis=0)
    assert np.all(np.abs(lag1) < 0.015), f"lag-1 autocorrelation {lag1}"


def test_bias_random_walk_has_independent_increments_of_std_nb_sqrt_dt():
    """A bias random walk of density N_b moves by N_b sqrt(dt) (std) per sample, and its
    increments are independent: 100 of them add up to std N_b sqrt(100 dt)."""
    params = Params()
    x, xdot, p = _fixed_state(params)
    n = 200_000
    nbg, nba = 1e-3, 3e-3
    imu = IMUSpec(gyro_noise=0.0, accel_noise=0.0, gyro_bias_walk=nbg, accel_bias_walk=nba)
    out = _imu_run(imu, x, xdot, p, n)
    nb = np.array([nbg] * 3 + [nba] * 3)
    inc = np.diff(out, axis=0)
    rms = np.sqrt(np.mean(inc**2, axis=0))
    expected = nb * math.sqrt(DT)
    assert np.all(np.abs(rms / expected - 1.0) < 0.03), f"increment std {rms} vs {expected}"
    blocks = inc[: (inc.shape[0] // 100) * 100].reshape(-1, 100, 6).sum(axis=1)
    for name, cols, density in (("gyro", slice(0, 3), nbg), ("accel", slice(3, 6), nba)):
        rms_b = math.sqrt(np.mean(blocks[:, cols] ** 2))
        exp_b = density * math.sqrt(100 * DT)
        assert abs(rms_b / exp_b - 1.0) < 0.05, f"{name} 100-step std {rms_b} vs {exp_b}"


def test_imu_noise_is_reproducible_by_seed():
    """The same IMU seed replays the same noise exactly; another seed gives another sequence."""
    params = Params()
    x, xdot, p = _fixed_state(params)
    a = _imu_run(IMUSpec(seed=11), x, xdot, p, 2000)
    b = _imu_run(IMUSpec(seed=11), x, xdot, p, 2000)
    c = _imu_run(IMUSpec(seed=12), x, xdot, p, 2000)
    np.testing.assert_array_equal(a, b)
    assert np.mean(a != c) > 0.99, "different seeds gave (nearly) the same readings"


# ----------------------------------------------------------------------------- 3. latency
def test_position_fix_arrives_exactly_latency_steps_after_its_sample():
    """A 100 Hz fix with 20 ms latency at dt = 1 ms is taken at k = 0, 10, 20, ... and delivered
    at k = 20, 30, ..., carrying the state as it was at the sample step."""
    params = Params()
    p = params_array(params)
    spec = SensorsSpec(
        position=PositionSpec(
            rate=100.0, latency=0.02, position_noise=0.0, velocity_noise=0.0, attitude_noise=0.0
        )
    )
    sp, ss = sensor_arrays(spec, dt=DT)
    meas = np.zeros(MEAS.size)
    flag = MEAS.fields["pos_new"].offset
    base = _random_state(np.random.default_rng(3))

    def state(k: int) -> np.ndarray:
        x = base.copy()
        x[0:3] += np.array([0.01, -0.02, 0.005]) * k
        x[3:6] += np.array([1e-3, -2e-3, 3e-3]) * k
        x[8:11] += np.array([0.03, 0.01, -0.02]) * k
        return x

    xdot = np.zeros(16)
    delivered = []
    for k in range(201):
        sense(sp, ss, meas, k, state(k), xdot, p)
        due = k >= 20 and (k - 20) % 10 == 0
        assert meas[flag] == (1.0 if due else 0.0), f"pos_new = {meas[flag]} at step {k}"
        if due:
            delivered.append(k)
            src = state(k - 20)
            _close(meas[MEAS["pos"]], src[0:3], what=f"pos at step {k}")
            _close(meas[MEAS["vel"]], src[8:11], what=f"vel at step {k}")
            _close(meas[MEAS["att"]], src[3:6], what=f"att at step {k}")
    assert delivered == list(range(20, 201, 10))


# ----------------------------------------------------------------------------- 4. rotor lag
def _omega(thrust: np.ndarray, k_f: float) -> np.ndarray:
    return np.sqrt(np.asarray(thrust) / k_f)


def _run_actuator(spec: ActuatorsSpec, commands: np.ndarray):
    """Delivered thrusts (n, 4) and returned rotor momenta (n,) for a command sequence (n, 4)."""
    params = Params()
    p = params_array(params)
    a, s = actuator_arrays(spec, p, DT)
    out = np.empty_like(commands, dtype=float)
    mom = np.empty(commands.shape[0])
    for j, c in enumerate(commands):
        thrusts = np.array(c, dtype=float)
        mom[j] = actuate(a, s, p, DT, thrusts)
        out[j] = thrusts
    return out, mom


def test_rotor_speed_lag_matches_the_first_order_closed_form():
    """A held command drives the rotor speed as Omega_n = Omega_c + (Omega_0 - Omega_c)
    exp(-n dt / tau): a step from hover to 1.5x hover thrust on all rotors; the thrust is
    k_f Omega^2 and the net rotor momentum I_r sum s_i Omega_i vanishes for equal speeds."""
    params = Params()
    k_f, tau = params.b, 0.03
    hover = (params.m + params.m_L) * params.g / 4.0
    n = 300
    cmd = np.full((n + 1, 4), 1.5 * hover)
    cmd[0] = hover
    out, mom = _run_actuator(ActuatorsSpec(tau_motor=tau), cmd)
    _close(out[0], np.full(4, hover), rtol=1e-12, what="first call sets the speed")
    w0, wc = _omega(hover, k_f), _omega(1.5 * hover, k_f)
    steps = np.arange(1, n + 1)
    w = wc + (w0 - wc) * np.exp(-steps * DT / tau)
    expected = k_f * w[:, None] ** 2 * np.ones(4)
    _close(out[1:], expected, rtol=1e-12, atol=0, what="lagged thrust after the step")
    np.testing.assert_allclose(mom, 0.0, atol=1e-12 * params.I_r * wc)


def test_rotor_lag_per_rotor_and_net_momentum_with_spin_senses():
    """Each rotor lags its own command independently, and the returned net momentum is
    I_r sum s_i Omega_i with spin senses s = (-1, 1, -1, 1)."""
    params = Params()
    k_f, tau = params.b, 0.03
    hover = (params.m + params.m_L) * params.g / 4.0
    c0 = hover * np.array([0.9, 1.1, 1.0, 1.2])
    c1 = hover * np.array([1.4, 0.7, 1.3, 0.8])
    n = 150
    cmd = np.vstack([c0, np.tile(c1, (n, 1))])
    out, mom = _run_actuator(ActuatorsSpec(tau_motor=tau), cmd)
    w0, wc = _omega(c0, k_f), _omega(c1, k_f)
    steps = np.arange(0, n + 1)[:, None]
    w = wc + (w0 - wc) * np.exp(-steps * DT / tau)
    _close(out, k_f * w**2, rtol=1e-12, atol=0, what="per-rotor lagged thrust")
    _close(mom, params.I_r * (w @ SPIN), rtol=1e-12, atol=1e-15, what="net rotor momentum")


def test_zero_time_constant_delivers_the_command():
    """With tau_motor = 0 the rotors follow the command at once: delivered thrust = command."""
    params = Params()
    rng = np.random.default_rng(5)
    cmd = rng.uniform(0.5, 0.9 * params.thrust_max, (100, 4))
    out, _ = _run_actuator(ActuatorsSpec(tau_motor=0.0), cmd)
    _close(out, cmd, rtol=1e-12, atol=0, what="tau_motor = 0")


def test_slew_limit_bounds_the_speed_change_per_step():
    """With slew_max = 100 rad/s^2 the rotor speed never changes by more than 100 dt per step
    (the limit binds on a hover -> 1.5x hover step and back), and the speed still settles on
    the command."""
    params = Params()
    k_f = params.b
    hover = (params.m + params.m_L) * params.g / 4.0
    up, down = 3000, 3000
    cmd = np.vstack([np.full((1, 4), hover), np.full((up, 4), 1.5 * hover), np.full((down, 4), hover)])
    out, _ = _run_actuator(ActuatorsSpec(tau_motor=0.03, slew_max=100.0), cmd)
    w = _omega(out, k_f)
    dw = np.diff(w, axis=0)
    limit = 100.0 * DT
    assert np.max(np.abs(dw)) <= limit * (1.0 + 1e-9), f"largest speed step {np.max(np.abs(dw))}"
    assert np.max(dw) > 0.99 * limit and np.min(dw) < -0.99 * limit, "slew limit never bound"
    _close(out[up], np.full(4, 1.5 * hover), rtol=1e-9, what="settled after the step up")
    _close(out[-1], np.full(4, hover), rtol=1e-9, what="settled after the step down")


def test_command_latency_reaches_the_rotors_exactly_later():
    """With a 5 ms command latency at dt = 1 ms (tau_motor = 0) the rotors deliver, at each
    call, the command given exactly 5 calls earlier."""
    params = Params()
    rng = np.random.default_rng(9)
    n = 60
    cmd = rng.uniform(1.0, 0.9 * params.thrust_max, (n, 4))
    cmd[:20] = cmd[0]
    out, _ = _run_actuator(ActuatorsSpec(tau_motor=0.0, latency=0.005), cmd)
    _close(out[5:], cmd[:-5], rtol=1e-12, atol=0, what="5-call command latency")
    # a single change at call 20 shows up at call 25, not before
    assert not np.allclose(cmd[20], cmd[19])
    _close(out[5:25], np.tile(cmd[0], (20, 1)), rtol=1e-12, atol=0, what="before the change")
    _close(out[25], cmd[20], rtol=1e-12, atol=0, what="the change arrives")
