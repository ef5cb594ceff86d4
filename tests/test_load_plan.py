"""Load-path planning (plan = "load"): the C4 leg shape, the flatness map's analytic
derivatives against finite differences, the transport targets with and without it, and the
checks that keep a plan from silently misleading."""

from __future__ import annotations

import json

import numpy as np
import pytest

import slung
from conftest import transport_targets_missed, variant
from slung.scenarios.schema import Scenario, ScenarioError
from slung.simulation.plan_check import PLAN_MARGIN, STRETCH_STEP, plan_violation, route_swing
from slung.simulation.run import build_reference
from slung.trajectory.load_plan import _shape, load_path_derivatives
from slung.trajectory.segments import C4_BREAKS

FAST = {"tilt_rate_max": 2.0, "tilt_acc_max": 2.0}


def test_the_c4_leg_rests_at_both_ends_and_peaks_below_a_minimum_jerk_leg():
    ends = np.array([0.0, 1.0])
    assert _shape(ends, 0).tolist() == pytest.approx([0.0, 1.0], abs=1e-9)
    for k in range(1, 5):
        assert np.abs(_shape(ends, k)).max() < 1e-6, k  # velocity .. snap vanish at both ends
    for b in C4_BREAKS[1:-1]:  # jerk and snap continuous at the pieces' joins
        for k in range(5):
            lo, hi = _shape(np.array([b - 1e-10]), k)[0], _shape(np.array([b + 1e-10]), k)[0]
            assert lo == pytest.approx(hi, abs=1e-5), (b, k)
    u = np.linspace(0.0, 1.0, 20001)
    assert np.max(np.abs(_shape(u, 2))) == pytest.approx(5.611, abs=1e-3)  # minimum jerk: 5.774
    assert np.all(np.diff(_shape(u, 0)) >= -1e-12)  # it never moves back


@pytest.mark.parametrize("drag", [False, True])
def test_the_planned_vehicle_reference_has_the_derivatives_it_claims(drag):
    sc = variant("square-flc-load-plan", params={"load_drag": drag})
    ref = build_reference(sc)
    t = np.round(np.arange(16.0, 26.0, 0.01), 9)  # the plan's own samples (10 ms)
    v = ref.sample(t)
    dt = t[1] - t[0]
    # velocity: the derivative of the position (central differences of the sampled reference)
    np.testing.assert_allclose(np.gradient(v[:, 0], dt)[5:-5], v[5:-5, 4], atol=2e-4)
    # the feed-forward: M a_ff = m a_H + f - m_L g e3 with f the load's cable force, so the hook's
    # acceleration a_H recovered from it is the derivative of the hook's velocity v_H
    p = sc.nominal_params
    d = load_path_derivatives(ref.load_plan, t)
    f = p.m_L * (d[2] + p.g * np.array([0.0, 0.0, 1.0]))
    if drag:
        speed = np.linalg.norm(d[1], axis=1, keepdims=True)
        f += 0.5 * p.rho * p.S_L * speed * d[1]
    a_h = ((p.m + p.m_L) * v[:, 8:11] - f + p.m_L * p.g * np.array([0.0, 0.0, 1.0])) / p.m
    err = np.abs(np.gradient(v[:, 4], dt) - a_h[:, 0])[5:-5]
    assert np.quantile(err, 0.99) < 2e-3 and err.max() < 1e-2  # the larger errors: at the C4 joins
    # at rest (the first corner, the load at 5 m) the vehicle hangs L + hook drop above the load
    r0 = ref(10.0)
    assert r0["z_ref"] == pytest.approx(5.0 + p.L - p.hook_offset[2]) and r0["ax_ref"] == 0.0


def test_planning_for_the_load_meets_the_transport_targets_on_the_bundled_square():
    none = slung.simulate("square-flc-load").metrics()
    r = slung.simulate("square-flc-load-plan")
    assert transport_targets_missed(r.metrics(), none) == []
    assert transport_targets_missed(none, none) != []
    # the result keeps the plan, and the tracking error is the load's against it
    err = np.sqrt(sum((r[f"{c}L"] - r[f"{c}L_plan"]) ** 2 for c in "xyz"))
    assert r.metrics()["rms_error"] == pytest.approx(float(np.sqrt(np.mean(err**2))))


@pytest.mark.parametrize(
    ("L", "m_L", "leg", "side"), [(1.2, 0.6, 6.0, 4.0), (2.8, 1.4, 10.0, 6.0), (1.7, 1.2, 7.0, 8.0)]
)
def test_planning_meets_the_targets_on_loads_cables_and_routes_it_was_not_tuned_on(L, m_L, leg, side):
    legs = {"start_altitude": 5.0, "altitude": 5.0, "leg_duration": leg, "side": side}
    none = slung.simulate(
        variant(
            "square-flc-load",
            params={"L": L, "m_L": m_L},
            initial={"position": [0.0, 0.0, 5.0]},
            trajectory=legs,
        )
    ).metrics()
    planned = variant("square-flc-load-plan", params={"L": L, "m_L": m_L},
                      initial={"position": [0.0, 0.0, 5.0 + L + 0.1]}, trajectory=legs)  # fmt: skip
    assert transport_targets_missed(slung.simulate(planned).metrics(), none) == []


def test_a_plan_that_would_mislead_is_refused_with_one_line():
    with pytest.raises(ScenarioError, match=r"initial.position = \[0.0, 0.0, 5.1\]"):
        variant("square-flc-load-plan", initial={"position": [0.0, 0.0, 3.0]})
    with pytest.raises(ScenarioError, match=r"tilt_rate_max = 1\.0, tilt_acc_max = 1\.2"):
        variant("square-flc-load-plan", controller={"kind": "flc"})
    with pytest.raises(ScenarioError, match="no load is attached"):
        variant("square-flc-load-plan", params={"load_attached": False})
    with pytest.raises(ScenarioError, match="plan"):
        variant("eight-flc-load", trajectory={"kind": "eight", "plan": "load"})


def _fast_leg(check: str, plan: str = "load", leg: float = 3.0) -> Scenario:
    """10 m in ``leg`` s with 1 kg on 2 m: far beyond the FLC's 20 deg of tilt at 3 s."""
    z = 5.0 if plan == "load" else 7.1
    return Scenario.from_dict({
        "duration": 30.0, "params": {"m_L": 1.0, "L": 2.0, "load_drag": False},
        "initial": {"position": [0.0, 0.0, 7.1]},
        "trajectory": {"kind": "route", "start": [0.0, 0.0, z], "waypoints": [[10.0, 0.0, z]],
                       "leg_durations": [leg], "dwells": [12.0], "t_start": 1.0, "plan": plan,
                       "plan_check": check},
        "controller": {"kind": "flc", "gains": FAST},
    })  # fmt: skip


def test_a_plan_the_vehicle_cannot_fly_is_stretched_to_the_shortest_one_it_can():
    unchecked = slung.simulate(_fast_leg("off"))
    alone = slung.simulate(_fast_leg("off", plan="vehicle"))
    assert not unchecked.status.ok and not alone.status.ok  # both lose the track
    r = slung.simulate(_fast_leg("stretch"))
    k = r.metrics()["plan_stretch"]
    assert r.status.ok and 1.5 < k < 4.0
    assert r.metrics()["swing_peak"] < 0.25 * alone.metrics()["swing_peak"]
    assert r.time[-1] == pytest.approx(30.0 + (k - 1.0) * 3.0, abs=0.01)  # the final hover kept
    # the shortest: the same legs one step (5 %) faster are not flyable, the stretched ones are
    faster = _fast_leg("off", leg=3.0 * (k - STRETCH_STEP))
    assert plan_violation(faster, build_reference(faster), route_swing(_fast_leg("off"))) is not None
    sc = Scenario.from_dict(json.loads(r.dataset.attrs["scenario"]))
    assert sc.trajectory.leg_durations == [pytest.approx(3.0 * k)]


def test_a_plan_that_is_not_flyable_is_refused_in_one_line_when_asked():
    with pytest.raises(ScenarioError, match=r"not flyable \(tilt .* legs 2\.\d+ times longer are") as e:
        slung.simulate(_fast_leg("refuse"))
    assert "\n" not in str(e.value)
    with pytest.raises(ScenarioError, match=r"no plan up to 4 times slower is flyable"):
        slung.simulate(_fast_leg("stretch", leg=0.3))


def test_the_bundled_plan_is_checked_and_flies_no_more_swing_than_its_route_allows():
    sc = slung.scenarios.load("square-flc-load-plan")
    r = slung.simulate(sc)
    k = r.metrics()["plan_stretch"]
    assert 1.0 <= k <= 1.1  # at most a little slower than asked
    planned = np.degrees(r.metrics()["swing_qs_peak"])
    assert planned <= PLAN_MARGIN * np.degrees(route_swing(sc)) + 1e-6
