"""Animate a cooperative run (``slung animate`` of a cooperative result.nc): every vehicle (its
arms and rotors), every cable (dashed while slack, gone once let go), the payload (a point, or
the box's edges at its attitude), the payload's reference; a fixed 3-D view of the whole flight."""

from __future__ import annotations

import json
from collections.abc import Callable
from pathlib import Path

import numpy as np
import xarray as xr

from slung.interface.animate import _check, write_frames
from slung.interface.coop_plots import box_edges
from slung.plant.cooperative import quaternion_matrix
from slung.plant.model import rotation
from slung.plant.rotors import rotor_positions

__all__ = ["animate_coop"]


def animate_coop(
    ds: xr.Dataset, out: str | Path, fps: float | None = None, start: float | None = None,
    end: float | None = None, speed: float = 1.0, size: tuple[int, int] | None = None,
    progress: Callable[[float], None] | None = None,
) -> Path:  # fmt: skip
    """Write the cooperative run ``ds`` as ``out`` (.mp4 or .gif); the options as
    ``interface.animate.animate``'s (the view is fixed on the whole flight)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    out = Path(out)
    _, fps, size = _check(out, fps, speed, size)
    sc = json.loads(ds.attrs["scenario"])
    t = ds.time.values
    t0 = 0.0 if start is None else float(start)
    t1 = float(t[-1]) if end is None else float(end)
    if not (0.0 <= t0 < t1 <= t[-1] + 1e-9):
        raise ValueError(
            f"start/end: a window 0 <= start < end <= {t[-1]:g} s of the run (got {t0:g}, {t1:g})"
        )
    n, m = ds.sizes["vehicle"], ds.sizes["cable"]
    X = np.stack([ds[v].values for v in ("x", "y", "z", "phi", "theta", "psi")], -1)  # (time, vehicle, 6)
    P = np.stack([ds.xP.values, ds.yP.values, ds.zP.values], -1)
    Q = np.stack([ds.qwP.values, ds.qxP.values, ds.qyP.values, ds.qzP.values], -1)
    T = ds.tension.values
    cv = ds.cable_vehicle.values
    attach = ds.cable_attach.values
    L = ds.cable_length.values
    hooks = [np.array(v["params"]["hook_offset"]) for v in sc["vehicles"]]
    arms = [rotor_positions(v["params"]["l"]) for v in sc["vehicles"]]
    rigid = sc["payload"]["kind"] == "rigid"
    half = np.array(sc["payload"]["size"]) / 2
    failed = [(i, v["rotor_failure"]["time"]) for i, v in enumerate(sc["vehicles"]) if v.get("rotor_failure")]
    released = failed[0][1] + sc["controller"]["gains"]["detection_delay"] if failed else np.inf
    w_px, h_px = size
    fig = plt.figure(figsize=(w_px / 100, h_px / 100), dpi=100)
    ax = fig.add_subplot(projection="3d")
    lo = np.minimum(X[..., :3].reshape(-1, 3).min(0), P.min(0)) - 0.5
    hi = np.maximum(X[..., :3].reshape(-1, 3).max(0), P.max(0)) + 0.5
    span = (hi - lo).max()
    mid = (hi + lo) / 2
    ax.set_xlim(mid[0] - span / 2, mid[0] + span / 2)
    ax.set_ylim(mid[1] - span / 2, mid[1] + span / 2)
    ax.set_zlim(0.0, max(hi[2], span / 2))
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_zlabel("z [m]")
    ax.plot(ds.x_ref.values, ds.y_ref.values, ds.z_ref.values, "k:", lw=0.8)
    arm_lines = [[ax.plot([], [], [], "b-", lw=1.5)[0] for _ in range(2)] for _ in range(n)]
    cables = [ax.plot([], [], [], "-", color="0.3", lw=1)[0] for _ in range(m)]
    payload = ax.plot([], [], [], "o" if not rigid else "-", color="tab:red", lw=1.5, ms=6)[0]
    trail = ax.plot([], [], [], "-", color="tab:red", lw=0.8, alpha=0.6)[0]
    clock = fig.text(0.02, 0.95, "")
    edges = box_edges(half) if rigid else None
    frames_t = np.arange(t0, t1 + 1e-9, speed / fps)
    idx = np.minimum(np.searchsorted(t, frames_t), t.size - 1)
    out.parent.mkdir(parents=True, exist_ok=True)

    def draw(ft: float, i: int) -> np.ndarray:
        hook_at = []
        for v in range(n):
            R = rotation(*X[i, v, 3:6])
            tips = X[i, v, :3] + 3.0 * (R @ arms[v].T).T
            arm_lines[v][0].set_data_3d(*np.stack([tips[0], tips[2]]).T)
            arm_lines[v][1].set_data_3d(*np.stack([tips[1], tips[3]]).T)
            hook_at.append(X[i, v, :3] + R @ hooks[v])
        RP = quaternion_matrix(Q[i])
        for c in range(m):
            a = P[i] + RP @ attach[c]
            h = hook_at[cv[c]]
            if failed and cv[c] == failed[0][0] and ft >= released:
                cables[c].set_data_3d([], [], [])
                continue
            cables[c].set_data_3d(*np.stack([h, a]).T)
            taut = np.linalg.norm(a - h) >= L[c] * (1 - 1e-6) or T[i, c] > 0.0
            cables[c].set_linestyle("-" if taut else "--")
        if rigid:
            pts = P[i] + (RP @ edges.T).T
            payload.set_data_3d(pts[:, 0], pts[:, 1], pts[:, 2])
        else:
            payload.set_data_3d([P[i, 0]], [P[i, 1]], [P[i, 2]])
        j = max(0, int(np.searchsorted(t, ft - 4.0)))
        trail.set_data_3d(P[j : i + 1, 0], P[j : i + 1, 1], P[j : i + 1, 2])
        clock.set_text(f"t = {ft:6.2f} s")
        fig.canvas.draw()
        return np.asarray(fig.canvas.buffer_rgba())[..., :3]

    try:
        write_frames(
            (draw(ft, i) for ft, i in zip(frames_t, idx, strict=True)), len(frames_t), out, fps, progress
        )
    finally:
        plt.close(fig)
    return out
