"""Pick-up and set-down legs: a route that lifts its load off the ground and lowers it onto a spot.

The legs are minimum-jerk legs of the route (``trajectory.reference.route``), expanded from the
task: ``hang`` is the CG height at which the cable is just taut with the load on the ground
straight below the hook (L + hook drop).

* pick-up: from the start (hovering, the cable slack) climb to ``TAKE_UP`` below ``hang`` and
  stop, then climb at no more than ``climb_speed`` through ``hang`` (the cable tautens, the
  load is lifted) to ``lift`` above it, hover ``PICKUP_DWELL``; then the route.
* set-down: after the route, fly to above the spot at the last waypoint's height, hover
  ``SETTLE_DWELL`` (the swing dies down), descend at no more than ``descent_speed`` to
  ``slack`` below ``hang`` (the load touches down, the cable goes slack), hover
  ``RELEASE_DWELL``; then move ``aside`` and land, or climb back and hover.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

__all__ = ["MIN_JERK_PEAK", "TAKE_UP", "Legs", "delivery_legs"]

MIN_JERK_PEAK = 1.875
"""A minimum-jerk leg's peak speed over its mean speed."""
TAKE_UP = 0.1
"""The pick-up's fast climb stops this far below the taut height [m]."""
PICKUP_DWELL = 3.0
SETTLE_DWELL = 5.0
RELEASE_DWELL = 2.0
FINAL_HOVER = 10.0
TRANSIT_SPEED = 1.0
"""Mean speed of the set-down's move to the spot and aside [m/s]."""

Legs = tuple[list[tuple[float, float, float]], list[float], list[float], float]
"""(waypoints, leg durations, dwells, landing duration) of the expanded route."""


def _duration(distance: float, peak_speed: float, least: float = 1.0) -> float:
    """A minimum-jerk leg over ``distance`` [m] whose peak speed is ``peak_speed`` [m/s]."""
    return max(least, MIN_JERK_PEAK * distance / peak_speed)


def delivery_legs(
    start: Sequence[float],
    waypoints: Sequence[Sequence[float]],
    durations: Sequence[float],
    dwells: Sequence[float],
    hang: float,
    pickup: tuple[float, float] | None = None,
    set_down: tuple[tuple[float, float], float, float, str, tuple[float, float]] | None = None,
) -> Legs:
    """The route with the pick-up legs before it and the set-down legs after it.

    pickup: (climb_speed [m/s], lift [m]); set_down: (spot (x, y) [m], descent_speed [m/s],
    slack [m], then ("land" or "climb"), aside (dx, dy) [m]). Positions [m], times [s].
    """
    wps = [tuple(float(v) for v in w) for w in waypoints]
    durs = [float(d) for d in durations]
    dws = [float(d) for d in dwells]
    land = 0.0
    x0, y0, z0 = (float(v) for v in start)
    if pickup is not None:
        climb_speed, lift = pickup
        z_stop = hang - TAKE_UP
        z_up = hang + lift
        pre = [(x0, y0, z_stop), (x0, y0, z_up)]
        pre_d = [_duration(abs(z_stop - z0), 0.5), _duration(z_up - z_stop, climb_speed)]
        wps, durs, dws = pre + wps, pre_d + durs, [1.0, PICKUP_DWELL, *dws]
    if set_down is not None:
        (sx, sy), descent_speed, slack, then, (ax, ay) = set_down
        lx, ly, lz = wps[-1]
        dist = math.hypot(sx - lx, sy - ly)
        if dist > 1e-9:
            wps.append((sx, sy, lz))
            durs.append(_duration(dist, TRANSIT_SPEED, 2.0))
            dws.append(SETTLE_DWELL)
        else:
            dws[-1] = max(dws[-1], SETTLE_DWELL)
        z_low = hang - slack
        wps.append((sx, sy, z_low))
        durs.append(_duration(lz - z_low, descent_speed))
        dws.append(RELEASE_DWELL)
        if then == "land":
            wps.append((sx + ax, sy + ay, z_low))
            durs.append(_duration(math.hypot(ax, ay), TRANSIT_SPEED, 2.0))
            dws.append(1.0)
            land = _duration(z_low, 0.4)
        else:
            wps.append((sx, sy, lz))
            durs.append(_duration(lz - z_low, 0.5))
            dws.append(FINAL_HOVER)
    return wps, durs, dws, land
