"""A simple position-hold controller that exercises the engine (not a thesis controller).

Outer loop: PD on position to a desired acceleration, the thrust vector
F = M (a_d + g e3) + k_t v with M = m + m_L, and the exact tilt inversion of physics.md C3:
phi_d = asin((F_x s_psi - F_y c_psi)/|F|), theta_d = atan2(F_x c_psi + F_y s_psi, F_z),
saturated at ``tilt_max``. Inner loop: PD on Euler-angle errors with body-rate damping, scaled
by the nominal inertia, plus w x I w, k_r w and the static hook moment m_L g (R_H x e3).
Thrust u = F . (R e3). The controller has no memory: its explicit state is empty.
"""

from __future__ import annotations

import math
from typing import ClassVar, Literal

import numpy as np
from numba import njit
from pydantic import BaseModel, ConfigDict, Field

from slung.control.base import NOMINAL_FIELDS, ControllerSpec
from slung.control.kernel import KernelController
from slung.layout import Layout
from slung.params import Params
from slung.plant import layout as ix
from slung.plant.coupled import rotation_entries
from slung.trajectory.segments import (
    REF_AX,
    REF_AY,
    REF_AZ,
    REF_PSI,
    REF_VX,
    REF_VY,
    REF_VZ,
    REF_X,
    REF_Y,
    REF_Z,
)

__all__ = ["NCP_HOVER", "HoverController", "HoverGains", "HoverSpec", "hover_step"]

HOVER_PARAMS = Layout(
    "hover params",
    [
        *NOMINAL_FIELDS,
        ("tau_x0", 1, "N m"),  # static hook moment m_L g (R_H x e3), x and y
        ("tau_y0", 1, "N m"),
        ("kp_xy", 1, "1/s^2"),
        ("kd_xy", 1, "1/s"),
        ("kp_z", 1, "1/s^2"),
        ("kd_z", 1, "1/s"),
        ("kp_att", 1, "1/s^2"),
        ("kd_att", 1, "1/s"),
        ("kp_yaw", 1, "1/s^2"),
        ("kd_yaw", 1, "1/s"),
        ("tilt_max", 1, "rad"),
    ],
)
"""The hover controller's parameter array (nominal model + gains)."""
C_MT, C_G, C_IXX, C_IYY, C_IZZ, C_KT, C_KR = HOVER_PARAMS.at("M", "g", "Ixx", "Iyy", "Izz", "k_t", "k_r")
C_TAUX0, C_TAUY0 = HOVER_PARAMS.at("tau_x0", "tau_y0")
(C_KP_XY, C_KD_XY, C_KP_Z, C_KD_Z, C_KP_ATT, C_KD_ATT, C_KP_YAW, C_KD_YAW, C_TILT) = HOVER_PARAMS.at(
    "kp_xy", "kd_xy", "kp_z", "kd_z", "kp_att", "kd_att", "kp_yaw", "kd_yaw", "tilt_max"
)
NCP_HOVER = HOVER_PARAMS.size


class HoverGains(BaseModel):
    """Gains of the hover controller: natural frequencies^2 [1/s^2] and dampings [1/s]."""

    model_config = ConfigDict(frozen=True, extra="forbid", allow_inf_nan=False)

    kp_xy: float = Field(1.0, gt=0, description="horizontal position gain [1/s^2]")
    kd_xy: float = Field(2.0, gt=0, description="horizontal velocity gain [1/s]")
    kp_z: float = Field(2.25, gt=0, description="altitude gain [1/s^2]")
    kd_z: float = Field(3.0, gt=0, description="vertical velocity gain [1/s]")
    kp_att: float = Field(25.0, gt=0, description="roll/pitch gain [1/s^2]")
    kd_att: float = Field(10.0, gt=0, description="roll/pitch rate gain [1/s]")
    kp_yaw: float = Field(1.0, gt=0, description="yaw gain [1/s^2]")
    kd_yaw: float = Field(2.0, gt=0, description="yaw rate gain [1/s]")
    tilt_max: float = Field(math.radians(20.0), gt=0, lt=math.pi / 2, description="tilt limit [rad]")


@njit(cache=True, error_model="numpy")
def hover_step(
    c: np.ndarray, state: np.ndarray, t: float, x: np.ndarray, ref: np.ndarray, cmd: np.ndarray,
    aux: np.ndarray,
) -> None:  # fmt: skip
    """One sample: cmd = (u, tau_p, tau_q, tau_r); aux[0:2] = (phi_d, theta_d)."""
    mt = c[C_MT]
    ax = ref[REF_AX] + c[C_KD_XY] * (ref[REF_VX] - x[ix.VX]) + c[C_KP_XY] * (ref[REF_X] - x[ix.X])
    ay = ref[REF_AY] + c[C_KD_XY] * (ref[REF_VY] - x[ix.VY]) + c[C_KP_XY] * (ref[REF_Y] - x[ix.Y])
    az = ref[REF_AZ] + c[C_KD_Z] * (ref[REF_VZ] - x[ix.VZ]) + c[C_KP_Z] * (ref[REF_Z] - x[ix.Z])
    fx = mt * ax + c[C_KT] * x[ix.VX]
    fy = mt * ay + c[C_KT] * x[ix.VY]
    fz = mt * (az + c[C_G]) + c[C_KT] * x[ix.VZ]
    if fz < 0.1 * mt * c[C_G]:
        fz = 0.1 * mt * c[C_G]
    fn = math.sqrt(fx * fx + fy * fy + fz * fz)
    psi_d = ref[REF_PSI]
    cps = math.cos(psi_d)
    sps = math.sin(psi_d)
    tilt = c[C_TILT]
    phi_d = math.asin(max(-1.0, min(1.0, (fx * sps - fy * cps) / fn)))  # physics.md C3
    theta_d = math.atan2(fx * cps + fy * sps, fz)
    phi_d = max(-tilt, min(tilt, phi_d))
    theta_d = max(-tilt, min(tilt, theta_d))
    phi = x[ix.PHI]
    theta = x[ix.THETA]
    # thrust along the current body z axis: u = F . R e3
    _, _, r13, _, _, r23, _, _, r33 = rotation_entries(phi, theta, x[ix.PSI])
    u = fx * r13 + fy * r23 + fz * r33
    if u < 0.0:
        u = 0.0
    e_psi = psi_d - x[ix.PSI]
    e_psi = (e_psi + math.pi) % (2.0 * math.pi) - math.pi
    wp = x[ix.P]
    wq = x[ix.Q]
    wr = x[ix.R]
    Ixx = c[C_IXX]
    Iyy = c[C_IYY]
    Izz = c[C_IZZ]
    kr = c[C_KR]
    cmd[0] = u
    cmd[1] = Ixx * (c[C_KP_ATT] * (phi_d - phi) - c[C_KD_ATT] * wp) + (Izz - Iyy) * wq * wr
    cmd[1] += kr * wp + c[C_TAUX0]
    cmd[2] = Iyy * (c[C_KP_ATT] * (theta_d - theta) - c[C_KD_ATT] * wq) + (Ixx - Izz) * wp * wr
    cmd[2] += kr * wq + c[C_TAUY0]
    cmd[3] = Izz * (c[C_KP_YAW] * e_psi - c[C_KD_YAW] * wr) + (Iyy - Ixx) * wp * wq + kr * wr
    aux[0] = phi_d
    aux[1] = theta_d


class HoverController(KernelController):
    """Position hold on the controller's nominal parameters (its own copy)."""

    step_kernel = staticmethod(hover_step)
    signals: ClassVar[dict[str, str]] = {"phi_d": "rad", "theta_d": "rad"}

    def __init__(
        self, nominal: Params, gains: HoverGains | None = None, control_period: float = 1e-3
    ) -> None:
        self.nominal = nominal  # (the hover law has no filter: the control period does not enter)
        self.gains = gains or HoverGains()

    def parameters(self) -> np.ndarray:
        """The flat gain/parameter array the kernel reads."""
        n, g = self.nominal, self.gains
        m_L = n.m_L if n.load_attached else 0.0
        c = np.zeros(NCP_HOVER)
        c[C_MT] = n.total_mass
        c[C_G] = n.g
        c[C_IXX], c[C_IYY], c[C_IZZ] = n.Ixx, n.Iyy, n.Izz
        c[C_KT], c[C_KR] = n.k_t, n.k_r
        c[C_TAUX0] = m_L * n.g * n.hook_offset[1]
        c[C_TAUY0] = -m_L * n.g * n.hook_offset[0]
        c[C_KP_XY], c[C_KD_XY] = g.kp_xy, g.kd_xy
        c[C_KP_Z], c[C_KD_Z] = g.kp_z, g.kd_z
        c[C_KP_ATT], c[C_KD_ATT] = g.kp_att, g.kd_att
        c[C_KP_YAW], c[C_KD_YAW] = g.kp_yaw, g.kd_yaw
        c[C_TILT] = g.tilt_max
        return c

    def init(self, params: Params) -> np.ndarray:
        """Initial explicit state (empty: the controller has no memory)."""
        return np.zeros(0)


class HoverSpec(ControllerSpec):
    """``[controller] kind = "hover"``: the simple position hold that exercises the engine."""

    controller = HoverController
    kind: Literal["hover"] = "hover"
    gains: HoverGains = Field(default_factory=HoverGains)
