"""Fault-tolerant control after the loss of rotor 2 (thesis section 4.4, physics.md C6)."""

from __future__ import annotations

import numpy as np
import pytest

import slung
from conftest import variant
from slung import Params, Scenario, SimStatus
from slung.control.fault_tolerant import reduced_mixer
from slung.plant import mix
from slung.scenarios.schema import load

WAYPOINTS = [(10.0, 0.0, 9.0), (10.0, 10.0, 9.0), (0.0, 10.0, 9.0), (0.0, 0.0, 9.0)]


@pytest.fixture(scope="module")
def square():
    return slung.simulate("fault-square")


def test_fault_square_passes_every_waypoint_and_lands(square):
    assert square.status is SimStatus.LANDED
    pos = np.stack([square["x"], square["y"], square["z"]], axis=1)
    for wp in WAYPOINTS:
        assert np.min(np.linalg.norm(pos - np.array(wp), axis=1)) < 0.5
    assert -square["vz"][-1] < 0.5  # touchdown speed
    assert np.hypot(square["x"][-1], square["y"][-1]) < 0.5  # at (0, 0)
    assert np.all(square["T2"] == 0.0)


def test_yaw_rate_settles_near_d_u_over_k_r(square):
    """With T4 near 0, tau_r is about d u and the spin settles where k_r r balances it (C6)."""
    p = square.params
    t = square.time
    late = (t > 60.0) & (t < 85.0)
    r = np.mean(square["r"][late])
    expected = np.mean(p.d * square["u"][late] / p.k_r)
    assert r == pytest.approx(expected, rel=0.1)
    assert r > 1.5


def test_thrusts_stay_within_their_limits(square):
    p = square.params
    for i, reversible in enumerate(p.reversible, start=1):
        lo = -p.thrust_reverse_max if reversible else 0.0
        assert np.all(square[f"T{i}"] >= lo) and np.all(square[f"T{i}"] <= p.thrust_max)
    assert np.min(square["T4"]) < 0.0  # the reversible rotor 4 does push down at times


def test_reduced_mixer_reproduces_eq_4_45():
    l, d = 0.205, 0.011
    live, inv, yaw = reduced_mixer(l, d, dead=1)
    assert list(live) == [0, 2, 3]
    rng = np.random.default_rng(0)
    for _ in range(5):
        u, tau_p, tau_q = rng.uniform(10, 30), rng.uniform(0, 1), rng.uniform(-1, 1)
        thrusts = np.zeros(4)
        thrusts[live] = inv @ [u, tau_p, tau_q]
        full = mix(thrusts, l, d)
        assert np.allclose(full[:3], [u, tau_p, tau_q])
        tau_r = yaw @ [u, tau_p, tau_q]
        assert full[3] == pytest.approx(tau_r)
        assert tau_p == pytest.approx(l / 2 * (u - tau_r / d))  # eq. 4.45
        assert thrusts[3] == pytest.approx(tau_p / l)  # T4 = tau_p / l (C6)


def test_push_only_rotors_end_with_a_status_that_says_why():
    sc = variant("fault-square", params={"reversible": (False,) * 4, "thrust_reverse_max": 0.0})
    r = slung.simulate(sc)
    assert r.status is SimStatus.FAULT_UNRECOVERABLE
    assert "negative roll torque" in r.message
    assert np.all(r["T4"] >= 0.0)


def test_nominal_flc_without_switch_crashes():
    r = slung.simulate(variant("fault-square", controller={"kind": "flc"}))
    assert r.status in (SimStatus.CRASHED, SimStatus.ATTITUDE_LIMIT)


def test_too_long_detection_delay_ends_with_a_clear_status():
    r = slung.simulate(variant("fault-square", controller={"kind": "ftc", "detection_delay": 5.0}))
    assert r.status is SimStatus.LOST_BEFORE_DETECTION
    assert "detection delay" in r.message
    ok = slung.simulate(variant("fault-square", controller={"kind": "ftc", "detection_delay": 0.2}))
    assert ok.status is SimStatus.LANDED


def test_midflight_failure_is_recovered():
    r = slung.simulate("fault-midflight")
    assert r.status is SimStatus.COMPLETED
    t = r.time
    assert np.all(r["ftc_mode"][t < 30.1] == 0.0) and np.all(r["ftc_mode"][t > 30.2] == 1.0)
    assert r.metrics()["rms_error"] < 0.1
    assert np.all(r["T2"][t >= 30.0] == 0.0)


def test_fault_with_load_sets_the_load_down():
    r = slung.simulate("fault-load")
    assert r.status is SimStatus.LOAD_SET_DOWN and r.status.ok
    x = np.array([r[n][-1] for n in slung.plant.STATE_NAMES])
    assert -slung.plant.load_velocity(x, r.params)[2] < 0.5
    assert r["z"][-1] > 1.5  # the vehicle itself is still in the air
    assert r["T4"].min() > -r.params.thrust_reverse_max + 0.5  # rotor 4 reverses, within its limit
    assert r.metrics()["time_at_thrust_limit"] == 0.0


def test_time_at_thrust_limit_counts_the_reverse_limit():
    """A reversible rotor held at its reverse limit is at a thrust limit (the FTC clips its own
    allocation there, so the mixer never sees a command beyond it)."""
    r = slung.simulate(variant("fault-load", params={"thrust_reverse_max": 0.5}))
    assert r["T4"].min() == -0.5
    assert r.metrics()["time_at_thrust_limit"] >= 0.1


def test_insufficient_thrust_after_failure_says_so():
    r = slung.simulate(variant("fault-load", params={"thrust_max": 14.0}))
    assert r.status is SimStatus.THRUST_INFEASIBLE


def test_reversible_rotor_needs_a_reverse_thrust():
    with pytest.raises(slung.ParamsError, match="thrust_reverse_max"):
        Params(reversible=(False, False, False, True))


def test_ftc_needs_a_rotor_failure_event():
    data = load("fault-square").model_dump()
    data["events"] = {"rotor_failure": None}
    with pytest.raises(slung.ScenarioError, match=r"needs an events\.rotor_failure"):
        Scenario.from_dict(data)
