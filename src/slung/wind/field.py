"""The wind a run flies in: steady air, 1 - cos gusts and turbulence, at the vehicle and at the
load (docs/wind.md).

The time-varying part (gusts and turbulence) is sampled before the run into a table on the
run's own step, so a replay is exact and the same seed gives the same wind bit for bit. The
field is Taylor's frozen field carried by the mean wind at airspeed V = max(|steady|,
``airspeed_min``): the load, a distance s downwind of the vehicle along the mean wind, meets
the air the vehicle met s / V earlier (across the wind and vertically the two see the same
air: the cable is short against the turbulence scales, 10-70 m). In hover with no mean wind the
frozen-field form is unsuitable (the standard says so): the floor ``airspeed_min`` then sets
the time scale, and the vehicle and the load see the same air.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from slung.layout import Layout
from slung.plant import layout as ix
from slung.wind.spec import WindSpec
from slung.wind.turbulence import SEVERITY_W20, scales, turbulence_series

__all__ = ["NW", "W_VARY", "WindField", "wind_into", "write_wind"]

# parameter array: on, time-varying, table start [s], table step [s], airspeed V [m/s],
# mean-wind direction (3), steady air velocity (3)
WIND_PARAMS = Layout(
    "wind params",
    [
        ("on", 1, "-"),  # flag
        ("vary", 1, "-"),  # flag: gusts or turbulence, from the table
        ("t0", 1, "s"),  # the table's start
        ("dt", 1, "s"),  # the table's step
        ("airspeed", 1, "m/s"),  # V of the frozen field
        ("direction", 3, "-"),  # unit vector of the mean wind (0 with none)
        ("steady", 3, "m/s"),  # steady air velocity, world frame
    ],
)
W_ON, W_VARY, W_T0, W_DT, W_V, W_DIR, W_STEADY = WIND_PARAMS.at(
    "on", "vary", "t0", "dt", "airspeed", "direction", "steady"
)
NW = WIND_PARAMS.size


class WindField:
    """The parameter array and the table of a scenario's wind for a run of ``duration`` [s]
    stepped at ``dt`` [s]; ``margin`` [s] covers the load's time shift (s / V)."""

    def __init__(self, spec: WindSpec | None, duration: float, dt: float, margin: float = 5.0) -> None:
        self.spec = spec
        self.params = np.zeros(NW)
        self.table = np.zeros((0, 3))
        if spec is None:
            return
        steady = np.array(spec.steady, dtype=float)
        speed = float(np.linalg.norm(steady))
        V = max(speed, spec.airspeed_min)
        direction = steady / speed if speed > 0.0 else np.zeros(3)
        p = self.params
        p[W_ON] = 1.0
        p[W_V] = V
        p[W_DIR : W_DIR + 3] = direction
        p[W_STEADY : W_STEADY + 3] = steady
        if not spec.gust and spec.turbulence is None and spec.ramp == 0.0:
            return
        t0 = -margin
        n = round((duration + 2.0 * margin) / dt) + 2
        t = t0 + dt * np.arange(n)
        table = np.zeros((n, 3))
        for g in spec.gust:  # only the samples inside the gust
            i0, i1 = _window(t0, dt, n, g.start, g.start + g.duration)
            phase = (t[i0:i1] - g.start) / g.duration
            shape = np.where(
                (phase >= 0.0) & (phase <= 1.0), 0.5 * (1.0 - np.cos(2.0 * math.pi * phase)), 0.0
            )
            table[i0:i1] += shape[:, None] * np.array(g.amplitude)
        turb = spec.turbulence
        if turb is not None:
            w20 = turb.W20 if turb.W20 is not None else SEVERITY_W20[turb.severity]
            L, sigma = scales(turb.altitude, w20)
            rng = np.random.default_rng(spec.seed)
            turbulence_series(turb.model, sigma, L, V, dt, n, rng, _axes(direction), table)
        if spec.ramp > 0.0:
            # the table holds the air less the steady part: ramp the whole air, rise(t) (steady + table)
            i1 = int(np.searchsorted(t, spec.ramp))  # the samples before the ramp's end
            rise = 0.5 * (1.0 - np.cos(math.pi * np.clip(t[:i1] / spec.ramp, 0.0, 1.0)))
            table[:i1] = rise[:, None] * (steady + table[:i1]) - steady
        p[W_VARY] = 1.0
        p[W_T0] = t0
        p[W_DT] = dt
        self.table = table

    @property
    def on(self) -> bool:
        return self.params[W_ON] != 0.0

    def at(self, t: np.ndarray, s: np.ndarray | float = 0.0) -> np.ndarray:
        """Air velocity [m/s] at times ``t`` for a point ``s`` [m] downwind of the vehicle, (n, 3)."""
        t = np.atleast_1d(np.asarray(t, dtype=float))
        out = np.empty((t.size, 3))
        s = np.broadcast_to(np.asarray(s, dtype=float), t.shape)
        for i in range(t.size):
            wind_into(self.params, self.table, t[i], s[i], out[i], 0)
        return out


def _window(t0: float, dt: float, n: int, start: float, end: float) -> tuple[int, int]:
    """An index range of the table's samples t0 + k dt that holds all those with start <= t <= end."""
    i0 = max(0, math.floor((start - t0) / dt) - 1)
    i1 = min(n, math.ceil((end - t0) / dt) + 2)
    return i0, max(i0, i1)


def _axes(direction: np.ndarray) -> np.ndarray:
    """World directions of the turbulence's u (along the mean wind), v (across) and w
    (vertical), as rows; x, y, z with no horizontal mean wind."""
    if not np.any(direction[:2]):
        return np.eye(3)
    along = np.array([direction[0], direction[1], 0.0])
    along /= np.linalg.norm(along)
    return np.array([along, [-along[1], along[0], 0.0], [0.0, 0.0, 1.0]])


@njit(cache=True, error_model="numpy")
def wind_into(w: np.ndarray, table: np.ndarray, t: float, s: float, out: np.ndarray, i0: int) -> None:
    """out[i0:i0+3] = air velocity [m/s] at time t [s] for a point s [m] downwind of the
    vehicle: steady + the table at t - s / V (linear interpolation, held at the ends)."""
    out[i0] = w[W_STEADY]
    out[i0 + 1] = w[W_STEADY + 1]
    out[i0 + 2] = w[W_STEADY + 2]
    if w[W_VARY] == 0.0:
        return
    pos = (t - s / w[W_V] - w[W_T0]) / w[W_DT]
    n = table.shape[0]
    if pos <= 0.0:
        i, f = 0, 0.0
    elif pos >= n - 1:
        i, f = n - 2, 1.0
    else:
        i = int(pos)
        f = pos - i
    for c in range(3):
        out[i0 + c] += (1.0 - f) * table[i, c] + f * table[i + 1, c]


@njit(cache=True, error_model="numpy")
def write_wind(
    w: np.ndarray, table: np.ndarray, t: float, x: np.ndarray, load_pos: np.ndarray, p: np.ndarray
) -> None:
    """Write the air at the vehicle and at the load (position ``load_pos``) at time t into the
    plant array's disturbance slots (plant.layout.P_DIST)."""
    wind_into(w, table, t, 0.0, p, ix.P_DIST + ix.D_WV)
    s = 0.0
    for c in range(3):
        s += (load_pos[c] - x[c]) * w[W_DIR + c]
    wind_into(w, table, t, s, p, ix.P_DIST + ix.D_WL)
