"""NN-FLC: learning, convergence toward the true inner-loop terms, boundedness, ablation."""

from __future__ import annotations

import itertools

import numpy as np
import pytest

import slung
from slung import Scenario, SimStatus
from slung.control.nnflc import inner_dynamics
from slung.scenario import load

LAP = 4 * (8.0 + 10.0)  # four legs with their dwells [s]
TAKEOFF = 1.0 + 5.0 + 10.0


def _square_laps(laps: int, hover_feedforward: bool, **nn) -> Scenario:
    data = load("square-nnflc").model_dump()
    data["trajectory"].update(laps=laps, diagonal=False)
    data["controller"] = {"kind": "nnflc", "gains": {"nn": {"hover_feedforward": hover_feedforward, **nn}}}
    data["duration"] = TAKEOFF + laps * LAP + 15.0
    return Scenario.from_dict(data)


def _lap_rms(r: slung.Result, laps: int) -> list[float]:
    """RMS 3D error per lap; the first lap includes the take-off (the network starts untrained)."""
    t = r.time
    e2 = (r["x"] - r["x_ref"]) ** 2 + (r["y"] - r["y_ref"]) ** 2 + (r["z"] - r["z_ref"]) ** 2
    edges = [0.0] + [TAKEOFF + k * LAP for k in range(1, laps + 1)]
    return [float(np.sqrt(np.mean(e2[(t >= a) & (t < b)]))) for a, b in itertools.pairwise(edges)]


@pytest.fixture(scope="module")
def three_laps_no_ff():
    sc = _square_laps(3, hover_feedforward=False)
    return sc, slung.simulate(sc)


def test_later_laps_improve_without_feedforward(three_laps_no_ff):
    _, r = three_laps_no_ff
    assert r.status is SimStatus.COMPLETED
    lap1, lap2, lap3 = _lap_rms(r, 3)
    assert lap2 < lap1 and lap3 < lap1


def test_later_laps_no_worse_with_feedforward():
    r = slung.simulate(_square_laps(3, hover_feedforward=True))
    lap1, lap2, lap3 = _lap_rms(r, 3)
    assert lap2 <= lap1 + 1e-3 and lap3 <= lap1 + 1e-3


def test_network_output_converges_to_true_inner_dynamics(three_laps_no_ff):
    sc, r = three_laps_no_ff
    f = inner_dynamics(r, sc.params, sc.controller.gains.Lambda)
    f_hat = np.stack([r["nn_phi"], r["nn_theta"], r["nn_psi"], r["nn_z"]], axis=1)
    t = r.time
    first = (t > 1.0) & (t < 3.0)  # lift-off: the network knows nothing yet
    last = t > TAKEOFF + 2 * LAP
    err_first = np.sqrt(np.mean((f_hat[first] - f[first]) ** 2))
    err_last = np.sqrt(np.mean((f_hat[last] - f[last]) ** 2))
    assert err_last < 0.1 * err_first
    assert err_last < 0.01 * np.sqrt(np.mean(f[last] ** 2))  # within 1 % of f (eq. 4.22)
    # the learned z term is the weight plus drag and acceleration terms: M g to within 0.2 %
    assert np.mean(r["nn_z"][last]) == pytest.approx(sc.params.total_mass * sc.params.g, rel=2e-3)


def test_weights_stay_bounded_for_ten_minutes():
    sc = _square_laps(8, hover_feedforward=False)
    data = sc.model_dump()
    data["params"]["m"] = 4.0  # a hard case: twice the nominal mass, no feed-forward
    data["controller"]["nominal"] = {"m": 2.0}
    data["duration"] = 600.0
    r = slung.simulate(Scenario.from_dict(data))
    assert r.status is SimStatus.COMPLETED
    t = r.time
    for name in ("W_norm", "V_norm"):
        w = r[name]
        assert np.all(np.isfinite(w))
        assert w[t > 300].max() <= 1.5 * w[t <= 300].max()
    assert r.metrics()["rms_error"] < 0.1


@pytest.fixture(scope="module")
def param_change():
    return {n: slung.simulate(n) for n in ("param-change-flc", "param-change-nnflc",
                                           "param-change-nnflc-nolearn")}  # fmt: skip


def test_parameter_change_defeats_flc_not_nnflc(param_change):
    flc = param_change["param-change-flc"]
    nn = param_change["param-change-nnflc"]
    assert flc.params.m == 2 * load("param-change-flc").nominal_params.m
    assert (not flc.status.ok) or flc.metrics()["rms_error"] > 1.0
    assert nn.status is SimStatus.COMPLETED
    assert nn.metrics()["rms_error"] < 0.3


def test_learning_is_what_tracks_under_parameter_change(param_change):
    """The same NN-FLC with F = G = 0 (same K_v) does clearly worse: the network does the work."""
    nn = param_change["param-change-nnflc"].metrics()["rms_error"]
    off = param_change["param-change-nnflc-nolearn"]
    assert np.all(off["W_norm"] == 0.0)
    assert off.metrics()["rms_error"] > 5 * nn and off.metrics()["rms_error"] > 0.3


def test_plain_thesis_laws_still_fly():
    data = load("square-nnflc").model_dump()
    data["controller"] = {"kind": "nnflc", "gains": {"nn": {"plain_laws": True, "kappa": 0.0}}}
    r = slung.simulate(Scenario.from_dict(data))
    assert r.status is SimStatus.COMPLETED
    assert r.metrics()["rms_error"] < 0.1


def test_same_seed_is_bit_identical_and_seed_matters():
    def run(seed: int) -> slung.Result:
        data = load("square-nnflc").model_dump()
        data["duration"] = 20.0
        data["controller"] = {"kind": "nnflc", "gains": {"nn": {"seed": seed, "hover_feedforward": False}}}
        return slung.simulate(Scenario.from_dict(data))

    a, b, c = run(3), run(3), run(4)
    assert a.dataset.identical(b.dataset)
    assert not np.array_equal(a["V_norm"], c["V_norm"])
