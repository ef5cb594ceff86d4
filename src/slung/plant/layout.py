"""Index layout of the plant's flat float64 arrays (state, inputs, parameters, disturbance),
declared once with :class:`slung.layout.Layout`; the constants below are generated from it.

Nothing outside the kernel layer should index arrays by number: use the names.
"""

from __future__ import annotations

from slung.layout import Layout

STATE = Layout("plant state", [
    ("x", 1, "m"), ("y", 1, "m"), ("z", 1, "m"),
    ("phi", 1, "rad"), ("theta", 1, "rad"), ("psi", 1, "rad"),
    ("phiL", 1, "rad"), ("thetaL", 1, "rad"),
    ("vx", 1, "m/s"), ("vy", 1, "m/s"), ("vz", 1, "m/s"),
    ("p", 1, "rad/s"), ("q", 1, "rad/s"), ("r", 1, "rad/s"),
    ("dphiL", 1, "rad/s"), ("dthetaL", 1, "rad/s"),
])  # fmt: skip
"""The 16 plant states: CG position [m], ZYX Euler angles [rad], inertial load angles [rad],
inertial velocity [m/s], body rates [rad/s], load-angle rates [rad/s]."""
STATE_NAMES = STATE.names

INPUT = Layout("plant input", [("u", 1, "N"), ("tau_p", 1, "N m"), ("tau_q", 1, "N m"), ("tau_r", 1, "N m")])
"""Plant inputs: total thrust [N] along +z_B, body torques [N m]."""
INPUT_NAMES = INPUT.names

NX = STATE.size
NU = INPUT.size

# state indices
X, Y, Z, PHI, THETA, PSI, PHIL, THETAL = STATE.at("x", "y", "z", "phi", "theta", "psi", "phiL", "thetaL")
VX, VY, VZ, P, Q, R, DPHIL, DTHETAL = STATE.at("vx", "vy", "vz", "p", "q", "r", "dphiL", "dthetaL")

# disturbance (a product extension, physics.md), at p[P_DIST + D_*]: air velocity at the
# vehicle and at the load [m/s, world frame], external force on the vehicle [N, world frame],
# external torque on it [N m, body frame]. It lives in the plant array, so the derivative's
# signature (and cost) stays that of the undisturbed plant; a run writes it there.
DISTURBANCE = Layout("disturbance", [("w_V", 3, "m/s"), ("w_L", 3, "m/s"), ("F", 3, "N"), ("tau", 3, "N m")])
D_WV, D_WL, D_F, D_TAU = DISTURBANCE.at("w_V", "w_L", "F", "tau")
ND = DISTURBANCE.size

PARAMS = Layout("plant params", [
    ("m", 1, "kg"), ("Ixx", 1, "kg m^2"), ("Iyy", 1, "kg m^2"), ("Izz", 1, "kg m^2"),
    ("I_r", 1, "kg m^2"), ("k_t", 1, "N s/m"), ("k_r", 1, "N m s/rad"), ("g", 1, "m/s^2"),
    ("m_L", 1, "kg"), ("L", 1, "m"), ("rho", 1, "kg/m^3"), ("S_L", 1, "m^2"),
    ("hook_x", 1, "m"), ("hook_y", 1, "m"), ("hook_z", 1, "m"), ("load_drag", 1, "-"),
    ("load_attached", 1, "-"),  # 1.0 while the cable carries the load (coupled model); 0 slack or none
    ("cable_model", 1, "-"),  # plant.cable: 0 rod (legacy, may push), 1 inextensible, 2 elastic
    ("l", 1, "m"), ("b", 1, "N s^2/rad^2"), ("d", 1, "m"), ("thrust_max", 1, "N"),
    ("Gamma", 16, "-"),  # 4x4 row-major: thrusts T1..T4 -> (u, tau_p, tau_q, tau_r)
    ("Gamma_inv", 16, "-"),  # 4x4 row-major: (u, tau_p, tau_q, tau_r) -> thrusts T1..T4
    ("spin", 4, "-"),  # spin senses s_i (+1: rotor spins about +z_B)
    ("thrust_min", 4, "N"),  # lower thrust limits: 0, or -thrust_reverse_max for a reversible rotor
    ("disturbed", 1, "-"),  # 1.0 when the disturbance is on (0: not a flop is spent on it)
    ("disturbance", ND, "-"),  # the disturbance (offsets D_*, units in DISTURBANCE)
])  # fmt: skip
"""The plant parameter array (``slung.plant.params_array``)."""

P_M, P_IXX, P_IYY, P_IZZ, P_IR, P_KT, P_KR, P_G = PARAMS.at(
    "m", "Ixx", "Iyy", "Izz", "I_r", "k_t", "k_r", "g"
)
P_ML, P_L, P_RHO, P_SL = PARAMS.at("m_L", "L", "rho", "S_L")
P_HX, P_HY, P_HZ, P_DRAG, P_LOAD = PARAMS.at("hook_x", "hook_y", "hook_z", "load_drag", "load_attached")
P_CABLE = PARAMS.at("cable_model")
P_ARM, P_B, P_D, P_TMAX = PARAMS.at("l", "b", "d", "thrust_max")
P_GAMMA, P_GINV, P_SPIN, P_TLO = PARAMS.at("Gamma", "Gamma_inv", "spin", "thrust_min")
P_DISTURBED, P_DIST = PARAMS.at("disturbed", "disturbance")
NP = PARAMS.size
