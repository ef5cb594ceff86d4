"""What a task asks of any controller before one flies it: the air-forced load angle.

``air_angle_peak`` is the largest angle from the vertical at which the task's load would hang
had the vehicle flown the task's reference exactly, in the task's own air, with the load
following it without swinging: the quasi-static angle of the swing metrics
(``simulation.metrics.quasi_static_angle``: a_ref + g e3 + D(v_ref - w) / m_L, D the load's
quadratic drag) with w the air the task's wind field gives along the reference. The wind field
is sampled before the flight and does not depend on where the vehicle flies (Taylor's frozen
field in time, docs/wind.md), so this is a property of the task, the same for every entrant: how
hard the air pushes the load. Where it passes the cable limit (``limits.cable_max``, 80 deg) a
route-following controller keeps the load inside only if the push is brief (the load's inertia
filters a short gust: docs/bench.md gives how often that happens).
Evaluated with the air at the vehicle (the load, L / V s downstream, meets the same air that
much later: a shift, not a different peak).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from slung.scenarios.schema import Scenario
from slung.simulation.metrics import quasi_static_angle
from slung.trajectory.segments import REF_AX, REF_AZ, REF_VX, REF_VZ

__all__ = ["SAMPLE", "air_angle_peak", "air_angles"]

SAMPLE = 0.02
"""Sampling period of the reference and the air [s]."""


def air_angles(sc: Scenario, step: float = SAMPLE) -> tuple[np.ndarray, np.ndarray]:
    """(times [s], quasi-static load angle [rad]) along ``sc``'s reference in its air."""
    from slung.simulation.run import build_reference, wind_field

    t = np.arange(0.0, sc.duration + 0.5 * step, step)
    ref = build_reference(sc).sample(t)
    acc, vel = ref[:, REF_AX : REF_AZ + 1], ref[:, REF_VX : REF_VZ + 1]
    wind = None
    if sc.wind is not None:
        field = wind_field(sc)
        wind = field.at(t) if field.on else None
    return t, quasi_static_angle(acc, vel, sc.params, wind)


def air_angle_peak(data: dict[str, Any]) -> float:
    """The task's air-forced load angle peak [rad] (module docstring); NaN for a task without
    a single vehicle's route (a cooperative or env task)."""
    if "vehicles" in data or "trajectory" not in data:
        return math.nan
    sc = Scenario.from_dict(data, source="the task")
    return float(np.max(air_angles(sc)[1]))
