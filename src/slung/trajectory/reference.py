"""Reference objects and builders: hold, waypoint routes (with landing), square, figure-eight.

Every reference is C2: position, velocity and acceleration are continuous (minimum-jerk legs
and a figure-eight whose phase rate ramps smoothly up and down). Rows of hover (dwells) are
recorded so that residual swing can be measured after each stop.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from slung.trajectory.segments import (
    NREF,
    REF_NAMES,
    c4_row,
    eight_row,
    evaluate_into,
    hold_row,
    min_jerk_row,
)

__all__ = ["LAND_DEPTH", "Reference", "eight", "hold", "route", "square"]

LAND_DEPTH = 0.25
"""A landing leg aims this far below the ground [m], so touchdown happens at a gentle, non-zero
sink rate instead of an asymptotic approach that never touches."""


@dataclass(frozen=True)
class Reference:
    """A smooth reference for (x, y, z, psi): a table of segments, and the hover windows."""

    table: np.ndarray
    dwells: tuple[tuple[float, float], ...] = field(default=())
    load_plan: Reference | None = None
    """With ``plan = "load"``: the load's planned path this (vehicle) reference was made from."""
    plan_stretch: float = 1.0
    """With ``plan = "load"``: how many times slower than asked its legs were made to be flyable."""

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


class _Builder:
    def __init__(self, start: Sequence[float], psi: float, t_start: float, c4: bool = False) -> None:
        self.row = c4_row if c4 else min_jerk_row  # the legs' shape
        self.rows: list[np.ndarray] = []
        self.dwells: list[tuple[float, float]] = []
        self.here = np.array([*start, psi], dtype=float)
        self.t = 0.0
        if t_start > 0.0:
            self.rows.append(hold_row(0.0, t_start, self.here))
            self.t = float(t_start)

    def leg(self, target: Sequence[float], duration: float) -> None:
        there = np.array([*target, self.here[3]], dtype=float)
        self.rows.append(self.row(self.t, self.t + duration, self.here, there))
        self.t += duration
        self.here = there

    def dwell(self, duration: float) -> None:
        if duration > 0.0:
            self.rows.append(hold_row(self.t, self.t + duration, self.here))
            self.dwells.append((self.t, self.t + duration))
            self.t += duration

    def land(self, duration: float, altitude: float = 0.0) -> None:
        self.leg((self.here[0], self.here[1], altitude - LAND_DEPTH), duration)

    def done(self) -> Reference:
        if not self.rows:
            self.rows.append(hold_row(0.0, 1.0, self.here))
        return Reference(np.array(self.rows), tuple(self.dwells))


def hold(position: Sequence[float], psi: float = 0.0, duration: float = 1.0) -> Reference:
    """Hold ``position`` [m] and yaw ``psi`` [rad] from t = 0 for ``duration`` [s]."""
    b = _Builder(position, psi, 0.0)
    b.dwell(duration)
    return b.done()


def route(
    start: Sequence[float],
    waypoints: Sequence[Sequence[float]],
    leg_durations: Sequence[float],
    dwells: Sequence[float],
    psi: float = 0.0,
    t_start: float = 0.0,
    land_duration: float = 0.0,
    land_altitude: float = 0.0,
    c4: bool = False,
) -> Reference:
    """Minimum-jerk legs from ``start`` through ``waypoints`` (each (x, y, z) [m]).

    Leg i lasts ``leg_durations[i]`` [s] and is followed by a hover of ``dwells[i]`` [s]; the
    route holds ``start`` until ``t_start``. With ``land_duration > 0`` a final vertical leg of
    that duration lands at the last waypoint's (x, y); ``land_altitude`` is the height of the
    vehicle's CG at touchdown (0; with a slung load, the cable length plus the hook drop, so
    that the load is set down). Yaw stays at ``psi`` [rad]. ``c4``: C4 legs (a load's path,
    ``trajectory.load_plan``) instead of minimum-jerk ones.
    """
    if not (len(waypoints) == len(leg_durations) == len(dwells)) or not waypoints:
        raise ValueError("route: waypoints, leg_durations and dwells must be non-empty, equal length")
    b = _Builder(start, psi, t_start, c4)
    for wp, dur, dwell in zip(waypoints, leg_durations, dwells, strict=True):
        b.leg(wp, dur)
        b.dwell(dwell)
    if land_duration > 0.0:
        b.land(land_duration, land_altitude)
    return b.done()


def square(
    side: float,
    altitude: float,
    leg_duration: float,
    dwell: float,
    takeoff_duration: float,
    final_hover: float,
    origin: Sequence[float] = (0.0, 0.0),
    diagonal: bool = True,
    psi: float = 0.0,
    t_start: float = 1.0,
    start_altitude: float = 0.0,
    laps: int = 1,
    c4: bool = False,
) -> Reference:
    """Thesis Fig. 5.1: take off, fly a square of ``side`` [m] and its diagonal, hover.

    Take-off from (origin, start_altitude) to ``altitude``; corners (s,0), (s,s), (0,s), (0,0)
    relative to ``origin``; then the diagonal to (s,s) when ``diagonal``. Each leg lasts
    ``leg_duration`` [s] and is followed by a hover of ``dwell`` [s]; the last hover lasts
    ``final_hover`` [s]. ``laps`` repeats the square before the diagonal. ``c4``: C4 legs.
    """
    ox, oy = origin
    b = _Builder((ox, oy, start_altitude), psi, t_start, c4)
    b.leg((ox, oy, altitude), takeoff_duration)
    b.dwell(dwell)
    corners = [(side, 0.0), (side, side), (0.0, side), (0.0, 0.0)] * laps
    if diagonal:
        corners.append((side, side))
    for k, (cx, cy) in enumerate(corners):
        b.leg((ox + cx, oy + cy, altitude), leg_duration)
        b.dwell(final_hover if k == len(corners) - 1 else dwell)
    return b.done()


def eight(
    size: float,
    period: float,
    loops: int,
    altitude: float,
    takeoff_duration: float,
    dwell: float,
    final_hover: float,
    ramp: float,
    centre: Sequence[float] = (0.0, 0.0),
    psi: float = 0.0,
    t_start: float = 1.0,
    start_altitude: float = 0.0,
) -> Reference:
    """Thesis Fig. 5.9: take off, fly a figure-eight (lemniscate of Gerono), hover.

    Path ``x = cx + size sin th``, ``y = cy + (size/2) sin 2 th`` at ``altitude`` [m]: ``2 size``
    long and ``size`` wide. The phase rate ramps smoothly from 0 to ``2 pi / period`` over
    ``ramp`` [s] (rate following 3u^2 - 2u^3, so acceleration is continuous), holds, and ramps
    down, so that ``loops`` full loops end at the centre at rest.
    """
    if ramp <= 0.0 or period <= 0.0 or loops < 1:
        raise ValueError("eight: ramp and period must be > 0 s and loops >= 1")
    omega = 2.0 * math.pi / period
    cruise = loops * period - ramp  # total phase: omega (ramp / 2 + cruise + ramp / 2)
    if cruise < 0.0:
        raise ValueError(f"eight: ramp ({ramp} s) must not exceed loops * period ({loops * period} s)")
    cx, cy = centre
    b = _Builder((cx, cy, start_altitude), psi, t_start)
    b.leg((cx, cy, altitude), takeoff_duration)
    b.dwell(dwell)
    ctr = np.array([cx, cy, altitude])
    t = b.t
    R = ramp
    # ramp up: th = omega R (u^3 - u^4 / 2), u = tau / R
    up = np.array([0.0, 0.0, 0.0, omega / R**2, -0.5 * omega / R**3, 0.0])
    th_up = 0.5 * omega * R
    cruise_poly = np.array([th_up, omega, 0.0, 0.0, 0.0, 0.0])
    th_cr = th_up + omega * cruise
    # ramp down: rate omega (1 - 3u^2 + 2u^3): th = th_cr + omega R (u - u^3 + u^4 / 2)
    down = np.array([th_cr, omega, 0.0, -omega / R**2, 0.5 * omega / R**3, 0.0])
    b.rows.append(eight_row(t, t + R, ctr, size, size / 2.0, psi, up))
    if cruise > 0.0:
        b.rows.append(eight_row(t + R, t + R + cruise, ctr, size, size / 2.0, psi, cruise_poly))
    b.rows.append(eight_row(t + R + cruise, t + 2 * R + cruise, ctr, size, size / 2.0, psi, down))
    b.t = t + 2 * R + cruise
    b.here = np.array([cx, cy, altitude, psi])
    b.dwell(final_hover)
    return b.done()
