"""What the two fault-tolerant controllers share: the nominal FLC until the failure is
detected, and the constructor that records the failed rotor and the detection time."""

from __future__ import annotations

import numpy as np
from numba import njit
from pydantic import Field, model_validator

from slung.control.base import ControllerSpec
from slung.control.flc import FLCGains, flc_step
from slung.control.kernel import KernelController
from slung.params import Params

__all__ = ["FaultController", "FaultSpec", "nominal_until_detection"]


@njit(cache=True, error_model="numpy")
def nominal_until_detection(
    c: np.ndarray, s: np.ndarray, t: float, x: np.ndarray, ref: np.ndarray, cmd: np.ndarray,
    aux: np.ndarray, t_detect: float, i_aux: int,
) -> bool:  # fmt: skip
    """Before ``t_detect`` [s]: one nominal FLC sample, aux[i_aux], aux[i_aux + 1] cleared, True.
    From detection on: False (the fault-tolerant law takes over)."""
    if t < t_detect:
        flc_step(c, s, t, x, ref, cmd, aux)
        aux[i_aux] = 0.0
        aux[i_aux + 1] = 0.0
        return True
    return False


class FaultController(KernelController):
    """Base of the fault-tolerant controllers: the nominal FLC's gains, the failed rotor and
    when its failure is detected."""

    def __init__(
        self,
        nominal: Params,
        gains: FLCGains | None,
        control_period: float,
        dead_rotor: int,
        fail_time: float,
        detection_delay: float = 0.0,
    ) -> None:
        if dead_rotor not in (1, 2, 3, 4):
            raise ValueError(f"dead_rotor must be 1..4 (got {dead_rotor})")
        self.nominal = nominal
        self.gains = gains or FLCGains()
        self.control_period = control_period
        self.dead = dead_rotor - 1
        self.fail_time = fail_time
        self.detection_delay = detection_delay

    @property
    def detection_time(self) -> float:
        """When the controller switches to its fault-tolerant law [s]."""
        return self.fail_time + self.detection_delay


class FaultSpec(ControllerSpec):
    """Base of the fault-tolerant ``[controller]`` tables: the nominal FLC's gains and the
    detection delay; they need a rotor failure in ``[events]``."""

    needs_rotor_failure = True
    gains: FLCGains = Field(default_factory=FLCGains, description="the nominal FLC's gains")
    detection_delay: float = Field(0.0, ge=0, description="time from the rotor failure to its detection [s]")

    @model_validator(mode="after")
    def _no_integral(self) -> FaultSpec:
        if self.gains.Ki != 0.0 or self.gains.Ki_z != 0.0:
            raise ValueError(
                "gains.Ki, gains.Ki_z: the fault-tolerant laws have no outer-loop integral action"
            )
        return self
