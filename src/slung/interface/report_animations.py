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

from slung.simulation.result import Result

__all__ = ["ANIMATIONS", "ANIMATION_FPS", "Animations"]

ANIMATIONS = {
    "square-flc-load": ((5.0, 25.0), "the first leg and stop of the square, no anti-swing"),
    "square-flc-load-swingfree": ((5.0, 27.5), "the same leg with the ZVD shaper (2.5 s later)"),
    "fault-midflight": ((26.0, 40.0), "rotor 2 fails at 30 s (red) and the fault-tolerant law flies on"),
}
"""Animations in the report: scenario -> ((start, end) [s], caption); GIFs at 10 fps, 480 x 360,
linked, not embedded (about 0.4 to 1.6 MB each)."""
ANIMATION_FPS = 10.0


def _render_all(jobs: list[tuple[str, str, float, float]]) -> None:
    """The side process: each (result.nc, gif, start, end) in turn."""
    from slung.interface.animate import animate
    from slung.simulation.result import load_result

    for nc, gif, start, end in jobs:
        animate(load_result(nc), gif, fps=ANIMATION_FPS, dpi=60, start=start, end=end)
        Path(nc).unlink()


class Animations:
    """Start the GIFs of :data:`ANIMATIONS` found in ``results``; :meth:`html` waits for them."""

    def __init__(self, results: dict[str, Result], out: Path) -> None:
        self.out = out
        self.items: list[tuple[str, float, float, str, Path]] = []
        jobs = []
        runs = out / "animations" / ".runs"
        for name in (n for n in ANIMATIONS if n in results):
            (t0, t1), caption = ANIMATIONS[name]
            runs.mkdir(parents=True, exist_ok=True)
            nc = runs / f"{name}.nc"
            results[name].save(nc)
            gif = out / "animations" / f"{name}.gif"
            self.items.append((name, t0, t1, caption, gif))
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
