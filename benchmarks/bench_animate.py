"""Animation speed: the 20 s flight `swing-release-drag-on` at the default settings to MP4 and to
GIF, and a 60 s square with the load to MP4, wall time and ms a frame, and where a frame's time
goes (drawing the figure vs encoding).

Run:  python benchmarks/bench_animate.py    (prints figures only)
"""

from __future__ import annotations

import tempfile
import time
from pathlib import Path

import slung
from slung.interface.animate import DEFAULT_FPS, DEFAULT_SIZE, _Scene, animate
from slung.scenarios.schema import Scenario, load


def _timed(result, path: Path, **kw) -> float:
    t0 = time.perf_counter()
    animate(result, path, **kw)
    return time.perf_counter() - t0


def _drawing_only(result, ext: str) -> float:
    """Seconds to make the frames of the flight (no encoding) at a format's defaults."""
    import matplotlib.pyplot as plt
    import numpy as np

    t = result.time
    frames_t = np.arange(0.0, t[-1] + 1e-9, 1.0 / DEFAULT_FPS[ext])
    idx = np.minimum(np.searchsorted(t, frames_t), t.size - 1)
    t0 = time.perf_counter()
    scene = _Scene(result, idx, frames_t, True, DEFAULT_SIZE[ext])
    for ft, i in zip(frames_t, idx, strict=True):
        scene.frame(ft, i)
    plt.close(scene.fig)
    return time.perf_counter() - t0


def main() -> None:
    short = slung.simulate("swing-release-drag-on")
    data = load("square-flc-load").model_dump()
    data["duration"] = 60.0
    square = slung.simulate(Scenario.from_dict(data))
    print("slung animate benchmark (defaults: MP4 25 fps 800x450, GIF 10 fps 480x270; camera following)")
    with tempfile.TemporaryDirectory() as d:
        for ext in (".mp4", ".gif"):
            n = round(20.0 * DEFAULT_FPS[ext]) + 1
            wall = _timed(short, Path(d) / f"a{ext}")
            draw = _drawing_only(short, ext)
            per, drawing = wall / n * 1e3, draw / n * 1e3
            print(f"  20 s flight to {ext[1:].upper()}: {wall:5.1f} s wall, {per:5.1f} ms a frame "
                  f"({drawing:.1f} ms drawing, {per - drawing:.1f} ms encoding)")  # fmt: skip
        wall = _timed(square, Path(d) / "sq.mp4")
        print(f"  60 s square to MP4      : {wall:5.1f} s wall ({wall / 1501 * 1e3:.1f} ms a frame)")


if __name__ == "__main__":
    main()
