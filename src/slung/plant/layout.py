"""Index layout of the flat float64 arrays shared by the numba kernels.

Nothing outside the kernel layer should index arrays by number: use the names.
"""

from __future__ import annotations

STATE_NAMES = (
    "x", "y", "z", "phi", "theta", "psi", "phiL", "thetaL",
    "vx", "vy", "vz", "p", "q", "r", "dphiL", "dthetaL",
)  # fmt: skip
"""The 16 plant states: CG position [m], ZYX Euler angles [rad], inertial load angles [rad],
inertial velocity [m/s], body rates [rad/s], load-angle rates [rad/s]."""

INPUT_NAMES = ("u", "tau_p", "tau_q", "tau_r")
"""Plant inputs: total thrust [N] along +z_B, body torques [N m]."""

NX = 16
NU = 4

# state indices
X, Y, Z, PHI, THETA, PSI, PHIL, THETAL = range(8)
VX, VY, VZ, P, Q, R, DPHIL, DTHETAL = range(8, 16)

# plant parameter array
P_M, P_IXX, P_IYY, P_IZZ, P_IR, P_KT, P_KR, P_G = range(8)
P_ML, P_L, P_RHO, P_SL, P_HX, P_HY, P_HZ, P_DRAG, P_LOAD = range(8, 17)
P_ARM, P_B, P_D, P_TMAX = range(17, 21)
P_GAMMA = 21  # 4x4 row-major: thrusts T1..T4 -> (u, tau_p, tau_q, tau_r)
P_GINV = 37  # 4x4 row-major: (u, tau_p, tau_q, tau_r) -> thrusts T1..T4
P_SPIN = 53  # 4 spin senses s_i (+1: rotor spins about +z_B)
P_TLO = 57  # 4 lower thrust limits [N]: 0, or -thrust_reverse_max for a reversible rotor
P_DISTURBED = 61  # 1.0 when the disturbance below is on (0: not a flop is spent on it)
P_DIST = 62  # 12 entries, the disturbance (offsets D_*)
NP = 74

# disturbance (a product extension, physics.md), at p[P_DIST + D_*]: air velocity at the
# vehicle and at the load [m/s, world frame], external force on the vehicle [N, world frame],
# external torque on it [N m, body frame]. It lives in the plant array, so the derivative's
# signature (and cost) stays that of the undisturbed plant; a run writes it there.
D_WV, D_WL, D_F, D_TAU = 0, 3, 6, 9
ND = 12
