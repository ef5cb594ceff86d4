"""Neural-network feedback linearization (thesis section 4.2, corrected per physics.md C1/C4).

The outer loop, the command filter and the filtered errors are the FLC's (``control/flc.py``).
The inner loop's model terms f(x) = M_a (x_ad_dd + Lambda e_dot) + C_a (x_ad_dot + Lambda e)
+ D_a x_a_dot + G_a (eq. 4.22) are not computed from a model: a two-layer network
(``control/nn.py``) with inputs x = [e, e_dot, x_ad, x_ad_dot, x_ad_dd, 1] (eq. 4.23 plus the
bias, 21 inputs) learns them online, and

    nu = W^T sigma(V^T x) + K_v gamma (+ K_z (|Z| + Z_B) gamma)        (eq. 4.34 with C4)

is converted like thesis Fig. 4.4: generalized input -> body torques tau_B = W^-T nu_eta and
thrust u = nu_z / (c_phi c_theta) -> rotor thrusts (the engine's mixer and limits).

The thesis's network sees only the inner loop: what the position error is made of (drag, the
cable's pull, wind) reaches the outer loop, which it does not touch. With ``nn.outer`` (a
product extension, docs/controllers.md) a second network of the same kind learns the outer
loop's model error: inputs the velocity demand and error, the velocity and the measured
inertial load angles and rates (11 with the bias), outputs the x, y accelerations added to the
outer loop's demand, tuned by the same laws on the outer loop's filtered error
gamma_o = (x_dot_d + v_demand - x_dot) (= e_dot + (Kp_o / Kd_o) e), with its own rates.

What it knows of the vehicle: the Euler kinematics W(eta) (geometry, not dynamics); g; and,
when ``hover_feedforward`` is on, the nominal hover thrust M g added to nu_z (so it can take
off before it has learned its weight), with ``climb_feedforward`` M z_ref_dd beside it (a
product extension, off in the thesis's scenarios: docs/controllers.md). The attitude channels
learn at their own rate ``F_attitude`` (0.3; the thesis's one F = 10 runs their weights away
under rotor lag or sensor noise). The outer loop's tilt inversion (eq. 4.19) needs the
ratio M / u, which near hover is 1 / g whatever the mass: with ``mass_free_outer`` (default)
it uses that; the small drag compensation k_t v of the outer loop uses the nominal k_t.
No inertias, rotational drag or gyroscopic terms.

With ``model = "nominal"`` (a product extension, the bench's ``nnflc-aug``) the inner loop is
instead the FLC's own law on its nominal model (eq. 4.18: inertias, Coriolis, drag, gyroscopic
term, M g, M z_ref_dd) with the network's output and robust term added to its generalized
input, so the network learns the model's error; the outer loop then gets this sample's thrust
from the FLC's altitude law with the network's previous z output. Frozen at W = 0 with
``mass_free_outer`` off it is the FLC exactly.
"""

from __future__ import annotations

import math
from typing import ClassVar, Literal

import numpy as np
from numba import njit
from pydantic import BaseModel, ConfigDict, Field, field_validator, model_validator

from slung.control import flc
from slung.control.base import ControllerSpec
from slung.control.flc import F_G, F_KV, F_LAM, F_M, F_SIGN, FLCGains, flc_parameters
from slung.control.kernel import KernelController
from slung.control.nn import BIAS, FULL, OUTPUT, forward, norms, update
from slung.layout import Layout
from slung.params import Params
from slung.plant import layout as ix
from slung.trajectory.segments import REF_AZ, REF_PSI, REF_VX, REF_VY, REF_VZ, REF_Z

__all__ = ["NNFLCController", "NNFLCGains", "NNFLCSpec", "NNGains", "nnflc_signals", "nnflc_step"]

N_IN = 21
N_OUT = 4
N_IN_O = 11  # the outer network: v_demand (2), velocity error (2), velocity (2), load angles, rates, 1
N_OUT_O = 2
LEARNING = {"off": 0.0, "full": float(FULL), "output": float(OUTPUT), "bias": float(BIAS)}
"""``NNGains.learning`` -> the kernel's mode (``control/nn.py``)."""

NNFLC_PARAMS = flc.FLC_PARAMS.extend(
    "nnflc params",
    [
        ("hidden", 1, "-"),  # L, hidden neurons of the inner network
        ("G", 1, "-"),  # hidden-layer learning rate
        ("kappa", 1, "-"),  # e-modification gain (C4)
        ("K_z", 1, "-"),  # robustifying gain (C4)
        ("Z_B", 1, "-"),  # bound on the ideal weights
        ("plain_laws", 1, "-"),  # flag: thesis laws 4.35-4.36
        ("learning", 1, "-"),  # mode (LEARNING), 0: off
        ("hover_feedforward", 1, "-"),  # flag: add M g to nu_z
        ("climb_feedforward", 1, "-"),  # flag: and M z_ref_dd with it
        ("model", 1, "-"),  # flag: the FLC's nominal model terms, the network learning their error
        ("outer", 1, "-"),  # flag: the outer network flies
        ("hidden_outer", 1, "-"),
        ("G_outer", 1, "-"),
        ("kappa_outer", 1, "-"),
        ("outer_every", 1, "-"),  # the outer network's period in control periods
        ("F", N_OUT, "-"),  # output-layer rates of the inner network's channels
        ("F_outer", N_OUT_O, "-"),  # output-layer rates of the outer network's
    ],
)
"""The NN-FLC's parameters: the FLC's, then the networks'."""
(N_L, N_GG, N_KAPPA, N_KZ, N_ZB, N_PLAIN, N_LEARN, N_FF) = NNFLC_PARAMS.at(
    "hidden", "G", "kappa", "K_z", "Z_B", "plain_laws", "learning", "hover_feedforward"
)
(N_OUTER, N_LO, N_GO, N_KAPPAO, N_OEVERY) = NNFLC_PARAMS.at(
    "outer", "hidden_outer", "G_outer", "kappa_outer", "outer_every"
)
N_CFF, N_MODEL = NNFLC_PARAMS.at("climb_feedforward", "model")
N_FC, N_FCO = NNFLC_PARAMS.at("F", "F_outer")  # the output rates, N_FCO = N_FC + N_OUT
NCP_NN = NNFLC_PARAMS.size

# state layout: filters (tilt, yaw), previous thrust and nu_z, then the network (not the FLC's
# state: one previous thrust instead of four)
NNFLC_STATE = Layout(
    "nnflc state",
    [
        *flc.FILTER_FIELDS,
        ("u_prev", 1, "N"),  # previous thrust
        ("psi_f", 1, "rad"),  # yaw filter
        ("dpsi_f", 1, "rad/s"),
        ("nu_z_prev", 1, "N"),  # previous nu_z
        ("ax_outer", 1, "m/s^2"),  # the outer network's last outputs
        ("ay_outer", 1, "m/s^2"),
        ("outer_count", 1, "-"),  # the outer network's sample counter
        ("T_prev", 4, "N"),  # with the nominal model: the previous thrusts (gyroscopic estimate)
        ("nn_z_prev", 1, "N"),  # with the nominal model: the previous z output of the network
    ],
)
"""The NN-FLC's fixed state; the networks' blocks (:func:`_block`, sized by the hidden layers)
follow from S_V."""
S_INIT, S_PHIF, S_DPHIF, S_THF, S_DTHF = NNFLC_STATE.at("init", "phi_f", "dphi_f", "theta_f", "dtheta_f")
S_UPREV, S_PSIF, S_DPSIF, S_NUZPREV = NNFLC_STATE.at("u_prev", "psi_f", "dpsi_f", "nu_z_prev")
S_AXO, S_AYO, S_OCOUNT = NNFLC_STATE.at("ax_outer", "ay_outer", "outer_count")
S_TPREV_NN, S_NNZPREV = NNFLC_STATE.at("T_prev", "nn_z_prev")
S_V = NNFLC_STATE.size


@njit(cache=True)
def _block(n_in: int, L: int, n_out: int) -> int:
    """One network's share of the state: V, W, then per-sample scratch (x, sigma, z, tmp, gamma)."""
    return n_in * L + (L + 1) * n_out + n_in + (L + 1) + L + L + n_out


def state_size(L: int, L_outer: int = 0) -> int:
    """Length of the NN-FLC state: filter and thrust memory, the inner network, the outer one."""
    return S_V + _block(N_IN, L, N_OUT) + (_block(N_IN_O, L_outer, N_OUT_O) if L_outer else 0)


class NNGains(BaseModel):
    """The network and its tuning laws."""

    model_config = ConfigDict(frozen=True, extra="forbid", allow_inf_nan=False)

    hidden: int = Field(10, ge=1, le=64, description="hidden sigmoid neurons (thesis: 10)")
    F: float = Field(10.0, ge=0, description="output-layer learning rate, F = F I")
    F_attitude: float | None = Field(
        0.3,
        ge=0,
        description=(
            "output-layer rate of the phi, theta, psi channels; None: F, the thesis's one rate "
            "(at 10 the attitude channels run away under rotor lag or sensor noise: docs/controllers.md)"
        ),
    )
    G: float = Field(1.0, ge=0, description="hidden-layer learning rate, G = G I")
    kappa: float = Field(0.02, ge=0, description="e-modification gain (C4); 0 with plain laws")
    K_z: float = Field(0.0, ge=0, description="robustifying gain K_z (C4), 0: off")
    Z_B: float = Field(0.0, ge=0, description="bound Z_B on the ideal weights in the robust term")
    plain_laws: bool = Field(False, description="thesis backprop laws 4.35-4.36 instead of C4's")
    learning: Literal["full", "output", "bias", "off"] = Field(
        "full",
        description=(
            "online tuning: full (both layers), output (the output layer over the fixed random "
            "hidden layer), bias (one adaptive constant per channel, same law), off (frozen at "
            "init); true / false mean full / off"
        ),
    )
    hover_feedforward: bool = Field(True, description="add the nominal hover thrust M g to nu_z")
    climb_feedforward: bool = Field(
        True,
        description=(
            "with the hover thrust, add M z_ref_dd (nominal mass x the reference's vertical "
            "acceleration), so the network need not learn each climb's inertia (off in the thesis)"
        ),
    )
    model: Literal["none", "nominal"] = Field(
        "none",
        description=(
            "none: the thesis's model-free inner loop (the network learns all of f(x)); nominal: "
            "the FLC's inner loop on the nominal model, the network learning its error (an "
            "augmentation, not the thesis's; the feed-forwards are then the model's)"
        ),
    )
    outer: bool = Field(
        False, description="a second network for the outer loop's model error (x, y; a product extension)"
    )
    hidden_outer: int = Field(10, ge=1, le=64, description="hidden neurons of the outer network")
    F_outer: float = Field(0.5, ge=0, description="outer network's output-layer learning rate")
    G_outer: float = Field(0.5, ge=0, description="outer network's hidden-layer learning rate")
    kappa_outer: float = Field(0.02, ge=0, description="outer network's e-modification gain")
    outer_period: float = Field(
        0.01,
        gt=0,
        description="outer network's sample period [s] (the outer loop is slow), whole control periods",
    )
    v_init: float = Field(0.1, ge=0, description="V(0) entries uniform in [-v_init, v_init]")
    seed: int = Field(0, ge=0, description="seed of V(0) (W(0) = 0), a non-negative integer")

    @field_validator("learning", mode="before")
    @classmethod
    def _boolean(cls, v: object) -> object:
        return {True: "full", False: "off"}.get(v, v) if isinstance(v, bool) else v

    @model_validator(mode="after")
    def _model_has_its_feedforwards(self) -> NNGains:
        off = [n for n in ("hover_feedforward", "climb_feedforward") if not getattr(self, n)]
        if self.model == "nominal" and off:
            raise ValueError(
                f"{', '.join(off)}: off, but model = 'nominal' always has the model's M g and M z_ref_dd"
            )
        return self


class NNFLCGains(FLCGains):
    """FLC gains (outer loop, filter, Lambda, K_v) plus the network's.

    Unlike the FLC, the outer loop takes the mass from the thrust by default
    (``mass_free_outer``), so the controller needs no mass at all once it has learned to hover.
    """

    mass_free_outer: bool = Field(True, description="outer loop mass from the thrust, M = u / g")
    nn: NNGains = Field(default_factory=NNGains)

    @model_validator(mode="after")
    def _no_integral(self) -> NNFLCGains:
        if self.Ki != 0.0 or self.Ki_z != 0.0:
            raise ValueError("Ki, Ki_z: the NN-FLC has no outer-loop integral action (the FLC has)")
        return self


@njit(cache=True, error_model="numpy", inline="always")
def _network(s: np.ndarray, i0: int, n_in: int, L: int, n_out: int) -> tuple[np.ndarray, ...]:
    """Views of one network's block of the state from i0 (layout of :func:`_block`): V, W, and
    the scratch x, sigma_hat, z, tmp, gamma."""
    iw = i0 + n_in * L
    ix_in = iw + (L + 1) * n_out
    isig = ix_in + n_in
    iz = isig + L + 1
    itmp = iz + L
    igam = itmp + L
    return (s[i0:iw], s[iw:ix_in], s[ix_in:isig], s[isig:iz], s[iz:itmp], s[itmp:igam],
            s[igam : igam + n_out])  # fmt: skip


@njit(cache=True, error_model="numpy")
def nnflc_step(
    c: np.ndarray, s: np.ndarray, t: float, x: np.ndarray, ref: np.ndarray, cmd: np.ndarray,
    aux: np.ndarray,
) -> None:  # fmt: skip
    """One NN-FLC sample. aux: phi_d, theta_d, (|W|, |V|: :func:`nnflc_signals`), nn_phi,
    nn_theta, nn_psi, nn_z, then the filtered phi_d, theta_d with their rates and accelerations,
    then the filtered yaw reference with its rate and acceleration; with the outer network nn_x,
    nn_y (and |W_o|)."""
    L = int(c[N_L])
    v, w, xin, sig, z, tmp, gam = _network(s, S_V, N_IN, L, N_OUT)

    sign = c[F_SIGN]
    # the thrust and its vertical part nu_z are known only after the network's pass: the outer
    # loop uses the previous sample's (the exact tilt form needs nu_z, C3)
    # the outer network's demand is the previous sample's (its inputs need this sample's state only,
    # but the inner network needs phi_d, theta_d first): a 1-sample delay
    sph, cph, sth, cth, rates0, rates1, rates2 = flc.euler_rates(x)  # eqs 3.12-3.14
    model = c[N_MODEL] != 0.0
    nu_z_model = 0.0
    if model:  # the FLC's altitude law with the network's previous z output: the thrust now
        nu_z_model = flc.altitude_force(c, x, ref, sign, 0.0)  # the network's output added below
        nu_z_o = nu_z_model + s[S_NNZPREV]
        u_o = max(nu_z_o / (cph * cth), c[flc.F_UMIN])
        phi_d, theta_d = flc.outer_loop(c, x, ref, u_o, nu_z_o, s[S_AXO], s[S_AYO])
    else:
        phi_d, theta_d = flc.outer_loop(c, x, ref, s[S_UPREV], s[S_NUZPREV], s[S_AXO], s[S_AYO])
    if s[S_INIT] == 0.0:
        s[S_INIT] = 1.0
        s[S_PHIF] = phi_d
        s[S_THF] = theta_d
        s[S_PSIF] = x[ix.PSI]
    # the offsets as np.int64, not literals: the FLC's compilation of the filters serves
    pf, dpf, ddpf = flc.command_filter(c, s, np.int64(S_PHIF), phi_d)
    tf, dtf, ddtf = flc.command_filter(c, s, np.int64(S_THF), theta_d)
    psf, dpsf, ddpsf = flc.yaw_filter(c, s, np.int64(S_PSIF), ref[REF_PSI])

    phi = x[ix.PHI]
    theta = x[ix.THETA]
    tth = sth / cth
    epsi = psf - x[ix.PSI]
    epsi = (epsi + math.pi) % (2.0 * math.pi) - math.pi
    # network input (eq. 4.23): e, e_dot, x_ad, x_ad_dot, x_ad_dd, 1  with e = x_ad - x_a (C1)
    xin[0] = sign * (pf - phi)
    xin[1] = sign * (tf - theta)
    xin[2] = sign * epsi
    # Lambda e_z is a velocity demand limited to vz_max, as in the FLC (identical for small errors)
    lim_z = c[flc.F_VZMAX] / c[F_LAM + 3]
    xin[3] = sign * max(-lim_z, min(lim_z, ref[REF_Z] - x[ix.Z]))
    xin[4] = sign * (dpf - rates0)
    xin[5] = sign * (dtf - rates1)
    xin[6] = sign * (dpsf - rates2)
    xin[7] = sign * (ref[REF_VZ] - x[ix.VZ])
    xin[8] = pf
    xin[9] = tf
    xin[10] = psf
    xin[11] = ref[REF_Z]
    xin[12] = dpf
    xin[13] = dtf
    xin[14] = dpsf
    xin[15] = ref[REF_VZ]
    xin[16] = ddpf
    xin[17] = ddtf
    xin[18] = ddpsf
    xin[19] = ref[REF_AZ]
    xin[20] = 1.0
    for ch in range(N_OUT):
        gam[ch] = xin[4 + ch] + c[F_LAM + ch] * xin[ch]  # gamma = e_dot + Lambda e (eq. 4.17)
    forward(v, w, xin, N_IN, L, N_OUT, z, sig, aux[4:8])
    robust = 0.0
    if c[N_KZ] > 0.0:
        zn = 0.0
        for k in range(N_IN * L):
            zn += v[k] * v[k]
        for k in range((L + 1) * N_OUT):
            zn += w[k] * w[k]
        robust = c[N_KZ] * (math.sqrt(zn) + c[N_ZB])
    if model:  # the FLC's law (eq. 4.18) with the network's output (and the robust term) added
        ex0 = aux[4] + robust * gam[0]
        ex1 = aux[5] + robust * gam[1]
        ex2 = aux[6] + robust * gam[2]
        ex_z = aux[7] + robust * gam[3]
        h = flc.gyro_momentum(c, s, S_TPREV_NN)
        tau0, tau1, tau2 = flc.attitude_torque(
            c, x, pf, tf, psf, dpf, dtf, dpsf, ddpf, ddtf, ddpsf, h, sign, ex0, ex1, ex2
        )
        nu_z = nu_z_model + ex_z
        cmd[0] = max(nu_z / (cph * cth), c[flc.F_UMIN])
        cmd[1] = tau0
        cmd[2] = tau1
        cmd[3] = tau2
        flc.remember_thrusts(c, s, cmd, S_TPREV_NN)
        s[S_NNZPREV] = ex_z
    else:
        nu0 = aux[4] + (c[F_KV] + robust) * gam[0]
        nu1 = aux[5] + (c[F_KV + 1] + robust) * gam[1]
        nu2 = aux[6] + (c[F_KV + 2] + robust) * gam[2]
        nu_z = aux[7] + (c[F_KV + 3] + robust) * gam[3]
        if c[N_FF] != 0.0:
            nu_z += c[F_M] * c[F_G]
            if c[N_CFF] != 0.0:  # the nominal model's vertical inertia of the reference (not the thesis's)
                nu_z += c[F_M] * ref[REF_AZ]
        # generalized input -> body torques tau_B = W^-T nu_eta, thrust u = nu_z / (c_phi c_theta)
        cmd[0] = max(nu_z / (cph * cth), 0.0)
        cmd[1] = nu0
        cmd[2] = sph * tth * nu0 + cph * nu1 + sph / cth * nu2
        cmd[3] = cph * tth * nu0 - sph * nu1 + cph / cth * nu2
    s[S_UPREV] = cmd[0]
    s[S_NUZPREV] = nu_z
    if c[N_LEARN] != 0.0:
        update(v, w, xin, N_IN, L, N_OUT, z, sig, gam, c, N_FC, c[N_GG], c[N_KAPPA],
               c[N_PLAIN] != 0.0, c[flc.F_TS], tmp, int(c[N_LEARN]))  # fmt: skip
    if c[N_OUTER] != 0.0:
        s[S_OCOUNT] += 1.0
        if s[S_OCOUNT] >= c[N_OEVERY]:  # its first sample after outer_period, then every one
            s[S_OCOUNT] = 0.0
            _outer_network(c, s, x, ref, S_V + _block(N_IN, L, N_OUT), aux)
    aux[0] = phi_d
    aux[1] = theta_d
    aux[8] = pf
    aux[9] = tf
    aux[10] = dpf
    aux[11] = dtf
    aux[12] = ddpf
    aux[13] = ddtf
    aux[14] = psf
    aux[15] = dpsf
    aux[16] = ddpsf


@njit(cache=True, error_model="numpy")
def _outer_network(
    c: np.ndarray, s: np.ndarray, x: np.ndarray, ref: np.ndarray, i0: int, aux: np.ndarray
) -> None:
    """The outer network's sample (every N_OEVERY control samples): outputs into s[S_AXO],
    s[S_AYO] (and aux[17:19], held between its samples), then its tuning on gamma_o over its own
    period; its block of the state starts at i0."""
    L = int(c[N_LO])
    v, w, xin, sig, z, tmp, gam = _network(s, i0, N_IN_O, L, N_OUT_O)
    vdx, vdy = flc.velocity_demand(c, x, ref)
    xin[0] = vdx
    xin[1] = vdy
    xin[2] = ref[REF_VX] - x[ix.VX]
    xin[3] = ref[REF_VY] - x[ix.VY]
    xin[4] = x[ix.VX]
    xin[5] = x[ix.VY]
    xin[6] = x[ix.PHIL]
    xin[7] = x[ix.THETAL]
    xin[8] = x[ix.DPHIL]
    xin[9] = x[ix.DTHETAL]
    xin[10] = 1.0
    gam[0] = xin[2] + vdx  # e_dot + (Kp_o / Kd_o) e, limited as the outer loop's demand
    gam[1] = xin[3] + vdy
    forward(v, w, xin, N_IN_O, L, N_OUT_O, z, sig, aux[17:19])
    s[S_AXO] = aux[17]
    s[S_AYO] = aux[18]
    if c[N_LEARN] != 0.0:
        update(v, w, xin, N_IN_O, L, N_OUT_O, z, sig, gam, c, N_FCO, c[N_GO], c[N_KAPPAO],
               c[N_PLAIN] != 0.0, c[flc.F_TS] * c[N_OEVERY], tmp, int(c[N_LEARN]))  # fmt: skip


@njit(cache=True, error_model="numpy")
def nnflc_signals(c: np.ndarray, s: np.ndarray, aux: np.ndarray) -> None:
    """The weights' norms into aux (|W|, |V| at 2, 3; |W_o| at 19 with the outer network), from
    the state's weights: the loop calls it where it logs, not at every sample (the weights
    change only at a sample, so these are the norms after the last one, bit for bit)."""
    L = int(c[N_L])
    v, w = _network(s, S_V, N_IN, L, N_OUT)[:2]
    wn, vn = norms(v, w, N_IN, L, N_OUT)
    aux[2] = math.sqrt(wn)
    aux[3] = math.sqrt(vn)
    if c[N_OUTER] != 0.0:
        Lo = int(c[N_LO])
        v, w = _network(s, S_V + _block(N_IN, L, N_OUT), N_IN_O, Lo, N_OUT_O)[:2]
        aux[19] = math.sqrt(norms(v, w, N_IN_O, Lo, N_OUT_O)[0])


class NNFLCController(KernelController):
    """NN-FLC on the controller's nominal parameters (model-free: it uses only M, k_t and,
    optionally, M g; with ``model = "nominal"`` the FLC's whole model)."""

    step_kernel = staticmethod(nnflc_step)
    signals_kernel = staticmethod(nnflc_signals)
    signals: ClassVar[dict[str, str]] = {
        "phi_d": "rad", "theta_d": "rad", "W_norm": "1", "V_norm": "1",
        "nn_phi": "N m", "nn_theta": "N m", "nn_psi": "N m", "nn_z": "N",
        "phi_f": "rad", "theta_f": "rad", "dphi_f": "rad/s", "dtheta_f": "rad/s",
        "ddphi_f": "rad/s^2", "ddtheta_f": "rad/s^2", "psi_f": "rad", "dpsi_f": "rad/s", "ddpsi_f": "rad/s^2",
    }  # fmt: skip
    outer_signals: ClassVar[dict[str, str]] = {"nn_x": "m/s^2", "nn_y": "m/s^2", "W_outer_norm": "1"}

    def __init__(self, nominal: Params, gains: NNFLCGains | None = None, control_period: float = 1e-3):
        self.nominal = nominal
        self.gains = gains or NNFLCGains()
        self.control_period = control_period
        if self.gains.nn.outer:  # logged only when the outer network flies
            self.signals = {**type(self).signals, **self.outer_signals}

    def parameters(self) -> np.ndarray:
        nn = self.gains.nn
        c = np.zeros(NCP_NN)
        c[: flc.NCP_FLC] = flc_parameters(self.nominal, self.gains, self.control_period)
        c[N_L], c[N_GG], c[N_KAPPA] = nn.hidden, nn.G, nn.kappa
        c[N_KZ], c[N_ZB] = nn.K_z, nn.Z_B
        c[N_PLAIN] = 1.0 if nn.plain_laws else 0.0
        c[N_LEARN] = LEARNING[nn.learning]
        c[N_FF] = 1.0 if nn.hover_feedforward else 0.0
        c[N_CFF] = 1.0 if nn.climb_feedforward else 0.0
        c[N_MODEL] = 1.0 if nn.model == "nominal" else 0.0
        c[N_OUTER] = 1.0 if nn.outer else 0.0
        c[N_LO], c[N_GO], c[N_KAPPAO] = nn.hidden_outer, nn.G_outer, nn.kappa_outer
        c[N_OEVERY] = max(1, round(nn.outer_period / self.control_period))  # scenarios: check_timing
        f_att = nn.F if nn.F_attitude is None else nn.F_attitude
        c[N_FC : N_FC + N_OUT] = (f_att, f_att, f_att, nn.F)
        c[N_FCO : N_FCO + N_OUT_O] = (nn.F_outer, nn.F_outer)
        return c

    def init(self, params: Params) -> np.ndarray:
        """Explicit state: W(0) = 0, V(0) uniform in [-v_init, v_init] from the seed."""
        nn = self.gains.nn
        L = nn.hidden
        Lo = nn.hidden_outer if nn.outer else 0
        s = np.zeros(state_size(L, Lo))
        rng = np.random.default_rng(nn.seed)
        s[S_V : S_V + N_IN * L] = rng.uniform(-nn.v_init, nn.v_init, N_IN * L)
        if Lo:  # drawn after the inner network's, which stays what it was without the outer one
            i0 = S_V + _block(N_IN, L, N_OUT)
            s[i0 : i0 + N_IN_O * Lo] = rng.uniform(-nn.v_init, nn.v_init, N_IN_O * Lo)
        return s


class NNFLCSpec(ControllerSpec):
    """``[controller] kind = "nnflc"``: the thesis's NN-FLC (section 4.2), learning online."""

    controller = NNFLCController
    kind: Literal["nnflc"] = "nnflc"
    gains: NNFLCGains = Field(default_factory=NNFLCGains)

    def check_timing(self, control_period: float) -> None:
        nn = self.gains.nn
        n = nn.outer_period / control_period
        if nn.outer and (round(n) < 1 or abs(n - round(n)) > 1e-9 * n):
            raise ValueError(
                f"controller.gains.nn.outer_period: a whole number of control periods of "
                f"{control_period:g} s (got {nn.outer_period:g} s)"
            )
