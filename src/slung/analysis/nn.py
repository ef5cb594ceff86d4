"""The NN-FLC's targets along a run: the true inner-loop terms f(x) of eq. 4.22 that the network
approximates (what an exact model would supply), for measuring what it learns."""

from __future__ import annotations

import numpy as np

from slung.params import Params

__all__ = ["inner_dynamics"]


def inner_dynamics(result, params: Params, Lambda: tuple[float, ...]) -> np.ndarray:
    """The true inner-loop terms f(x) of eq. 4.22 along a logged NN-FLC run, shape (n, 4).

    f = M_a (x_ad_dd + Lambda e_dot) + C_a (x_ad_dot + Lambda e) + D_a x_a_dot + G_a with the
    plant's parameters (what an exact model would supply and the network approximates).
    """
    phi, theta, psi = result["phi"], result["theta"], result["psi"]
    w = np.stack([result["p"], result["q"], result["r"]], axis=1)
    sph, cph, sth, cth = np.sin(phi), np.cos(phi), np.sin(theta), np.cos(theta)
    rates = np.stack(
        [w[:, 0] + (w[:, 1] * sph + w[:, 2] * cph) * sth / cth, w[:, 1] * cph - w[:, 2] * sph,
         (w[:, 1] * sph + w[:, 2] * cph) / cth], axis=1)  # fmt: skip
    eta_d = np.stack([result["phi_f"], result["theta_f"], result["psi_f"]], axis=1)
    deta_d = np.stack([result["dphi_f"], result["dtheta_f"], result["dpsi_f"]], axis=1)
    ddeta_d = np.stack([result["ddphi_f"], result["ddtheta_f"], result["ddpsi_f"]], axis=1)
    eta = np.stack([phi, theta, psi], axis=1)
    e = eta_d - eta
    e[:, 2] = (e[:, 2] + np.pi) % (2 * np.pi) - np.pi
    de = deta_d - rates
    lam = np.asarray(Lambda[:3])
    vr = deta_d + lam * e
    ar = ddeta_d + lam * de
    W = np.zeros((len(phi), 3, 3))
    W[:, 0, 0] = 1.0
    W[:, 0, 2] = -sth
    W[:, 1, 1] = cph
    W[:, 1, 2] = sph * cth
    W[:, 2, 1] = -sph
    W[:, 2, 2] = cph * cth
    dphi, dth = rates[:, 0], rates[:, 1]
    Wd = np.zeros_like(W)
    Wd[:, 0, 2] = -cth * dth
    Wd[:, 1, 1] = -sph * dphi
    Wd[:, 1, 2] = cph * cth * dphi - sph * sth * dth
    Wd[:, 2, 1] = -cph * dphi
    Wd[:, 2, 2] = -sph * cth * dphi - cph * sth * dth
    inertia = np.array([params.Ixx, params.Iyy, params.Izz])
    Wv = np.einsum("nij,nj->ni", W, vr)
    body = inertia * (np.einsum("nij,nj->ni", W, ar) + np.einsum("nij,nj->ni", Wd, vr))
    body -= np.cross(inertia * w, Wv)
    body += params.k_r * w  # D_a x_a_dot = k_r W^T w, so W^-T of it is k_r w
    f_eta = np.einsum("nji,nj->ni", W, body)  # W^T (...)
    M = params.total_mass
    ez_dot = result["vz_ref"] - result["vz"]
    f_z = M * (result["az_ref"] + Lambda[3] * ez_dot) + params.k_t * result["vz"] + M * params.g
    return np.column_stack([f_eta, f_z])
