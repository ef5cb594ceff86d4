"""The one RK4 integrator of the plant (the flight step, the estimator and the open-loop
integration all call it)."""

from __future__ import annotations

import numpy as np
from numba import njit

from slung.plant import layout as ix
from slung.plant.coupled import deriv_h

__all__ = ["rk4_step"]


@njit(cache=True, error_model="numpy")
def rk4_step(
    x: np.ndarray, u: np.ndarray, h_rot: float, p: np.ndarray, dt: float, xn: np.ndarray,
    k1: np.ndarray, k2: np.ndarray, k3: np.ndarray, k4: np.ndarray, xt: np.ndarray,
) -> float:  # fmt: skip
    """Classical RK4 over one step dt [s] with inputs (and p's disturbance) held: xn = x(t + dt);
    k1..k4, xt scratch (16). k1 is left holding the derivative at x (the accelerometer reads it).
    Returns the least cable tension [N] of the four stages (the hybrid cable's cue that the
    cable may go slack within the step; 0 with the load detached)."""
    t1 = deriv_h(x, u, h_rot, p, k1)
    for i in range(ix.NX):
        xt[i] = x[i] + 0.5 * dt * k1[i]
    t2 = deriv_h(xt, u, h_rot, p, k2)
    for i in range(ix.NX):
        xt[i] = x[i] + 0.5 * dt * k2[i]
    t3 = deriv_h(xt, u, h_rot, p, k3)
    for i in range(ix.NX):
        xt[i] = x[i] + dt * k3[i]
    t4 = deriv_h(xt, u, h_rot, p, k4)
    for i in range(ix.NX):
        xn[i] = x[i] + dt / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i])
    return min(min(t1, t2), min(t3, t4))
