"""The bench's LQR entrant: ``u = u_hover - K (x - x_ref)``, K from ``control.lqr`` on the plant
linearized at hover (python-control, the optional extra ``slung[control]``)."""

from __future__ import annotations

import math

import numpy as np

from slung.params import Params
from slung.plant import hover_input
from slung.plant import layout as ix
from slung.trajectory.segments import REF_PSI, REF_VX, REF_X

__all__ = ["Q_DIAG", "R_DIAG", "LQRController"]

Q_DIAG = (1.0, 1.0, 1.0, 0.1, 0.1, 1.0, 10.0, 10.0, 0.1, 0.1, 0.1, 0.01, 0.01, 0.01, 0.1, 0.1)
"""State weights (plant state order: x, y, z, phi, theta, psi, phiL, thetaL, then rates)."""
R_DIAG = (0.01, 1.0, 1.0, 1.0)
"""Input weights (u [N], tau_p, tau_q, tau_r [N m])."""


class LQRController:
    """A linear-quadratic regulator about hover, tracking the reference's position, velocity
    and yaw (the load angles regulated to zero)."""

    def __init__(self, params: Params) -> None:
        try:
            import control as ct
        except ImportError:
            raise ValueError("the lqr entrant needs python-control: pip install 'slung[control]'") from None
        from slung.interop.control import hover_linearization, hover_state

        lin = hover_linearization(params)
        self.K = np.asarray(ct.lqr(lin.A, lin.B, np.diag(Q_DIAG), np.diag(R_DIAG))[0])
        self.u0 = hover_input(params)
        self.x_hover = hover_state(params, 0.0)

    def init(self, params: Params) -> np.ndarray:
        return np.zeros(0)

    def step(
        self, state: np.ndarray, t: float, x: np.ndarray, ref: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray]:
        want = self.x_hover.copy()
        want[ix.X : ix.Z + 1] = ref[REF_X : REF_X + 3]
        want[ix.VX : ix.VZ + 1] = ref[REF_VX : REF_VX + 3]
        want[ix.PSI] = ref[REF_PSI]
        err = x - want
        err[ix.PSI] = math.remainder(err[ix.PSI], 2.0 * math.pi)
        return state, self.u0 - self.K @ err
