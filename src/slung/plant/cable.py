"""The hybrid cable: a one-sided constraint that pulls and never pushes (docs/physics.md, "The
hybrid cable"). A product departure: the thesis's cable is a rigid rod (eqs 3.24-3.32, whose
tension may come out negative); while taut this module keeps that model (physics.md B.3).

While the cable is **taut** and the load in the air, the plant is the coupled model of
``plant.coupled`` (physics.md B.3), unchanged. Otherwise the vehicle and the load are **free
bodies** in maximal coordinates: the vehicle's 16-entry state (its load entries then hold the
direction of the load from the hook) and the load's position and velocity, joined by the
cable force T n at the hook (n: unit vector from hook to load; -T n on the load) with

* slack (|d| < L): T = 0;
* taut with the load on the ground (``TETHER``): T from the constraint d . d_dd + |d_dot|^2 = 0,
  linear in T:  T (1/m_eff - n . b_L) = n . a_L0 - n . h_dd0 + |d_dot|^2 / |d|, where
  1/m_eff = 1/m + c^T I^-1 c (c = R_H x n_B) is the vehicle's inverse mass at the hook along n,
  h_dd0 the hook's acceleration without the cable and a_L = a_L0 + T b_L the load's;
* an elastic cable (``model = elastic``): T = max(0, k (|d| - L) + c d_dot . n) for |d| > L.

A snap (slack -> taut) is an impulse J = (1 + e) mu v_rel along n, 1/mu = 1/m_L + 1/m_eff,
v_rel = (v_L - h_dot) . n: the pair's linear momentum and its angular momentum about their
centre of mass are unchanged, and with e = 0 the energy 1/2 mu v_rel^2 is lost.

The load on the ground (z_L = 0) rests under a normal force N = m_L g - D_z + T n_z >= 0 and
Coulomb friction mu N (stuck while the horizontal force is within it, else sliding against
its velocity); it lifts off when N would become negative.

The event logic (locating the events inside the step) is ``simulation.hybrid``; this module
holds the physics: layouts, the free bodies' derivative, the impulse, the conversions between
the coupled state and the free bodies.
"""

from __future__ import annotations

import math
from typing import Literal

import numpy as np
from numba import njit
from pydantic import BaseModel, ConfigDict, Field, model_validator

from slung.layout import Layout
from slung.plant import layout as ix
from slung.plant.coupled import deriv_h, load_drag, load_kinematics, rotation_entries

__all__ = [
    "CABLE_PARAMS",
    "CABLE_STATE",
    "ELASTIC",
    "INEXTENSIBLE",
    "NCP",
    "NCS",
    "NZ",
    "RELEASED",
    "ROD",
    "SLACK",
    "TAUT",
    "TETHER",
    "CableSpec",
    "cable_arrays",
    "cable_geometry",
    "cable_log",
    "cable_to",
    "carries",
    "direction_angles",
    "free_deriv",
    "hook_acceleration_along",
    "hook_kinematics",
    "inverse_mass_at_hook",
    "new_cable_state",
    "pull_at_hook",
    "snap",
    "to_coupled",
    "to_free",
]

ROD, INEXTENSIBLE, ELASTIC = 0, 1, 2
"""Cable models (``p[P_CABLE]``): the legacy bilateral rod (today's coupled model everywhere,
it may push; a run ends at the load's first touch), the one-sided inextensible cable, the
tension-only spring-damper."""
MODELS = {"rod": ROD, "inextensible": INEXTENSIBLE, "elastic": ELASTIC}

TAUT, SLACK, TETHER, RELEASED = 0, 1, 2, 3
"""Cable states: taut with the load in the air (the coupled model), slack (free bodies), taut
with the load on the ground (the vehicle tethered), released (the hook let go: the bodies no
longer joined). An elastic cable is always flown as free bodies; its state is reported as taut
(T > 0), slack, or taut on the ground."""

CABLE_PARAMS = Layout("cable params", [
    ("model", 1, "-"), ("e", 1, "-"), ("k", 1, "N/m"), ("c", 1, "N s/m"), ("mu", 1, "-"),
    ("M_taut", 1, "kg"), ("M_free", 1, "kg"),  # the controller's mass with the load carried / not
    ("feed", 1, "-"),  # 1: write the controller's mass (a built-in's c[0]) as the cable changes state
    ("release", 1, "s"),  # the hook lets the cable go at this time (inf: never): a set-down's climb away
])  # fmt: skip
"""The cable's parameters (from ``[cable]``) and the controller feed-forward it drives."""
C_MODEL, C_E, C_K, C_C, C_MU, C_MTAUT, C_MFREE, C_FEED, C_RELEASE = CABLE_PARAMS.at(*CABLE_PARAMS.field_names)
NCP = CABLE_PARAMS.size

CABLE_STATE = Layout("cable state", [
    ("mode", 1, "-"), ("grounded", 1, "-"),  # TAUT / SLACK / TETHER; 1 while the load is on the ground
    ("rL", 3, "m"), ("vL", 3, "m/s"),  # the load (the free bodies' copy; in TAUT, as of the last log)
    ("T", 1, "N"),  # tension at the end of the last step
    ("snaps", 1, "-"), ("J_max", 1, "N s"), ("T_max", 1, "N"), ("T_min", 1, "N"),
    ("slack_steps", 1, "steps"), ("push_steps", 1, "steps"),  # push: the rod needed T < 0
    ("lift_time", 1, "s"), ("lift_T_max", 1, "N"),  # first lift-off; peak tension within 2 s of it
    ("touch_time", 1, "s"), ("touch_vz", 1, "m/s"), ("touch_x", 1, "m"), ("touch_y", 1, "m"),
    ("snap_t", 1, "s"), ("snap_J", 1, "N s"), ("snap_vrel", 1, "m/s"), ("snap_meff", 1, "kg"),
    ("events", 1, "-"),
])  # fmt: skip
"""What the hybrid cable remembers and counts (``-1`` times: never)."""
(CS_MODE, CS_GROUND, CS_RL, CS_VL, CS_T, CS_SNAPS, CS_JMAX, CS_TMAX, CS_TMIN, CS_SLACK, CS_PUSH) = (
    CABLE_STATE.at("mode", "grounded", "rL", "vL", "T", "snaps", "J_max", "T_max", "T_min", "slack_steps",
                   "push_steps")
)  # fmt: skip
CS_LIFT, CS_LIFT_TMAX, CS_TOUCH_T, CS_TOUCH_VZ, CS_TOUCH_X, CS_TOUCH_Y = CABLE_STATE.at(
    "lift_time", "lift_T_max", "touch_time", "touch_vz", "touch_x", "touch_y"
)
CS_SNAP_T, CS_SNAP_J, CS_SNAP_VREL, CS_SNAP_MEFF, CS_EVENTS = CABLE_STATE.at(
    "snap_t", "snap_J", "snap_vrel", "snap_meff", "events"
)
NCS = CABLE_STATE.size

FREE_STATE = Layout("free bodies", [("x", ix.NX, "-"), ("rL", 3, "m"), ("vL", 3, "m/s")])
"""The free bodies' state: the vehicle's 16 entries, then the load's position and velocity."""
Z_RL, Z_VL = FREE_STATE.at("rL", "vL")
NZ = FREE_STATE.size
STUCK_SPEED = 1e-9
"""A load on the ground slower than this [m/s] is stuck (static friction)."""


class CableSpec(BaseModel):
    """The ``[cable]`` table: how the cable behaves (docs/physics.md, the hybrid cable)."""

    model_config = ConfigDict(frozen=True, extra="forbid", allow_inf_nan=False)
    model: Literal["inextensible", "elastic", "rod"] = Field(
        "inextensible",
        description=(
            "inextensible: pulls, never pushes, goes slack, snaps taut; elastic: a tension-only "
            "spring-damper; rod: the legacy rigid rod (it may push; a run ends at the load's touch)"
        ),
    )
    restitution: float = Field(0.0, ge=0.0, le=1.0, description="snap restitution e [-] (0: inelastic)")
    stiffness: float | None = Field(None, gt=0.0, description="elastic: stiffness k [N/m]")
    EA: float | None = Field(None, gt=0.0, description="elastic: axial rigidity [N]; k = EA / L")
    damping: float = Field(0.0, ge=0.0, description="elastic: damping c [N s/m] (while stretched)")
    friction: float = Field(0.5, ge=0.0, description="Coulomb friction of the load on the ground [-]")

    @model_validator(mode="after")
    def _check(self) -> CableSpec:
        if self.model == "elastic" and (self.stiffness is None) == (self.EA is None):
            raise ValueError("cable: an elastic cable needs exactly one of stiffness [N/m] or EA [N]")
        if self.model != "elastic" and (self.stiffness is not None or self.EA is not None):
            raise ValueError(f"cable: stiffness and EA are for model = 'elastic', not '{self.model}'")
        return self

    def spring(self, L: float) -> float:
        """The stiffness k [N/m] for a cable of length L [m] (0 unless elastic)."""
        if self.model != "elastic":
            return 0.0
        return float(self.stiffness) if self.stiffness is not None else float(self.EA) / L


def cable_arrays(
    spec: CableSpec, L: float, M_taut: float, M_free: float, feed: bool, release: float = math.inf
) -> np.ndarray:  # fmt: skip
    """The cable's parameter array (``CABLE_PARAMS``) for a cable of length L [m]; the controller's
    masses [kg] with the load carried and without (``feed``: a built-in's, written into its c[0]);
    the time the hook lets go [s]."""
    cp = np.zeros(NCP)
    cp[C_MODEL] = MODELS[spec.model]
    cp[C_E] = spec.restitution
    cp[C_K] = spec.spring(L)
    cp[C_C] = spec.damping
    cp[C_MU] = spec.friction
    cp[C_MTAUT] = M_taut
    cp[C_MFREE] = M_free
    cp[C_FEED] = 1.0 if feed else 0.0
    cp[C_RELEASE] = release
    return cp


def new_cable_state() -> np.ndarray:
    """A cable state: taut, load in the air, nothing counted yet."""
    cs = np.zeros(NCS)
    for i in (CS_LIFT, CS_TOUCH_T, CS_SNAP_T):
        cs[i] = -1.0
    cs[CS_TMIN] = np.inf
    return cs


@njit(cache=True, error_model="numpy")
def carries(p: np.ndarray, cp: np.ndarray, cs: np.ndarray) -> bool:
    """Whether the cable carries the load now: the coupled model (taut, in the air), the legacy
    rod, or an elastic cable stretched with the load off the ground. The controllers' load inputs
    and the delayed feedback follow it."""
    if p[ix.P_LOAD] != 0.0 or p[ix.P_CABLE] == 0.0:
        return True
    return cp[C_MODEL] == ELASTIC and cs[CS_T] > 0.0 and cs[CS_GROUND] == 0.0


@njit(cache=True, error_model="numpy")
def hook_kinematics(z: np.ndarray, p: np.ndarray) -> tuple[float, ...]:
    """Hook position and velocity [m, m/s] (world) of the vehicle in state z (its first 16
    entries): h = xi + R R_H, h_dot = v + R (w x R_H); then R's nine entries."""
    r11, r12, r13, r21, r22, r23, r31, r32, r33 = rotation_entries(z[ix.PHI], z[ix.THETA], z[ix.PSI])
    hx, hy, hz = p[ix.P_HX], p[ix.P_HY], p[ix.P_HZ]
    wp, wq, wr = z[ix.P], z[ix.Q], z[ix.R]
    c0 = wq * hz - wr * hy
    c1 = wr * hx - wp * hz
    c2 = wp * hy - wq * hx
    return (
        z[ix.X] + r11 * hx + r12 * hy + r13 * hz, z[ix.Y] + r21 * hx + r22 * hy + r23 * hz,
        z[ix.Z] + r31 * hx + r32 * hy + r33 * hz,
        z[ix.VX] + r11 * c0 + r12 * c1 + r13 * c2, z[ix.VY] + r21 * c0 + r22 * c1 + r23 * c2,
        z[ix.VZ] + r31 * c0 + r32 * c1 + r33 * c2,
        r11, r12, r13, r21, r22, r23, r31, r32, r33,
    )  # fmt: skip


@njit(cache=True, error_model="numpy")
def cable_to(
    z: np.ndarray, p: np.ndarray, rx: float, ry: float, rz: float, vx: float, vy: float, vz: float
) -> tuple[float, ...]:  # fmt: skip
    """The cable from the hook of the vehicle in state z (its first 16 entries) to a load at r
    [m] moving at v [m/s]: (|d| [m], n (3), d_dot [m/s] (3), n_B = R^T n (3), c = R_H x n_B [m]
    (3)), d = r - h, n = d / |d|."""
    hpx, hpy, hpz, hvx, hvy, hvz, r11, r12, r13, r21, r22, r23, r31, r32, r33 = hook_kinematics(z, p)
    dx = rx - hpx
    dy = ry - hpy
    dz = rz - hpz
    dist = math.sqrt(dx * dx + dy * dy + dz * dz)
    n0, n1, n2 = dx / dist, dy / dist, dz / dist
    nb0 = r11 * n0 + r21 * n1 + r31 * n2
    nb1 = r12 * n0 + r22 * n1 + r32 * n2
    nb2 = r13 * n0 + r23 * n1 + r33 * n2
    hx, hy, hz = p[ix.P_HX], p[ix.P_HY], p[ix.P_HZ]
    return (
        dist, n0, n1, n2, vx - hvx, vy - hvy, vz - hvz, nb0, nb1, nb2,
        hy * nb2 - hz * nb1, hz * nb0 - hx * nb2, hx * nb1 - hy * nb0,
    )  # fmt: skip


@njit(cache=True, error_model="numpy")
def cable_geometry(z: np.ndarray, p: np.ndarray) -> tuple[float, ...]:
    """:func:`cable_to` the load of free-body state z (``FREE_STATE``)."""
    return cable_to(z, p, z[Z_RL], z[Z_RL + 1], z[Z_RL + 2], z[Z_VL], z[Z_VL + 1], z[Z_VL + 2])


@njit(cache=True, error_model="numpy")
def inverse_mass_at_hook(p: np.ndarray, c0: float, c1: float, c2: float) -> float:
    """1/m_eff = 1/m + c^T I^-1 c [1/kg]: the vehicle's inverse mass at its hook along n
    (c = R_H x n_B)."""
    return 1.0 / p[ix.P_M] + c0 * c0 / p[ix.P_IXX] + c1 * c1 / p[ix.P_IYY] + c2 * c2 / p[ix.P_IZZ]


@njit(cache=True, error_model="numpy")
def hook_acceleration_along(
    z: np.ndarray, dz: np.ndarray, p: np.ndarray, n0: float, n1: float, n2: float, nb0: float, nb1: float,
    nb2: float, c0: float, c1: float, c2: float,
) -> float:  # fmt: skip
    """n . h_dd [m/s^2] for the vehicle in state z with derivative dz (its cable's pull not yet
    in it): n . v_dot + c . w_dot + n_B . (w x (w x R_H))."""
    hx, hy, hz = p[ix.P_HX], p[ix.P_HY], p[ix.P_HZ]
    wp, wq, wr = z[ix.P], z[ix.Q], z[ix.R]
    e0, e1, e2 = wq * hz - wr * hy, wr * hx - wp * hz, wp * hy - wq * hx
    f0, f1, f2 = wq * e2 - wr * e1, wr * e0 - wp * e2, wp * e1 - wq * e0
    out = n0 * dz[ix.VX] + n1 * dz[ix.VY] + n2 * dz[ix.VZ] + c0 * dz[ix.P] + c1 * dz[ix.Q] + c2 * dz[ix.R]
    return out + nb0 * f0 + nb1 * f1 + nb2 * f2


@njit(cache=True, error_model="numpy")
def pull_at_hook(
    a: np.ndarray, p: np.ndarray, k: float, n0: float, n1: float, n2: float, c0: float, c1: float, c2: float
) -> None:  # fmt: skip
    """Add what k along n at the hook does to the vehicle's velocity and body rates in a (a force
    k [N] to their derivatives, an impulse k [N s] to themselves): k n / m and k I^-1 c, c = R_H x n_B."""
    m = p[ix.P_M]
    a[ix.VX] += k * n0 / m
    a[ix.VY] += k * n1 / m
    a[ix.VZ] += k * n2 / m
    a[ix.P] += k * c0 / p[ix.P_IXX]
    a[ix.Q] += k * c1 / p[ix.P_IYY]
    a[ix.R] += k * c2 / p[ix.P_IZZ]


@njit(cache=True, error_model="numpy")
def free_deriv(
    z: np.ndarray, u: np.ndarray, h_rot: float, p: np.ndarray, cp: np.ndarray, mode: int, grounded: bool,
    out: np.ndarray,
) -> float:  # fmt: skip
    """Derivative of the free bodies (``FREE_STATE``, 22 entries) into ``out``; returns the cable
    tension T [N]. The vehicle's part is the coupled model's with the load detached (p[P_LOAD]
    must be 0), plus T n at the hook; the load's is gravity, its drag (on the air at the load),
    the ground's normal force and friction when ``grounded``, and -T n (module docstring)."""
    deriv_h(z, u, h_rot, p, out)  # the vehicle alone (its load entries: 0)
    m_L = p[ix.P_ML]
    g = p[ix.P_G]
    dist, n0, n1, n2, ddx, ddy, ddz, nb0, nb1, nb2, c0, c1, c2 = cable_geometry(z, p)
    # the load without the cable: a_L = a0 + T b
    Dx, Dy, Dz = 0.0, 0.0, 0.0
    if p[ix.P_DRAG] != 0.0:
        Dx, Dy, Dz = load_drag(p, z[Z_VL], z[Z_VL + 1], z[Z_VL + 2])
    a0x, a0y, a0z = Dx / m_L, Dy / m_L, Dz / m_L - g
    bx, by, bz = -n0 / m_L, -n1 / m_L, -n2 / m_L
    if grounded:  # on the ground: no vertical motion; friction against the sliding velocity
        a0z = 0.0
        bz = 0.0
        vh = math.sqrt(z[Z_VL] ** 2 + z[Z_VL + 1] ** 2)
        if vh > STUCK_SPEED:
            mu = cp[C_MU]
            ux, uy = z[Z_VL] / vh, z[Z_VL + 1] / vh
            normal0 = m_L * g - Dz  # N = normal0 + T n_z
            a0x -= mu * normal0 * ux / m_L
            a0y -= mu * normal0 * uy / m_L
            bx -= mu * n2 * ux / m_L
            by -= mu * n2 * uy / m_L
        else:  # stuck (static friction; hybrid checks the cone)
            a0x, a0y, bx, by = 0.0, 0.0, 0.0, 0.0
    T = 0.0
    if mode == RELEASED:
        pass
    elif cp[C_MODEL] == ELASTIC:
        if dist > p[ix.P_L]:
            T = max(0.0, cp[C_K] * (dist - p[ix.P_L]) + cp[C_C] * (n0 * ddx + n1 * ddy + n2 * ddz))
    elif mode == TETHER:
        nh = hook_acceleration_along(z, out, p, n0, n1, n2, nb0, nb1, nb2, c0, c1, c2)
        inv_meff = inverse_mass_at_hook(p, c0, c1, c2)
        rhs = n0 * a0x + n1 * a0y + n2 * a0z - nh + (ddx * ddx + ddy * ddy + ddz * ddz) / dist
        T = rhs / (inv_meff - (n0 * bx + n1 * by + n2 * bz))
    if T != 0.0:
        pull_at_hook(out, p, T, n0, n1, n2, c0, c1, c2)
    for i in range(3):
        out[Z_RL + i] = z[Z_VL + i]
    out[Z_VL] = a0x + T * bx
    out[Z_VL + 1] = a0y + T * by
    out[Z_VL + 2] = a0z + T * bz
    if grounded:
        out[Z_RL + 2] = 0.0
    return T


@njit(cache=True, error_model="numpy")
def snap(z: np.ndarray, p: np.ndarray, e: float, load_held: bool) -> tuple[float, float, float]:
    """The snap impulse at a taut-going state z (free bodies, |d| = L): J = (1 + e) mu v_rel
    along n, applied in place (+J n at the hook, -J n on the load). Returns (J [N s], v_rel
    [m/s], m_eff [kg]); nothing when the bodies approach (v_rel <= 0). ``load_held``: the load
    does not move (held by the ground): J = (1 + e) m_eff v_rel on the vehicle alone."""
    m_L = p[ix.P_ML]
    _, n0, n1, n2, ddx, ddy, ddz, _, _, _, c0, c1, c2 = cable_geometry(z, p)
    v_rel = n0 * ddx + n1 * ddy + n2 * ddz
    inv_meff = inverse_mass_at_hook(p, c0, c1, c2)
    if v_rel <= 0.0:
        return 0.0, v_rel, 1.0 / inv_meff
    J = (1.0 + e) * v_rel / ((0.0 if load_held else 1.0 / m_L) + inv_meff)
    pull_at_hook(z, p, J, n0, n1, n2, c0, c1, c2)
    if not load_held:
        z[Z_VL] -= J * n0 / m_L
        z[Z_VL + 1] -= J * n1 / m_L
        z[Z_VL + 2] -= J * n2 / m_L
    return J, v_rel, 1.0 / inv_meff


@njit(cache=True, error_model="numpy")
def to_free(x: np.ndarray, p: np.ndarray, z: np.ndarray) -> None:
    """The free bodies' state z from a coupled state x (the load where the cable puts it)."""
    for i in range(ix.NX):
        z[i] = x[i]
    load_kinematics(x, p, z[Z_RL : Z_RL + 6])


@njit(cache=True, error_model="numpy")
def direction_angles(z: np.ndarray, p: np.ndarray) -> float:
    """Write into z's load entries the inertial angles (and rates) of the direction from the hook
    to the load (the coupled model's load angles when |d| = L); returns |d| [m]."""
    dist, n0, n1, n2, ddx, ddy, ddz = cable_geometry(z, p)[:7]
    radial = n0 * ddx + n1 * ddy + n2 * ddz
    # n_dot = (d_dot - n (n . d_dot)) / |d|
    e0 = (ddx - n0 * radial) / dist
    e1 = (ddy - n1 * radial) / dist
    e2 = (ddz - n2 * radial) / dist
    b = math.asin(max(-1.0, min(1.0, n1)))
    a = math.atan2(n0, -n2)
    ca, sa, cb, sb = math.cos(a), math.sin(a), math.cos(b), math.sin(b)
    z[ix.PHIL] = a
    z[ix.THETAL] = b
    z[ix.DPHIL] = (ca * cb * e0 + sa * cb * e2) / (cb * cb)  # n_dot = N alpha_dot, N^T N = diag(c_b^2, 1)
    z[ix.DTHETAL] = -sa * sb * e0 + cb * e1 + ca * sb * e2
    return dist


@njit(cache=True, error_model="numpy")
def cable_log(
    cs: np.ndarray, x: np.ndarray, p: np.ndarray, F: np.ndarray, kin: np.ndarray, out: np.ndarray
) -> None:
    """What is logged of the cable into out: tension [N], state (TAUT, SLACK, TETHER), the load's
    position [m]. While the coupled model carries the load, T = F . n from the load force on
    the vehicle F [N] it computed; otherwise from the free bodies' record cs, and F is set to
    T n. kin: scratch of 6. Zeros without a load."""
    a, b = x[ix.PHIL], x[ix.THETAL]
    n0, n1, n2 = math.sin(a) * math.cos(b), math.sin(b), -math.cos(a) * math.cos(b)
    if p[ix.P_LOAD] != 0.0:
        load_kinematics(x, p, kin)
        out[0] = F[0] * n0 + F[1] * n1 + F[2] * n2
        out[1] = float(TAUT)
        for i in range(3):
            out[2 + i] = kin[i]
        return
    if p[ix.P_CABLE] == 0.0:
        for i in range(5):
            out[i] = 0.0
        return
    T = cs[CS_T]
    out[0] = T
    grounded = cs[CS_GROUND] != 0.0
    if int(cs[CS_MODE]) == RELEASED:
        out[1] = float(RELEASED)
    else:
        out[1] = float(TETHER if (T > 0.0 and grounded) else (TAUT if T > 0.0 else SLACK))
    for i in range(3):
        out[2 + i] = cs[CS_RL + i]
    F[0], F[1], F[2] = T * n0, T * n1, T * n2


@njit(cache=True, error_model="numpy")
def to_coupled(z: np.ndarray, p: np.ndarray, x: np.ndarray) -> None:
    """The coupled state x from free bodies with the cable taut (|d| = L): the load angles from
    the direction, their rates from the relative velocity across the cable (the radial part,
    zero after a snap, is dropped)."""
    direction_angles(z, p)
    for i in range(ix.NX):
        x[i] = z[i]
