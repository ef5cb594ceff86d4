"""Two-layer neural network with online tuning (thesis eqs 4.23-4.36, augmented per physics.md C4).

y = W^T sigma_hat(V^T x): x has n_in entries (the last one is the constant 1 for the hidden
thresholds), V is (n_in, L), sigma_hat = (1, sigma(z_1), ..., sigma(z_L)) with the logistic
sigma (the leading 1 carries the output thresholds), W is (L + 1, n_out).

Tuning laws (Lewis, Yesildirek & Liu 1996), with gamma the filtered error:

    W_dot = (sigma_hat gamma^T - sigma_hat' V^T x gamma^T - kappa |gamma| W) F
    V_dot = G x (sigma_hat'^T W gamma)^T - kappa G |gamma| V

(``plain`` drops the second W term and kappa: the thesis's backprop laws 4.35-4.36).
F = diag(f_c), a rate per output channel (the thesis's F I when they are equal); G = g I.
Ablations (``mode``): FULL tunes both layers; OUTPUT only W (the hidden layer stays at its
random V(0): a linear-in-parameters law over fixed features); BIAS only W's first row, the
output thresholds (one adaptive constant per channel with the same law, the hidden rows kept
at 0). The laws are integrated by forward Euler over each control period (docs/controllers.md).
All arrays are flat row-major float64; V[i, j] is v[i * L + j], W[k, c] is w[k * n_out + c].
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

__all__ = ["BIAS", "FULL", "OUTPUT", "forward", "norms", "update"]

FULL, OUTPUT, BIAS = 1, 2, 3


@njit(cache=True, error_model="numpy")
def forward(
    v: np.ndarray, w: np.ndarray, xin: np.ndarray, n_in: int, L: int, n_out: int,
    z: np.ndarray, sig: np.ndarray, y: np.ndarray,
) -> None:  # fmt: skip
    """z = V^T x (L), sig = sigma_hat (L + 1), y = W^T sig (n_out).

    Four hidden units at a time: four independent sums, each in the order of one unit's alone
    (the same numbers, bit for bit), where one sum at a time waits on each addition's latency
    (0.73x the forward pass's time on the 2-core AMD machine, 21-10-4)."""
    sig[0] = 1.0
    j = 0
    while j + 3 < L:
        a0 = 0.0
        a1 = 0.0
        a2 = 0.0
        a3 = 0.0
        for i in range(n_in):
            xi = xin[i]
            r = i * L + j
            a0 += v[r] * xi
            a1 += v[r + 1] * xi
            a2 += v[r + 2] * xi
            a3 += v[r + 3] * xi
        z[j] = a0
        z[j + 1] = a1
        z[j + 2] = a2
        z[j + 3] = a3
        sig[j + 1] = 1.0 / (1.0 + math.exp(-a0))
        sig[j + 2] = 1.0 / (1.0 + math.exp(-a1))
        sig[j + 3] = 1.0 / (1.0 + math.exp(-a2))
        sig[j + 4] = 1.0 / (1.0 + math.exp(-a3))
        j += 4
    while j < L:  # the last L mod 4 units
        a0 = 0.0
        for i in range(n_in):
            a0 += v[i * L + j] * xin[i]
        z[j] = a0
        sig[j + 1] = 1.0 / (1.0 + math.exp(-a0))
        j += 1
    for c in range(n_out):
        s = 0.0
        for k in range(L + 1):
            s += w[k * n_out + c] * sig[k]
        y[c] = s


@njit(cache=True, error_model="numpy", inline="always")  # inlined: 0.63 -> 0.55 us a sample
def update(
    v: np.ndarray, w: np.ndarray, xin: np.ndarray, n_in: int, L: int, n_out: int,
    z: np.ndarray, sig: np.ndarray, gamma: np.ndarray, f: np.ndarray, f0: int, g: float, kappa: float,
    plain: bool, dt: float, tmp: np.ndarray, mode: int = FULL,
) -> None:  # fmt: skip
    """One forward-Euler step of the tuning laws (``mode``: FULL, OUTPUT or BIAS); ``z``, ``sig``
    from :func:`forward` at (v, w); ``f[f0 + c]`` the output-layer rate of output channel c
    (F = diag(f) acting on the output side, so each channel learns at its own rate; an offset
    into the caller's parameter array, not a slice: a view per sample costs).

    tmp: scratch of at least L floats (receives sigma_hat'^T W gamma). The weights' norms are
    :func:`norms`, taken where they are logged: summed here on the way, they cost the NN-FLC's
    sample about 80 ns on the 2-core AMD machine (a chain of 254 dependent additions) at every
    sample, for a signal logged at one sample in ten (docs/engine.md).
    """
    gn = 0.0
    for c in range(n_out):
        gn += gamma[c] * gamma[c]
    gn = math.sqrt(gn)
    # r_j = sigma'_j (W_{j+1} . gamma), computed with the W of this sample
    for j in range(L):
        s = 0.0
        for c in range(n_out):
            s += w[(j + 1) * n_out + c] * gamma[c]
        sj = sig[j + 1]
        tmp[j] = sj * (1.0 - sj) * s
    kap = 0.0 if plain else kappa
    decay_v = 0.0 if plain else kappa * g * gn
    # W update: F sigma_hat gamma^T - F (sigma_hat' V^T x) gamma^T - kappa F |gamma| W
    for k in range(L + 1):
        if mode == BIAS and k > 0:  # the hidden rows stay as they are
            continue
        a = sig[k]
        if not plain and k > 0:
            sk = sig[k]
            a -= sk * (1.0 - sk) * z[k - 1]
        for c in range(n_out):
            idx = k * n_out + c
            fc = f[f0 + c]
            w[idx] = w[idx] + dt * (fc * a * gamma[c] - kap * fc * gn * w[idx])
    # V update: G x r^T - kappa G |gamma| V
    if mode != FULL:  # the hidden layer is fixed
        return
    for i in range(n_in):
        gxi = g * xin[i]
        for j in range(L):
            idx = i * L + j
            v[idx] = v[idx] + dt * (gxi * tmp[j] - decay_v * v[idx])


@njit(cache=True, error_model="numpy", inline="always")
def norms(v: np.ndarray, w: np.ndarray, n_in: int, L: int, n_out: int) -> tuple[float, float]:
    """The squared Frobenius norms of W and V, each summed in the order of its flat array."""
    wn = 0.0
    for idx in range((L + 1) * n_out):
        wn += w[idx] * w[idx]
    vn = 0.0
    for idx in range(n_in * L):
        vn += v[idx] * v[idx]
    return wn, vn
