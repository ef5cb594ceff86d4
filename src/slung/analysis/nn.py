"""The NN-FLC's targets along a run: the true inner-loop terms f(x) of eq. 4.22 that the network
approximates (what an exact model would supply), and how well it learned them.

:func:`inner_dynamics` is the rigid-vehicle form (total mass, no load force, still air);
:func:`learning_target` the exact one for any run: the vehicle's own mass with the logged load
force and its moment about the CG, the vehicle's drag on its air-relative velocity, minus
what the controller adds itself (the hover feed-forward M g) — the model error the network is
meant to cancel.
"""

from __future__ import annotations

import numpy as np

from slung.params import Params
from slung.plant.coupled import rotation_from_trig

__all__ = [
    "CHANNELS",
    "OUTER_CHANNELS",
    "inner_dynamics",
    "learning_metrics",
    "learning_target",
    "outer_model_error",
]

CHANNELS = ("phi", "theta", "psi", "z")
OUTER_CHANNELS = ("x", "y")


def inner_dynamics(result, params: Params, Lambda: tuple[float, ...], exact: bool = False) -> np.ndarray:
    """The true inner-loop terms f(x) of eq. 4.22 along a logged NN-FLC run, shape (n, 4).

    f = M_a (x_ad_dd + Lambda e_dot) + C_a (x_ad_dot + Lambda e) + D_a x_a_dot + G_a with the
    plant's parameters (what an exact model would supply and the network approximates).
    ``exact``: with the vehicle's own mass m, the logged load force F (world axes) and its moment
    R_H x R^T F, and the drag on the air-relative velocity (the form of eqs 3.21-3.23 and 3.32
    with the load as the external force it is); else the rigid form with M = m + m_L.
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
    ez_dot = result["vz_ref"] - result["vz"]
    if not exact:
        f_eta = np.einsum("nji,nj->ni", W, body)  # W^T (...)
        M = params.total_mass
        f_z = M * (result["az_ref"] + Lambda[3] * ez_dot) + params.k_t * result["vz"] + M * params.g
        return np.column_stack([f_eta, f_z])
    F = np.stack([result["Fx"], result["Fy"], result["Fz"]], axis=1)
    R = np.stack(rotation_from_trig.py_func(cph, sph, cth, sth, np.cos(psi), np.sin(psi)), axis=1)
    R = R.reshape(-1, 3, 3)  # ZYX body -> world (the plant's own formula, elementwise)
    F_body = np.einsum("nji,nj->ni", R, F)  # R^T F
    body -= np.cross(np.asarray(params.hook_offset), F_body)  # the load's moment helps or hinders
    f_eta = np.einsum("nji,nj->ni", W, body)
    wz = result["wind_z"] if "wind_z" in result.dataset else 0.0
    f_z = params.m * (result["az_ref"] + Lambda[3] * ez_dot) + params.k_t * (result["vz"] - wz)
    f_z = f_z + params.m * params.g - F[:, 2]
    return np.column_stack([f_eta, f_z])


def outer_model_error(result, scenario) -> np.ndarray:
    """The outer loop's model error along a run, (n, 2) [m/s^2]: the horizontal acceleration its
    model predicts from the thrust actually delivered, (u R e3 - k_t,nom v) / M (M = u / g when
    the outer loop is mass-free), less the plant's, (u R e3 - k_t (v - w) + F) / m. An outer
    network that adds exactly this to the demand makes the vehicle accelerate as demanded."""
    p, nominal, gains = scenario.params, scenario.nominal_params, scenario.controller.gains
    phi, theta, psi = result["phi"], result["theta"], result["psi"]
    r = rotation_from_trig.py_func(np.cos(phi), np.sin(phi), np.cos(theta), np.sin(theta), np.cos(psi),
                                   np.sin(psi))  # fmt: skip
    u = result["u"]
    thrust = np.stack([u * r[2], u * r[5]], axis=1)  # u R e3, horizontal
    v = np.stack([result["vx"], result["vy"]], axis=1)
    wind = np.stack([result["wind_x"], result["wind_y"]], axis=1) if "wind_x" in result.dataset else 0.0
    F = np.stack([result["Fx"], result["Fy"]], axis=1)
    M = nominal.total_mass
    if gains.mass_free_outer:
        M = np.maximum(u, gains.u_floor * M * nominal.g)[:, None] / nominal.g
    model = (thrust - nominal.k_t * v) / M
    plant = (thrust - p.k_t * (v - wind) + F) / p.m
    return model - plant


def learning_target(result, scenario) -> np.ndarray:
    """What the network should output along an NN-FLC run, (n, 4), or (n, 6) with the outer
    network: the exact f of :func:`inner_dynamics` less the controller's own feed-forward
    M g (nominal M; with ``climb_feedforward`` M (g + z_ref_dd)), then :func:`outer_model_error`."""
    gains = scenario.controller.gains
    target = inner_dynamics(result, scenario.params, gains.Lambda, exact=True)
    if gains.nn.hover_feedforward:
        M = scenario.nominal_params.total_mass
        target[:, 3] -= M * scenario.params.g
        if gains.nn.climb_feedforward:
            target[:, 3] -= M * np.asarray(result["az_ref"])
    if gains.nn.outer:
        target = np.column_stack([target, outer_model_error(result, scenario)])
    return target


def learning_metrics(result, scenario, t_from: float = 10.0) -> dict[str, float]:
    """Per channel (``CHANNELS``), from ``t_from`` [s] on: the correlation of the learned output
    with :func:`learning_target` (about their means), the RMS of the target, its standard
    deviation (the part of it a correlation speaks of) and the RMS residual
    (target - output); the largest |W| and |V| over the run (and |W_o| with the outer network)."""
    target = learning_target(result, scenario)
    channels = CHANNELS + OUTER_CHANNELS if target.shape[1] > len(CHANNELS) else CHANNELS
    out = np.stack([result[f"nn_{c}"] for c in channels], axis=1)
    keep = result.time >= t_from
    m: dict[str, float] = {}
    for i, c in enumerate(channels):
        y, f = out[keep, i], target[keep, i]
        sy, sf = np.std(y), np.std(f)
        m[f"corr_{c}"] = float(np.mean((y - y.mean()) * (f - f.mean())) / (sy * sf)) if sy * sf > 0 else 0.0
        m[f"target_rms_{c}"] = float(np.sqrt(np.mean(f**2)))
        m[f"target_std_{c}"] = float(sf)
        m[f"residual_rms_{c}"] = float(np.sqrt(np.mean((f - y) ** 2)))
    m["W_max"] = float(np.max(result["W_norm"]))
    m["V_max"] = float(np.max(result["V_norm"]))
    if "W_outer_norm" in result.dataset:
        m["W_outer_max"] = float(np.max(result["W_outer_norm"]))
    return m
