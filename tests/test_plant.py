"""The coupled plant against reference vectors and the invariants of physics.md B.4."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.signal import find_peaks

from conftest import no_drag, random_state
from slung import Params
from slung.plant import (
    STATE_NAMES,
    dynamics,
    energy,
    hover_input,
    load_force,
    load_position,
    load_velocity,
    params_array,
    rotation,
    rotor_momentum,
    unmix,
)
from slung.simulation.loop import integrate_open_loop


def _params_of(case: dict) -> Params:
    pr = dict(case["params"])
    pr["hook_offset"] = tuple(pr["hook_offset"])
    return Params(**pr)


def test_reproduces_reference_vectors(plant_vectors):
    assert plant_vectors["state_names"] == list(STATE_NAMES)
    assert len(plant_vectors["cases"]) == 60
    for i, case in enumerate(plant_vectors["cases"]):
        xdot = dynamics(0.0, np.array(case["x"]), np.array(case["u"]), _params_of(case))
        ref = np.array(case["xdot"])
        assert np.max(np.abs(xdot - ref)) <= 1e-9 * np.max(np.abs(ref)), f"case {i}"


def test_energy_conserved_without_drag_or_inputs():
    rng = np.random.default_rng(1)
    params = no_drag()
    x0 = random_state(rng)
    traj = integrate_open_loop(x0, np.zeros(4), params_array(params), 1e-3, 10_000)
    e = np.array([energy(x, params) for x in traj[::100]])
    assert np.max(np.abs(e - e[0])) / abs(e[0]) < 1e-6
    assert np.ptp(traj[:, 6]) > 0.1  # the load really swung


@pytest.mark.parametrize("seed", range(5))
def test_energy_balance_at_random_states(seed):
    """dE/dt = u (R e3).v + tau.w - k_t |v|^2 - k_r |w|^2 + D_L.v_L; the gyro term does no work."""
    rng = np.random.default_rng(seed)
    params = Params(hook_offset=tuple(rng.uniform(-0.2, 0.2, 3)), I_r=3.36e-3)
    x = random_state(rng)
    u = np.array([rng.uniform(20, 40), *rng.uniform(-1, 1, 3)])
    xdot = dynamics(0.0, x, u, params)
    h = 1e-5
    de_dt = (energy(x + h * xdot, params) - energy(x - h * xdot, params)) / (2 * h)
    v, w = x[8:11], x[11:14]
    rot = rotation(*x[3:6])
    v_L = load_velocity(x, params)
    drag = -0.5 * params.rho * params.S_L * np.linalg.norm(v_L) * v_L
    power = u[0] * rot[:, 2] @ v + u[1:] @ w - params.k_t * v @ v - params.k_r * w @ w + drag @ v_L
    assert de_dt == pytest.approx(power, rel=1e-6, abs=1e-6)


@pytest.mark.parametrize("hook", [(0.0, 0.0, -0.1), (0.0, 0.0, 0.0), (0.05, -0.08, -0.12)])
def test_hover_is_equilibrium(hook):
    params = Params(hook_offset=hook)
    rng = np.random.default_rng(3)
    for _ in range(5):
        x = np.zeros(16)
        x[0:3] = rng.uniform(-10, 10, 3) + np.array([0, 0, 20])
        x[5] = rng.uniform(-math.pi, math.pi)
        xdot = dynamics(0.0, x, hover_input(params), params)
        assert np.max(np.abs(xdot)) < 1e-12


def test_weight_of_vehicle_alone_sinks_at_load_share():
    """Thrust m g alone: the whole system accelerates down at m_L g / (m + m_L) (B.4 item 2)."""
    params = Params(hook_offset=(0.0, 0.0, 0.0))
    x = np.zeros(16)
    x[2] = 10.0
    xdot = dynamics(0.0, x, np.array([params.m * params.g, 0, 0, 0]), params)
    assert xdot[10] == pytest.approx(-params.m_L * params.g / (params.m + params.m_L), rel=1e-12)


def _period(t: np.ndarray, signal: np.ndarray) -> float:
    peaks, _ = find_peaks(signal)
    return float(np.mean(np.diff(t[peaks])))


def test_pendulum_period_with_vehicle_held():
    big = 1e9
    params = no_drag(m=big, Ixx=big, Iyy=big, Izz=big, thrust_max=10 * big)
    x0 = np.zeros(16)
    x0[2] = 10.0
    x0[6] = 0.01
    dt = 1e-3
    traj = integrate_open_loop(x0, hover_input(params), params_array(params), dt, 12_000)
    t = np.arange(traj.shape[0]) * dt
    assert _period(t, traj[:, 6]) == pytest.approx(2 * math.pi * math.sqrt(params.L / params.g), rel=5e-3)


def test_pendulum_period_with_vehicle_free():
    params = no_drag(hook_offset=(0.0, 0.0, 0.0))
    x0 = np.zeros(16)
    x0[2] = 10.0
    x0[7] = 0.01
    dt = 1e-3
    traj = integrate_open_loop(x0, hover_input(params), params_array(params), dt, 12_000)
    t = np.arange(traj.shape[0]) * dt
    m, m_L = params.m, params.m_L
    expected = 2 * math.pi * math.sqrt(params.L * m / (params.g * (m + m_L)))
    assert _period(t, traj[:, 7]) == pytest.approx(expected, rel=1e-2)


def _momenta(x: np.ndarray, params: Params) -> tuple[np.ndarray, np.ndarray]:
    m, m_L = params.m, params.m_L
    r_L, v_L = load_position(x, params), load_velocity(x, params)
    xi, v = x[0:3], x[8:11]
    r_c = (m * xi + m_L * r_L) / (m + m_L)
    v_c = (m * v + m_L * v_L) / (m + m_L)
    inertia = np.array([params.Ixx, params.Iyy, params.Izz])
    ang = m * np.cross(xi - r_c, v) + rotation(*x[3:6]) @ (inertia * x[11:14])
    ang += m_L * np.cross(r_L - r_c, v_L)
    return v_c, ang


def test_momentum_conserved_in_zero_gravity():
    params = no_drag(g=0.0, hook_offset=(0.04, -0.03, -0.1))
    rng = np.random.default_rng(7)
    x0 = random_state(rng)
    traj = integrate_open_loop(x0, np.zeros(4), params_array(params), 1e-3, 5_000)
    v0, h0 = _momenta(traj[0], params)
    for x in traj[::500]:
        v, h = _momenta(x, params)
        assert np.allclose(v, v0, atol=1e-9)
        assert np.allclose(h, h0, atol=1e-8)
    assert np.ptp(traj[:, 11]) > 1e-3  # the body really tumbled


def _thesis_vehicle_eqs(x: np.ndarray, u: np.ndarray, prm: Params) -> np.ndarray:
    """Thesis eqs 3.12-3.23 verbatim, with Omega := O2 + O4 - O1 - O3 (physics.md U5)."""
    phi, theta, psi = x[3:6]
    p, q, r = x[11:14]
    # rotor speeds from the thrusts the inputs imply (negative: spinning backwards)
    thrusts = unmix(np.array([u[0], u[1], u[2], u[3]]), prm.l, prm.d, thrust_min=-np.inf)
    Omega = rotor_momentum(thrusts, prm.b, 1.0)
    s, c, tn = math.sin, math.cos, math.tan
    out = np.zeros(16)
    out[0:3] = x[8:11]
    out[3] = p + q * s(phi) * tn(theta) + r * c(phi) * tn(theta)  # eq. 3.12
    out[4] = q * c(phi) - r * s(phi)  # eq. 3.13
    out[5] = (q * s(phi) + r * c(phi)) / c(theta)  # eq. 3.14
    out[11] = (-q * r * (prm.Izz - prm.Iyy) - prm.k_r * p - prm.I_r * q * Omega + u[1]) / prm.Ixx
    out[12] = (-p * r * (prm.Ixx - prm.Izz) - prm.k_r * q + prm.I_r * p * Omega + u[2]) / prm.Iyy
    out[13] = (-p * q * (prm.Iyy - prm.Ixx) - prm.k_r * r + u[3]) / prm.Izz
    ct = c(phi) * s(theta) * c(psi) + s(phi) * s(psi)
    out[8] = (ct * u[0] - prm.k_t * x[8]) / prm.m  # eq. 3.21
    out[9] = ((c(phi) * s(theta) * s(psi) - s(phi) * c(psi)) * u[0] - prm.k_t * x[9]) / prm.m
    out[10] = (c(phi) * c(theta) * u[0] - prm.k_t * x[10] - prm.m * prm.g) / prm.m  # eq. 3.23
    return out


@pytest.mark.parametrize("seed", range(4))
def test_without_load_reduces_to_thesis_equations(seed):
    rng = np.random.default_rng(seed)
    x = random_state(rng)
    u = np.array([29.0, *rng.uniform(-0.5, 0.5, 3)])
    detached = Params(load_attached=False)
    expected = _thesis_vehicle_eqs(x, u, detached)
    got = dynamics(0.0, x, u, detached)
    vehicle = np.r_[0:6, 8:14]
    assert np.allclose(got[vehicle], expected[vehicle], rtol=1e-12, atol=1e-12)
    assert np.all(got[6:8] == 0.0) and np.all(got[14:] == 0.0)  # a detached load is frozen
    # a vanishing load (m_L -> 0, no drag) converges to the same vehicle equations
    tiny = Params(m_L=1e-9, S_L=0.0)
    got_tiny = dynamics(0.0, x, u, tiny)
    assert np.allclose(got_tiny[vehicle], expected[vehicle], rtol=1e-7, atol=1e-7)


def test_gyroscopic_torque_sign_and_absence():
    """h = I_r sum s_i Omega_i gives body torque (-h q, h p, 0) (U5); nothing when I_r = 0."""
    x = np.zeros(16)
    x[2] = 10.0
    x[11], x[12] = 0.3, -0.2
    u = np.array([30.0, 0.0, 0.0, 0.05])  # more thrust on rotors 1 and 3 (spin -z)
    base = Params(load_attached=False, k_r=0.0, I_r=0.0)
    gyro = base.replace(I_r=3.36e-3)
    thrusts = unmix(u, base.l, base.d)
    h = float(rotor_momentum(thrusts, base.b, gyro.I_r))
    assert h < 0.0
    d0 = dynamics(0.0, x, u, base)
    d1 = dynamics(0.0, x, u, gyro)
    assert (d1[11] - d0[11]) * base.Ixx == pytest.approx(-h * x[12], rel=1e-10)
    assert (d1[12] - d0[12]) * base.Iyy == pytest.approx(h * x[11], rel=1e-10)
    assert d1[13] == pytest.approx(d0[13], abs=1e-15)


def test_rk4_agrees_with_solve_ivp():
    params = Params(I_r=3.36e-3)
    rng = np.random.default_rng(11)
    x0 = np.zeros(16)
    x0[2] = 10.0
    x0[6:8] = [0.3, -0.2]
    x0[11:14] = rng.uniform(-0.2, 0.2, 3)
    u = hover_input(params) + np.array([1.0, 0.02, -0.01, 0.005])
    p = params_array(params)
    dt = 1e-3
    traj = integrate_open_loop(x0, u, p, dt, 5_000)
    sol = solve_ivp(
        lambda t, x: dynamics(t, x, u, p), (0.0, 5.0), x0, method="DOP853", rtol=1e-10, atol=1e-12
    )
    assert np.max(np.abs(traj[-1] - sol.y[:, -1])) < 1e-6


def test_load_force_is_cable_tension():
    """At hover the load pulls the hook down with its weight; in general along the cable."""
    params = Params()
    x = np.zeros(16)
    x[2] = 10.0
    f = load_force(x, hover_input(params), params)
    assert np.allclose(f, [0, 0, -params.m_L * params.g], atol=1e-12)
    rng = np.random.default_rng(5)
    for _ in range(5):
        x = random_state(rng)
        f = load_force(x, np.array([30.0, 0.1, -0.1, 0.0]), params)
        hook = x[0:3] + rotation(*x[3:6]) @ np.array(params.hook_offset)
        cable = load_position(x, params) - hook
        assert np.linalg.norm(np.cross(f, cable)) < 1e-9 * np.linalg.norm(f) * params.L
        assert f @ cable > 0.0  # the taut cable pulls the hook toward the load
