"""Delayed-feedback anti-swing: swing cut, tracking, sign, linear analysis, drag."""

from __future__ import annotations

import numpy as np
import pytest

import slung
from slung import Params, Scenario, ScenarioError, SimStatus
from slung.analysis import (
    closed_loop_response,
    closed_loop_root,
    decay_rate,
    pendulum_response,
    pendulum_root,
)
from slung.control.flc import WIND_GAINS
from slung.scenarios.schema import load
from slung.simulation.metrics import swing_angle


def _square(controller: str = "flc", **antiswing) -> slung.Result:
    data = load("square-flc-load").model_dump()
    data["controller"] = {"kind": controller}
    if antiswing:
        data["antiswing"] = {"enabled": True, **antiswing}
    return slung.simulate(Scenario.from_dict(data))


@pytest.fixture(scope="module")
def runs():
    return {
        "none": _square(),
        "default": _square(preset="default"),
        "thesis": _square(preset="thesis"),
        "flipped": _square(preset="default", k=-0.2),
    }


def _stop_decay(r: slung.Result) -> float:
    """Mean decay rate of the swing after the stops at the square's corners [1/s]."""
    t = r.time
    rates = []
    for t0, t1 in r.dwells[1:-1]:
        m = (t >= t0) & (t <= t1)
        sig = r["phiL"][m] if np.ptp(r["phiL"][m]) > np.ptp(r["thetaL"][m]) else r["thetaL"][m]
        rates.append(decay_rate(t[m], sig, t0))
    return float(np.mean(rates))


def test_default_damps_the_swing_after_each_stop(runs):
    """The preset's effect: the after-stop residual (largest swing from 3 s after each stop to
    the end of the hover, mean over the stops) falls by 63 % (0.292 deg -> 0.108 deg)."""
    none = runs["none"].metrics()["after_stop_residual"]
    default = runs["default"].metrics()["after_stop_residual"]
    assert runs["default"].status is SimStatus.COMPLETED
    assert default < 0.5 * none


def test_default_settles_within_two_seconds_of_every_stop_and_off_does_not(runs):
    """Below 0.5 deg for good within 1.5 s of every stop with the preset; 2.6 s without."""
    assert runs["default"].metrics()["settle_time_0p5deg"] < 2.0
    assert runs["none"].metrics()["settle_time_0p5deg"] > 2.0
    assert runs["default"].metrics()["stops_unsettled_0p5deg"] == 0.0


def test_default_barely_changes_the_swing_during_transport(runs):
    """Measured honestly, the delayed feedback acts after the stops, not while the load is
    carried: excess swing (beyond the quasi-static angle) 0.410 -> 0.381 deg, peak ratio
    1.55 -> 1.45, whole-flight RMS unchanged at its quasi-static floor (docs/antiswing.md)."""
    none, default = runs["none"].metrics(), runs["default"].metrics()
    assert default["excess_swing_rms"] > 0.8 * none["excess_swing_rms"]
    assert default["swing_rms"] == pytest.approx(none["swing_rms"], rel=0.02)
    assert none["swing_rms"] > none["swing_qs_rms"] > 0.8 * none["swing_rms"]


def test_thesis_preset_does_not_damp_with_a_real_outer_loop(runs):
    """C5b: with the outer loop's lag in the loop, k = 0.4, tau = 0.32 T_L swings more."""
    assert (
        runs["thesis"].metrics()["after_stop_residual"] > 1.2 * runs["none"].metrics()["after_stop_residual"]
    )


def test_tracking_against_the_nominal_path(runs):
    r, none = runs["default"], runs["none"]
    assert r.metrics()["rms_error"] < 0.2
    assert np.array_equal(r["x_ref"], none["x_ref"])  # x_ref stays the nominal path
    assert np.max(np.abs(r["x_cor"])) > 0.01


def test_correction_is_the_delayed_load_angle():
    """The thesis's law (eqs 4.42-4.43), the default preset without its washout and fade."""
    data = load("square-flc-load").model_dump()
    data.update(duration=30.0, log_period=0.001)
    data["antiswing"] = {"enabled": True, "preset": "default", "washout": 0.0, "fade": False}
    sc = Scenario.from_dict(data)
    r = slung.simulate(sc)
    k, _, tau_frac, _ = sc.antiswing.resolved()
    n = round(tau_frac * sc.params.T_L / sc.control_period)
    assert np.all(r["x_cor"][:n] == 0.0)  # zero before t < tau
    expected = k * sc.params.L * r["phiL"][: -n or None]
    # (the final sample holds the last control sample's correction, so it is left out)
    assert np.allclose(r["x_cor"][n:-1], expected[:-1], rtol=1e-12, atol=1e-15)


def test_the_default_correction_is_the_delayed_washed_out_angle_faded_by_the_amplitude():
    """A second implementation of the default preset's law in numpy from the logged load state
    (logged every control sample): the angle less its first-order low-pass (corner 0.1 omega),
    delayed by tau, times k L, times the fade of the amplitude sqrt(angle^2 + (rate / omega)^2)
    from 10 to 20 deg; a 3 m/s steady wind on a large drag area drives the load through the
    fade's band."""
    data = load("square-flc-load").model_dump()
    data.update(duration=30.0, log_period=0.001)
    data["wind"] = {"seed": 0, "steady": [3.0, 0.0, 0.0], "ramp": 1.0}
    data["params"] = {**data.get("params", {}), "S_L": 0.3, "load_drag": True}
    data["antiswing"] = {"enabled": True}
    sc = Scenario.from_dict(data)
    r = slung.simulate(sc)
    k, _, tau_frac, _ = sc.antiswing.resolved()
    lo, hi = sc.antiswing.resolved_fade()
    p = sc.nominal_params
    w2 = p.g / p.L
    c = sc.antiswing.resolved_washout() * np.sqrt(w2) * sc.control_period
    n = round(tau_frac * p.T_L / sc.control_period)
    phi, theta, dphi, dtheta = r["phiL"], r["thetaL"], r["dphiL"], r["dthetaL"]
    lp_phi = np.zeros_like(phi)
    lp = 0.0
    for i, v in enumerate(phi):
        lp += c * (v - lp)
        lp_phi[i] = lp
    amp = np.sqrt(phi**2 + theta**2 + (dphi**2 + dtheta**2) / w2)
    fade = np.clip((hi - amp) / (hi - lo), 0.0, 1.0)
    expected = k * p.L * (phi - lp_phi)[: -n or None] * fade[n:]
    assert amp.max() > lo  # the fade acted
    assert np.allclose(r["x_cor"][n:-1], expected[:-1], rtol=1e-9, atol=1e-12)


def test_the_fade_keeps_a_large_swing_out_of_the_feedback_s_limit_cycle():
    """Released at 30 deg under a 0.84 kg load on 1.1 m (bench transport task 19's): the FLC
    alone damps it, the delayed feedback without its fade pumps it into a 60-70 deg limit
    cycle, and with the default fade (10 -> 20 deg) it damps as the FLC's own loop does."""

    def release(antiswing: dict | None) -> float:
        data = {
            "duration": 30.0, "log_period": 0.02,
            "params": {"m_L": 0.8414, "L": 1.0988, "S_L": 0.0814, "load_drag": True},
            "initial": {"position": [0.0, 0.0, 5.0], "load_angles": [0.0, np.radians(30.0)]},
            "trajectory": {"kind": "hold", "start": [0.0, 0.0, 5.0]},
            "controller": {"kind": "flc"},
        }  # fmt: skip
        if antiswing is not None:
            data["antiswing"] = {"enabled": True, **antiswing}
        r = slung.simulate(Scenario.from_dict(data))
        return float(np.degrees(np.max(swing_angle(r["phiL"], r["thetaL"])[r.time > 20.0])))

    assert release(None) < 1.0
    assert release({"fade": False}) > 40.0
    assert release({}) < 1.0


def test_the_washout_leaves_no_steady_offset_in_a_steady_wind():
    """A 2 m/s steady wind hangs the load at a steady angle (below the fade): the thesis's law offsets the
    reference by k L phiL for good; with the default washout the offset decays away (the FLC
    with its wind gains, which hold station there)."""

    def final_correction(washout: float) -> tuple[float, float]:
        data = {
            "duration": 60.0, "log_period": 0.02,
            "params": {"m_L": 0.5, "L": 2.0, "S_L": 0.2, "load_drag": True},
            "wind": {"seed": 0, "steady": [2.0, 0.0, 0.0], "ramp": 5.0},
            "trajectory": {"kind": "hold", "start": [0.0, 0.0, 5.0]},
            "initial": {"position": [0.0, 0.0, 5.0]},
            "controller": {"kind": "flc", "gains": dict(WIND_GAINS)},  # it holds station in wind
            "antiswing": {"enabled": True, "washout": washout},
        }  # fmt: skip
        r = slung.simulate(Scenario.from_dict(data))
        assert r.status is SimStatus.COMPLETED
        last = r.time > 50.0
        cor = np.hypot(r["x_cor"][last], r["y_cor"][last]).max()
        return float(cor), float(0.2 * 2.0 * np.max(swing_angle(r["phiL"], r["thetaL"])[last]))

    plain, k_l_phi = final_correction(0.0)
    washed, _ = final_correction(0.1)
    assert k_l_phi > 0.02 and plain == pytest.approx(k_l_phi, rel=0.05)  # the steady offset
    assert washed < 0.05 * plain


@pytest.mark.parametrize(
    ("antiswing", "message"),
    [
        ({"fade": [0.3, 0.2]}, "fade"),
        ({"fade": [0.1, 2.0]}, "fade"),
        ({"washout": 1.5}, "washout"),
        ({"method": "zvd", "washout": 0.1}, "washout"),
        ({"method": "zvd", "fade": False}, "fade"),
    ],
)
def test_bad_fade_or_washout_is_refused_in_one_line(antiswing, message):
    data = load("square-flc-load").model_dump()
    data["antiswing"] = {"enabled": True, **antiswing}
    with pytest.raises(ScenarioError) as err:
        Scenario.from_dict(data)
    assert message in str(err.value).splitlines()[0]


def test_flipped_sign_grows_the_swing_as_predicted(runs):
    assert (
        runs["flipped"].metrics()["after_stop_residual"] > 2.0 * runs["none"].metrics()["after_stop_residual"]
    )
    p = Params()
    assert closed_loop_root(-0.2, 0.1 * p.T_L, True, p).real > closed_loop_root(0.0, 0.0, False, p).real


@pytest.mark.parametrize(("k", "tau_frac"), [(0.4, 0.32), (0.3, 0.325), (0.1, 0.25)])
def test_pendulum_root_matches_its_simulation(k, tau_frac):
    p = Params()
    root = pendulum_root(k, tau_frac * p.T_L, p.L, p.g)
    t, phi = pendulum_response(k, tau_frac * p.T_L, p.L, p.g, t_end=25.0)
    assert decay_rate(t, phi, 3.0) == pytest.approx(root.real, rel=0.1)


def test_pendulum_root_reproduces_the_design_notes():
    """physics.md C5: -0.38 at the thesis preset, about -0.70 at the optimum, k = 0.8 unstable."""
    p = Params()
    assert pendulum_root(0.4, 0.32 * p.T_L, p.L).real == pytest.approx(-0.38, abs=0.01)
    assert pendulum_root(0.30, 0.325 * p.T_L, p.L).real == pytest.approx(-0.70, abs=0.01)
    assert pendulum_root(0.8, 0.32 * p.T_L, p.L).real > 0.0
    assert pendulum_root(-0.4, 0.32 * p.T_L, p.L).real > 0.0


@pytest.mark.parametrize(("k", "tau_frac", "velocity"), [(0.0, 0.0, False), (0.4, 0.32, False),
                                                         (0.2, 0.32, True)])  # fmt: skip
def test_closed_loop_root_matches_its_simulation(k, tau_frac, velocity):
    p = Params()
    root = closed_loop_root(k, tau_frac * p.T_L, velocity, p)
    t, z = closed_loop_response(k, tau_frac * p.T_L, velocity, p, t_end=25.0)
    assert decay_rate(t, z[:, 6], 5.0) == pytest.approx(root.real, rel=0.1)


def test_the_rightmost_root_does_not_depend_on_the_seeds_discretization():
    """closed_loop_root seeds Newton with 12 Chebyshev nodes (ROOT_CHEB): the refined root is the
    one 24 nodes give, across k, tau and both settings, to 1e-12 (a coarser seed that fell in
    another root's basin would move it by far more)."""
    from slung.analysis.antiswing import ROOT_CHEB, closed_loop_roots

    p = Params()
    assert ROOT_CHEB < 24
    for velocity in (False, True):
        for k in (0.0, 0.3, 0.6):
            for f in (0.05, 0.3, 0.6):
                fine = closed_loop_roots(k, f * p.T_L, velocity, p, count=4, n_cheb=24)[0]
                assert abs(closed_loop_root(k, f * p.T_L, velocity, p) - fine) < 1e-12, (k, f, velocity)


def test_closed_loop_root_predicts_the_measured_change_in_damping(runs):
    """(b) says the thesis preset damps less and the default more than no anti-swing;
    the full nonlinear flights agree, and the decay rates match to 10 %."""
    p = load("square-flc-load").nominal_params
    base = closed_loop_root(0.0, 0.0, False, p).real
    thesis = closed_loop_root(0.4, 0.32 * p.T_L, False, p).real
    default = closed_loop_root(0.2, 0.1 * p.T_L, True, p).real
    measured = {name: _stop_decay(runs[name]) for name in ("none", "thesis", "default")}
    assert thesis > base > default
    assert measured["thesis"] > measured["none"] > measured["default"]
    assert measured["none"] == pytest.approx(base, rel=0.1)
    assert measured["thesis"] == pytest.approx(thesis, rel=0.1)


def test_nnflc_with_antiswing_also_damps_after_stops():
    none = _square("nnflc").metrics()["after_stop_residual"]
    on = _square("nnflc", preset="default").metrics()["after_stop_residual"]
    assert on < 0.5 * none


def test_load_drag_damps_the_swing_faster():
    on, off = slung.simulate("swing-release-drag-on"), slung.simulate("swing-release-drag-off")
    t = on.time
    window = (t > 1.0) & (t < 6.0)
    assert np.max(swing_angle(on["phiL"], on["thetaL"])[window]) < 0.8 * np.max(
        swing_angle(off["phiL"], off["thetaL"])[window]
    )
    assert on.metrics()["swing_rms"] < 0.9 * off.metrics()["swing_rms"]


def test_antiswing_needs_a_load():
    data = load("square-flc").model_dump()
    data["antiswing"] = {"enabled": True}
    with pytest.raises(ScenarioError, match="antiswing: enabled, but no load"):
        Scenario.from_dict(data)
