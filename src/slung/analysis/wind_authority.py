"""Where the vehicle's authority in a steady wind ends: mean wind speed x the load's drag area.

In a steady wind ``w`` the vehicle holding its point leans into the total horizontal drag
``F = k_t w + 1/2 rho S_L w^2`` (its own linear drag on the airspeed and the load's quadratic
drag; physics.md, docs/wind.md), so it must tilt ``atan(F / (M g))`` with thrust
``sqrt((M g)^2 + F^2)``. The controller runs out of authority when that tilt passes its
``tilt_max`` or the thrust the four rotors' ``4 thrust_max``: the closed-form boundary
(:func:`authority_limit`) is the largest drag area each wind speed allows. :func:`authority_map`
flies the grid (the FLC with its wind gains holding a hover with the load, the wind rising over
10 s) so that the boundary is measured, not only computed.
"""

from __future__ import annotations

import math
import os
from collections.abc import Sequence
from pathlib import Path

import numpy as np
import xarray as xr

from slung._threads import thread_map
from slung.control.flc import WIND_GAINS
from slung.params import Params

__all__ = ["AREAS", "SPEEDS", "authority_figure", "authority_limit", "authority_map", "steady_tilt"]

SPEEDS = (0.0, 2.0, 4.0, 6.0, 8.0, 10.0, 12.0, 14.0)
"""Mean wind speeds of the map [m/s]."""
AREAS = (0.0, 0.1, 0.2, 0.4, 0.8, 1.6)
"""Load drag areas of the map [m^2]."""


def steady_tilt(params: Params, speed: float) -> tuple[float, float]:
    """(tilt [rad], thrust [N]) that holds the vehicle and its load in a steady wind ``speed``."""
    drag = params.k_t * speed + 0.5 * params.rho * params.S_L * speed**2
    weight = (params.m + params.m_L) * params.g
    return math.atan2(drag, weight), math.hypot(drag, weight)


def authority_limit(
    params: Params, speeds: Sequence[float], tilt_max: float = WIND_GAINS["tilt_max"]
) -> np.ndarray:
    """The largest load drag area [m^2] at which each wind speed leaves the steady tilt within
    ``tilt_max`` and the thrust within ``4 thrust_max`` (inf at no wind; <= 0: none)."""
    weight = (params.m + params.m_L) * params.g
    f_max = min(weight * math.tan(tilt_max), math.sqrt(max((4.0 * params.thrust_max) ** 2 - weight**2, 0.0)))
    out = []
    for v in speeds:
        out.append(math.inf if v == 0.0 else (f_max - params.k_t * v) / (0.5 * params.rho * v**2))
    return np.array(out)


def _hover(speed: float, area: float, m_L: float, L: float) -> dict:
    from slung.scenarios.schema import Scenario
    from slung.simulation import simulate

    z = L + 3.0
    sc = Scenario.from_dict({
        "name": "wind-authority", "duration": 40.0, "log_period": 0.02,
        "params": {"m_L": m_L, "L": L, "S_L": max(area, 1e-6), "load_drag": area > 0.0},
        "initial": {"position": [0.0, 0.0, z]},
        "trajectory": {"kind": "hold", "start": [0.0, 0.0, z]},
        "controller": {"kind": "flc", "gains": WIND_GAINS},
        "wind": {"steady": [speed, 0.0, 0.0], "ramp": 10.0},
    })  # fmt: skip
    r = simulate(sc)
    late = r.time >= 30.0
    tilt = np.arccos(np.clip(np.cos(r["phi"][late]) * np.cos(r["theta"][late]), -1.0, 1.0))
    return {
        "ok": bool(r.status.ok),
        "status": r.status.name,
        "tilt": float(np.mean(tilt)) if r.status.ok else math.nan,
    }


def authority_map(
    speeds: Sequence[float] = SPEEDS,
    areas: Sequence[float] = AREAS,
    m_L: float = 1.0,
    L: float = 2.0,
    threads: int | None = None,
) -> xr.Dataset:
    """Fly the (speed, area) grid: ``ok``, ``status`` and the mean tilt over the last 10 s [rad]
    of a 40 s hover, beside the closed-form ``limit`` (the largest area per speed)."""
    grid = [(v, a) for v in speeds for a in areas]
    res = thread_map(lambda va: _hover(va[0], va[1], m_L, L), grid, threads or os.cpu_count() or 1)
    shape = (len(speeds), len(areas))
    params = Params(m_L=m_L, L=L)
    return xr.Dataset(
        {
            "ok": (("speed", "area"), np.array([r["ok"] for r in res]).reshape(shape)),
            "status": (("speed", "area"), np.array([r["status"] for r in res]).reshape(shape)),
            "tilt": (("speed", "area"), np.array([r["tilt"] for r in res]).reshape(shape), {"units": "rad"}),
            "limit": (("speed",), authority_limit(params, speeds), {"units": "m^2"}),
        },
        coords={
            "speed": ("speed", list(speeds), {"units": "m/s"}),
            "area": ("area", list(areas), {"units": "m^2"}),
        },
        attrs={"m_L": m_L, "L": L, "tilt_max": WIND_GAINS["tilt_max"]},
    )


def authority_figure(ds: xr.Dataset, path: Path) -> Path:
    """The map: flown hovers (o held, x lost) over the closed-form boundary."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6, 4))
    v = np.linspace(0.5, float(ds.speed.max()), 200)
    ax.plot(v, authority_limit(Params(m_L=ds.attrs["m_L"], L=ds.attrs["L"]), v), "k-",
            label="closed form: steady tilt = tilt_max")  # fmt: skip
    for ok, marker, colour, label in (
        (True, "o", "tab:green", "flown: held"),
        (False, "x", "tab:red", "flown: lost"),
    ):
        vv, aa = np.meshgrid(ds.speed.values, ds.area.values, indexing="ij")
        sel = ds["ok"].values == ok
        ax.scatter(vv[sel], aa[sel], marker=marker, color=colour, label=label)
    ax.set_ylim(-0.05, float(ds.area.max()) * 1.1)
    ax.set_xlabel("mean wind speed [m/s]")
    ax.set_ylabel("load drag area S_L [m²]")
    ax.set_title(
        f"FLC wind gains, {ds.attrs['m_L']:g} kg on {ds.attrs['L']:g} m: where authority ends", fontsize=9
    )
    ax.legend(fontsize=7)
    ax.grid(alpha=0.3)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=100, bbox_inches="tight")
    plt.close(fig)
    return path
