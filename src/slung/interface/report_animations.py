"""The report's animations, rendered in a side process while the report's other work goes on.

Rendering frames holds the GIL (matplotlib), so a thread would not overlap it with the rest of
``slung reproduce``; one spawned process does, on the second core. Each run travels as a
netCDF file in ``out/animations/.runs`` (removed once rendered). The process never sees Ctrl-C
(it starts with SIGINT ignored, which Python then leaves so): the report stops it
(:meth:`Animations.stop`), so an interrupt prints no traceback from it and leaves no process.
"""

from __future__ import annotations

import html
import multiprocessing
import shutil
import signal
from collections.abc import Callable
from pathlib import Path

import numpy as np

from slung.simulation.result import Result

__all__ = ["ANIMATIONS", "ANIMATION_FPS", "ANIMATION_SIZE", "Animations", "digest"]

ANIMATIONS = {
    "square-flc-load": ((5.0, 25.0), "the first leg and stop of the square, no anti-swing"),
    "square-flc-load-swingfree": ((5.0, 27.5), "the same leg with the ZVD shaper (2.5 s later)"),
    "fault-midflight": ((26.0, 40.0), "rotor 2 fails at 30 s (red) and the fault-tolerant law flies on"),
}
"""Animations in the report: scenario -> ((start, end) [s], caption); GIFs at 10 fps, 480 x 270,
linked, not embedded."""
ANIMATION_FPS = 10.0
ANIMATION_SIZE = (480, 270)


def _render_all(jobs: list[tuple[str, str, float, float]]) -> None:
    """The side process: each (result.nc, gif, start, end) in turn."""
    from slung.interface.animate import animate
    from slung.simulation.result import load_result

    for nc, gif, start, end in jobs:
        animate(load_result(nc), gif, fps=ANIMATION_FPS, size=ANIMATION_SIZE, start=start, end=end)
        Path(nc).unlink()


def digest(result: Result, start: float, end: float) -> str:
    """What a report GIF shows: the run's logged motion and thrusts, its status and scenario,
    the window, the frame rate and size, and the source of the renderer."""
    import hashlib

    from slung.interface import animate

    h = hashlib.sha256()
    h.update(np.asarray(result.time, dtype=np.float64).tobytes())
    for name in _SHOWN:
        if name in result.dataset:
            h.update(name.encode() + np.asarray(result[name], dtype=np.float64).tobytes())
    h.update(f"{result.status.name}|{result.dataset.attrs.get('scenario', '')}".encode())
    h.update(f"{start!r}|{end!r}|{ANIMATION_FPS!r}|{ANIMATION_SIZE!r}".encode())
    h.update(Path(animate.__file__).read_bytes())
    return h.hexdigest()


_SHOWN = ("x", "y", "z", "phi", "theta", "psi", "phiL", "thetaL", "x_ref", "y_ref", "z_ref",
          "T1", "T2", "T3", "T4")  # fmt: skip


class Animations:
    """Start the GIFs of :data:`ANIMATIONS` found in ``results``; :meth:`html` waits for them.
    A GIF whose :func:`digest` matches the one in ``previous`` (the report being replaced) is
    copied from there instead of rendered again."""

    def __init__(self, results: dict[str, Result], out: Path, previous: Path | None = None) -> None:
        self.out = out
        self.items: list[tuple[str, float, float, str, Path]] = []
        self.reused: list[str] = []
        jobs = []
        runs = out / "animations" / ".runs"
        for name in (n for n in ANIMATIONS if n in results):
            (t0, t1), caption = ANIMATIONS[name]
            gif = out / "animations" / f"{name}.gif"
            self.items.append((name, t0, t1, caption, gif))
            key = digest(results[name], t0, t1)
            gif.parent.mkdir(parents=True, exist_ok=True)
            gif.with_name(gif.name + ".sha256").write_text(key)
            if previous is not None:
                old = previous / "animations" / gif.name
                stamp = old.with_name(old.name + ".sha256")
                if old.exists() and stamp.exists() and stamp.read_text() == key:
                    shutil.copyfile(old, gif)
                    self.reused.append(name)
                    continue
            runs.mkdir(parents=True, exist_ok=True)
            nc = runs / f"{name}.nc"
            results[name].save(nc)
            jobs.append((str(nc), str(gif), t0, t1))
        self.process = None
        if jobs:
            ctx = multiprocessing.get_context("spawn")
            self.process = ctx.Process(target=_render_all, args=(jobs,), daemon=True)
            old = signal.signal(signal.SIGINT, signal.SIG_IGN)  # an ignored signal stays so in it
            try:
                self.process.start()
            finally:
                signal.signal(signal.SIGINT, old)

    def wait(self, progress: Callable[[int, int], None] | None = None) -> None:
        """Wait for the GIFs, calling ``progress(done, total)`` as they appear."""
        if self.process is None:
            return
        total = len(self.items)
        while self.process.is_alive():
            self.process.join(0.2)
            if progress is not None:
                progress(sum(gif.exists() for *_, gif in self.items), total)
        if self.process.exitcode != 0:
            raise RuntimeError(f"the animations' process failed (exit code {self.process.exitcode})")
        shutil.rmtree(self.out / "animations" / ".runs", ignore_errors=True)

    def stop(self) -> None:
        """Stop the side process now (on an interrupt or an error elsewhere)."""
        if self.process is not None and self.process.is_alive():
            self.process.terminate()
            self.process.join(2.0)
            if self.process.is_alive():
                self.process.kill()
                self.process.join()

    def html(self) -> str:
        """The report's Animations section (empty when there are none); call after :meth:`wait`."""
        items = [
            f'<li><a href="{html.escape(gif.relative_to(self.out).as_posix())}">{html.escape(name)}</a>, '
            f"{t0:g} to {t1:g} s: {html.escape(caption)}</li>"
            for name, t0, t1, caption, gif in self.items
        ]
        if not items:
            return ""
        return (
            f'<h2 id="animations">Animations</h2><p>GIF, {ANIMATION_FPS:g} frames per simulated second '
            f"(<code>slung animate</code> writes any run, MP4 too).</p><ul>{''.join(items)}</ul>"
        )
