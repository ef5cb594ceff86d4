"""What the NN-FLC's networks learn, against the ablations that would show they do not."""

from __future__ import annotations

import numpy as np
import pytest

import slung
from slung.analysis.nn import learning_target
from slung.analysis.nn_study import CASES, case_scenario, run_study
from slung.control.nnflc import N_IN, N_OUT, S_V, NNFLCController, NNFLCGains, NNGains
from slung.scenarios.schema import Scenario, ScenarioError
from slung.status import SimStatus


def _weights_after(learning, steps: int = 200) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """(V(0), W(0), V, W) of the inner network after ``steps`` samples with a tracking error."""
    ctrl = NNFLCController(slung.Params(), NNFLCGains(nn=NNGains(learning=learning)))
    s = ctrl.init(slung.Params())
    L = ctrl.gains.nn.hidden
    x = np.zeros(16)
    x[2] = 4.0
    ref = np.zeros(12)
    ref[0], ref[2] = 0.5, 5.0  # off in x and z: every channel sees an error
    s0 = s.copy()
    for k in range(steps):
        s, _ = ctrl.step(s, k * 1e-3, x, ref)
    iw = S_V + N_IN * L
    ie = iw + (L + 1) * N_OUT
    return s0[S_V:iw], s0[iw:ie].reshape(L + 1, N_OUT), s[S_V:iw], s[iw:ie].reshape(L + 1, N_OUT)


def test_each_learning_mode_tunes_what_it_says_and_nothing_else():
    v0, w0, v, w = _weights_after("off")
    assert np.array_equal(v, v0) and np.array_equal(w, w0)
    v0, w0, v, w = _weights_after("bias")
    assert np.array_equal(v, v0) and np.all(w[1:] == 0.0) and np.abs(w[0]).max() > 1e-3
    v0, w0, v, w = _weights_after("output")
    assert np.array_equal(v, v0) and np.abs(w[1:]).max() > 1e-3
    v0, w0, v, w = _weights_after("full")
    assert np.abs(v - v0).max() > 1e-6 and np.abs(w[1:]).max() > 1e-3
    assert NNGains(learning=True).learning == "full" and NNGains(learning=False).learning == "off"
    with pytest.raises(ValueError):
        NNGains(learning="some")


@pytest.fixture(scope="module")
def study():
    rows = run_study(("drag-nnflc", "load-unmodelled-nnflc"), ("full", "output", "bias", "off"))
    others = ("param-change-nnflc", "inertia-change-nnflc", "wind-nnflc")
    rows += run_study(others, ("full", "off"), ("square",))
    rows += run_study(("inertia-change-nnflc",), ("thesis NN",), ("square",))
    return {(r["case"], r["route"], r["method"]): r for r in rows}


@pytest.mark.parametrize("case", ["drag-nnflc", "load-unmodelled-nnflc"])
@pytest.mark.parametrize("route", ["square", "eight"])
def test_the_network_beats_an_adaptive_bias_where_the_error_depends_on_the_state(study, case, route):
    """Drag and the load's pull depend on the velocity and the swing: the outer network learns
    them (x, y correlation >= 0.8 with the true model error); an adaptive constant with the
    same law cannot (position RMS 1.5x worse, lower correlation). The eight was not set up on."""
    full, bias = study[case, route, "full"], study[case, route, "bias"]
    assert full["status"] == bias["status"] == "COMPLETED"
    assert bias["position_rms"] >= 1.5 * full["position_rms"]
    for c in CASES[case][1]:
        assert full[f"corr_{c}"] >= 0.8 > bias[f"corr_{c}"]
        assert full[f"residual_rms_{c}"] < 0.6 * full[f"target_rms_{c}"]


@pytest.mark.parametrize("case", list(CASES))
def test_learning_never_flies_worse_than_learning_off(study, case):
    full, off = study[case, "square", "full"], study[case, "square", "off"]
    assert full["status"] == "COMPLETED"
    assert full["position_rms"] < off["position_rms"]


def test_one_rate_for_every_channel_loses_the_attitude_with_twice_the_inertia(study):
    """The thesis's single F = 10 drives the attitude channels unstable when the inertias are
    doubled; their own rate (F_attitude = 2) keeps them bounded."""
    assert study["inertia-change-nnflc", "square", "thesis NN"]["status"] == "ATTITUDE_LIMIT"
    full = study["inertia-change-nnflc", "square", "full"]
    assert full["status"] == "COMPLETED" and full["W_max"] < 1.0


def test_the_altitude_channel_learns_the_missing_weight(study):
    """Mass x 2: the z channel's target is (m - m_nom) g + m (a + Lambda e_dot) + ...; the
    network's output matches it within 2 % of its size; with learning off the vehicle sags."""
    full = study["param-change-nnflc", "square", "full"]
    assert full["residual_rms_z"] < 0.02 * 19.62
    assert study["param-change-nnflc", "square", "off"]["position_rms"] > 20 * full["position_rms"]


def test_the_learning_target_is_the_model_error_at_hover():
    """At a still hover the z target is the unmodelled weight and the outer target is zero."""
    for case, weight in (("param-change-nnflc", 2.0 * 9.81), ("load-unmodelled-nnflc", 1.0 * 9.81)):
        data = case_scenario(case, "full").model_dump()
        data.update(duration=60.0, trajectory={"kind": "hold", "start": (0.0, 0.0, 5.0)})
        sc = Scenario.from_dict(data)
        r = slung.simulate(sc)
        target = learning_target(r, sc)
        assert target[-1, 3] == pytest.approx(weight, rel=1e-3)
        assert np.abs(target[-1, 4:]).max() < 1e-3


@pytest.mark.parametrize("case", list(CASES))
def test_weights_stay_bounded_for_ten_minutes(case):
    """Ten minutes of the same laps (the route is longer than the run): the second five minutes
    take the weights no further than 1.5 times the first five did."""
    data = case_scenario(case, "full").model_dump()
    data["trajectory"]["laps"] = 10
    data["duration"] = 600.0
    r = slung.simulate(Scenario.from_dict(data))
    assert r.status is SimStatus.COMPLETED
    t = r.time
    for name in ("W_norm", "V_norm", "W_outer_norm"):
        w = r[name]
        assert np.all(np.isfinite(w)) and w[t > 300].max() <= 1.5 * w[t <= 300].max() + 1e-3, name


def test_an_outer_period_that_is_not_whole_control_periods_is_refused_in_one_line():
    data = case_scenario("drag-nnflc", "full").model_dump()
    data["controller"]["gains"]["nn"]["outer_period"] = 0.0125
    data["control_period"] = 0.005
    with pytest.raises(ScenarioError, match="outer_period: a whole number of control periods") as exc:
        Scenario.from_dict(data)
    assert "\n" not in str(exc.value)
