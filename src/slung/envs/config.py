"""What a Gymnasium environment of slung flies: task, action mode, rates, episode draws.

Validated once (pydantic, one-line errors naming the field); :func:`env_arrays` turns it into
the flat arrays of ``slung.envs.kernel``. Units are SI, angles in radians.
"""

from __future__ import annotations

import math
from typing import Annotated, Literal

from pydantic import BaseModel, ConfigDict, Field, Strict, ValidationError, field_validator, model_validator

from slung.control.flc import FLCGains
from slung.plant.actuators import ActuatorsSpec
from slung.sensing.spec import EstimatorSpec, SensorsSpec, check_sensing

__all__ = ["ACTIONS", "TASKS", "EnvConfig", "Randomization", "config_error"]

TASKS = ("hover", "waypoint")
"""hover: start perturbed (offset, velocity, a swinging load) and hold the start point with the
load still; waypoint: start at rest and carry the load to a goal a few metres away."""

ACTIONS = ("residual", "rates", "thrusts")
"""residual: accelerations added to the FLC's outer loop (x, y, z [m/s^2]) and a yaw reference
offset [rad];
rates: collective thrust and body rates through an inner rate loop; thrusts: the four rotors."""

Real = Annotated[float, Strict()]
"""A number (an int or a float; a string such as "50" is refused, not read)."""
Range = tuple[Real, Real]


class Randomization(BaseModel):
    """What each reset draws (uniformly) beyond the task's own start and goal; ``None``: nominal.

    A reset's ``options`` may override any field for that episode (a number fixes it, a pair
    draws from that range).
    """

    model_config = ConfigDict(frozen=True, extra="forbid", allow_inf_nan=False)

    load_mass: Range | None = Field(None, description="load mass m_L [kg]")
    cable_length: Range | None = Field(None, description="cable length L [m]")
    wind_speed: Range | None = Field(
        None, description="steady horizontal wind speed [m/s], from a uniformly drawn direction"
    )
    rotor_failure: Real = Field(
        0.0, ge=0.0, le=1.0, description="probability that one rotor (drawn uniformly) fails"
    )
    failure_time: Range = Field((1.0, 5.0), description="when the rotor fails [s after reset]")

    @field_validator("load_mass", "cable_length", "wind_speed", "failure_time", mode="before")
    @classmethod
    def _number_fixes_it(cls, v: object) -> object:
        """A number fixes the value: the range (v, v)."""
        return (v, v) if isinstance(v, int | float) and not isinstance(v, bool) else v

    @model_validator(mode="after")
    def _ranges(self) -> Randomization:
        for name in ("load_mass", "cable_length", "wind_speed", "failure_time"):
            r = getattr(self, name)
            if r is None:
                continue
            lo, hi = r
            positive = name in ("load_mass", "cable_length")
            if lo > hi or lo < 0.0 or (positive and lo <= 0.0):
                bound = "0 <" if positive else "0 <="
                raise ValueError(f"{name}: a range (low, high) with {bound} low <= high")
        return self


class EnvConfig(BaseModel):
    """An environment: task, action mode, timing, start and goal draws, reward weights."""

    model_config = ConfigDict(frozen=True, extra="forbid", allow_inf_nan=False)

    task: Literal["hover", "waypoint"] = Field("hover", description="what the agent is asked to do")
    action: Literal["residual", "rates", "thrusts"] = Field("residual", description="the action mode")
    control_rate: Real = Field(50.0, gt=0, description="agent decisions per second [Hz]")
    dt: Real = Field(1e-3, gt=0, le=0.01, description="plant RK4 step inside an action [s]")
    episode_time: Real | None = Field(
        None, gt=0, description="truncation time [s]; default 10 s hover, 15 s waypoint"
    )
    altitude: Real = Field(5.0, gt=0, description="start (and hover goal) altitude of the CG [m]")
    perturbation: tuple[Real, Real, Real] = Field(
        (0.5, 0.5, 0.25),
        description=(
            "hover start: largest offset [m] and velocity [m/s] per axis, largest load angle "
            "per axis [rad] (uniform draws; the load angle rates start at 0)"
        ),
    )
    goal_distance: Range = Field((2.0, 6.0), description="waypoint: horizontal distance to the goal [m]")
    goal_climb: Real = Field(1.0, ge=0, description="waypoint: largest change of altitude [m]")
    arena: Real = Field(30.0, gt=0, description="an episode ends when the CG is this far from the goal [m]")
    randomize: Randomization = Field(default_factory=Randomization)
    flc_gains: FLCGains = Field(default_factory=FLCGains, description="the FLC under the residual")
    residual_max: tuple[Real, Real] = Field(
        (3.0, 0.5),
        description="residual action scale: acceleration [m/s^2] per axis, yaw reference offset [rad]",
    )
    rate_max: tuple[Real, Real] = Field(
        (3.0, 1.5), description="rates action scale: roll/pitch rate, yaw rate [rad/s]"
    )
    rate_gain: Real = Field(20.0, gt=0, description="inner rate loop bandwidth [rad/s]")
    reward_weights: tuple[Real, Real, Real, Real] = Field(
        (1.0, 5.0, 0.5, 0.05),
        description=(
            "cost c = w0 |e| [m] + w1 |theta_L| [rad] + w2 |dtheta_L| [rad/s] + w3 |a|^2; "
            "reward exp(-c) per action"
        ),
    )
    actuators: ActuatorsSpec | None = Field(None, description="rotor speed lag and limits (docs/sensing.md)")
    sensors: SensorsSpec | None = Field(None, description="IMU, position fix, encoder (docs/sensing.md)")
    estimator: EstimatorSpec = Field(
        default_factory=EstimatorSpec,
        description="what the observation holds: the truth or the EKF's estimate",
    )
    terminal_penalty: Real = Field(10.0, ge=0, description="subtracted from the reward on termination")
    att_max: Real = Field(math.radians(80.0), gt=0, lt=math.pi / 2, description="roll/pitch limit [rad]")
    cable_max: Real = Field(math.radians(85.0), gt=0, lt=math.pi / 2, description="load angle limit [rad]")

    @model_validator(mode="after")
    def _consistent(self) -> EnvConfig:
        n = 1.0 / (self.control_rate * self.dt)
        if abs(n - round(n)) > 1e-9 * n or round(n) < 1:
            raise ValueError(
                f"control_rate: 1 / (control_rate dt) must be a whole number of plant steps (got {n:g})"
            )
        if self.goal_distance[0] > self.goal_distance[1] or self.goal_distance[0] < 0:
            raise ValueError("goal_distance: a range (low, high) with 0 <= low <= high")
        if self.goal_distance[1] >= self.arena:
            raise ValueError("goal_distance: the farthest goal must lie inside the arena")
        if any(v < 0 for v in self.perturbation):
            raise ValueError("perturbation: offsets, velocities and angles must be >= 0")
        if self.perturbation[2] >= self.cable_max:
            raise ValueError("perturbation: the largest load angle must be below cable_max")
        check_sensing(self.sensors, self.estimator, self.dt, True)
        return self

    @property
    def substeps(self) -> int:
        """Plant steps per action."""
        return round(1.0 / (self.control_rate * self.dt))

    @property
    def horizon(self) -> float:
        """Truncation time [s]."""
        if self.episode_time is not None:
            return self.episode_time
        return 10.0 if self.task == "hover" else 15.0


def config_error(exc: ValidationError) -> ValueError:
    """A pydantic error as one line naming the field."""
    e = exc.errors()[0]
    where = ".".join(str(p) for p in e["loc"]) or "environment"
    return ValueError(f"slung env: {where}: {e['msg'].removeprefix('Value error, ')}")
