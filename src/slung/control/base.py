"""The controller contract and the kernel dispatch of the built-in controllers.

A controller is sampled every ``control_period`` with zero-order hold. All its memory lives in
an explicit state array: ``init(params) -> state`` and ``step(state, t, x, ref) -> (state, cmd)``,
with ``cmd = (u [N], tau_p, tau_q, tau_r [N m])`` before the mixer and thrust limits.

Built-in controllers also expose ``kind`` (an integer dispatched inside the numba loop) and
``parameters()`` (their flat gain array); the engine then runs them without leaving compiled
code. Any other object satisfying :class:`Controller` runs through the same loop, sampled from
Python (slower, but identical semantics).
"""

from __future__ import annotations

from typing import Protocol, runtime_checkable

import numpy as np
from numba import njit

from slung.control.fault_tolerant import ftc_step
from slung.control.flc import flc_step
from slung.control.hover import hover_step
from slung.control.nnflc import nnflc_step
from slung.control.relaxed_hover import relaxed_step
from slung.params import Params

__all__ = ["EXTERNAL", "NAUX", "Controller", "controller_step"]

EXTERNAL = -1
"""``kind`` of a controller sampled from Python."""

NAUX = 20
"""Auxiliary controller outputs logged each sample (e.g. phi_d, theta_d)."""


@runtime_checkable
class Controller(Protocol):
    """What :func:`slung.simulate` needs of a controller."""

    def init(self, params: Params) -> np.ndarray: ...

    def step(
        self, state: np.ndarray, t: float, x: np.ndarray, ref: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray]: ...


@njit(cache=True, error_model="numpy")
def controller_step(
    kind: int, c: np.ndarray, state: np.ndarray, t: float, x: np.ndarray, ref: np.ndarray,
    cmd: np.ndarray, aux: np.ndarray,
) -> None:  # fmt: skip
    """Dispatch one sample of built-in controller ``kind``; updates ``state`` and ``cmd`` in place."""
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
