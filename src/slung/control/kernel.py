"""The Python side of the controller contract for the compiled controllers."""

from __future__ import annotations

from collections.abc import Callable
from typing import ClassVar

import numpy as np
from numba import njit

from slung.control.base import NAUX
from slung.params import Params

__all__ = ["KernelController", "no_signals"]


@njit(cache=True)
def no_signals(c: np.ndarray, state: np.ndarray, aux: np.ndarray) -> None:
    """The ``signals_kernel`` of a controller whose step writes every signal it logs."""


class KernelController:
    """Base of the compiled controllers: ``step_kernel`` is the numba step (the contract of
    ``slung.control.base``), ``parameters()`` its flat array, ``signals`` the names and units of
    the ``aux`` entries it writes. ``step`` runs one sample of that kernel from Python, so a
    compiled controller can also be driven by hand or through the Python path.
    ``signals_kernel(c, state, aux)`` writes the signals that are only logged, not needed by
    the next sample, from the state (the NN-FLC's weight norms): the loop calls it where it
    logs, so a signal logged once in ten samples is not computed at all ten."""

    step_kernel: ClassVar[Callable[..., None]]
    signals_kernel: ClassVar[Callable[..., None]] = staticmethod(no_signals)
    signals: ClassVar[dict[str, str]] = {}

    def parameters(self) -> np.ndarray:  # pragma: no cover - every subclass defines it
        raise NotImplementedError

    def init(self, params: Params) -> np.ndarray:  # pragma: no cover - every subclass defines it
        raise NotImplementedError

    def kernel_parameters(self) -> np.ndarray:
        """:meth:`parameters`, built once (some, the relaxed hover's gain schedule, are costly)."""
        params = self.__dict__.get("_kernel_parameters")
        if params is None:
            params = self.__dict__["_kernel_parameters"] = np.ascontiguousarray(
                self.parameters(), dtype=float
            )
        return params

    def step(
        self, state: np.ndarray, t: float, x: np.ndarray, ref: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray]:
        """(new state, command (u, tau_p, tau_q, tau_r)) at time t [s]."""
        new = np.array(state, dtype=float)
        cmd = np.zeros(4)
        type(self).step_kernel(self.kernel_parameters(), new, float(t), np.asarray(x, dtype=float),
                               np.asarray(ref, dtype=float), cmd, np.zeros(NAUX))  # fmt: skip
        return new, cmd
