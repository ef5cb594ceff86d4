"""The Illinois (modified regula falsi) bracket update that locates an event inside a step, the
same for every event finder (``simulation.hybrid``, ``coop.loop``): each keeps its own event
function (numba cannot pass one cheaply) and calls these between evaluations.

Convention: the event is where the function is <= 0; the bracket (a, fa) has fa > 0 and (b, fb)
fb <= 0; ``side`` remembers which end moved last (-1: b, 1: a, 0: none yet), and the end that
stays twice has its value halved (the Illinois modification), so that the bracket shrinks from
both sides."""

from __future__ import annotations

from numba import njit

__all__ = ["illinois_point", "illinois_update"]


@njit(cache=True, error_model="numpy")
def illinois_point(a: float, fa: float, b: float, fb: float) -> float:
    """The secant's zero between a and b, or the midpoint where rounding puts it outside."""
    s = (a * fb - b * fa) / (fb - fa)
    if not (a < s < b):
        s = 0.5 * (a + b)
    return s


@njit(cache=True, error_model="numpy")
def illinois_update(
    a: float, fa: float, b: float, fb: float, side: int, s: float, fs: float
) -> tuple[float, float, float, float, int]:
    """The bracket after the function was fs at s: (a, fa, b, fb, side)."""
    if fs <= 0.0:
        b, fb = s, fs
        if side == -1:
            fa *= 0.5
        side = -1
    else:
        a, fa = s, fs
        if side == 1:
            fb *= 0.5
        side = 1
    return a, fa, b, fb, side
