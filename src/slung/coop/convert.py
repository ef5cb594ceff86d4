"""A single-vehicle scenario as the n = 1 point-payload case of cooperative transport (its load
the payload, its cable the one cable, the thesis FLC as the decentralized controller with the
whole load as its share); it flies to the same numbers (tests/test_coop.py)."""

from __future__ import annotations

import numpy as np

from slung.coop.schema import CoopScenario
from slung.scenarios.schema import Scenario, ScenarioError

__all__ = ["from_single"]


def from_single(sc: Scenario) -> tuple[CoopScenario, dict]:
    """(the cooperative scenario, the keyword arguments of ``simulate_coop`` that keep the
    single scenario's reference as the vehicle's): a taut cable, the load hanging still under
    the hook, the FLC, no wind, sensors, actuators or events; else one line saying what is not."""
    if sc.controller.kind != "flc" or sc.controller.nominal:
        raise ScenarioError(f"{sc.name}: only an FLC scenario on the plant's own parameters converts")
    if sc.wind or sc.actuators or sc.sensors or sc.events.rotor_failure or sc.antiswing.enabled:
        raise ScenarioError(f"{sc.name}: wind, actuators, sensors, events and anti-swing do not convert")
    if not sc.params.load_attached or any(sc.initial.load_angles) or any(sc.initial.load_rates):
        raise ScenarioError(f"{sc.name}: needs a load hanging still at the start")
    if (
        sc.trajectory.kind not in ("hold", "route", "square")
        or getattr(sc.trajectory, "plan", "vehicle") != "vehicle"
    ):
        raise ScenarioError(f"{sc.name}: the trajectory must be a vehicle's hold, route or square")
    p = sc.params
    start = np.array(sc.initial.position, dtype=float)
    payload = start + np.array(p.hook_offset) - np.array([0.0, 0.0, p.L])
    data = {
        "name": sc.name, "description": sc.description, "duration": sc.duration, "dt": sc.dt,
        "control_period": sc.control_period, "log_period": sc.log_period,
        "vehicles": [{"params": p.model_dump(), "cables": [{"length": p.L}], "position": tuple(start)}],
        "payload": {"kind": "point", "mass": p.m_L, "drag_area": p.S_L if p.load_drag else 0.0, "rho": p.rho,
                    "position": tuple(payload)},
        "trajectory": sc.trajectory.model_dump(),
        "controller": {"kind": "decentralized", "flc_gains": sc.controller.gains.model_dump()},
    }  # fmt: skip
    return CoopScenario.from_dict(data, source=sc.name), {"offP": payload - start, "offV": np.zeros((1, 3))}
