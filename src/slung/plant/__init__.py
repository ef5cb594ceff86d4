"""The coupled quadrotor + slung-load plant (physics.md section B).

Contract: ``dynamics(t, x, u, params, wind=None, force=None)`` (Python) and the kernel
``coupled.deriv_h(x, u, h_rot, p, out)`` over flat arrays (``layout.py``: state, inputs, the
plant array with its disturbance slots); the mixer and thrust limits (``rotors.py``); load
kinematics and hook-frame angles (``load.py``). Imports only ``slung.params``."""

from slung.plant.layout import INPUT_NAMES, STATE_NAMES
from slung.plant.load import cable_direction, from_hook_angles, to_hook_angles
from slung.plant.model import (
    dynamics,
    energy,
    hover_input,
    load_force,
    load_position,
    load_velocity,
    params_array,
    rotation,
    with_disturbance,
)
from slung.plant.rotors import (
    SPIN,
    mix,
    mixer_matrix,
    rotor_momentum,
    rotor_positions,
    rotor_speeds,
    unmix,
)

__all__ = [
    "INPUT_NAMES",
    "SPIN",
    "STATE_NAMES",
    "cable_direction",
    "dynamics",
    "energy",
    "from_hook_angles",
    "hover_input",
    "load_force",
    "load_position",
    "load_velocity",
    "mix",
    "mixer_matrix",
    "params_array",
    "rotation",
    "rotor_momentum",
    "rotor_positions",
    "rotor_speeds",
    "to_hook_angles",
    "unmix",
    "with_disturbance",
]
