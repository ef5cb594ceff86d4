"""The report's animations, rendered in a side process while the report's other work goes on.

Rendering frames holds the GIL (matplotlib), so a thread would not overlap it with the rest of
``slung reproduce``; one spawned process does, on the second core. Each run travels as a
netCDF file in ``out/animations/.runs`` (removed once rendered).
"""

from __future__ import annotations

import html
import multiprocessing
from concurrent.futures import Future, ProcessPoolExecutor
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


def _render(nc: str, gif: str, start: float, end: float) -> str:
    from slung.interface.animate import animate
    from slung.simulation.result import load_result

    result = load_result(nc)
    animate(result, gif, fps=ANIMATION_FPS, dpi=60, start=start, end=end)
    Path(nc).unlink()
    return gif


class Animations:
    """Start the GIFs of :data:`ANIMATIONS` found in ``results``; :meth:`html` waits for them."""

    def __init__(self, results: dict[str, Result], out: Path) -> None:
        self.out = out
        self.jobs: list[tuple[str, float, float, str, Future]] = []
        todo = [n for n in ANIMATIONS if n in results]
        self.pool = ProcessPoolExecutor(1, mp_context=multiprocessing.get_context("spawn")) if todo else None
        runs = out / "animations" / ".runs"
        for name in todo:
            (t0, t1), caption = ANIMATIONS[name]
            runs.mkdir(parents=True, exist_ok=True)
            nc = runs / f"{name}.nc"
            results[name].save(nc)
            gif = out / "animations" / f"{name}.gif"
            self.jobs.append((name, t0, t1, caption, self.pool.submit(_render, str(nc), str(gif), t0, t1)))

    def html(self) -> str:
        """The report's Animations section (empty when there are none), once all are written."""
        items = []
        try:
            for name, t0, t1, caption, job in self.jobs:
                gif = Path(job.result())
                rel = html.escape(gif.relative_to(self.out).as_posix())
                items.append(
                    f'<li><a href="{rel}">{html.escape(name)}</a>, {t0:g} to {t1:g} s: '
                    f"{html.escape(caption)}</li>"
                )
        finally:
            if self.pool is not None:
                self.pool.shutdown(cancel_futures=True)
            runs = self.out / "animations" / ".runs"
            if runs.exists():
                for f in runs.iterdir():
                    f.unlink()
                runs.rmdir()
        if not items:
            return ""
        return (
            f'<h2 id="animations">Animations</h2><p>GIF, {ANIMATION_FPS:g} frames per simulated second '
            f"(<code>slung animate</code> writes any run, MP4 too).</p><ul>{''.join(items)}</ul>"
        )
