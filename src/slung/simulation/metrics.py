"""Figures of merit of a run (SI units, radians; shown in degrees by the CLI and report).

Swing metrics (the definitions README, docs and report share; docs/antiswing.md):

- ``swing``: the cable's angle from the vertical, acos(cos phiL cos thetaL), while the cable
  carries the load (0 while it is slack or the load rests on the ground);
- quasi-static angle theta_qs(t): the angle from the vertical of
  a_ref + g e3 + D(v_ref - w) / m_L with D(v) = 1/2 rho S_L |v| v when load drag is on (w the
  air velocity logged at the load, zero without wind): the angle at which the load would hang
  had it followed the reference without oscillating (without drag atan(|a_ref,h| / (g + a_z)));
- ``swing_rms``, ``swing_peak``: whole-flight RMS and peak of the swing;
- ``swing_qs_rms``, ``swing_qs_peak``: the same of theta_qs (the floor a swing-free transport
  of this reference would reach);
- ``swing_peak_ratio``: swing_peak / swing_qs_peak (absent when the reference never
  accelerates);
- ``excess_swing_rms``: RMS of |swing - theta_qs|, the oscillation beyond what the reference
  forces;
- hover windows: the reference's dwells of at least ``HOVER_MIN`` s that ended within the run;
  ``after_stop_residual``: mean over them of the largest swing from ``AFTER_STOP`` s after the
  stop to the window's end; ``settle_time_0p5deg``: the longest time after a stop until the
  swing stays below 0.5 deg (a window that never settles counts its whole length, and
  ``stops_unsettled_0p5deg`` counts them);
- ``residual_swing_last5s``: the largest swing over the last 5 s of any dwell (the product's
  earlier metric, kept under its exact name).

Saturation and tracking come from the engine's per-step counters: ``time_at_thrust_limit``
(total time with a working rotor at its upper, lower (0) or reverse limit, whoever put it
there), ``time_saturated`` (total time the mixer could not deliver the controller's command:
a rotor clipped or yaw given up) and ``saturation_longest`` (its longest stretch), and
``off_track_longest`` (the longest stretch with the position error above ``limits.track_max``).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import TYPE_CHECKING, TypeAlias

import numpy as np

from slung.params import Params
from slung.plant.cable import TAUT

if TYPE_CHECKING:
    import xarray as xr

__all__ = [
    "AFTER_STOP",
    "HOVER_MIN",
    "RESIDUAL_WINDOW",
    "SETTLE_ANGLE",
    "UNITS",
    "compute_metrics",
    "format_metrics",
    "logged_wind",
    "quasi_static_angle",
    "swing_angle",
]

RESIDUAL_WINDOW = 5.0
"""``residual_swing_last5s`` looks at the last this-many seconds of each dwell [s]."""
HOVER_MIN = 5.0
"""A dwell counts as a hover window (a stop) when it lasts at least this long [s]."""
AFTER_STOP = 3.0
"""``after_stop_residual`` starts this long after each stop [s]."""
SETTLE_ANGLE = math.radians(0.5)
"""Threshold of ``settle_time_0p5deg`` [rad]."""

UNITS = {
    "t_end": "s",
    "rms_error": "m",
    "max_error": "m",
    "final_error": "m",
    "max_attitude": "rad",
    "swing_rms": "rad",
    "swing_peak": "rad",
    "swing_qs_rms": "rad",
    "swing_qs_peak": "rad",
    "swing_peak_ratio": "1",
    "excess_swing_rms": "rad",
    "after_stop_residual": "rad",
    "settle_time_0p5deg": "s",
    "stops_unsettled_0p5deg": "1",
    "residual_swing_last5s": "rad",
    "time_at_thrust_limit": "s",
    "time_saturated": "s",
    "saturation_longest": "s",
    "off_track_longest": "s",
    "wind_mean": "m/s",
    "wind_rms": "m/s",
    "wind_peak": "m/s",
    "slack_time": "s",
    "snaps": "1",
    "snap_impulse_max": "N s",
    "tension_max": "N",
    "tension_min": "N",
    "rod_push_steps": "1",
    "lift_off_time": "s",
    "lift_off_tension_max": "N",
    "set_down_vz": "m/s",
    "set_down_error": "m",
    "plan_stretch": "1",
}


Columns: TypeAlias = "xr.Dataset | Mapping[str, np.ndarray]"
"""A run's logged signals by name: its dataset, or the plain arrays of ``simulation.summarize``."""


def _col(ds: Columns, name: str) -> np.ndarray:
    return np.asarray(ds[name])


def swing_angle(phiL: np.ndarray, thetaL: np.ndarray) -> np.ndarray:
    """Angle of the cable from the vertical [rad]: acos(cos phiL cos thetaL)."""
    return np.arccos(np.clip(np.cos(phiL) * np.cos(thetaL), -1.0, 1.0))


def quasi_static_angle(
    acc: np.ndarray, vel: np.ndarray, params: Params, wind: np.ndarray | None = None
) -> np.ndarray:
    """theta_qs [rad] of a load following a reference with accelerations ``acc`` [m/s^2] and
    velocities ``vel`` [m/s], shape (n, 3): the angle from the vertical of
    a + g e3 + D(v - w) / m_L, D(v) = 1/2 rho S_L |v| v when ``params.load_drag``."""
    f = np.array(acc, dtype=float)
    f[:, 2] += params.g
    if params.load_drag:
        v_air = np.asarray(vel, dtype=float) - (0.0 if wind is None else wind)
        speed = np.linalg.norm(v_air, axis=1, keepdims=True)
        f += 0.5 * params.rho * params.S_L * speed * v_air / params.m_L
    return np.arctan2(np.hypot(f[:, 0], f[:, 1]), f[:, 2])


def logged_wind(ds: Columns, prefix: str = "wind_L_") -> np.ndarray | None:
    """The logged air velocity (n, 3) at the load (``wind_L_``) or the vehicle (``wind_``);
    None for a run without wind."""
    if f"{prefix}x" not in ds:
        return None
    return np.stack([_col(ds, f"{prefix}{c}") for c in "xyz"], axis=1)


def planned_motion(ds: Columns) -> tuple[np.ndarray, np.ndarray]:
    """(acceleration, velocity), each (n, 3), of the motion the load was planned to make: the
    reference's, or with ``plan = "load"`` the load's own plan (``axL_plan`` ...)."""
    post = "L_plan" if "axL_plan" in ds else "_ref"
    acc = np.stack([_col(ds, f"a{c}{post}") for c in "xyz"], axis=1)
    vel = np.stack([_col(ds, f"v{c}{post}") for c in "xyz"], axis=1)
    return acc, vel


def _rms(a: np.ndarray) -> float:
    return float(np.sqrt(np.mean(a**2)))


def _swing_metrics(
    ds: Columns, params: Params, dwells: Sequence[tuple[float, float]], window: float
) -> dict[str, float]:
    t = _col(ds, "time")
    swing = swing_angle(_col(ds, "phiL"), _col(ds, "thetaL"))
    acc, vel = planned_motion(ds)
    wind = logged_wind(ds, "wind_L_")
    qs = quasi_static_angle(acc, vel, params, wind)
    if "cable_state" in ds:  # only a carried load swings: a slack or resting one counts as still
        carried = _col(ds, "cable_state") == TAUT
        swing = np.where(carried, swing, 0.0)
        qs = np.where(carried, qs, 0.0)
    out = {
        "swing_rms": _rms(swing),
        "swing_peak": float(np.max(swing)),
        "swing_qs_rms": _rms(qs),
        "swing_qs_peak": float(np.max(qs)),
    }
    if out["swing_qs_peak"] > 1e-9:
        out["swing_peak_ratio"] = out["swing_peak"] / out["swing_qs_peak"]
    out["excess_swing_rms"] = _rms(np.abs(swing - qs))
    last5, residual, settle = [], [], []
    unsettled = 0
    for t0, t1 in dwells:
        if t1 > t[-1] + 1e-9:
            continue  # the run ended before this hover did
        in_dwell = (t >= t0) & (t <= t1)
        tail = in_dwell & (t >= max(t0, t1 - window))
        if tail.any():
            last5.append(float(np.max(swing[tail])))
        if t1 - t0 < HOVER_MIN - 1e-9:
            continue
        after = in_dwell & (t >= t0 + AFTER_STOP)
        residual.append(float(np.max(swing[after])))
        above = t[in_dwell][swing[in_dwell] >= SETTLE_ANGLE]
        if above.size and above[-1] >= t1 - 1e-9:
            unsettled += 1
            settle.append(t1 - t0)
        else:
            settle.append(float(above[-1] - t0) if above.size else 0.0)
    if residual:
        out["after_stop_residual"] = float(np.mean(residual))
        out["settle_time_0p5deg"] = max(settle)
        out["stops_unsettled_0p5deg"] = float(unsettled)
    if last5:
        out["residual_swing_last5s"] = max(last5)
    return out


def compute_metrics(
    ds: Columns,
    params: Params,
    dwells: Sequence[tuple[float, float]],
    counters: Mapping[str, float] | None = None,
    window: float = RESIDUAL_WINDOW,
) -> dict[str, float]:
    """Tracking errors, attitude, swing and saturation figures of one run.

    ds: the run's dataset (or its columns by name, ``time`` included); params: the plant's
    parameters; dwells: the reference's hover windows (start, end) [s]; counters: the engine's
    ``time_at_thrust_limit``, ``time_saturated``, ``saturation_longest`` and
    ``off_track_longest`` [s], copied in.
    """
    t = _col(ds, "time")
    # tracking: the vehicle's against its reference, or with plan = "load" the load's against its plan
    pos, want = (("xL", "yL", "zL"), ("xL_plan", "yL_plan", "zL_plan")) if "xL_plan" in ds else (
        ("x", "y", "z"), ("x_ref", "y_ref", "z_ref"))  # fmt: skip
    err = np.sqrt(sum((_col(ds, a) - _col(ds, b)) ** 2 for a, b in zip(pos, want, strict=True)))
    out = {
        "t_end": float(t[-1]),
        "rms_error": _rms(err),
        "max_error": float(np.max(err)),
        "final_error": float(err[-1]),
        "max_attitude": float(max(np.max(np.abs(_col(ds, "phi"))), np.max(np.abs(_col(ds, "theta"))))),
    }
    if params.load_attached:
        out.update(_swing_metrics(ds, params, dwells, window))
    wind = logged_wind(ds, "wind_")
    if wind is not None:  # the air the vehicle met: mean (magnitude of), RMS about it, peak
        mean = wind.mean(axis=0)
        out["wind_mean"] = float(np.linalg.norm(mean))
        out["wind_rms"] = float(np.sqrt(np.mean(np.sum((wind - mean) ** 2, axis=1))))
        out["wind_peak"] = float(np.max(np.linalg.norm(wind, axis=1)))
    out.update(counters or {})
    return out


def format_metrics(metrics: dict[str, float]) -> list[tuple[str, str]]:
    """(name, value with unit) rows, angles in degrees."""
    rows = []
    for key, value in metrics.items():
        unit = UNITS.get(key, "")
        if unit == "rad":
            rows.append((key, f"{np.degrees(value):.3f} deg"))
        elif unit == "1":
            rows.append((key, f"{value:.4g}"))
        else:
            rows.append((key, f"{value:.4g} {unit}".strip()))
    return rows
