"""Fault tolerance with push-only rotors: the spinning relaxed hover (Mueller & D'Andrea)."""

from __future__ import annotations

import math

import numpy as np
import pytest

import slung
from conftest import variant
from slung import Params, SimStatus
from slung.control.relaxed_hover import linearization, relaxed_hover
from slung.plant import dynamics, mix

WAYPOINTS = [(10.0, 0.0, 9.0), (10.0, 10.0, 9.0), (0.0, 10.0, 9.0), (0.0, 0.0, 9.0)]


def _state(eq, psi: float = 0.3) -> np.ndarray:
    """A state on the equilibrium: the primary axis vertical, spinning at omega."""
    n = eq.axis  # the inertial vertical in body axes: R^T e3 = (-s_th, c_th s_ph, c_th c_ph)
    x = np.zeros(16)
    x[2] = 10.0
    x[4] = -math.asin(n[0])
    x[3] = math.atan2(n[1], n[2])
    x[5] = psi
    x[11:14] = eq.rates
    return x


def test_equilibrium_with_rotor_4_off():
    p = Params(load_attached=False)
    eq = relaxed_hover(p)
    assert np.all(eq.thrusts >= 0.0) and eq.thrusts[1] == 0.0 and eq.thrusts[3] == 0.0
    assert eq.thrusts[0] == pytest.approx(p.m * p.g / 2) == eq.thrusts[2]
    assert eq.omega == pytest.approx(p.d * p.m * p.g / p.k_r, rel=1e-9)  # yaw drag balance
    assert eq.tilt == pytest.approx(0.0, abs=1e-9)
    xdot = dynamics(0.0, _state(eq), mix(eq.thrusts, p.l, p.d), p)
    # in the frame spinning with the body only psi changes: everything else is still
    assert np.max(np.abs(np.delete(xdot, 5))) < 1e-9
    assert xdot[5] == pytest.approx(eq.omega)


def test_equilibrium_with_rotor_4_running_tilts_the_axis():
    p = Params(load_attached=False)
    eq = relaxed_hover(p, partner_ratio=0.1)
    assert np.all(eq.thrusts >= 0.0)
    assert math.degrees(eq.tilt) == pytest.approx(7.0, abs=0.5)  # the rotors' momentum cancels
    xdot = dynamics(0.0, _state(eq), mix(eq.thrusts, p.l, p.d), p)
    assert np.max(np.abs(xdot[11:14])) < 1e-9  # body rates constant
    assert abs(xdot[10]) < 1e-9  # the average thrust holds the weight
    # the tilted thrust has a horizontal part (centripetal: the CG circles once per spin)
    # of exactly u sin(tilt) / m at rest
    u = float(np.sum(eq.thrusts))
    assert np.hypot(xdot[8], xdot[9]) == pytest.approx(u * math.sin(eq.tilt) / p.m, rel=1e-9)


def test_spinning_vehicle_is_controllable_and_lqr_stabilises():
    p = Params(load_attached=False)
    eq = relaxed_hover(p)
    A, B = linearization(p, eq.omega, eq.h)
    ctrb = np.hstack([np.linalg.matrix_power(A, k) @ B for k in range(4)])
    assert np.linalg.matrix_rank(ctrb) == 4
    from slung.control.relaxed_hover import RelaxedHoverController

    c = RelaxedHoverController(p, None, None, 1e-3, 2, 0.0)
    grid, gains = c.gain_schedule()
    k = gains[np.argmin(np.abs(grid - eq.omega))]
    A, B = linearization(p, grid[np.argmin(np.abs(grid - eq.omega))], eq.h)
    assert np.max(np.linalg.eigvals(A - B @ k[None, :]).real) < -0.3


@pytest.fixture(scope="module")
def route():
    return slung.simulate("fault-square-unidirectional")


def test_thesis_route_with_push_only_rotors(route):
    assert route.status is SimStatus.LANDED
    pos = np.stack([route["x"], route["y"], route["z"]], axis=1)
    for wp in WAYPOINTS:
        assert np.min(np.linalg.norm(pos - np.array(wp), axis=1)) < 0.5
    assert -route["vz"][-1] < 0.5
    p = route.params
    assert not any(p.reversible)
    for i in range(1, 5):
        assert np.all(route[f"T{i}"] >= 0.0) and np.all(route[f"T{i}"] <= p.thrust_max)
    t = route.time
    late = (t > 120.0) & (t < 160.0)
    assert np.mean(route["r"][late]) == pytest.approx(relaxed_hover(p).omega, rel=0.05)


def test_midflight_failure_recovers_without_touching_the_ground():
    r = slung.simulate("fault-midflight-unidirectional")
    assert r.status is SimStatus.COMPLETED
    t = r.time
    assert np.min(r["z"][t > 40.0]) > 3.0
    assert np.all(r["relaxed_mode"][t > 40.1] == 1.0)
    for i in range(1, 5):
        assert np.all(r[f"T{i}"] >= 0.0)


def test_with_the_load_sets_it_down():
    """Push-only rotors, load on: the route ends with the load set down gently at (0, 0)."""
    from slung.plant import load_position, load_velocity

    r = slung.simulate("fault-load-unidirectional")
    assert r.status is SimStatus.LOAD_SET_DOWN
    x = np.array([r[n][-1] for n in slung.plant.STATE_NAMES])
    assert -load_velocity(x, r.params)[2] < r.scenario["limits"]["load_set_down_vz"]
    assert np.hypot(*load_position(x, r.params)[:2]) < 0.1  # below the last waypoint
    assert r["z"][-1] > 1.5  # the vehicle is still in the air
    for i in range(1, 5):
        assert np.all(r[f"T{i}"] >= 0.0) and np.all(r[f"T{i}"] <= r.params.thrust_max)


def test_thesis_strategy_on_the_same_rotors_still_explains_its_failure():
    r = slung.simulate(variant("fault-square-unidirectional", controller={"kind": "ftc"}))
    assert r.status is SimStatus.FAULT_UNRECOVERABLE


def test_relaxed_hover_needs_rotor_2_or_4():
    data = variant("fault-square-unidirectional").model_dump()
    data["events"]["rotor_failure"]["rotor"] = 1
    with pytest.raises(slung.ScenarioError, match="rotor 2 or 4 must fail"):
        slung.Scenario.from_dict(data)
