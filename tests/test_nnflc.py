"""NN-FLC: learning, convergence toward the true inner-loop terms, boundedness, ablation."""

from __future__ import annotations

import itertools

import numpy as np
import pytest

import slung
from slung import Scenario, SimStatus
from slung.analysis import inner_dynamics
from slung.scenarios.schema import load

LAP = 4 * (8.0 + 10.0)  # four legs with their dwells [s]
TAKEOFF = 1.0 + 5.0 + 10.0


def _square_laps(laps: int, hover_feedforward: bool, **nn) -> Scenario:
    data = load("square-nnflc").model_dump()
    data["trajectory"].update(laps=laps, diagonal=False)
    nn = {"F_attitude": 10.0, "hover_feedforward": hover_feedforward, **nn}  # the thesis's network
    data["controller"] = {"kind": "nnflc", "gains": {"nn": nn}}
    data["duration"] = TAKEOFF + laps * LAP + 15.0
    return Scenario.from_dict(data)


def _segment_rms(r: slung.Result, laps: int) -> list[float]:
    """RMS 3D error of the take-off (climb and first hover) and of each lap after it."""
    t = r.time
    e2 = (r["x"] - r["x_ref"]) ** 2 + (r["y"] - r["y_ref"]) ** 2 + (r["z"] - r["z_ref"]) ** 2
    edges = [1.0] + [TAKEOFF + k * LAP for k in range(laps + 1)]
    return [float(np.sqrt(np.mean(e2[(t >= a) & (t < b)]))) for a, b in itertools.pairwise(edges)]


@pytest.fixture(scope="module")
def three_laps_no_ff():
    sc = _square_laps(3, hover_feedforward=False)
    return sc, slung.simulate(sc)


def test_network_learns_during_takeoff_then_laps_are_alike(three_laps_no_ff):
    """Without feed-forward the network learns the weight while taking off (49 mm RMS); the
    three laps after it are alike to 0.1 % (9.48 mm): nothing more is learned lap by lap."""
    _, r = three_laps_no_ff
    assert r.status is SimStatus.COMPLETED
    takeoff, *laps = _segment_rms(r, 3)
    assert takeoff > 3.0 * max(laps)
    assert max(laps) - min(laps) < 5e-3 * min(laps)


def test_laps_alike_with_feedforward():
    r = slung.simulate(_square_laps(3, hover_feedforward=True))
    _, *laps = _segment_rms(r, 3)
    assert max(laps) - min(laps) < 5e-3 * min(laps)


def _channels(sc: Scenario, r: slung.Result, mask: np.ndarray) -> list[tuple[float, float, float]]:
    """Per channel (phi, theta, psi, z): RMS of the true term f (eq. 4.22), RMS of the learned
    output f_hat, RMS of f_hat - f, over ``mask``."""
    f = inner_dynamics(r, sc.params, sc.controller.gains.Lambda)[mask]
    f_hat = np.stack([r["nn_phi"], r["nn_theta"], r["nn_psi"], r["nn_z"]], axis=1)[mask]
    rms = lambda a: float(np.sqrt(np.mean(a**2)))  # noqa: E731
    return [(rms(f[:, c]), rms(f_hat[:, c]), rms(f_hat[:, c] - f[:, c])) for c in range(4)]


def test_altitude_channel_learns_its_term(three_laps_no_ff):
    """The z output converges to f_z = M (z_dd_d + Lambda e_dot) + k_t z_dot + M g: in the last
    lap to 0.05 % (0.010 N of 19.6 N); at lift-off it knew nothing."""
    sc, r = three_laps_no_ff
    t = r.time
    f_z, _, err_last = _channels(sc, r, t > TAKEOFF + 2 * LAP)[3]
    _, _, err_first = _channels(sc, r, (t > 1.0) & (t < 3.0))[3]
    assert err_last < 1e-3 * f_z
    assert err_last < 0.01 * err_first
    assert np.mean(r["nn_z"][t > TAKEOFF + 2 * LAP]) == pytest.approx(
        sc.params.total_mass * sc.params.g, rel=2e-3
    )


def test_attitude_channels_do_not_learn_their_terms_on_gentle_flights(three_laps_no_ff):
    """What the data say (docs/controllers.md): on the square the roll and pitch terms are
    about 0.05 N m RMS and the network does not model them (its outputs are smaller than the
    terms and uncorrelated with them; the error is larger than outputting zero); K_v does that
    work. A network that learned them would fail here: update the docs with it."""
    sc, r = three_laps_no_ff
    t = r.time
    last = t > TAKEOFF + 2 * LAP
    f = inner_dynamics(r, sc.params, sc.controller.gains.Lambda)[last]
    f_hat = np.stack([r["nn_phi"], r["nn_theta"]], axis=1)[last]
    for c, (f_rms, hat_rms, err_rms) in enumerate(_channels(sc, r, last)[:2]):
        assert hat_rms < f_rms
        assert err_rms > f_rms  # worse than outputting zero
        assert abs(np.corrcoef(f[:, c], f_hat[:, c])[0, 1]) < 0.5
    assert np.max(np.abs(r["phi"] - r["phi_f"])[t > TAKEOFF]) < np.radians(0.5)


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


def _steady_sag(name: str) -> float:
    """(m - m_nominal) g / (K_v,z Lambda_z): where a controller without integral action hovers."""
    sc = load(name)
    g = sc.controller.gains
    return (sc.params.m - sc.nominal_params.m) * sc.params.g / (g.K_v[3] * g.Lambda[3])


def test_parameter_change_flc_hovers_low_nnflc_learns(param_change):
    """Mass x 2 under the same limits (vz_max = 3 m/s for both): the FLC, with no integral
    action, sags to (m - m_nom) g / (K_v Lambda) = 0.73 m below its reference (0.74 m RMS);
    the NN-FLC learns the weight and tracks at 0.03 m RMS."""
    flc = param_change["param-change-flc"]
    nn = param_change["param-change-nnflc"]
    assert flc.params.m == 2 * load("param-change-flc").nominal_params.m
    assert flc.status is SimStatus.COMPLETED
    assert flc["z_ref"][-1] - flc["z"][-1] == pytest.approx(_steady_sag("param-change-flc"), rel=0.01)
    assert nn.status is SimStatus.COMPLETED
    assert nn.metrics()["rms_error"] < 0.05
    assert flc.metrics()["rms_error"] > 15 * nn.metrics()["rms_error"]


def test_learning_is_what_tracks_under_parameter_change(param_change):
    """The same NN-FLC with F = G = 0 (same K_v, same limits) sags exactly like the FLC."""
    nn = param_change["param-change-nnflc"].metrics()["rms_error"]
    off = param_change["param-change-nnflc-nolearn"]
    assert np.all(off["W_norm"] == 0.0)
    assert off["z_ref"][-1] - off["z"][-1] == pytest.approx(
        _steady_sag("param-change-nnflc-nolearn"), rel=0.01
    )
    assert off.metrics()["rms_error"] > 15 * nn


def test_vz_max_limits_the_nnflc_like_the_flc():
    """With the default vz_max = 1.5 m/s both controllers can push at most K_v,z vz_max =
    13.5 N against the missing 19.6 N: without learning the NN-FLC sinks like the FLC does."""
    for name in ("param-change-flc", "param-change-nnflc-nolearn"):
        data = load(name).model_dump()
        data["controller"]["gains"]["vz_max"] = 1.5
        assert slung.simulate(Scenario.from_dict(data)).status is SimStatus.GROUNDED, name


@pytest.mark.parametrize("exact", [False, True])
def test_exact_tilt_option_tracks_like_the_flc(exact):
    """exact_tilt = true once commanded twice the tilt in the NN-FLC (it passed nu_z = 0)."""
    runs = {}
    for kind in ("flc", "nnflc"):
        data = load("square-nnflc").model_dump()
        data["controller"] = {"kind": kind, "gains": {"exact_tilt": exact}}
        runs[kind] = slung.simulate(Scenario.from_dict(data)).metrics()["rms_error"]
    assert runs["nnflc"] < 1.2 * runs["flc"] and runs["nnflc"] < 0.015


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


def test_the_default_attitude_rate_survives_real_rotors_and_sensors_where_the_thesiss_runs_away():
    """Rotor lag (30 ms), IMU noise and biases and the EKF's estimate: the thesis's one rate
    F = 10 on the attitude channels drives their weights away within seconds (attitude limit);
    the default F_attitude = 0.3 flies the whole square with them bounded (docs/controllers.md)."""
    base = load("square-nnflc-load-real").model_dump()
    runs = {}
    for rate in (None, 0.3):
        data = {**base, "controller": {"kind": "nnflc", "gains": {"nn": {"F_attitude": rate}}}}
        runs[rate] = slung.simulate(Scenario.from_dict(data))
    thesis, default = runs[None], runs[0.3]
    assert thesis.status is SimStatus.ATTITUDE_LIMIT and thesis.time[-1] < 30.0
    assert float(thesis["W_norm"].max()) > 20.0  # the weights ran away
    assert default.status is SimStatus.COMPLETED and default.time[-1] == pytest.approx(120.0)
    assert float(default["W_norm"].max()) < 5.0 and default.metrics()["rms_error"] < 0.03


def test_the_climb_feedforward_takes_the_reference_s_vertical_inertia_off_the_network():
    """Take-off (5 m in 5 s): with M z_ref_dd added to the hover thrust the altitude error is
    under 1 cm; with the thesis's M g alone the network must learn each climb's inertia and lags
    by 3 cm (measured 0.0097 vs 0.031 m peak)."""
    base = load("square-nnflc").model_dump()
    base["duration"] = 20.0
    peaks = {}
    for climb in (False, True):
        data = {**base, "controller": {"kind": "nnflc", "gains": {"nn": {"climb_feedforward": climb}}}}
        r = slung.simulate(Scenario.from_dict(data))
        window = (r.time >= 1.0) & (r.time < 8.0)
        peaks[climb] = float(np.max(np.abs(r["z"] - r["z_ref"])[window]))
    assert peaks[True] < 0.012 and peaks[False] > 2.5 * peaks[True]


def _bench_task(family: str, seed: int, controller: dict) -> slung.Result:
    from slung.bench.families import FAMILIES, task_rng

    data = FAMILIES[family].draw(task_rng(family, seed))  # a tuning seed of the bench
    nominal = data.get("controller", {}).get("nominal")
    data["controller"] = {**controller, **({"nominal": nominal} if nominal else {})}
    return slung.simulate(Scenario.from_dict(data))


def test_the_nominal_model_with_learning_off_is_the_flc_exactly():
    """``model = "nominal"`` is the FLC's law plus the network's output: frozen at W = 0 and with
    the FLC's outer loop (mass from the model), the flight is the FLC's bit for bit (a heavy
    transport task of the bench: 0.55 kg on 0.6 m, two legs)."""
    flc = _bench_task("transport", 2, {"kind": "flc"})
    frozen = {"mass_free_outer": False, "nn": {"model": "nominal", "learning": "off"}}
    aug = _bench_task("transport", 2, {"kind": "nnflc", "gains": frozen})
    assert flc.status is SimStatus.COMPLETED and aug.status is SimStatus.COMPLETED
    for name in ("x", "y", "z", "phi", "theta", "psi", "phiL", "thetaL", "T1", "T2", "T3", "T4"):
        np.testing.assert_array_equal(aug[name], flc[name], err_msg=name)
    learning = _bench_task("transport", 2, {"kind": "nnflc", "gains": {**frozen, "nn": {"model": "nominal"}}})
    assert not np.array_equal(learning["x"], flc["x"])  # the network does act when it learns


def test_the_augmented_network_carries_an_unmodelled_load_that_the_flc_and_its_frozen_self_lose():
    """A 1.41 kg load the controller's model does not have (bench task unmodelled-load 9): the FLC
    and the augmented NN-FLC with learning off sag off the track (TRACKING_LOST, RMS about 1 m);
    learning, the network takes the load's weight and pull (RMS 0.026 m measured)."""
    flc = _bench_task("unmodelled-load", 9, {"kind": "flc"})
    runs = {}
    for learning in ("off", "full"):
        gains = {"nn": {"model": "nominal", "learning": learning}}
        runs[learning] = _bench_task("unmodelled-load", 9, {"kind": "nnflc", "gains": gains})
    assert flc.status is SimStatus.TRACKING_LOST
    assert runs["off"].status is SimStatus.TRACKING_LOST
    assert runs["full"].status is SimStatus.COMPLETED
    assert runs["full"].metrics()["rms_error"] < 0.04
    assert float(runs["full"]["W_norm"].max()) < 10.0


@pytest.mark.parametrize(
    ("nn", "word"),
    [({"model": "exact"}, "model"), ({"model": "nominal", "hover_feedforward": False}, "hover_feedforward")],
)
def test_an_unknown_model_or_a_feedforward_the_model_overrides_is_refused_in_one_line(nn, word):
    data = load("square-nnflc").model_dump()
    data["controller"] = {"kind": "nnflc", "gains": {"nn": nn}}
    with pytest.raises(slung.ScenarioError) as err:
        Scenario.from_dict(data)
    assert word in str(err.value).splitlines()[0]


@pytest.mark.parametrize("L", [1, 3, 4, 10, 13])
def test_the_forward_pass_is_the_two_layer_network_in_each_units_own_order(L):
    """z = V^T x, sigma_hat = (1, logistic(z)), y = W^T sigma_hat (eq. 4.24), evaluated one unit at
    a time in plain Python in the order of the sums: the compiled pass (four units at a time, a
    remainder for L mod 4) gives the same numbers bit for bit."""
    import math

    from slung.control.nn import forward

    rng = np.random.default_rng(L)
    n_in, n_out = 21, 4
    v, w, x = rng.normal(size=n_in * L), rng.normal(size=(L + 1) * n_out), rng.normal(size=n_in)
    z, sig, y = np.zeros(L), np.zeros(L + 1), np.zeros(n_out)
    forward(v, w, x, n_in, L, n_out, z, sig, y)
    zr = []
    for j in range(L):
        a = 0.0
        for i in range(n_in):
            a += float(v[i * L + j]) * float(x[i])
        zr.append(a)
    sr = [1.0] + [1.0 / (1.0 + math.exp(-a)) for a in zr]
    yr = []
    for c in range(n_out):
        a = 0.0
        for k in range(L + 1):
            a += float(w[k * n_out + c]) * sr[k]
        yr.append(a)
    assert z.tolist() == zr and sig.tolist() == sr and y.tolist() == yr
    np.testing.assert_allclose(y, w.reshape(L + 1, n_out).T @ sr, rtol=1e-12)


@pytest.mark.parametrize("period", [0.001, 0.002])
def test_the_logged_weight_norms_are_those_of_the_weights_flown(period):
    """The norms are taken where the loop logs (not at each sample): the last sample logged holds
    the Frobenius norms of the inner network's W and V and the outer network's W as the run left
    them; with the norms missing from the log, or read from the wrong block, this fails."""
    from slung.control.nnflc import N_IN, N_IN_O, N_OUT, N_OUT_O, S_V, _block
    from slung.simulation.run import collect, prepare, run

    data = load("square-nnflc").model_dump()
    data.update(duration=25.0, control_period=period)
    data["controller"]["gains"] = {"nn": {"outer": True, "F_attitude": 2.0}}
    prep = run(prepare(Scenario.from_dict(data)))
    r = collect(prep)
    s, L, Lo = prep.state.cstate, 10, 10
    iw = S_V + N_IN * L
    v, w = s[S_V:iw], s[iw : iw + (L + 1) * N_OUT]
    io = S_V + _block(N_IN, L, N_OUT) + N_IN_O * Lo
    w_outer = s[io : io + (Lo + 1) * N_OUT_O]
    assert min(np.linalg.norm(v), np.linalg.norm(w), np.linalg.norm(w_outer)) > 1e-3  # all learning
    for name, weights in (("V_norm", v), ("W_norm", w), ("W_outer_norm", w_outer)):
        assert r[name][-1] == pytest.approx(np.linalg.norm(weights), rel=1e-12), name
