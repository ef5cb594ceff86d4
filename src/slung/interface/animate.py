"""``slung animate``: a saved run as MP4 (the imageio-ffmpeg wheel, no system ffmpeg) or GIF
(Pillow), rendered headless (Agg).

A frame is a dashboard: on the left a 3-D view of the vehicle (arms and rotors, a failed rotor
in red), the cable and the load, the reference, a trail, the ground with the shadows of vehicle
and load, the camera following the vehicle by default; on the right small traces over the
animated window of the swing angle, the tracking error and the four rotor thrusts (a failed
rotor's trace in red), with a cursor at the frame's time.

Speed: the figure is drawn once; each frame restores that background, redraws only the 3-D
view and the cursors (blitting), and copies the pixels. A GIF's palette is built once, from
three frames, and every frame is mapped onto it (Pillow's adaptive palette per frame is what
made GIFs slow).
"""

from __future__ import annotations

import json
import math
from collections.abc import Callable, Iterable
from pathlib import Path
from typing import Any

import numpy as np

from slung.plant.cable import RELEASED, TAUT
from slung.plant.model import load_positions, rotation
from slung.plant.rotors import rotor_positions
from slung.simulation.metrics import swing_angle
from slung.simulation.result import Result

__all__ = ["DEFAULT_FPS", "DEFAULT_SIZE", "animate"]

TRAIL = 4.0
"""Seconds of trail behind the vehicle and the load."""
DEFAULT_FPS = {".mp4": 25.0, ".gif": 10.0}
"""Frames per second of the file, by format."""
DEFAULT_SIZE = {".mp4": (800, 450), ".gif": (480, 270)}
"""Frame size [px] (width, height), by format; the layout is drawn at 6.4 in wide."""
WIDTH_IN = 6.4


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


class _Gif:
    """GIF frames mapped onto one palette, made from the first frames it is given."""

    def __init__(self) -> None:
        self.frames: list[Any] = []
        self.pending: list[np.ndarray] = []
        self.palette: Any = None

    def add(self, frame: np.ndarray, last: bool = False) -> None:
        from PIL import Image

        if self.palette is None:
            self.pending.append(frame.copy())
            if len(self.pending) < 3 and not last:
                return
            strip = Image.fromarray(np.concatenate(self.pending, axis=0))
            self.palette = strip.quantize(colors=255, method=Image.Quantize.MEDIANCUT)
            frames, self.pending = self.pending, []
        else:
            frames = [frame]
        for f in frames:
            self.frames.append(Image.fromarray(f).quantize(palette=self.palette, dither=Image.Dither.NONE))

    def save(self, path: Path, fps: float) -> None:
        first, *rest = self.frames
        first.save(path, format="GIF", save_all=True, append_images=rest, duration=round(1000 / fps),
                   loop=0, optimize=False)  # fmt: skip


def _check(
    out: Path, fps: float | None, speed: float, size: tuple[int, int] | None
) -> tuple[str, float, tuple[int, int]]:
    ext = out.suffix.lower()
    if ext not in DEFAULT_FPS:
        raise ValueError(f"{out}: write a .mp4 or a .gif")
    fps = DEFAULT_FPS[ext] if fps is None else float(fps)
    if not fps > 0:
        raise ValueError(f"fps must be > 0 (got {fps})")
    if not speed > 0:
        raise ValueError(f"speed must be > 0 (got {speed})")
    size = DEFAULT_SIZE[ext] if size is None else tuple(size)
    if len(size) != 2 or not all(isinstance(v, int) and 160 <= v <= 3840 for v in size):
        raise ValueError(f"size: two whole numbers of pixels, 160 to 3840 (got {size})")
    if ext == ".mp4":
        _ffmpeg()  # before rendering: say what to install
    return ext, fps, size


def write_frames(
    frames: Iterable[np.ndarray], n: int, out: Path, fps: float, progress: Callable[[float], None] | None
) -> None:
    """Write the ``n`` RGB frames as ``out`` (.mp4 through imageio-ffmpeg, or .gif) at ``fps``,
    under a temporary name renamed at the end (nothing half-written is left);
    ``progress(fraction)`` as they go."""
    ext = out.suffix.lower()
    tmp = out.with_name(f".{out.stem}.part{ext}")
    writer: Any = None
    try:
        for k, frame in enumerate(frames):
            if ext == ".mp4":
                if writer is None:
                    writer = _mp4_writer(tmp, (frame.shape[1], frame.shape[0]), fps)
                writer.send(np.ascontiguousarray(frame))
            else:
                if writer is None:
                    writer = _Gif()
                writer.add(frame, last=k == n - 1)
            if progress is not None:
                progress((k + 1) / n)
        if ext == ".mp4":
            writer.close()
        else:
            writer.save(tmp, fps)
        tmp.replace(out)
    finally:
        if tmp.exists():
            tmp.unlink()


def animate(
    result: Result, out: str | Path, fps: float | None = None, follow: bool = True,
    start: float | None = None, end: float | None = None, speed: float = 1.0,
    size: tuple[int, int] | None = None, progress: Callable[[float], None] | None = None,
) -> Path:  # fmt: skip
    """Write the run as ``out`` (.mp4 or .gif) from ``start`` to ``end`` [s] of simulated time
    (default: the whole run), ``speed`` simulated seconds per second of the file (2: twice real
    time), at ``fps`` frames per second of the file (default 25 for MP4, 10 for GIF) and ``size``
    (width, height) pixels (default 800 x 450 MP4, 480 x 270 GIF); ``follow``: the camera
    follows the vehicle (else a fixed view of the window). ``progress(fraction)`` as frames
    are made. Written under a temporary name, then renamed."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    out = Path(out)
    _, fps, size = _check(out, fps, speed, size)
    t = result.time
    t0 = 0.0 if start is None else float(start)
    t1 = float(t[-1]) if end is None else float(end)
    if not (0.0 <= t0 < t1 <= t[-1] + 1e-9):
        raise ValueError(
            f"start/end: a window 0 <= start < end <= {t[-1]:g} s of the run (got {t0:g}, {t1:g})"
        )
    out.parent.mkdir(parents=True, exist_ok=True)
    frames_t = np.arange(t0, t1 + 1e-9, speed / fps)
    idx = np.minimum(np.searchsorted(t, frames_t), t.size - 1)
    scene = _Scene(result, idx, frames_t, follow, size)
    try:
        frames = (scene.frame(ft, i) for ft, i in zip(frames_t, idx, strict=True))
        write_frames(frames, len(frames_t), out, fps, progress)
    finally:
        plt.close(scene.fig)
    return out


def slack_curve(hook: np.ndarray, load: np.ndarray, L: float, n: int = 16) -> np.ndarray:
    """Points (n, 3) [m] of the cable from the hook to the load: straight when taut; when slack
    (|d| < L) a parabola sagging in the vertical plane so that its length is about L (shallow
    parabola: length = span + 8 sag^2 / (3 span)), its lowest point no lower than the ground."""
    d = load - hook
    span = float(np.linalg.norm(d))
    s = np.linspace(0.0, 1.0, n)[:, None]
    pts = hook + s * d
    if span >= L or span == 0.0:
        return pts
    sag = min(math.sqrt(3.0 * span * (L - span) / 8.0), L / 2)
    pts[:, 2] -= 4.0 * sag * s[:, 0] * (1.0 - s[:, 0])
    pts[:, 2] = np.maximum(pts[:, 2], 0.05)  # drawn on the ground, not under it
    return pts


class _Scene:
    """The dashboard's figure, its static background and the artists that change per frame."""

    def __init__(self, result: Result, idx: np.ndarray, frames_t: np.ndarray, follow: bool,
                 size: tuple[int, int]) -> None:  # fmt: skip
        import matplotlib.pyplot as plt

        ds, params = result.dataset, result.params
        t = result.time
        self.t = t
        self.x = np.stack([ds[n].values for n in ("x", "y", "z", "phi", "theta", "psi", "phiL", "thetaL")], 1)
        if not params.load_attached:
            self.load = None
        elif "xL" in ds:  # where the load was logged: on a taut cable, or lying on a slack one
            self.load = np.stack([ds[n].values for n in ("xL", "yL", "zL")], 1)
        else:  # results saved before the load was logged: where the cable puts it
            states = np.zeros((t.size, 16))
            states[:, :8] = self.x
            self.load = load_positions(states, params)
        self.hook = np.array(params.hook_offset)
        self.let_go = ds["cable_state"].values == RELEASED if "cable_state" in ds else None
        self.L = params.L
        self.failure = json.loads(ds.attrs.get("scenario", "{}")).get("events", {}).get("rotor_failure")
        self.arms = rotor_positions(params.l)
        self.follow = follow
        w = slice(idx[0], idx[-1] + 1)
        pts = np.concatenate([self.x[w, :3]] + ([self.load[w]] if self.load is not None else []))
        self.half = max(2.5, (params.L + 1.0) if params.load_attached else 0.0)
        lo, hi = pts.min(axis=0), pts.max(axis=0)
        if not follow:
            self.half = max(self.half, float(max(hi[:2] - lo[:2])) / 2 + 0.5)
        self.mid = (hi + lo) / 2
        self.ztop = float(max(hi[2], 1.0)) + 0.7

        fig = plt.figure(figsize=(WIDTH_IN, WIDTH_IN * size[1] / size[0]), dpi=size[0] / WIDTH_IN)
        self.fig = fig
        rows = 3 if self.load is not None else 2
        gs = fig.add_gridspec(rows, 2, width_ratios=(1.35, 1.0), left=0.0, right=0.97, top=0.9, bottom=0.11,
                              hspace=0.35, wspace=0.22)  # fmt: skip
        ax3 = fig.add_subplot(gs[:, 0], projection="3d")
        self.ax3 = ax3
        name = result.scenario.get("name", "")
        fig.suptitle(f"{name}: {result.status.name.lower()}", fontsize=9, x=0.02, ha="left")
        step = max(1, t.size // 600)
        ax3.plot(ds["x_ref"].values[::step], ds["y_ref"].values[::step], ds["z_ref"].values[::step], "--",
                 color="0.55", lw=0.7)  # fmt: skip
        from mpl_toolkits.mplot3d.art3d import Poly3DCollection

        self.ground = Poly3DCollection([np.zeros((4, 3))], facecolor="#dfe8d8", edgecolor="none", alpha=0.9)
        ax3.add_collection3d(self.ground)
        (self.trail_v,) = ax3.plot([], [], [], color="C0", lw=1.0, alpha=0.7)
        (self.trail_l,) = ax3.plot([], [], [], color="C3", lw=0.8, alpha=0.6)
        (self.shadow,) = ax3.plot([], [], [], "o", color="0.25", ms=4, alpha=0.55)
        self.arm_lines = [ax3.plot([], [], [], color="k", lw=1.6)[0] for _ in range(2)]
        (self.rotors,) = ax3.plot([], [], [], "o", color="C2", ms=3.5, ls="none")
        (self.dead,) = ax3.plot([], [], [], "X", color="red", ms=9, ls="none")  # a failed rotor
        (self.cable,) = ax3.plot([], [], [], color="0.25", lw=1.0)
        (self.load_pt,) = ax3.plot([], [], [], "o", color="C3", ms=6)
        ax3.set_xlabel("x [m]", labelpad=-6, fontsize=7)
        ax3.set_ylabel("y [m]", labelpad=-6, fontsize=7)
        ax3.set_zlabel("z [m]", labelpad=-6, fontsize=7)
        ax3.tick_params(pad=-2, labelsize=6)
        from matplotlib.ticker import MaxNLocator

        for axis in (ax3.xaxis, ax3.yaxis, ax3.zaxis):  # few ticks: their text is most of a frame's cost
            axis.set_major_locator(MaxNLocator(3))
        ax3.set_zlim(0.0, self.ztop)
        ax3.set_box_aspect((1.0, 1.0, min(1.2, self.ztop / (2 * self.half))))
        self.clock = fig.text(0.02, 0.02, "", fontsize=8)
        ax3.set_animated(True)
        self.clock.set_animated(True)

        t0, t1 = frames_t[0], frames_t[-1]
        sel = (t >= t0 - 1e-9) & (t <= t1 + 1e-9)
        err = np.sqrt(sum((ds[a].values - ds[f"{a}_ref"].values) ** 2 for a in ("x", "y", "z")))
        traces: list[tuple[str, list[tuple[np.ndarray, str, str]]]] = []
        if self.load is not None:
            swing = np.degrees(swing_angle(self.x[:, 6], self.x[:, 7]))
            if "cable_state" in ds:  # a slack cable or a resting load: no swing to show
                swing = np.where(ds["cable_state"].values == TAUT, swing, np.nan)
            traces.append(("swing [°]", [(swing, "C3", "-")]))
        traces.append(("tracking error [m]", [(err, "C0", "-")]))
        failed = None if self.failure is None else self.failure["rotor"]
        thrusts = [(ds[f"T{j}"].values, "red" if j == failed else f"C{j + 3}", "--" if j == failed else "-")
                   for j in range(1, 5)]  # fmt: skip
        traces.append(("thrusts [N]", thrusts))
        self.cursors, self.dots = [], []
        for row, (label, lines) in enumerate(traces):
            ax = fig.add_subplot(gs[row, 1])
            for y, colour, style in lines:
                ax.plot(t[sel], y[sel], style, color=colour, lw=0.8)
            if label.startswith("thrusts"):
                ax.axhline(params.thrust_max, color="k", ls=":", lw=0.7)
                if failed is not None:
                    ax.text(0.98, 0.9, f"rotor {failed} failed (red)", color="red", ha="right", va="top",
                            transform=ax.transAxes, fontsize=6)  # fmt: skip
            ax.set_xlim(t0, t1 if t1 > t0 else t0 + 1.0)
            ax.set_ylabel(label, fontsize=7)
            ax.tick_params(labelsize=6)
            ax.grid(alpha=0.3)
            if row < len(traces) - 1:
                ax.tick_params(labelbottom=False)
            else:
                ax.set_xlabel("time [s]", fontsize=7)
            cursor = ax.axvline(t0, color="0.2", lw=0.8, animated=True)
            (dot,) = ax.plot([], [], "o", color=lines[0][1], ms=3, animated=True)
            self.cursors.append(cursor)
            self.dots.append((dot, lines[0][0]))
        fig.canvas.draw()
        self.background = fig.canvas.copy_from_bbox(fig.bbox)

    def frame(self, ft: float, i: int) -> np.ndarray:
        """The RGB pixels of the frame at time ``ft`` (log index ``i``)."""
        x, load = self.x, self.load
        c = x[i, :3]
        tips = c + 3.0 * (rotation(*x[i, 3:6]) @ self.arms.T).T  # arms drawn 3x long, to be seen
        self.arm_lines[0].set_data_3d(*np.stack([tips[0], tips[2]]).T)
        self.arm_lines[1].set_data_3d(*np.stack([tips[1], tips[3]]).T)
        self.rotors.set_data_3d(tips[:, 0], tips[:, 1], tips[:, 2])
        if self.failure is not None and ft >= self.failure["time"]:
            k = self.failure["rotor"] - 1
            self.dead.set_data_3d([tips[k, 0]], [tips[k, 1]], [tips[k, 2]])
        j = max(0, int(np.searchsorted(self.t, ft - TRAIL)))
        self.trail_v.set_data_3d(x[j : i + 1, 0], x[j : i + 1, 1], x[j : i + 1, 2])
        sx, sy = [c[0]], [c[1]]
        if load is not None:
            hook = c + rotation(*x[i, 3:6]) @ self.hook
            if self.let_go is not None and self.let_go[i]:  # the hook let the cable go
                self.cable.set_data_3d([], [], [])
            else:
                self.cable.set_data_3d(*slack_curve(hook, load[i], self.L).T)
            self.cable.set_linestyle("-" if np.linalg.norm(load[i] - hook) >= self.L * (1 - 1e-6) else "--")
            self.load_pt.set_data_3d([load[i, 0]], [load[i, 1]], [max(load[i, 2], 0.05)])  # above the ground
            self.trail_l.set_data_3d(load[j : i + 1, 0], load[j : i + 1, 1], load[j : i + 1, 2])
            sx.append(load[i, 0])
            sy.append(load[i, 1])
        self.shadow.set_data_3d(sx, sy, [0.0] * len(sx))
        centre = c if self.follow else self.mid
        h = self.half
        self.ax3.set_xlim(centre[0] - h, centre[0] + h)
        self.ax3.set_ylim(centre[1] - h, centre[1] + h)
        (x0, y0), (x1, y1) = centre[:2] - h, centre[:2] + h
        self.ground.set_verts([[(x0, y0, 0.0), (x1, y0, 0.0), (x1, y1, 0.0), (x0, y1, 0.0)]])
        self.clock.set_text(f"t = {ft:6.2f} s")
        canvas = self.fig.canvas
        canvas.restore_region(self.background)
        self.fig.draw_artist(self.ax3)
        self.fig.draw_artist(self.clock)
        for cursor, (dot, y) in zip(self.cursors, self.dots, strict=True):
            cursor.set_xdata([ft, ft])
            dot.set_data([ft], [y[i]])
            cursor.axes.draw_artist(cursor)
            dot.axes.draw_artist(dot)
        return np.asarray(canvas.buffer_rgba())[..., :3]
