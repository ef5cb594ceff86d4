"""A load-path plan checked before it flies, and stretched in time until the vehicle can fly it.

The plan (``trajectory.plan = "load"``, ``trajectory.load_plan``) asks the vehicle for a thrust
``M (a_ff + g e3)`` along its reference. It is flyable when, on the controller's nominal model,
every sample keeps (``PLAN_MARGIN`` of each limit):
- the tilt of ``a_ff + g e3`` within the FLC's ``tilt_max`` and its rate within
  ``tilt_rate_max`` (the command filter's limits);
- every jump ``Δ`` of the tilt rate small enough that the command filter, ramping the rate at
  ``tilt_acc_max``, falls at most ``TILT_LAG`` behind: ``Δ² / (2 tilt_acc_max) ≤ TILT_LAG``. C4
  legs make the tilt rate jump where a leg starts and ends (it needs the path's fifth
  derivative, which they leave discontinuous); a 10 m leg of 6 s with 1 kg on 2 m jumps
  1.7 rad/s, a lag of 40°, and the load swung to 75° after the stop: fast legs are lost there;
- the thrust within the four rotors' ``4 thrust_max``;
- the planned cable angle (of the force on the load, ``m_L (a_L + g e3) - D``) within
  ``limits.cable_max``, and no larger than the quasi-static swing of the same legs flown as
  the vehicle's route (minimum-jerk, ``plan = "vehicle"``): the plan never asks for more swing
  than a vehicle flying the route itself would have at best (C4 legs cruise 13 % faster than
  minimum-jerk ones, and with drag the load trails further).
A plan that is not flyable is stretched (``plan_check = "stretch"``, the default): every leg's
duration (and the square's climb) times the smallest ``k`` in steps of ``STRETCH_STEP`` up to
``STRETCH_MAX`` that makes it flyable, the dwells kept and the run lengthened by the time added.
``"refuse"`` refuses such a plan in one line (naming the first limit it breaks and the ``k`` it
needs); ``"off"`` flies it unchecked (the behaviour before the check).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from slung.scenarios.schema import Scenario, ScenarioError
from slung.simulation.metrics import quasi_static_angle
from slung.trajectory.reference import Reference

__all__ = [
    "PLAN_MARGIN",
    "STRETCH_MAX",
    "STRETCH_STEP",
    "TILT_LAG",
    "feasible_plan",
    "plan_violation",
    "route_swing",
]

PLAN_MARGIN = 0.9
"""A plan may use this share of each limit (the rest is the feedback's)."""
TILT_LAG = math.radians(1.0)
"""The largest tilt error a tilt-rate jump may cost the command filter [rad]."""
STRETCH_STEP = 0.05
STRETCH_MAX = 4.0
SAMPLE = 0.01
"""Check step [s]."""


def _limits(sc: Scenario) -> dict[str, float]:
    g = getattr(sc.controller, "gains", None)
    p = sc.nominal_params
    return {
        "tilt": getattr(g, "tilt_max", math.radians(20.0)),
        "tilt rate": getattr(g, "tilt_rate_max", 2.0),
        "thrust": 4.0 * p.thrust_max,
        "cable angle": sc.limits.cable_max,
    }


def route_swing(sc: Scenario) -> float:
    """The peak quasi-static swing of ``sc``'s legs flown as the vehicle's route [rad]."""
    t = np.arange(0.0, sc.duration, SAMPLE)
    flown = sc.trajectory.model_copy(update={"plan": "vehicle"}).build(sc.duration).sample(t)
    return float(np.max(quasi_static_angle(flown[:, 8:11], flown[:, 4:7], sc.nominal_params)))


def plan_violation(sc: Scenario, ref: Reference, floor: float | None = None) -> str | None:
    """The first limit the planned reference ``ref`` of ``sc`` breaks (a phrase), or None;
    ``floor``: the swing it may plan (default: :func:`route_swing` of ``sc``) [rad]."""
    p = sc.nominal_params
    t = np.arange(0.0, ref.end_time, SAMPLE)
    rows = ref.sample(t)
    n = rows[:, 8:11] + np.array([0.0, 0.0, p.g])  # a_ff + g e3: the thrust per unit mass
    norm = np.linalg.norm(n, axis=1)
    b3 = n / norm[:, None]
    tilt = np.arccos(np.clip(b3[:, 2], -1.0, 1.0))
    rate_v = np.gradient(b3, SAMPLE, axis=0)
    rate = np.linalg.norm(rate_v, axis=1)
    jump = np.zeros_like(rate)
    jump[1:-1] = np.linalg.norm(rate_v[2:] - rate_v[:-2], axis=1)
    tilt_acc_max = getattr(getattr(sc.controller, "gains", None), "tilt_acc_max", 2.0)
    lag = jump**2 / (2.0 * tilt_acc_max)
    load = ref.load_plan.sample(t) if ref.load_plan is not None else rows
    drag = 0.5 * p.rho * p.S_L if p.load_drag else 0.0
    v_L = load[:, 4:7]
    f = (
        p.m_L * (load[:, 8:11] + np.array([0.0, 0.0, p.g]))
        + drag * np.linalg.norm(v_L, axis=1)[:, None] * v_L
    )
    cable = np.arccos(np.clip(f[:, 2] / np.linalg.norm(f, axis=1), -1.0, 1.0))
    floor = route_swing(sc) if floor is None else floor
    values = {
        "tilt": tilt, "tilt rate": rate, "filter lag": lag, "thrust": (p.m + p.m_L) * norm,
        "cable angle": cable,
        "swing over the route's own": cable,
    }  # fmt: skip
    units = {
        "tilt": "rad",
        "tilt rate": "rad/s",
        "filter lag": "rad",
        "thrust": "N",
        "cable angle": "rad",
        "swing over the route's own": "rad",
    }
    limits = {
        **_limits(sc),
        "filter lag": TILT_LAG / PLAN_MARGIN,
        "swing over the route's own": max(floor, 1e-3),  # with the margin: below the route's own
    }
    for name, limit in limits.items():
        i = int(np.argmax(values[name]))
        if values[name][i] > PLAN_MARGIN * limit:
            value, most = values[name][i], PLAN_MARGIN * limit
            return f"{name} {value:.3g} {units[name]} at t = {t[i]:.2f} s (limit {most:.3g})"
    return None


def _stretched(sc: Scenario, k: float) -> Scenario:
    """``sc`` with every leg (and the square's climb) ``k`` times longer and the run lengthened
    by the time that adds."""
    tr = sc.trajectory
    if tr.kind == "route":
        update: dict[str, Any] = {"leg_durations": [d * k for d in tr.leg_durations]}
    else:  # square
        update = {"leg_duration": tr.leg_duration * k, "takeoff_duration": tr.takeoff_duration * k}
    added = tr.model_copy(update=update).build(1e6).end_time - tr.build(1e6).end_time
    data: dict[str, Any] = sc.model_dump(mode="json")
    data["trajectory"].update(update)
    data["duration"] = sc.duration + added
    return Scenario.from_dict(data, source=sc.name)


def feasible_plan(sc: Scenario, build: Any) -> tuple[Scenario, Reference, float]:
    """``(scenario, its planned reference, k)``: ``sc`` itself (k = 1) when its plan is flyable
    or unchecked, else stretched by the smallest flyable ``k``; ScenarioError (one line) when
    ``plan_check = "refuse"`` or no ``k`` up to STRETCH_MAX is enough. ``build(sc)`` plans."""
    mode = getattr(sc.trajectory, "plan_check", "off")
    ref = build(sc)
    if mode == "off":
        return sc, ref, 1.0
    floor = route_swing(sc)  # the route as asked: stretching must not lower the bar
    why = plan_violation(sc, ref, floor)
    if why is None:
        return sc, ref, 1.0
    first = why
    k = 1.0
    while why is not None:
        k = round(k + STRETCH_STEP, 10)
        if k > STRETCH_MAX + 1e-9:
            raise ScenarioError(
                f"{sc.name}: trajectory.plan = 'load': no plan up to {STRETCH_MAX:g} times slower is flyable "
                f"({why}); lengthen the legs or lighten the task"
            )
        stretched = _stretched(sc, k)
        ref = build(stretched)
        why = plan_violation(stretched, ref, floor)
    if mode == "refuse":
        raise ScenarioError(
            f"{sc.name}: trajectory.plan = 'load': the plan is not flyable ({first}); legs {k:g} times "
            "longer are (or set trajectory.plan_check = 'stretch')"
        )
    return stretched, ref, k
