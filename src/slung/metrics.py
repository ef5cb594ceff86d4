"""Figures of merit of a run (SI units, radians; shown in degrees by the CLI and report)."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import xarray as xr

__all__ = ["RESIDUAL_WINDOW", "UNITS", "compute_metrics", "format_metrics"]

RESIDUAL_WINDOW = 5.0
"""Residual swing is the largest cable angle over the last this-many seconds of each hover [s]
(the second half of the bundled scenarios' 10 s dwells)."""

UNITS = {
    "t_end": "s",
    "rms_error": "m",
    "max_error": "m",
    "final_error": "m",
    "max_attitude": "rad",
    "peak_swing": "rad",
    "residual_swing": "rad",
    "final_residual_swing": "rad",
    "time_at_thrust_limit": "s",
}


def swing_angle(phiL: np.ndarray, thetaL: np.ndarray) -> np.ndarray:
    """Angle of the cable from the vertical [rad]: acos(cos phiL cos thetaL)."""
    return np.arccos(np.clip(np.cos(phiL) * np.cos(thetaL), -1.0, 1.0))


def compute_metrics(
    ds: xr.Dataset,
    thrust_max: float,
    load_attached: bool,
    dwells: Sequence[tuple[float, float]],
    window: float = RESIDUAL_WINDOW,
) -> dict[str, float]:
    """Tracking errors, attitude, swing and saturation figures of one run."""
    t = ds["time"].values
    err = np.sqrt(
        (ds["x"] - ds["x_ref"]) ** 2 + (ds["y"] - ds["y_ref"]) ** 2 + (ds["z"] - ds["z_ref"]) ** 2
    ).values
    out = {
        "t_end": float(t[-1]),
        "rms_error": float(np.sqrt(np.mean(err**2))),
        "max_error": float(np.max(err)),
        "final_error": float(err[-1]),
        "max_attitude": float(max(np.max(np.abs(ds["phi"].values)), np.max(np.abs(ds["theta"].values)))),
    }
    if load_attached:
        swing = swing_angle(ds["phiL"].values, ds["thetaL"].values)
        out["peak_swing"] = float(np.max(swing))
        residual = []
        for t0, t1 in dwells:
            if t1 > t[-1]:
                continue  # the run ended before this hover did
            mask = (t >= max(t0, t1 - window)) & (t <= t1)
            if mask.any():
                residual.append(float(np.max(swing[mask])))
        if residual:
            out["residual_swing"] = max(residual)
            out["final_residual_swing"] = residual[-1]
    thrusts = np.stack([ds[f"T{i}"].values for i in range(1, 5)])
    at_limit = np.any(thrusts >= thrust_max * (1.0 - 1e-9), axis=0)
    dt = float(np.median(np.diff(t))) if t.size > 1 else 0.0
    out["time_at_thrust_limit"] = float(np.count_nonzero(at_limit[:-1]) * dt)
    return out


def format_metrics(metrics: dict[str, float]) -> list[tuple[str, str]]:
    """(name, value with unit) rows, angles in degrees."""
    rows = []
    for key, value in metrics.items():
        unit = UNITS.get(key, "")
        if unit == "rad":
            rows.append((key, f"{np.degrees(value):.3f} deg"))
        else:
            rows.append((key, f"{value:.4g} {unit}".strip()))
    return rows
