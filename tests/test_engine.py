"""The closed-loop engine: equilibrium, ground contact, events, limits, status, controllers."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.optimize import brentq

import slung
from conftest import variant
from slung import ScenarioError, SimStatus
from slung.control import HoverController


class Constant:
    """An external controller that always commands ``cmd``."""

    def __init__(self, cmd):
        self.cmd = np.asarray(cmd, dtype=float)

    def init(self, params):
        return np.zeros(0)

    def step(self, state, t, x, ref):
        return state, self.cmd


class PythonHover:
    """The built-in hover controller driven from Python through the Controller protocol."""

    def __init__(self, inner: HoverController):
        self.inner = inner

    def init(self, params):
        return self.inner.init(params)

    def step(self, state, t, x, ref):
        return self.inner.step(state, t, x, ref)


def test_hover_holds_position_with_load_still():
    r = slung.simulate("hover")
    assert r.status is SimStatus.COMPLETED
    m = r.metrics()
    assert m["max_error"] < 1e-9
    assert m["swing_peak"] < 1e-9
    assert np.allclose(r["Fz"], -r.params.m_L * r.params.g, atol=1e-9)  # the load's weight
    assert np.allclose(r["u"], r.params.total_mass * r.params.g, rtol=1e-12)


def test_swing_decays_under_position_hold_with_load_drag():
    sc = variant("hover", duration=30.0, initial={"position": (0.0, 0.0, 5.0), "load_angles": (0.15, -0.1)})
    r = slung.simulate(sc)
    assert r.status is SimStatus.COMPLETED
    swing = np.hypot(r["phiL"], r["thetaL"])
    t = r.time
    assert swing[t > 25].max() < 0.5 * swing[t < 5].max()
    assert np.max(np.hypot(r["x"], r["y"])) < 0.5


def test_takeoff_rests_on_ground_then_climbs():
    r = slung.simulate("takeoff")
    assert r.status is SimStatus.COMPLETED
    t, z = r.time, r["z"]
    assert np.all(z[t <= 1.0] == 0.0)  # resting before the reference rises
    assert np.all(z >= 0.0)
    assert z[-1] == pytest.approx(5.0, abs=1e-3)
    assert r.metrics()["max_error"] < 0.05


def test_gentle_descent_lands_and_fast_fall_crashes():
    land = variant("hover",
        duration=30.0,
        params={"load_attached": False},
        trajectory={"kind": "route", "start": (0, 0, 5), "waypoints": [(0, 0, -0.3)],
                    "leg_durations": [10.0], "dwells": [10.0]},
    )  # fmt: skip
    r = slung.simulate(land)
    assert r.status is SimStatus.LANDED
    assert -r["vz"][-1] <= 1.0 and r.time[-1] < 30.0
    sc = variant("hover", params={"load_attached": False})
    fall = slung.simulate(sc, controller=Constant([0.0, 0.0, 0.0, 0.0]))
    assert fall.status is SimStatus.CRASHED
    # free fall with linear drag: z(t) = z0 - g tau (t - tau (1 - exp(-t / tau))), tau = m / k_t
    tau = fall.params.m / fall.params.k_t
    t_hit = brentq(lambda t: 5.0 - 9.81 * tau * (t - tau * (1 - math.exp(-t / tau))), 0.1, 5.0)
    assert fall.time[-1] == pytest.approx(t_hit, abs=2e-3)


def test_load_striking_the_ground_ends_the_run():
    sc = variant("hover",
        duration=20.0,
        trajectory={"kind": "route", "start": (0, 0, 5), "waypoints": [(0, 0, 1.0)],
                    "leg_durations": [6.0], "dwells": [10.0]},
    )  # fmt: skip
    r = slung.simulate(sc)
    assert r.status is SimStatus.LOAD_GROUND_STRIKE
    assert r["z"][-1] > 1.0  # the vehicle itself is still airborne


def test_load_starting_below_ground_is_rejected():
    with pytest.raises(ScenarioError, match="load would start"):
        slung.simulate(variant("hover", initial={"position": (0.0, 0.0, 1.0)}))


def test_rotor_failure_removes_its_thrust():
    sc = variant("hover", duration=4.0, log_period=0.001, events={"rotor_failure": {"rotor": 2, "time": 2.0}})
    r = slung.simulate(sc)
    t = r.time
    assert np.all(r["T2"][t >= 2.0] == 0.0)
    assert np.all(r["T2"][t < 2.0] > 1.0)
    assert np.all((r["T1"] >= 0) & (r["T1"] <= r.params.thrust_max))


def test_external_controller_gives_identical_result():
    sc = variant("hover", duration=5.0, initial={"position": (0.5, -0.3, 5.0), "load_angles": (0.1, 0.05)})
    fast = slung.simulate(sc)
    slow = slung.simulate(sc, controller=PythonHover(HoverController(sc.nominal_params, sc.controller.gains)))
    for name in ("x", "y", "z", "phiL", "u", "T1", "Fx"):
        assert np.array_equal(fast[name], slow[name]), name


def test_zero_order_hold_at_the_control_period():
    sc = variant("hover", duration=1.0, control_period=0.01, log_period=0.001,
                   initial={"position": (0.3, 0.0, 5.0)})  # fmt: skip
    r = slung.simulate(sc)
    tau = r["tau_q"]
    blocks = tau[:1000].reshape(100, 10)
    assert np.all(blocks == blocks[:, :1])  # held between samples
    assert np.ptp(blocks[:, 0]) > 0.0


def test_nan_command_ends_diverged_not_traceback():
    r = slung.simulate(variant("hover", duration=2.0), controller=Constant([np.nan, 0, 0, 0]))
    assert r.status is SimStatus.DIVERGED
    assert "diverged" in r.message


def test_attitude_and_cable_limits():
    solo = variant("hover", duration=10.0, params={"load_attached": False})
    flip = slung.simulate(solo, controller=Constant([19.62, 1.0, 0.0, 0.0]))
    assert flip.status is SimStatus.ATTITUDE_LIMIT
    whirl = variant("hover", duration=10.0, initial={"position": (0, 0, 20), "load_rates": (4.0, 0.0)})
    assert slung.simulate(whirl).status is SimStatus.CABLE_LIMIT


def test_non_finite_initial_state_is_a_clear_error():
    x0 = np.zeros(16)
    x0[2] = 5.0
    x0[7] = np.inf
    with pytest.raises(ScenarioError, match="non-finite value in thetaL"):
        slung.simulate("hover", x0=x0)


@pytest.mark.parametrize(
    ("change", "needle"),
    [
        ({"durationn": 3.0}, "durationn: unknown key"),
        ({"control_period": 0.0015}, "control_period must be a whole multiple"),
        ({"params": {"m": -1.0}}, "params.m: must be > 0"),
        ({"params": {"thrust_max": 7.0}}, "cannot hover"),
        ({"initial": {"position": (0.0, 0.0, -1.0)}}, "below the ground"),
        ({"duration": float("nan")}, "duration"),
    ],
)
def test_bad_scenarios_raise_one_line(change, needle):
    with pytest.raises(ScenarioError) as info:
        variant("hover", **change)
    assert needle in str(info.value) and "\n" not in str(info.value)


def test_unknown_scenario_name():
    with pytest.raises(ScenarioError, match=r"unknown scenario 'nope'; `slung scenarios` lists them"):
        slung.simulate("nope")


def test_result_round_trip(tmp_path):
    r = slung.simulate(
        variant("hover", duration=2.0, initial={"position": (0, 0, 5), "load_angles": (0.1, 0)})
    )
    path = r.save(tmp_path / "out" / "result.nc")
    back = slung.load_result(path)
    assert back.dataset.identical(r.dataset)
    assert back.status is r.status and back.params == r.params
    assert back.dataset.attrs["slung_version"]
    for name in (*slung.plant.STATE_NAMES, "u", "T1", "Fx", "phiL_H", "x_ref", "phi_d"):
        assert name in back.dataset
