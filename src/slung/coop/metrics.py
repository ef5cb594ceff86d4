"""The metrics of a cooperative run, from its logged dataset (docs/cooperative.md, "Results").

- ``payload_rms_error`` [m]: RMS over the logged samples of |r_P - r_ref| (3-D), the whole run;
  ``payload_max_error`` [m] its largest;
- ``payload_attitude_rms`` [rad] (rigid payloads): RMS of the rotation angle of R_ref^T R_P, R_ref
  level at the reference yaw;
- ``payload_swing_max`` [rad]: the largest angle from the vertical of the line from the attached
  vehicles' mean hook to the payload's centre;
- ``tension_spread_max`` [-]: the largest (T_max - T_min) / (m_P g / m_a) over the samples, among
  the m_a attached cables; ``tension_min``, ``tension_max`` [N] over the attached cables;
- ``slack_time`` [s]: time with an attached cable slack; ``snaps``, ``snap_impulse_max`` [N s];
- ``clearance_min`` [m]: the least distance between two vehicles' rotor discs (centre distance
  minus both reaches l + D / 2);
- ``saturation_time`` [s]: time with a command a vehicle's rotors could not deliver.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

from slung.coop.schema import CoopScenario
from slung.plant.cooperative import euler_matrix, quaternion_matrix
from slung.status import SimStatus

if TYPE_CHECKING:
    import xarray as xr

__all__ = ["UNITS", "coop_metrics"]

UNITS = {
    "payload_rms_error": "m", "payload_max_error": "m", "payload_attitude_rms": "rad",
    "payload_swing_max": "rad", "tension_spread_max": "-", "tension_min": "N", "tension_max": "N",
    "slack_time": "s", "snaps": "-", "snap_impulse_max": "N s", "clearance_min": "m",
    "saturation_time": "s", "flight_time": "s",
}  # fmt: skip


def coop_metrics(sc: CoopScenario, ds: xr.Dataset, counters: dict, status: SimStatus) -> dict:
    """The metrics (module docstring) of a run's dataset."""
    rP = np.stack([ds.xP.values, ds.yP.values, ds.zP.values], -1)
    rr = np.stack([ds.x_ref.values, ds.y_ref.values, ds.z_ref.values], -1)
    err = np.linalg.norm(rP - rr, axis=1)
    dt = sc.dt
    out: dict[str, float | int | str | None] = {"status": status.name}
    out["payload_rms_error"] = float(np.sqrt(np.mean(err**2)))
    out["payload_max_error"] = float(err.max())
    out["payload_attitude_rms"] = None
    if sc.payload.kind == "rigid":
        R = quaternion_matrix(np.stack([ds.qwP.values, ds.qxP.values, ds.qyP.values, ds.qzP.values], -1))
        psi = sc.trajectory.psi
        Rr = np.array([[math.cos(psi), -math.sin(psi), 0], [math.sin(psi), math.cos(psi), 0], [0, 0, 1.0]])
        tr = np.einsum("ij,tij->t", Rr, R)
        ang = np.arccos(np.clip((tr - 1.0) / 2.0, -1.0, 1.0))
        out["payload_attitude_rms"] = float(np.sqrt(np.mean(ang**2)))
    # the attached vehicles' mean hook; a cable counts as attached while it carries or is taut
    n = ds.sizes["vehicle"]
    hooks = np.zeros((ds.sizes["time"], n, 3))
    R = euler_matrix(ds.phi.values, ds.theta.values, ds.psi.values)  # (time, vehicle, 3, 3)
    for i, v in enumerate(sc.vehicles):
        hooks[:, i] = np.stack([ds.x.values[:, i], ds.y.values[:, i], ds.z.values[:, i]], -1)
        hooks[:, i] += R[:, i] @ np.array(v.params.hook_offset)
    cv = ds.cable_vehicle.values
    T = ds.tension.values
    holding = np.ones((ds.sizes["time"], n), dtype=bool)  # a vehicle holds its cables until it lets go
    for i, v in enumerate(sc.vehicles):
        if v.rotor_failure is not None:
            holding[:, i] = ds.time.values < v.rotor_failure.time + sc.controller.gains.detection_delay
    centre = (hooks * holding[..., None]).sum(axis=1) / holding.sum(axis=1)[:, None]
    d = centre - rP
    swing = np.arctan2(np.linalg.norm(d[:, :2], axis=1), d[:, 2])
    out["payload_swing_max"] = float(swing.max())
    attached = holding[:, cv]
    m_a = attached.sum(axis=1)
    share = sc.payload.mass * sc.vehicles[0].params.g / np.maximum(m_a, 1)
    Tm = np.where(attached, T, np.nan)
    spread = (np.nanmax(Tm, axis=1) - np.nanmin(Tm, axis=1)) / share
    out["tension_spread_max"] = float(np.nanmax(spread))
    out["tension_min"] = float(np.nanmin(Tm))
    out["tension_max"] = float(np.nanmax(Tm))
    out["slack_time"] = float(counters["slack_steps"] * dt)
    out["snaps"] = int(counters["snaps"])
    out["snap_impulse_max"] = float(counters["snap_impulse_max"])
    gap = counters["clearance_min"]
    out["clearance_min"] = float(gap) if math.isfinite(gap) else None
    out["saturation_time"] = float(counters["saturated_steps"] * dt)
    out["flight_time"] = float(counters["t_end"])
    if any(v.rotor_failure is not None for v in sc.vehicles):
        out["failed_vehicle_landed"] = bool(counters["failed_vehicle_landed"])
    return out
