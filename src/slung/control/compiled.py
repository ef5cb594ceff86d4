"""A user's numba controller, run inside the compiled loop.

``CompiledController(step, parameters, state0, signals=...)`` wraps an ``@numba.njit`` function
with the built-ins' kernel contract (``slung.control.base``)::

    @numba.njit
    def step(c, state, t, x, ref, cmd, aux):  # write cmd (u, tau_p, tau_q, tau_r), maybe aux
        ...

``slung.simulate(scenario, controller=CompiledController(step, c, s0))`` then runs it in the
compiled loop, at the built-ins' speed; it is compiled for that step once per process (numba
cannot cache a loop that takes a function). Its ``step`` method (the Python contract) runs the
same kernel from Python, for prototyping and tests.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence

import numpy as np
from numba import njit

from slung.control.base import NAUX
from slung.params import Params

__all__ = ["CompiledController"]


def _adapt(step: Callable[..., None]) -> Callable[..., None]:
    """The loop's ``step(kind, c, state, t, x, ref, cmd, aux)`` around a user's kernel."""

    @njit(error_model="numpy")
    def dispatch(kind, c, state, t, x, ref, cmd, aux):
        step(c, state, t, x, ref, cmd, aux)

    return dispatch


class CompiledController:
    """A user's compiled controller: ``step`` an ``@numba.njit`` kernel
    ``step(c, state, t, x, ref, cmd, aux)``, ``parameters`` its flat float64 array ``c``,
    ``state0`` its initial state, ``signals`` the names (or a name -> unit mapping) of the
    ``aux`` entries it writes, logged in the result (at most ``NAUX``)."""

    def __init__(
        self,
        step: Callable[..., None],
        parameters: np.ndarray | Sequence[float],
        state0: np.ndarray | Sequence[float] = (),
        signals: Sequence[str] | Mapping[str, str] = (),
    ) -> None:
        if not callable(step) or (not hasattr(step, "py_func") and not _jit_disabled()):
            raise TypeError(
                f"step must be compiled with @numba.njit (got {type(step).__name__}); a plain Python "
                "controller is an object with init/step (slung.control.Controller)"
            )
        self.step_kernel = step
        self._c = np.ascontiguousarray(parameters, dtype=float).ravel()
        self._s0 = np.ascontiguousarray(state0, dtype=float).ravel()
        sig = dict(signals) if isinstance(signals, Mapping) else dict.fromkeys(signals, "")
        if len(sig) > NAUX:
            raise ValueError(f"signals: at most {NAUX} logged signals (got {len(sig)})")
        self.signals = sig
        self._dispatch: Callable[..., None] | None = None

    @property
    def dispatch_step(self) -> Callable[..., None]:
        """The kernel in the loop's calling convention ``(kind, c, state, t, x, ref, cmd, aux)``."""
        if self._dispatch is None:
            self._dispatch = _adapt(self.step_kernel)
        return self._dispatch

    def kernel_parameters(self) -> np.ndarray:
        return self._c

    def init(self, params: Params) -> np.ndarray:
        """A fresh copy of ``state0``."""
        return self._s0.copy()

    def step(
        self, state: np.ndarray, t: float, x: np.ndarray, ref: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray]:
        """One sample from Python (the Controller contract): (new state, command)."""
        new = np.array(state, dtype=float)
        cmd = np.zeros(4)
        self.step_kernel(self._c, new, float(t), np.asarray(x, dtype=float), np.asarray(ref, dtype=float),
                         cmd, np.zeros(NAUX))  # fmt: skip
        return new, cmd


def _jit_disabled() -> bool:
    from numba.core import config

    return bool(config.DISABLE_JIT)
