"""Yaw must not cost altitude: yaw given up first in the mixer, a rate-limited yaw reference."""

from __future__ import annotations

import math

import numpy as np
import pytest

import slung
from conftest import variant
from slung import Params, SimStatus
from slung.plant import mix, params_array
from slung.plant.rotors import unmix_into


def test_mixer_gives_up_yaw_before_thrust_and_roll_pitch():
    p = Params()
    pa = params_array(p)
    cmd = np.array([29.43, 0.3, -0.2, 5.0])  # a yaw torque far beyond the rotors' d = 0.011 m
    thrusts = np.zeros(4)
    assert unmix_into(pa, cmd, np.zeros(4), thrusts) == 1
    delivered = mix(thrusts, p.l, p.d)
    assert delivered[:3] == pytest.approx(cmd[:3], rel=1e-12)  # thrust, roll, pitch kept
    assert 0.0 < delivered[3] < cmd[3]  # as much yaw as is left
    assert np.all(thrusts >= -1e-12) and np.all(thrusts <= p.thrust_max + 1e-12)
    assert min(thrusts.min(), p.thrust_max - thrusts.max()) == pytest.approx(0.0, abs=1e-12)
    feasible = np.array([29.43, 0.3, -0.2, 0.05])
    assert unmix_into(pa, feasible, np.zeros(4), thrusts) == 0
    assert mix(thrusts, p.l, p.d) == pytest.approx(feasible, rel=1e-12)


@pytest.mark.parametrize("name", ["yaw-step-flc", "eight-flc-load-heading90"])
def test_a_90_degree_yaw_costs_no_altitude(name):
    r = slung.simulate(name)
    m = r.metrics()
    assert r.status is SimStatus.COMPLETED
    assert np.max(np.abs(r["z"] - r["z_ref"])) <= 0.2
    assert m["time_saturated"] == 0.0
    assert abs(math.degrees(r["psi"][-1]) - 90.0) < 0.5  # the heading converges
    assert math.degrees(np.max(r["psi"])) < 91.0  # without overshoot
    assert m["rms_error"] < 0.05


def test_without_the_yaw_filter_the_mixer_still_holds_altitude():
    """With the yaw reference passed straight in the rotors saturate for seconds (SATURATED),
    but yaw is what gives: the altitude stays put (before: 1.84 m above the reference)."""
    fast = {"kind": "flc", "gains": {"yaw_acc_max": 100.0, "yaw_rate_max": 100.0}}
    r = slung.simulate(variant("yaw-step-flc", controller=fast))
    assert r.status is SimStatus.SATURATED
    assert np.max(np.abs(r["z"] - r["z_ref"])) <= 0.2
    assert r.metrics()["saturation_longest"] > 2.0
