"""``slung animate``: a saved run as MP4 (the imageio-ffmpeg wheel, no system ffmpeg) or GIF
(Pillow), rendered headless (Agg): a 3-D view of the vehicle (arms and rotors, a failed rotor
in red), the cable and the load, the reference, a fading trail and the time; optionally a view
that follows the vehicle."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np

from slung.plant.model import load_positions, rotation
from slung.plant.rotors import rotor_positions
from slung.simulation.result import Result

__all__ = ["animate"]

TRAIL = 4.0
"""Seconds of trail behind the vehicle and the load."""


def _ffmpeg() -> Any:
    try:
        import imageio_ffmpeg
    except ImportError:
        raise ImportError("MP4 needs imageio-ffmpeg: pip install 'slung[video]' (or write a .gif)") from None
    return imageio_ffmpeg


def _mp4_writer(out: Path, size: tuple[int, int], fps: float) -> Any:
    w = _ffmpeg().write_frames(str(out), size, fps=fps, codec="libx264", quality=7,
                               macro_block_size=1, ffmpeg_log_level="error")  # fmt: skip
    w.send(None)
    return w


def animate(
    result: Result, out: str | Path, fps: float = 25.0, follow: bool = False, dpi: int = 80,
    start: float | None = None, end: float | None = None,
) -> Path:  # fmt: skip
    """Write the run as ``out`` (.mp4 or .gif) at ``fps`` frames per simulated second, from
    ``start`` to ``end`` [s] (default: the whole run); ``dpi`` 80 gives 640 x 480."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    out = Path(out)
    if not fps > 0:
        raise ValueError(f"fps must be > 0 (got {fps})")
    mp4 = out.suffix.lower() == ".mp4"
    if not mp4 and out.suffix.lower() != ".gif":
        raise ValueError(f"{out}: write a .mp4 or a .gif")
    if mp4:
        _ffmpeg()  # before rendering: say what to install
    out.parent.mkdir(parents=True, exist_ok=True)
    ds, params = result.dataset, result.params
    t = result.time
    x = np.stack([ds[n].values for n in ("x", "y", "z", "phi", "theta", "psi", "phiL", "thetaL")], axis=1)
    states = np.zeros((t.size, 16))
    states[:, :8] = x
    load = load_positions(states, params) if params.load_attached else None
    failure = json.loads(ds.attrs.get("scenario", "{}")).get("events", {}).get("rotor_failure")
    arms = rotor_positions(params.l)  # (4, 3) in body axes
    t0 = 0.0 if start is None else float(start)
    t1 = float(t[-1]) if end is None else float(end)
    if not (0.0 <= t0 < t1 <= t[-1] + 1e-9):
        raise ValueError(
            f"start/end: a window 0 <= start < end <= {t[-1]:g} s of the run (got {t0:g}, {t1:g})"
        )
    frames_t = np.arange(t0, t1 + 1e-9, 1.0 / fps)
    idx = np.minimum(np.searchsorted(t, frames_t), t.size - 1)

    fig = plt.figure(figsize=(8, 6), dpi=dpi)
    ax = fig.add_subplot(projection="3d")
    ax.plot(
        ds["x_ref"].values,
        ds["y_ref"].values,
        ds["z_ref"].values,
        "--",
        color="0.6",
        lw=0.8,
        label="reference",
    )
    w = slice(idx[0], idx[-1] + 1)  # the fixed view spans what the window shows
    pts = np.concatenate([x[w, :3]] + ([load[w]] if load is not None else []))
    lo, hi = pts.min(axis=0) - 0.5, pts.max(axis=0) + 0.5
    span = max(hi - lo)
    mid = (hi + lo) / 2
    (trail_v,) = ax.plot([], [], [], color="C0", lw=1.0, alpha=0.6)
    (trail_l,) = ax.plot([], [], [], color="C3", lw=0.8, alpha=0.5)
    arm_lines = [ax.plot([], [], [], color="k", lw=2)[0] for _ in range(2)]
    rotors = ax.scatter([], [], [], s=30, c=[])
    (cable,) = ax.plot([], [], [], color="0.3", lw=1)
    (load_pt,) = ax.plot([], [], [], "o", color="C3", ms=7)
    clock = ax.text2D(0.02, 0.95, "", transform=ax.transAxes)
    ax.set_title(f"{result.scenario.get('name', '')}: {result.status.name.lower()}", fontsize=10)
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_zlabel("z [m]")
    scale = 3.0  # the arms drawn 3x longer, to be seen
    frames_gif = []
    writer = None
    try:
        for ft, i in zip(frames_t, idx, strict=True):
            R = rotation(*x[i, 3:6])
            c = x[i, :3]
            tips = c + scale * (R @ arms.T).T
            arm_lines[0].set_data_3d(*np.stack([tips[0], tips[2]]).T)
            arm_lines[1].set_data_3d(*np.stack([tips[1], tips[3]]).T)
            colours = ["C2"] * 4
            if failure is not None and ft >= failure["time"]:
                colours[failure["rotor"] - 1] = "red"
            rotors._offsets3d = (tips[:, 0], tips[:, 1], tips[:, 2])
            rotors.set_color(colours)
            j = max(0, np.searchsorted(t, ft - TRAIL))
            trail_v.set_data_3d(x[j : i + 1, 0], x[j : i + 1, 1], x[j : i + 1, 2])
            if load is not None:
                cable.set_data_3d(*np.stack([c, load[i]]).T)
                load_pt.set_data_3d([load[i, 0]], [load[i, 1]], [load[i, 2]])
                trail_l.set_data_3d(load[j : i + 1, 0], load[j : i + 1, 1], load[j : i + 1, 2])
            clock.set_text(f"t = {ft:5.1f} s")
            if follow or ft == frames_t[0]:  # a fixed view is set once
                centre, half = (c, 2.5) if follow else (mid, span / 2)
                ax.set_xlim(centre[0] - half, centre[0] + half)
                ax.set_ylim(centre[1] - half, centre[1] + half)
                ax.set_zlim(centre[2] - half, centre[2] + half)
            fig.canvas.draw()
            frame = np.asarray(fig.canvas.buffer_rgba())[..., :3]
            if mp4:
                if writer is None:
                    writer = _mp4_writer(
                        out.with_name(out.name + ".part.mp4"), (frame.shape[1], frame.shape[0]), fps
                    )
                writer.send(np.ascontiguousarray(frame))
            else:
                frames_gif.append(frame.copy())
        if mp4:
            writer.close()
            out.with_name(out.name + ".part.mp4").replace(out)
        else:
            from PIL import Image

            images = [Image.fromarray(f).convert("P", palette=Image.ADAPTIVE) for f in frames_gif]
            tmp = out.with_name(out.name + ".part.gif")
            images[0].save(tmp, save_all=True, append_images=images[1:], duration=round(1000 / fps), loop=0)
            tmp.replace(out)
    finally:
        plt.close(fig)
    return out
