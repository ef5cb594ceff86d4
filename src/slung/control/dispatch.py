"""The compiled loop's switch over the built-in controllers, in ``registry.BUILTINS`` order.

numba cannot cache a loop that takes a compiled function as an argument, so the built-ins are
dispatched by an integer inside one cached kernel (docs/design.md).
"""

from __future__ import annotations

import numpy as np
from numba import njit

from slung.control.fault_tolerant import ftc_step
from slung.control.flc import flc_step
from slung.control.hover import hover_step
from slung.control.nnflc import nnflc_signals, nnflc_step
from slung.control.registry import BUILTINS
from slung.control.relaxed_hover import relaxed_step

__all__ = ["KERNELS", "SIGNALS", "controller_signals", "controller_step"]


@njit(cache=True, error_model="numpy")
def controller_step(
    kind: int, c: np.ndarray, state: np.ndarray, t: float, x: np.ndarray, ref: np.ndarray,
    cmd: np.ndarray, aux: np.ndarray,
) -> None:  # fmt: skip
    """One sample of built-in controller ``kind``; updates ``state``, ``cmd`` and ``aux`` in place."""
    if kind == 0:
        hover_step(c, state, t, x, ref, cmd, aux)
    elif kind == 1:
        flc_step(c, state, t, x, ref, cmd, aux)
    elif kind == 2:
        nnflc_step(c, state, t, x, ref, cmd, aux)
    elif kind == 3:
        ftc_step(c, state, t, x, ref, cmd, aux)
    elif kind == 4:
        relaxed_step(c, state, t, x, ref, cmd, aux)


@njit(cache=True, error_model="numpy")
def controller_signals(kind: int, c: np.ndarray, state: np.ndarray, aux: np.ndarray) -> None:
    """The logged-only signals of built-in ``kind`` into ``aux`` (its ``signals_kernel``), where
    the loop logs; only the NN-FLC has any."""
    if kind == 2:
        nnflc_signals(c, state, aux)


KERNELS = tuple(cls.step_kernel for _, cls in BUILTINS)
"""Each built-in's kernel ``(c, state, t, x, ref, cmd, aux)``, in ``kind`` order: a loop variant
with one controller calls its kernel directly."""

SIGNALS = tuple(cls.signals_kernel for _, cls in BUILTINS)
"""Each built-in's ``signals_kernel`` ``(c, state, aux)``, in ``kind`` order (for a loop variant)."""
