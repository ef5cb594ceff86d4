"""Figures of a cooperative run: the payload's and the vehicles' tracks (top view), the payload's
tracking error and every cable's tension."""

from __future__ import annotations

from pathlib import Path

import numpy as np

__all__ = ["save_coop_figures"]


def save_coop_figures(result, out: Path, tensions: bool = True) -> list[Path]:
    """Write coop_tracks.png (and with ``tensions`` coop_tensions.png) into ``out``; their paths."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from slung.interface.plots import save_png

    ds = result.data
    out.mkdir(parents=True, exist_ok=True)
    fig, ax = plt.subplots(figsize=(6, 6))
    ax.plot(ds.x_ref, ds.y_ref, "k--", lw=1, label="payload reference")
    ax.plot(ds.xP, ds.yP, "k", lw=2, label="payload")
    for i in ds.vehicle.values:
        ax.plot(ds.x.sel(vehicle=i), ds.y.sel(vehicle=i), lw=1, label=f"vehicle {i}")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_aspect("equal")
    ax.legend(fontsize=7)
    ax.set_title(f"{result.scenario.name}: {result.scenario.controller.kind}")
    tracks = out / "coop_tracks.png"
    save_png(fig, tracks, dpi=90)
    if not tensions:
        return [tracks]
    fig, (a1, a2) = plt.subplots(2, 1, figsize=(8, 6), sharex=True)
    err = np.sqrt((ds.xP - ds.x_ref) ** 2 + (ds.yP - ds.y_ref) ** 2 + (ds.zP - ds.z_ref) ** 2)
    a1.plot(ds.time, err)
    a1.set_ylabel("payload error [m]")
    for k in ds.cable.values:
        a2.plot(ds.time, ds.tension.sel(cable=k), label=f"cable {k}")
    a2.set_ylabel("tension [N]")
    a2.set_xlabel("time [s]")
    a2.legend(fontsize=7)
    tensions = out / "coop_tensions.png"
    save_png(fig, tensions, dpi=90)
    return [tracks, tensions]


def box_edges(half: np.ndarray) -> np.ndarray:
    """A polyline through all 12 edges of a box of half-sizes ``half`` [m] about its centre
    (body axes), (16, 3)."""
    hx, hy, hz = half
    b = [(-hx, -hy, -hz), (hx, -hy, -hz), (hx, hy, -hz), (-hx, hy, -hz)]
    t = [(x, y, hz) for x, y, _ in b]
    order = [b[0], b[1], b[2], b[3], b[0], t[0], t[1], b[1], t[1], t[2], b[2], t[2], t[3], b[3], t[3], t[0]]
    return np.array(order, dtype=float)
