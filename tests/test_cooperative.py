"""Several vehicles carrying one point payload (plant.cooperative): the model against today's
coupled plant (n = 1), the symmetric hover's closed form, and the conservation laws."""

from __future__ import annotations

import math

import numpy as np
import pytest

import slung
from slung.plant import layout as ix
from slung.plant.cable import to_free
from slung.plant.cooperative import coop_deriv, coop_rk4, payload_slot
from slung.plant.coupled import deriv_h, load_force_into, rotation_entries
from slung.plant.model import params_array
from slung.plant.rotors import net_rotor_momentum

G = 9.81


def _vehicle(**over) -> np.ndarray:
    """A vehicle's parameter array with its cable's length and hook, the load detached."""
    p = params_array(slung.Params(**{"I_r": 0.0, "k_t": 0.0, "k_r": 0.0, **over}))
    p[ix.P_LOAD] = 0.0
    return p


def _scratch(n: int) -> tuple[np.ndarray, np.ndarray]:
    return np.zeros(n), np.zeros(6 * (n * ix.NX + 6) + n * (n + 20))


@pytest.mark.parametrize("seed", range(5))
def test_one_vehicle_is_todays_coupled_plant(seed):
    """n = 1 with the cable taut: the vehicle's accelerations and the payload's equal the coupled
    model's (Kane form, physics.md B.3) to 1e-9 at random states (tilted, spinning, swinging,
    an off-axis hook, the load's drag and the rotors' gyroscopic torque on)."""
    rng = np.random.default_rng(seed)
    params = slung.Params(hook_offset=(0.03, -0.02, -0.1), load_drag=True)
    pc = params_array(params)
    x = np.zeros(ix.NX)
    x[ix.X : ix.Z + 1] = rng.normal(0, 1, 3) + np.array([0.0, 0.0, 5.0])
    x[ix.PHI : ix.PSI + 1] = rng.uniform(-0.4, 0.4, 3)
    x[ix.PHIL : ix.THETAL + 1] = rng.uniform(-0.5, 0.5, 2)
    x[ix.VX :] = rng.normal(0, 0.8, 8)
    u = np.array([30.0, 0.05, -0.03, 0.01]) + rng.normal(0, 0.02, 4)
    h = net_rotor_momentum(pc, *u)
    ref = np.zeros(ix.NX)
    deriv_h(x, u, h, pc, ref)
    F = np.zeros(3)
    load_force_into(x, u, pc, np.zeros(ix.NX), np.zeros(6), F)
    kin = np.zeros(6)
    from slung.plant.coupled import load_drag, load_kinematics

    load_kinematics(x, pc, kin)
    D = np.array(load_drag(pc, *kin[3:]))
    a_load = (D - F) / params.m_L - [0, 0, G]  # F = D_L - m_L (a_L + g e3)
    z = np.zeros(ix.NX + 6)
    to_free(x, pc, z)
    pv = pc.copy()
    pv[ix.P_LOAD] = 0.0
    out = np.zeros_like(z)
    T, w = _scratch(1)
    pp = np.array([params.m_L, 0.5 * params.rho * params.S_L, G])
    coop_deriv(z, u[None, :], np.array([h]), pv[None, :], pp, True, out, T, w)
    for name in ("VX", "VY", "VZ", "P", "Q", "R"):
        i = getattr(ix, name)
        assert out[i] == pytest.approx(ref[i], rel=1e-9, abs=1e-9), name
    ip = payload_slot(1)
    assert np.allclose(out[ip + 3 : ip + 6], a_load, rtol=1e-9, atol=1e-9)
    n = (
        z[ip : ip + 3] - (x[:3] + np.array(rotation_entries(*x[3:6])).reshape(3, 3) @ params.hook_offset)
    ) / params.L
    assert T[0] == pytest.approx(F @ n, rel=1e-9)


def _formation(n: int, m_P: float, alpha: float, L: float = 2.0):
    """n vehicles evenly around a payload at the origin, cables at alpha from the vertical, each
    vehicle tilted and torqued so that it is in equilibrium under T = m_P g / (n cos alpha)."""
    T = m_P * G / (n * math.cos(alpha))
    hook = np.array([0.0, 0.0, -0.1])
    P, U, Z = [], [], np.zeros(n * ix.NX + 6)
    for i in range(n):
        beta = 2 * math.pi * i / n
        nvec = np.array(
            [-math.sin(alpha) * math.cos(beta), -math.sin(alpha) * math.sin(beta), -math.cos(alpha)]
        )
        p = _vehicle(L=L, hook_offset=tuple(hook))
        f = p[ix.P_M] * G * np.array([0, 0, 1.0]) - T * nvec  # u R e3 = m g e3 - T n
        b3 = f / np.linalg.norm(f)
        phi, theta = math.asin(-b3[1]), math.atan2(b3[0], b3[2])
        R = np.array(rotation_entries(phi, theta, 0.0)).reshape(3, 3)
        torque = -np.cross(hook, R.T @ (T * nvec))  # cancels the cable's moment about the CG
        xi = -L * nvec - R @ hook
        Z[i * ix.NX : i * ix.NX + 3] = xi
        Z[i * ix.NX + ix.PHI], Z[i * ix.NX + ix.THETA] = phi, theta
        P.append(p)
        U.append([np.linalg.norm(f), *torque])
    return Z, np.array(U), np.array(P), T


@pytest.mark.parametrize(("n", "alpha"), [(3, 0.5), (4, 0.3), (6, 0.7)])
def test_a_symmetric_hover_holds_with_the_closed_form_tension(n, alpha):
    """Vehicles evenly around the payload, cables at alpha from the vertical, each tilted to
    balance its cable: every tension is m_P g / (n cos alpha) to 1e-9 and nothing accelerates."""
    Z, U, P, T_exact = _formation(n, 1.5, alpha)
    out = np.zeros_like(Z)
    T, w = _scratch(n)
    coop_deriv(Z, U, np.zeros(n), P, np.array([1.5, 0.0, G]), False, out, T, w)
    assert np.allclose(T, T_exact, rtol=1e-9, atol=0)
    for i in range(n):
        assert np.allclose(out[i * ix.NX + ix.VX : i * ix.NX + ix.R + 1], 0.0, atol=1e-9)
    assert np.allclose(out[payload_slot(n) + 3 :], 0.0, atol=1e-9)


def _energy(Z, P, m_P, g=G):
    n = P.shape[0]
    e = 0.0
    for i in range(n):
        x, p = Z[i * ix.NX : (i + 1) * ix.NX], P[i]
        v, wb = x[ix.VX : ix.VZ + 1], x[ix.P : ix.R + 1]
        inertia = np.array([p[ix.P_IXX], p[ix.P_IYY], p[ix.P_IZZ]])
        e += 0.5 * p[ix.P_M] * v @ v + 0.5 * np.sum(inertia * wb * wb) + p[ix.P_M] * g * x[ix.Z]
    ip = payload_slot(n)
    vp = Z[ip + 3 : ip + 6]
    return e + 0.5 * m_P * vp @ vp + m_P * g * Z[ip + 2]


def _spinning(g: float):
    """Three vehicles and the payload spinning rigidly about the vertical through the payload."""
    n, m_P, spin = 3, 1.5, 1.2
    Z, _, P, _ = _formation(n, m_P, 0.5)
    P[:, ix.P_G] = g
    for i in range(n):  # v = spin e3 x r, body rates the same spin
        x = Z[i * ix.NX : (i + 1) * ix.NX]
        x[ix.VX : ix.VY + 1] = spin * np.array([-x[ix.Y], x[ix.X]])
        R = np.array(rotation_entries(x[ix.PHI], x[ix.THETA], x[ix.PSI])).reshape(3, 3)
        x[ix.P : ix.R + 1] = R.T @ [0.0, 0.0, spin]
    return Z, P, np.array([m_P, 0.0, g])


def _momentum(Z, P, m_P):
    n = P.shape[0]
    return sum(P[i, ix.P_M] * Z[i * ix.NX + ix.VX : i * ix.NX + ix.VZ + 1] for i in range(n)) + m_P * Z[-3:]


def test_a_spinning_formation_conserves_energy_and_keeps_its_cables():
    """Zero gravity, thrusts and drag off, the formation spinning: over 10 s at 1 ms the total
    energy is conserved to 1e-6 relative, the linear momentum to 1e-9, and every cable stays
    taut (the spin pulls it) at its length (1e-9)."""
    Z, P, pp = _spinning(0.0)
    n = P.shape[0]
    e0, p0 = _energy(Z, P, pp[0], 0.0), _momentum(Z, P, pp[0])
    T, w = _scratch(n)
    coop_rk4(Z, np.zeros((n, 4)), np.zeros(n), P, pp, True, 1e-3, 10_000, T, w)
    assert abs(_energy(Z, P, pp[0], 0.0) - e0) <= 1e-6 * abs(e0)
    assert np.allclose(_momentum(Z, P, pp[0]), p0, rtol=0, atol=1e-9)
    assert np.all(T > 0.0)
    ip = payload_slot(n)
    for i in range(n):
        x = Z[i * ix.NX : (i + 1) * ix.NX]
        R = np.array(rotation_entries(x[ix.PHI], x[ix.THETA], x[ix.PSI])).reshape(3, 3)
        hook = x[:3] + R @ P[i, ix.P_HX : ix.P_HZ + 1]
        assert abs(np.linalg.norm(Z[ip : ip + 3] - hook) - 2.0) < 1e-9


def test_a_falling_formation_gains_exactly_the_weights_impulse():
    """The same in gravity: over 2 s the linear momentum changes by exactly -(sum m) g t e3 (the
    cables' forces cancel in pairs), to 1e-9."""
    Z, P, pp = _spinning(G)
    n = P.shape[0]
    p0 = _momentum(Z, P, pp[0])
    T, w = _scratch(n)
    coop_rk4(Z, np.zeros((n, 4)), np.zeros(n), P, pp, True, 1e-3, 2000, T, w)
    masses = P[:, ix.P_M].sum() + pp[0]
    assert np.allclose(_momentum(Z, P, pp[0]) - p0, [0.0, 0.0, -masses * G * 2.0], rtol=0, atol=1e-9)


def test_a_cable_that_would_push_goes_slack_and_the_rest_carry_on():
    """One-sided cables: two vehicles in a symmetric hover, the second diving toward the payload
    (no thrust). Bilateral, its cable would push (a negative tension); one-sided, it carries
    nothing, and every acceleration equals that of the same bodies with its cable made slack
    (longer than the distance) to 1e-12, while the first cable still carries."""
    Z, U, P, _ = _formation(2, 1.5, 0.4)
    U[1] = 0.0
    pp = np.array([1.5, 0.0, G])
    T, w = _scratch(2)
    out_b, out_1, out_s = np.zeros_like(Z), np.zeros_like(Z), np.zeros_like(Z)
    coop_deriv(Z, U, np.zeros(2), P, pp, True, out_b, T, w)
    assert T[1] < -1.0  # the rod would push
    coop_deriv(Z, U, np.zeros(2), P, pp, False, out_1, T, w)
    assert T[1] == 0.0 and T[0] > 0.0
    slack = P.copy()
    slack[1, ix.P_L] = 3.0
    T2, w2 = _scratch(2)
    coop_deriv(Z, U, np.zeros(2), slack, pp, False, out_s, T2, w2)
    assert np.allclose(out_1, out_s, rtol=0, atol=1e-12) and T2[0] == pytest.approx(T[0], rel=1e-12)
