"""The coupled quadrotor + slung-load plant (physics.md section B)."""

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
    "STATE_NAMES",
    "INPUT_NAMES",
    "dynamics",
    "energy",
    "hover_input",
    "load_force",
    "load_position",
    "load_velocity",
    "params_array",
    "rotation",
    "cable_direction",
    "to_hook_angles",
    "from_hook_angles",
    "SPIN",
    "mix",
    "mixer_matrix",
    "unmix",
    "rotor_positions",
    "rotor_speeds",
    "rotor_momentum",
]
