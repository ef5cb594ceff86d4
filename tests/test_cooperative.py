"""Several vehicles and several cables carrying one payload (plant.cooperative): the model against
today's coupled plant (n = 1), the closed forms of symmetric hovers (point payload, plate, sling),
the conservation laws, the snap's impulse, and an independent implementation written for the test
(tests/coop_reference.py)."""

from __future__ import annotations

import math

import numpy as np
import pytest

import slung
from slung.plant import layout as ix
from slung.plant.cable import to_free
from slung.plant.cooperative import (
    C_ATT,
    C_L,
    C_ON,
    C_VEH,
    NC,
    NPAY,
    NPP,
    PP_DRAG,
    PP_G,
    PP_J,
    PP_KW,
    PP_M,
    PP_WIND,
    S_Q,
    S_V,
    S_W,
    attachment_kinematics,
    coop_deriv,
    coop_energy,
    coop_rk4,
    coop_snap,
    payload_rotation,
    payload_slot,
    scratch_size,
)
from slung.plant.coupled import deriv_h, load_drag, load_force_into, load_kinematics, rotation_entries
from slung.plant.model import params_array
from slung.plant.rotors import net_rotor_momentum

G = 9.81


def _vehicle(**over) -> np.ndarray:
    """A vehicle's parameter array (no drag, no rotor inertia), the load detached."""
    p = params_array(slung.Params(**{"I_r": 0.0, "k_t": 0.0, "k_r": 0.0, **over}))
    p[ix.P_LOAD] = 0.0
    return p


def _scratch(n: int, m: int | None = None) -> tuple[np.ndarray, np.ndarray]:
    m = n if m is None else m
    return np.zeros(m), np.zeros(scratch_size(n, m))


def _pp(m_P: float, drag: float = 0.0, g: float = G, J=(1.0, 1.0, 1.0), k_W: float = 0.0, wind=(0, 0, 0)):
    pp = np.zeros(NPP)
    pp[PP_M], pp[PP_DRAG], pp[PP_G], pp[PP_KW] = m_P, drag, g, k_W
    pp[PP_J : PP_J + 3] = J
    pp[PP_WIND : PP_WIND + 3] = wind
    return pp


def _cables(rows) -> np.ndarray:
    """Cable rows (vehicle, L, attachment point), attached."""
    C = np.zeros((len(rows), NC))
    for k, (v, L, s) in enumerate(rows):
        C[k, C_VEH], C[k, C_L], C[k, C_ATT : C_ATT + 3], C[k, C_ON] = v, L, s, 1.0
    return C


def _state(n: int) -> np.ndarray:
    Z = np.zeros(n * ix.NX + NPAY)
    Z[payload_slot(n) + S_Q] = 1.0
    return Z


def _R(x: np.ndarray) -> np.ndarray:
    return np.array(rotation_entries(x[ix.PHI], x[ix.THETA], x[ix.PSI])).reshape(3, 3)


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
    load_kinematics(x, pc, kin)
    D = np.array(load_drag(pc, *kin[3:]))
    a_load = (D - F) / params.m_L - [0, 0, G]  # F = D_L - m_L (a_L + g e3)
    z = np.zeros(ix.NX + 6)
    to_free(x, pc, z)
    Z = _state(1)
    Z[: ix.NX] = z[: ix.NX]
    Z[ix.PHIL : ix.THETAL + 1] = 0.0
    Z[ix.DPHIL : ix.NX] = 0.0
    ip = payload_slot(1)
    Z[ip : ip + 6] = z[ix.NX :]
    pv = pc.copy()
    pv[ix.P_LOAD] = 0.0
    out = np.zeros_like(Z)
    T, w = _scratch(1)
    pp = _pp(params.m_L, 0.5 * params.rho * params.S_L)
    coop_deriv(
        Z, u[None, :], np.array([h]), pv[None, :], _cables([(0, params.L, (0, 0, 0))]), pp, True, out, T, w
    )
    for name in ("VX", "VY", "VZ", "P", "Q", "R"):
        i = getattr(ix, name)
        assert out[i] == pytest.approx(ref[i], rel=1e-9, abs=1e-9), name
    assert np.allclose(out[ip + 3 : ip + 6], a_load, rtol=1e-9, atol=1e-9)
    n = (Z[ip : ip + 3] - (x[:3] + _R(x) @ params.hook_offset)) / params.L
    assert T[0] == pytest.approx(F @ n, rel=1e-9)


def _balance(Z, P, U, i, force_world, hook):
    """Tilt vehicle i and set its inputs so that it is in equilibrium under a cable pull
    ``force_world`` at its hook (its position given, its yaw 0)."""
    p = P[i]
    f = p[ix.P_M] * G * np.array([0, 0, 1.0]) - force_world  # u R e3 = m g e3 - F
    b3 = f / np.linalg.norm(f)
    phi, theta = math.asin(-b3[1]), math.atan2(b3[0], b3[2])
    x = Z[i * ix.NX : (i + 1) * ix.NX]
    x[ix.PHI], x[ix.THETA] = phi, theta
    torque = -np.cross(hook, _R(x).T @ force_world)  # cancels the cable's moment about the CG
    U[i] = [np.linalg.norm(f), *torque]


def _formation(n: int, m_P: float, alpha: float, L: float = 2.0, attach_radius: float = 0.0):
    """n vehicles evenly around a payload at the origin (their cables' attachment points on a
    circle of ``attach_radius``), cables at alpha from the vertical, each vehicle tilted and
    torqued so that it is in equilibrium under T = m_P g / (n cos alpha)."""
    T = m_P * G / (n * math.cos(alpha))
    hook = np.array([0.0, 0.0, -0.1])
    P = np.array([_vehicle(hook_offset=tuple(hook)) for _ in range(n)])
    Z, U, rows = _state(n), np.zeros((n, 4)), []
    for i in range(n):
        beta = 2 * math.pi * i / n
        out = np.array([math.cos(beta), math.sin(beta), 0.0])
        nvec = -math.sin(alpha) * out - math.cos(alpha) * np.array([0, 0, 1.0])
        s = attach_radius * out
        rows.append((i, L, tuple(s)))
        x = Z[i * ix.NX : (i + 1) * ix.NX]
        _balance(Z, P, U, i, T * nvec, hook)
        x[:3] = s - L * nvec - _R(x) @ hook
    return Z, U, P, _cables(rows), T


@pytest.mark.parametrize(
    ("n", "alpha", "radius"), [(3, 0.5, 0.0), (4, 0.3, 0.0), (6, 0.7, 0.0), (4, 0.4, 0.5)]
)
def test_a_symmetric_hover_holds_with_the_closed_form_tension(n, alpha, radius):
    """Vehicles evenly around the payload (a point, or a plate with the cables at its corners),
    cables at alpha from the vertical, each tilted to balance its cable: every tension is
    m_P g / (n cos alpha) to 1e-9 and nothing accelerates or turns."""
    Z, U, P, C, T_exact = _formation(n, 1.5, alpha, attach_radius=radius)
    out = np.zeros_like(Z)
    T, w = _scratch(n)
    coop_deriv(Z, U, np.zeros(n), P, C, _pp(1.5, J=(0.2, 0.2, 0.3)), False, out, T, w)
    assert np.allclose(T, T_exact, rtol=1e-9, atol=0)
    for i in range(n):
        assert np.allclose(out[i * ix.NX + ix.VX : i * ix.NX + ix.R + 1], 0.0, atol=1e-9)
    assert np.allclose(out[payload_slot(n) + S_V :], 0.0, atol=1e-9)


def test_a_sling_hover_holds_with_the_closed_form_tension():
    """One vehicle, a 1 m beam on a two-leg sling of 1.2 m legs from its hook to the beam's
    ends: each leg carries m_P g / (2 cos beta), beta the legs' half-angle, and nothing moves."""
    m_P, L, half = 1.0, 1.2, 0.5
    beta = math.asin(half / L)
    P = np.array([_vehicle()])
    C = _cables([(0, L, (-half, 0.0, 0.0)), (0, L, (half, 0.0, 0.0))])
    Z, U = _state(1), np.zeros((1, 4))
    hook = P[0, ix.P_HX : ix.P_HZ + 1]
    Z[:3] = np.array([0.0, 0.0, L * math.cos(beta)]) - hook
    U[0, 0] = (P[0, ix.P_M] + m_P) * G
    out = np.zeros_like(Z)
    T, w = _scratch(1, 2)
    coop_deriv(Z, U, np.zeros(1), P, C, _pp(m_P, J=(0.01, 1 / 12, 1 / 12)), False, out, T, w)
    assert np.allclose(T, m_P * G / (2 * math.cos(beta)), rtol=1e-9)
    assert np.allclose(out[ix.VX : ix.R + 1], 0.0, atol=1e-9)
    assert np.allclose(out[payload_slot(1) + S_V :], 0.0, atol=1e-9)


def _spinning(g: float, radius: float = 0.0, spin: float = 1.2):
    """Three vehicles and the payload spinning rigidly about the vertical through the payload."""
    n, m_P = 3, 1.5
    Z, _, P, C, _ = _formation(n, m_P, 0.5, attach_radius=radius)
    P[:, ix.P_G] = g
    for i in range(n):  # v = spin e3 x r, body rates the same spin
        x = Z[i * ix.NX : (i + 1) * ix.NX]
        x[ix.VX : ix.VY + 1] = spin * np.array([-x[ix.Y], x[ix.X]])
        x[ix.P : ix.R + 1] = _R(x).T @ [0.0, 0.0, spin]
    Z[payload_slot(n) + S_W + 2] = spin
    return Z, P, C, _pp(m_P, g=g, J=(0.05, 0.05, 0.09))


def _momentum(Z, P, m_P):
    n = P.shape[0]
    ip = payload_slot(n)
    return (
        sum(P[i, ix.P_M] * Z[i * ix.NX + ix.VX : i * ix.NX + ix.VZ + 1] for i in range(n))
        + m_P * Z[ip + S_V : ip + S_V + 3]
    )


def _angular_momentum(Z, P, pp):
    """About the origin, world axes: every body's r x m v + R J W."""
    n = P.shape[0]
    out = np.zeros(3)
    for i in range(n):
        x, p = Z[i * ix.NX : (i + 1) * ix.NX], P[i]
        J = p[[ix.P_IXX, ix.P_IYY, ix.P_IZZ]]
        out += np.cross(x[:3], p[ix.P_M] * x[ix.VX : ix.VZ + 1]) + _R(x) @ (J * x[ix.P : ix.R + 1])
    ip = payload_slot(n)
    R = np.array(payload_rotation(Z, ip)).reshape(3, 3)
    W = Z[ip + S_W : ip + S_W + 3]
    return (
        out + np.cross(Z[ip : ip + 3], pp[PP_M] * Z[ip + S_V : ip + S_V + 3]) + R @ (pp[PP_J : PP_J + 3] * W)
    )


@pytest.mark.parametrize("radius", [0.0, 0.4])
def test_a_spinning_formation_conserves_energy_and_keeps_its_cables(radius):
    """Zero gravity, thrusts and drag off, one-sided cables, the formation spinning (about a point
    payload, or a plate with the cables at its rim): over 10 s at 1 ms the total energy is
    conserved to 1e-6 relative, the linear and angular momenta to 1e-9, and every cable stays taut
    (the spin pulls it) at its length (1e-9)."""
    Z, P, C, pp = _spinning(0.0, radius)
    n = P.shape[0]
    e0, p0, h0 = coop_energy(Z, P, pp), _momentum(Z, P, pp[PP_M]), _angular_momentum(Z, P, pp)
    T, w = _scratch(n)
    coop_rk4(Z, np.zeros((n, 4)), np.zeros(n), P, C, pp, False, 1e-3, 10_000, T, w)
    assert abs(coop_energy(Z, P, pp) - e0) <= 1e-6 * abs(e0)
    assert np.allclose(_momentum(Z, P, pp[PP_M]), p0, rtol=0, atol=1e-9)
    assert np.allclose(_angular_momentum(Z, P, pp), h0, rtol=0, atol=1e-9)
    assert np.all(T > 0.0)
    ip = payload_slot(n)
    for k in range(n):
        x = Z[k * ix.NX : (k + 1) * ix.NX]
        hook = x[:3] + _R(x) @ P[k, ix.P_HX : ix.P_HZ + 1]
        a = np.array(attachment_kinematics(Z, ip, C, k)[:3])
        assert abs(np.linalg.norm(a - hook) - 2.0) < 1e-9


def test_a_falling_formation_gains_exactly_the_weights_impulse():
    """The same plate in gravity: over 2 s the linear momentum changes by exactly -(sum m) g t e3
    (the cables' forces cancel in pairs), to 1e-9."""
    Z, P, C, pp = _spinning(G, 0.4)
    n = P.shape[0]
    p0 = _momentum(Z, P, pp[PP_M])
    T, w = _scratch(n)
    coop_rk4(Z, np.zeros((n, 4)), np.zeros(n), P, C, pp, False, 1e-3, 2000, T, w)
    masses = P[:, ix.P_M].sum() + pp[PP_M]
    assert np.allclose(_momentum(Z, P, pp[PP_M]) - p0, [0.0, 0.0, -masses * G * 2.0], rtol=0, atol=1e-9)


def _power(Z, U, P):
    """The thrusts' and torques' power [W]: u (R e3) . v + tau . w per vehicle."""
    out = 0.0
    for i in range(P.shape[0]):
        x = Z[i * ix.NX : (i + 1) * ix.NX]
        out += U[i, 0] * (_R(x)[:, 2] @ x[ix.VX : ix.VZ + 1]) + U[i, 1:] @ x[ix.P : ix.R + 1]
    return out


def test_the_energy_changes_by_exactly_the_thrusts_work():
    """Thrusts and torques on (different for each vehicle), drag off, a plate on four cables,
    gravity: over 5 s the total energy changes by the inputs' work integrated along the run (the
    power appended to the state and integrated by the same RK4), to 1e-6 relative."""
    Z, U, P, C, _ = _formation(4, 2.0, 0.4, attach_radius=0.5)
    U = U * np.array([1.02, 1.0, 1.0, 1.0]) + np.array([[0.0, 0.01, -0.02, 0.005]] * 4) * [
        [1],
        [-1],
        [0.5],
        [2],
    ]
    pp = _pp(2.0, J=(0.17, 0.17, 0.33))
    n, dt = 4, 1e-3
    T, w = _scratch(n)
    e0 = coop_energy(Z, P, pp)
    work = 0.0

    def f(z):
        out = np.zeros_like(z)
        coop_deriv(z, U, np.zeros(n), P, C, pp, False, out, T, w[6 * len(z) + n :])
        return out, _power(z, U, P)

    for _ in range(5000):
        k1, p1 = f(Z)
        k2, p2 = f(Z + 0.5 * dt * k1)
        k3, p3 = f(Z + 0.5 * dt * k2)
        k4, p4 = f(Z + dt * k3)
        Z = Z + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
        work += dt / 6 * (p1 + 2 * p2 + 2 * p3 + p4)
    change = coop_energy(Z, P, pp) - e0
    assert abs(work) > 10.0  # the inputs did real work
    assert abs(change - work) <= 1e-6 * abs(work)


def test_a_free_rigid_payload_conserves_its_angular_momentum():
    """The payload alone (its cables released), tumbling about all three axes in zero gravity:
    R J W is conserved over 10 s at 1 ms to 1e-9, and its energy to 1e-9 relative."""
    P = np.array([_vehicle(g=0.0)])
    C = _cables([(0, 2.0, (0.5, 0.0, 0.0))])
    C[0, C_ON] = 0.0
    pp = _pp(2.0, g=0.0, J=(0.1, 0.2, 0.3))
    Z = _state(1)
    Z[2] = 10.0
    ip = payload_slot(1)
    Z[ip + S_W : ip + S_W + 3] = [1.0, 2.0, 0.5]
    R0 = np.array(payload_rotation(Z, ip)).reshape(3, 3)
    h0 = R0 @ (pp[PP_J : PP_J + 3] * Z[ip + S_W : ip + S_W + 3])
    e0 = coop_energy(Z, P, pp)
    T, w = _scratch(1)
    coop_rk4(Z, np.zeros((1, 4)), np.zeros(1), P, C, pp, False, 1e-3, 10_000, T, w)
    R = np.array(payload_rotation(Z, ip)).reshape(3, 3)
    h = R @ (pp[PP_J : PP_J + 3] * Z[ip + S_W : ip + S_W + 3])
    assert np.linalg.norm(R.T @ R0 - np.eye(3)) > 0.5  # it did tumble
    assert np.allclose(h, h0, rtol=0, atol=1e-9)
    assert abs(coop_energy(Z, P, pp) - e0) <= 1e-9 * e0


def test_a_snap_stops_the_separation_and_keeps_the_momentum():
    """Two vehicles on cables to a plate; the plate falling away from them, one cable at its
    length (snapping), the other taut: the impulses leave no cable separating (n . d_dot <= 0,
    the snapping one exactly 0 with e = 0), are non-negative, and the bodies' linear momentum and
    angular momentum are unchanged (1e-12)."""
    Z, _, P, C, _ = _formation(2, 1.5, 0.3, attach_radius=0.3)
    pp = _pp(1.5, J=(0.05, 0.05, 0.09))
    n = 2
    ip = payload_slot(n)
    Z[ip + S_V : ip + S_V + 3] = [0.3, -0.2, -1.0]  # falling away from both vehicles
    Z[ip + S_W : ip + S_W + 3] = [0.4, 0.0, 0.0]
    p0 = _momentum(Z, P, pp[PP_M]) + 0.0
    h0 = _angular_momentum(Z, P, pp)
    J = np.zeros(2)
    w = np.zeros(scratch_size(n, 2) + len(Z))
    coop_snap(Z, P, C, pp, np.array([1.0, 0.0]), 0.0, J, w)
    assert np.all(J >= 0.0) and J[0] > 0.1
    assert np.allclose(_momentum(Z, P, pp[PP_M]), p0, atol=1e-12)
    assert np.allclose(_angular_momentum(Z, P, pp), h0, atol=1e-12)
    for k in range(2):
        x = Z[k * ix.NX : (k + 1) * ix.NX]
        R = _R(x)
        hook = P[k, ix.P_HX : ix.P_HZ + 1]
        hv = x[ix.VX : ix.VZ + 1] + R @ np.cross(x[ix.P : ix.R + 1], hook)
        a = np.array(attachment_kinematics(Z, ip, C, k))
        d = a[:3] - (x[:3] + R @ hook)
        sep = d @ (a[3:] - hv) / np.linalg.norm(d)
        assert sep <= 1e-12
        if J[k] > 0.0:
            assert abs(sep) <= 1e-12


def test_a_cable_that_would_push_goes_slack_and_the_rest_carry_on():
    """One-sided cables: two vehicles in a symmetric hover, the second diving toward the payload
    (no thrust). Bilateral, its cable would push (a negative tension); one-sided, it carries
    nothing, and every acceleration equals that of the same bodies with its cable made slack
    (longer than the distance) to 1e-12, while the first cable still carries."""
    Z, U, P, C, _ = _formation(2, 1.5, 0.4)
    U[1] = 0.0
    pp = _pp(1.5)
    T, w = _scratch(2)
    out_b, out_1, out_s = np.zeros_like(Z), np.zeros_like(Z), np.zeros_like(Z)
    coop_deriv(Z, U, np.zeros(2), P, C, pp, True, out_b, T, w)
    assert T[1] < -1.0  # the rod would push
    coop_deriv(Z, U, np.zeros(2), P, C, pp, False, out_1, T, w)
    assert T[1] == 0.0 and T[0] > 0.0
    slack = C.copy()
    slack[1, C_L] = 3.0
    T2, w2 = _scratch(2)
    coop_deriv(Z, U, np.zeros(2), P, slack, pp, False, out_s, T2, w2)
    assert np.allclose(out_1, out_s, rtol=0, atol=1e-12) and T2[0] == pytest.approx(T[0], rel=1e-12)


def _reference_args(P, C, pp):
    from coop_reference import reference_deriv  # noqa: F401 (tests/ is on the path)

    vehicles = [
        {
            "m": p[ix.P_M],
            "I": tuple(p[[ix.P_IXX, ix.P_IYY, ix.P_IZZ]]),
            "hook": tuple(p[ix.P_HX : ix.P_HZ + 1]),
        }
        for p in P
    ]
    cables = [
        {"vehicle": int(c[C_VEH]), "L": c[C_L], "attach": tuple(c[C_ATT : C_ATT + 3]), "on": bool(c[C_ON])}
        for c in C
    ]
    payload = {
        "m": pp[PP_M], "J": tuple(pp[PP_J : PP_J + 3]), "kd": pp[PP_DRAG], "k_W": pp[PP_KW],
        "wind": tuple(pp[PP_WIND : PP_WIND + 3]), "g": pp[PP_G],
    }  # fmt: skip
    return vehicles, cables, payload


@pytest.mark.parametrize("case", ["point3", "plate4", "sling2", "mixed"])
@pytest.mark.parametrize("seed", range(3))
def test_the_model_equals_an_independent_implementation(case, seed):
    """Against tests/coop_reference.py (written for this test from the equations alone: Newton-Euler
    per body, the cables' constraint Jacobian and an exact LCP over the taut cables): at random
    tilted, spinning states, with the payload's drag in a wind and its rotational damping, one-sided
    and bilateral, every derivative and tension agrees to 1e-9."""
    from coop_reference import reference_deriv

    rng = np.random.default_rng(seed)
    n, radius = {"point3": (3, 0.0), "plate4": (4, 0.5), "sling2": (1, 0.0), "mixed": (2, 0.3)}[case]
    if case == "sling2":
        P = np.array([_vehicle(hook_offset=(0.02, -0.01, -0.1))])
        C = _cables([(0, 1.2, (-0.5, 0.0, 0.0)), (0, 1.2, (0.5, 0.0, 0.0))])
        Z, U = _state(1), np.zeros((1, 4))
        Z[:3] = [0.0, 0.0, 1.2 * math.cos(math.asin(0.5 / 1.2)) + 0.1]
        U[0, 0] = 3.0 * G
    else:
        Z, U, P, C, _ = _formation(n, 1.5, 0.45, attach_radius=radius)
        if case == "mixed":  # a second cable on vehicle 0's hook, to a third attachment point
            C = np.vstack([C, C[:1]])
            C[-1, C_ATT : C_ATT + 3] = [0.0, 0.3, 0.0]
    pp = _pp(1.5, drag=0.3, J=(0.08, 0.11, 0.17), k_W=0.02, wind=(2.0, -1.0, 0.3))
    ip = payload_slot(n)
    # random velocities and rates, a tilted payload
    for i in range(n):
        x = Z[i * ix.NX : (i + 1) * ix.NX]
        x[ix.VX : ix.VZ + 1] = rng.normal(0, 0.5, 3)
        x[ix.P : ix.R + 1] = rng.normal(0, 0.5, 3)
    q = rng.normal(0, 0.1, 4) + np.array([1.0, 0, 0, 0])
    Z[ip + S_Q : ip + S_Q + 4] = q / np.linalg.norm(q)
    Z[ip + S_V : ip + S_V + 3] = rng.normal(0, 0.5, 3)
    Z[ip + S_W : ip + S_W + 3] = rng.normal(0, 0.8, 3)
    U = U + rng.normal(0, 0.3, U.shape) * [[3.0, 0.1, 0.1, 0.1]]
    m = C.shape[0]
    # the cables' lengths set to the distances at this state (taut), one of them 2 cm longer (slack)
    for k in range(m):
        i = int(C[k, C_VEH])
        x = Z[i * ix.NX : (i + 1) * ix.NX]
        hook = x[:3] + _R(x) @ P[i, ix.P_HX : ix.P_HZ + 1]
        C[k, C_L] = np.linalg.norm(np.array(attachment_kinematics(Z, ip, C, k)[:3]) - hook)
    if m > 2:
        C[m - 1, C_L] += 0.02
    vehicles, cables, payload = _reference_args(P, C, pp)
    for bilateral in (False, True):
        out = np.zeros_like(Z)
        T, w = _scratch(n, m)
        coop_deriv(Z, U, np.zeros(n), P, C, pp, bilateral, out, T, w)
        dZ, T_ref = reference_deriv(Z, U, vehicles, cables, payload, bilateral=bilateral)
        rows = [i * ix.NX + j for i in range(n) for j in range(ix.NX) if j not in (6, 7, 14, 15)]
        rows += list(range(ip, ip + NPAY))
        assert np.allclose(out[rows], dZ[rows], rtol=1e-9, atol=1e-9), (bilateral, out[rows] - dZ[rows])
        assert np.allclose(T, T_ref, rtol=1e-9, atol=1e-9), (bilateral, T, T_ref)
        if not bilateral and m > 2:
            assert T[m - 1] == 0.0  # the slack one
