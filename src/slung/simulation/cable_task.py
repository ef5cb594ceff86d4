"""The cable's part of a run: its arrays from the scenario, the load resting for a pick-up, the
cable metrics and the set-down's verdict (``DELIVERED``)."""

from __future__ import annotations

import math

import numpy as np

from slung.plant import layout as ix
from slung.plant.cable import (
    CS_GROUND,
    CS_JMAX,
    CS_LIFT,
    CS_LIFT_TMAX,
    CS_MODE,
    CS_PUSH,
    CS_RL,
    CS_SLACK,
    CS_SNAPS,
    CS_TMAX,
    CS_TMIN,
    CS_TOUCH_T,
    CS_TOUCH_VZ,
    CS_VL,
    ELASTIC,
    MODELS,
    RELEASED,
    SLACK,
    Z_RL,
    cable_arrays,
    direction_angles,
    new_cable_state,
    to_free,
)
from slung.scenarios.schema import Scenario
from slung.status import SimStatus

__all__ = ["cable_metrics", "cable_setup", "delivery_verdict"]


def cable_setup(sc: Scenario, p: np.ndarray, x: np.ndarray, builtin: bool) -> tuple[np.ndarray, np.ndarray]:
    """The cable's parameter and state arrays of a run (``plant.cable``); writes the model into
    p[P_CABLE] and, for a pick-up or an elastic cable, starts the free bodies (p[P_LOAD] = 0,
    x's load entries the direction of the load). ``builtin``: the controller is a built-in, whose
    mass (c[0]) follows the cable's state."""
    nominal = sc.nominal_params
    release = sc.trajectory.release_time(sc.hang) if hasattr(sc.trajectory, "release_time") else math.inf
    cp = cable_arrays(sc.cable, sc.params.L, nominal.total_mass, nominal.m, builtin, release)
    cs = new_cable_state()
    if not sc.params.load_attached:
        return cp, cs
    model = MODELS[sc.cable.model]
    p[ix.P_CABLE] = float(model)
    z = np.zeros(ix.NX + 6)
    under = sc.pickup_load
    if under is not None:  # the load at rest on the ground under the hook, the cable slack
        z[: ix.NX] = x
        z[Z_RL : Z_RL + 3] = (under[0], under[1], 0.0)
        cs[CS_GROUND] = 1.0
    elif sc.initial.load_slack > 0.0:  # held nearer the hook, moving with the cable's direction
        near = p.copy()
        near[ix.P_L] = sc.params.L - sc.initial.load_slack
        to_free(x, near, z)
    elif model == ELASTIC:
        to_free(x, p, z)
    else:
        return cp, cs
    cs[CS_MODE] = float(SLACK)
    p[ix.P_LOAD] = 0.0
    direction_angles(z, p)
    x[:] = z[: ix.NX]
    cs[CS_RL : CS_RL + 3] = z[Z_RL : Z_RL + 3]
    cs[CS_VL : CS_VL + 3] = z[Z_RL + 3 : Z_RL + 6]
    return cp, cs


def cable_metrics(sc: Scenario, cs: np.ndarray, dt: float) -> dict[str, float]:
    """The cable's figures (empty without a load): slack time [s], snaps and the largest snap
    impulse [N s], the tension's extremes [N] (the rod's least is negative where it pushed, and
    ``rod_push_steps`` counts those steps); when they happened: the first lift-off time [s] and
    the peak tension within 2 s after it [N], the last touchdown's sink rate [m/s] and, with a
    set-down and the load on the ground at the end, its distance from the spot [m]."""
    if not sc.params.load_attached:
        return {}
    out = {
        "slack_time": float(cs[CS_SLACK] * dt),
        "snaps": float(cs[CS_SNAPS]),
        "snap_impulse_max": float(cs[CS_JMAX]),
        "tension_max": float(cs[CS_TMAX]),
        "tension_min": float(cs[CS_TMIN]) if math.isfinite(cs[CS_TMIN]) else 0.0,
        "rod_push_steps": float(cs[CS_PUSH]),
    }
    if cs[CS_LIFT] >= 0.0:  # the figures of events that happened (absent otherwise)
        out["lift_off_time"] = float(cs[CS_LIFT])
        out["lift_off_tension_max"] = float(cs[CS_LIFT_TMAX])
    if cs[CS_TOUCH_T] >= 0.0:
        out["set_down_vz"] = float(cs[CS_TOUCH_VZ])
    sd = getattr(sc.trajectory, "set_down", None)
    if sd is not None and cs[CS_GROUND] != 0.0:
        out["set_down_error"] = float(math.hypot(cs[CS_RL] - sd.position[0], cs[CS_RL + 1] - sd.position[1]))
    return out


def delivery_verdict(sc: Scenario, status: SimStatus, cs: np.ndarray) -> tuple[SimStatus, str]:
    """A run with a set-down that ended well is DELIVERED when its load rests on the ground within
    the tolerance of the spot, touched down no faster than limits.load_set_down_vz, on a slack
    cable; else NOT_DELIVERED, with the reason. Other runs keep their status (reason "")."""
    sd = getattr(sc.trajectory, "set_down", None)
    if sd is None or not status.ok:
        return status, ""
    if cs[CS_GROUND] == 0.0:
        return SimStatus.NOT_DELIVERED, "the load was not on the ground at the end"
    err = math.hypot(cs[CS_RL] - sd.position[0], cs[CS_RL + 1] - sd.position[1])
    if err > sd.tolerance:
        return (
            SimStatus.NOT_DELIVERED,
            f"the load rests {err:.3f} m from the spot (tolerance {sd.tolerance:g} m)",
        )
    if cs[CS_TOUCH_VZ] > sc.limits.load_set_down_vz:
        return SimStatus.NOT_DELIVERED, f"it touched down at {cs[CS_TOUCH_VZ]:.3f} m/s"
    if int(cs[CS_MODE]) not in (SLACK, RELEASED):
        return SimStatus.NOT_DELIVERED, "the cable was still taut at the end"
    speed = math.hypot(cs[CS_VL], cs[CS_VL + 1])
    if speed > 1e-6:
        return SimStatus.NOT_DELIVERED, f"the load was still sliding at {speed:.3g} m/s"
    return SimStatus.DELIVERED, ""
