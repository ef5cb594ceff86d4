"""The Python side of the controller contract for the built-in (compiled) controllers."""

from __future__ import annotations

import numpy as np

from slung.params import Params

__all__ = ["KernelController"]


class KernelController:
    """Base of the built-in controllers: ``kind`` selects the kernel, ``parameters()`` gives its
    flat array; ``step`` runs one sample of that kernel from Python (the contract of
    ``slung.control.Controller``), so a built-in controller can also be driven by hand."""

    kind: int
    aux_names: tuple[str, ...] = ()

    def parameters(self) -> np.ndarray:  # pragma: no cover - every subclass defines it
        raise NotImplementedError

    def init(self, params: Params) -> np.ndarray:  # pragma: no cover - every subclass defines it
        raise NotImplementedError

    def step(
        self, state: np.ndarray, t: float, x: np.ndarray, ref: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray]:
        """(new state, command (u, tau_p, tau_q, tau_r)) at time t [s]."""
        from slung.control.base import NAUX, controller_step

        params = self.__dict__.get("_kernel_parameters")
        if params is None:  # built once: some (the relaxed hover's gain schedule) are costly
            params = self.__dict__["_kernel_parameters"] = self.parameters()
        new = np.array(state, dtype=float)
        cmd = np.zeros(4)
        controller_step(self.kind, params, new, float(t), np.asarray(x, dtype=float),
                        np.asarray(ref, dtype=float), cmd, np.zeros(NAUX))  # fmt: skip
        return new, cmd
