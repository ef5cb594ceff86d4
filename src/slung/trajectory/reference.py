"""Reference objects built from piecewise-quintic segments (see segments.py)."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from slung.trajectory.segments import NREF, REF_NAMES, evaluate_into, hold_row, min_jerk_row

__all__ = ["Reference", "hold", "route"]


@dataclass(frozen=True)
class Reference:
    """A smooth reference for (x, y, z, psi): a table of quintic segments."""

    table: np.ndarray

    def __call__(self, t: float) -> dict[str, float]:
        """The reference at time t [s], keyed by REF_NAMES."""
        out = np.empty(NREF)
        evaluate_into(self.table, float(t), out)
        return dict(zip(REF_NAMES, out.tolist(), strict=True))

    def sample(self, t: np.ndarray) -> np.ndarray:
        """The reference at times ``t``, shape (len(t), 12)."""
        out = np.empty((len(t), NREF))
        for i, ti in enumerate(np.asarray(t, dtype=float)):
            evaluate_into(self.table, ti, out[i])
        return out

    @property
    def end_time(self) -> float:
        """Time of the last segment's end [s]."""
        return float(self.table[-1, 1])


def hold(position: Sequence[float], psi: float = 0.0, duration: float = 1.0) -> Reference:
    """Hold ``position`` [m] and yaw ``psi`` [rad] from t = 0 for ``duration`` [s]."""
    point = np.array([*position, psi], dtype=float)
    return Reference(np.array([hold_row(0.0, duration, point)]))


def route(
    start: Sequence[float],
    waypoints: Sequence[Sequence[float]],
    leg_durations: Sequence[float],
    dwells: Sequence[float],
    psi: float = 0.0,
    t_start: float = 0.0,
) -> Reference:
    """Minimum-jerk legs from ``start`` through ``waypoints`` (each (x, y, z) [m]).

    Leg i lasts ``leg_durations[i]`` [s] and is followed by a hover of ``dwells[i]`` [s];
    the route holds ``start`` until ``t_start``. Yaw stays at ``psi`` [rad].
    """
    if not (len(waypoints) == len(leg_durations) == len(dwells)) or not waypoints:
        raise ValueError("route: waypoints, leg_durations and dwells must be non-empty, equal length")
    rows = []
    here = np.array([*start, psi], dtype=float)
    t = float(t_start)
    if t > 0.0:
        rows.append(hold_row(0.0, t, here))
    for wp, dur, dwell in zip(waypoints, leg_durations, dwells, strict=True):
        there = np.array([*wp, psi], dtype=float)
        rows.append(min_jerk_row(t, t + dur, here, there))
        t += dur
        if dwell > 0.0:
            rows.append(hold_row(t, t + dwell, there))
            t += dwell
        here = there
    return Reference(np.array(rows))
