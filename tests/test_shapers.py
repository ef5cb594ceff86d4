"""Input shapers (ZV, ZVD, EI) tuned on the identified closed-loop swing mode: their
frequency tolerance, the identification, and the transport targets on the bundled square and
on routes, loads and cables that are not bundled."""

from __future__ import annotations

import math

import numpy as np
import pytest

import slung
from conftest import transport_targets_missed, variant
from slung.control.antiswing import AntiSwing, AntiSwingSpec
from slung.control.shapers import impulses, residual_vibration
from slung.scenarios.schema import ScenarioError, load
from slung.simulation.run import identify_swing_mode
from slung.simulation.swing_mode import fit_swing_mode


@pytest.mark.parametrize(
    ("method", "lo", "hi"),
    [("zv", 0.968, 1.032), ("zvd", 0.856, 1.143), ("zvdd", 0.760, 1.240), ("ei", 0.800, 1.200)],
)
def test_each_shaper_leaves_under_5_percent_over_its_frequency_band(method, lo, hi):
    """At 5 % residual: about +-3 % (ZV), +-14 % (ZVD), +-24 % (ZVDD: |cos(pi r / 2)|^3 <= 0.05), +-20 % (EI)
    of the frequency (zeta = 0)."""
    t, a = impulses(method, 2.5, 0.0)
    assert a.sum() == pytest.approx(1.0) and np.all(a > 0)
    w = 2.0 * math.pi / 2.5
    r = np.linspace(0.6, 1.4, 4001)
    v = residual_vibration(t, a, w * r, 0.0)
    band = r[v <= 0.0501]
    assert band.min() == pytest.approx(lo, abs=0.005) and band.max() == pytest.approx(hi, abs=0.005)
    assert residual_vibration(t, a, w, 0.0)[0] == pytest.approx(0.05 if method == "ei" else 0.0, abs=1e-9)
    unshaped = residual_vibration(np.zeros(1), np.ones(1), w * r, 0.0)
    assert np.all(unshaped == pytest.approx(1.0))


def test_damped_shapers_cancel_the_damped_mode():
    for method in ("zv", "zvd", "zvdd"):
        t, a = impulses(method, 2.5, 0.17)
        w_n = 2.0 * math.pi / 2.5 / math.sqrt(1.0 - 0.17**2)
        assert residual_vibration(t, a, w_n, 0.17)[0] < 1e-12
        # tuned without the damping it would not (ZVDD, robust to it, still leaves 1.9 %)
        assert residual_vibration(t, a, w_n, 0.0)[0] > (0.015 if method == "zvdd" else 0.05)


def test_the_identified_mode_is_the_swing_the_runs_show():
    """Hover release of the nominal model: 2.65 s, zeta 0.19, as the free swing after the
    square's stops shows; the bare pendulum's 2.84 s is 7 % off, model (b)'s 2.61 s 1.3 %."""
    from slung.analysis.antiswing import swing_mode

    sc = load("square-flc-load")
    period, zeta = identify_swing_mode(sc)
    assert period == pytest.approx(2.645, abs=0.01) and zeta == pytest.approx(0.194, abs=0.005)
    r = slung.simulate(sc)
    for t0, t1 in r.dwells[1:4]:
        m = (r.time > t0) & (r.time < t1)
        name = "phiL" if np.ptp(r["phiL"][m]) > np.ptp(r["thetaL"][m]) else "thetaL"
        p_run, z_run = fit_swing_mode(r.time[m] - t0, r[name][m])
        assert p_run == pytest.approx(period, rel=0.01) and z_run == pytest.approx(zeta, rel=0.05)
    assert period / sc.params.T_L == pytest.approx(0.932, abs=0.005)
    w_n, z_b = swing_mode(sc.params)
    assert 2.0 * math.pi / (w_n * math.sqrt(1.0 - z_b**2)) == pytest.approx(period, rel=0.02)


def test_a_shaper_delays_the_route_by_its_length_and_reports_it():
    sc = variant(
        "square-flc-load", antiswing={"enabled": True, "method": "zvd", "period": 2.5, "damping": 0.0}
    )
    shaper = AntiSwing(sc.antiswing, sc.nominal_params, sc.control_period)
    assert shaper.delay == pytest.approx(2.5)
    r = slung.simulate(sc)
    nominal = slung.simulate("square-flc-load")
    # the shaped x reference is the nominal one convolved with (1/4, 1/2, 1/4) at 0, 1.25, 2.5 s
    t = 20.0
    i = np.searchsorted(r.time, t)
    want = sum(
        w * np.interp(t - d, nominal.time, nominal["x_ref"])
        for w, d in ((0.25, 0.0), (0.5, 1.25), (0.25, 2.5))
    )
    assert r["x_ref"][i] == pytest.approx(want, abs=1e-4)
    assert r["x_ref"][i] - r["x_cor"][i] == pytest.approx(nominal["x_ref"][i], abs=1e-9)
    assert np.array_equal(r["z_ref"], nominal["z_ref"])  # altitude is not shaped


@pytest.fixture(scope="module")
def square():
    names = {"none": "square-flc-load", "zvd": "square-flc-load-swingfree", "tdf": "square-flc-antiswing"}
    return {m: slung.simulate(n).metrics() for m, n in names.items()}


def test_the_swing_free_square_meets_every_transport_target_and_the_feedback_does_not(square):
    assert transport_targets_missed(square["zvd"], square["none"]) == []
    assert set(transport_targets_missed(square["tdf"], square["none"])) >= {"excess", "peak ratio"}


@pytest.mark.parametrize(
    ("L", "m_L", "leg", "side"),
    [(1.2, 0.6, 6.0, 4.0), (2.8, 1.4, 10.0, 6.0), (1.7, 1.2, 7.0, 8.0)],
)
def test_the_zvd_shaper_meets_the_targets_on_loads_cables_and_routes_it_was_not_tuned_on(L, m_L, leg, side):
    change = {
        "params": {"L": L, "m_L": m_L},
        "initial": {"position": [0.0, 0.0, 5.0]},
        "trajectory": {"start_altitude": 5.0, "leg_duration": leg, "side": side},
    }
    none = slung.simulate(variant("square-flc-load", **change)).metrics()
    zvd = slung.simulate(
        variant("square-flc-load", antiswing={"enabled": True, "method": "zvd"}, **change)
    ).metrics()
    assert transport_targets_missed(zvd, none) == []
    assert transport_targets_missed(none, none) != []  # without it the targets are missed


def test_shaper_settings_are_checked():
    with pytest.raises(ValueError, match="delayed-feedback settings"):
        AntiSwingSpec(enabled=True, method="zv", k=0.2)
    with pytest.raises(ValueError, match="shaper settings"):
        AntiSwingSpec(enabled=True, period=2.0)
    with pytest.raises(ScenarioError, match=r"antiswing\.method"):
        variant("square-flc-load", antiswing={"enabled": True, "method": "zzv"})
    with pytest.raises(ValueError, match="zeta must lie"):
        impulses("zv", 2.0, 1.0)
