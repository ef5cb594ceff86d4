"""Swing metrics against the quasi-static angle, tracking and saturation verdicts."""

from __future__ import annotations

import math

import numpy as np
import pytest
import xarray as xr

import slung
from conftest import variant
from slung import Params, SimStatus
from slung.simulation.metrics import SETTLE_ANGLE, compute_metrics, quasi_static_angle


def test_quasi_static_angle_without_drag_is_the_tilt_of_the_specific_force():
    p = Params(load_drag=False)
    acc = np.array([[3.0, 4.0, 0.0], [0.0, 0.0, 0.0], [1.0, 0.0, 2.0]])
    qs = quasi_static_angle(acc, np.zeros((3, 3)), p)
    assert qs == pytest.approx([math.atan2(5.0, p.g), 0.0, math.atan2(1.0, p.g + 2.0)], rel=1e-12)


def test_quasi_static_angle_with_drag_leans_against_the_airflow():
    """At constant speed v the load trails at atan(rho S_L v^2 / (2 m_L g))."""
    p = Params()
    v = 3.0
    qs = quasi_static_angle(np.zeros((1, 3)), np.array([[v, 0.0, 0.0]]), p)
    assert qs[0] == pytest.approx(math.atan(0.5 * p.rho * p.S_L * v * v / (p.m_L * p.g)), rel=1e-12)


def _dataset(t: np.ndarray, phiL: np.ndarray, ax: np.ndarray) -> xr.Dataset:
    zero = np.zeros_like(t)
    names = {"x": zero, "y": zero, "z": zero, "phi": zero, "theta": zero, "phiL": phiL, "thetaL": zero}
    names |= {f"{n}_ref": zero for n in ("x", "y", "z", "vx", "vy", "vz", "ay", "az")} | {"ax_ref": ax}
    return xr.Dataset({k: ("time", v) for k, v in names.items()}, coords={"time": t})


def test_a_load_hanging_at_its_quasi_static_angle_has_no_excess_swing():
    p = Params(load_drag=False)
    t = np.linspace(0.0, 10.0, 1001)
    ax = np.where(t < 5.0, 2.0, 0.0)
    m = compute_metrics(_dataset(t, np.arctan2(ax, p.g), ax), p, ())
    assert m["excess_swing_rms"] < 1e-12
    assert m["swing_peak_ratio"] == pytest.approx(1.0)
    assert m["swing_rms"] == pytest.approx(m["swing_qs_rms"])


def test_after_stop_residual_and_settling_of_a_decaying_swing():
    """A swing 2 deg e^(-t/2) cos(2 pi t / 2.5) after a stop at t = 0, hover window 10 s."""
    p = Params(load_drag=False)
    t = np.linspace(0.0, 10.0, 10001)
    swing = math.radians(2.0) * np.exp(-t / 2.0) * np.cos(2 * math.pi * t / 2.5)
    m = compute_metrics(_dataset(t, swing, np.zeros_like(t)), p, ((0.0, 10.0),))
    after = t >= 3.0
    assert m["after_stop_residual"] == pytest.approx(np.max(np.abs(swing[after])), rel=1e-12)
    # settles for good once the envelope is below 0.5 deg: t = 2 ln(4) = 2.77 s, less a peak
    last_above = t[np.abs(swing) >= SETTLE_ANGLE][-1]
    assert m["settle_time_0p5deg"] == pytest.approx(last_above)
    assert 2.0 < m["settle_time_0p5deg"] < 2 * math.log(4.0)
    assert m["stops_unsettled_0p5deg"] == 0.0


def test_quasi_static_floor_of_the_bundled_square():
    """Whole-flight swing RMS 1.170 deg of which 0.955 deg is the quasi-static floor."""
    m = slung.simulate("square-flc-load").metrics()
    assert math.degrees(m["swing_rms"]) == pytest.approx(1.170, abs=0.005)
    assert math.degrees(m["swing_qs_rms"]) == pytest.approx(0.955, abs=0.005)
    assert m["swing_peak"] > m["swing_qs_peak"]


def test_tracking_lost_is_not_ok_and_the_run_goes_on():
    """Outer-loop gains far too stiff: 3 m RMS, the load swinging 75 deg; the run continues."""
    sc = variant("square-flc-load", duration=30.0,
                 controller={"kind": "flc", "gains": {"Kp_o": 20.0, "Kd_o": 0.2, "v_max": 20.0,
                                                      "tilt_max": 0.7}})  # fmt: skip
    r = slung.simulate(sc)
    assert r.status is SimStatus.TRACKING_LOST and not r.status.ok
    assert r.time[-1] == pytest.approx(30.0)
    assert r.metrics()["off_track_longest"] > sc.limits.track_time
    loose = variant("square-flc-load", duration=30.0, controller=sc.controller.model_dump(),
                    limits={"track_max": 20.0})  # fmt: skip
    assert slung.simulate(loose).status is SimStatus.COMPLETED


def test_thrust_starved_flight_is_saturated_not_ok():
    """thrust_max = 7.5 N carries the 29.4 N of vehicle and load with almost nothing to spare."""
    r = slung.simulate(variant("square-flc-load", params={"thrust_max": 7.5}))
    m = r.metrics()
    assert r.status is SimStatus.SATURATED and not r.status.ok
    assert m["saturation_longest"] > 2.0 and m["time_at_thrust_limit"] >= m["saturation_longest"]
    assert r.time[-1] == pytest.approx(120.0)
    ok = slung.simulate("square-flc-load").metrics()
    assert ok["time_saturated"] == 0.0 and ok["time_at_thrust_limit"] == 0.0
