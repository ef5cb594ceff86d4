"""Cooperative-transport scenarios (docs/cooperative.md): several vehicles, their cables, one
payload, as validated TOML (pydantic, unknown keys rejected). SI units, radians.

``[[vehicles]]`` (1-6), each with its ``params`` (the single-vehicle ``[params]`` fields; its
load fields are not used), its ``cables`` (length, attachment point on the payload) and where it
starts (``azimuth`` and ``spread``: the cable's direction from its attachment point; or an
explicit ``position``); ``[payload]`` (``kind = "point" | "rigid"``), the payload's reference in
``[trajectory]`` (the single-vehicle hold, route and square kinds), ``[controller]``
(``kind = "cooperative" | "decentralized"``).
"""

from __future__ import annotations

import math
import tomllib
from importlib import resources
from pathlib import Path
from typing import Annotated, Any, Literal, Union

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, ValidationError, model_validator

from slung.control.antiswing import AntiSwingSpec
from slung.control.flc import FLCGains
from slung.params import Params, format_validation_error
from slung.plant.cooperative import MAX_CABLES, MAX_VEHICLES, TAUT_TOL
from slung.scenarios.schema import (
    HoldSpec,
    RotorFailure,
    RouteSpec,
    ScenarioError,
    SquareSpec,
    did_you_mean,
    read_toml,
)
from slung.trajectory import Reference

__all__ = [
    "CoopCable",
    "CoopController",
    "CoopScenario",
    "CoopVehicle",
    "PayloadSpec",
    "bundled_coop",
    "is_cooperative",
    "load_coop",
]

_STRICT = ConfigDict(frozen=True, extra="forbid", allow_inf_nan=False)
Vec3 = tuple[float, float, float]


class CoopCable(BaseModel):
    """One cable from the vehicle's hook to the payload."""

    model_config = _STRICT
    length: float = Field(2.0, gt=0, le=20.0, description="cable length [m]")
    attach: Vec3 = Field((0.0, 0.0, 0.0), description="attachment point, payload body axes [m]")


class CoopVehicle(BaseModel):
    """One vehicle: its parameters, its cable(s), where it starts."""

    model_config = _STRICT
    params: Params = Field(
        default_factory=lambda: Params(load_attached=False), description="vehicle parameters"
    )
    cables: list[CoopCable] = Field(
        default_factory=lambda: [CoopCable()], min_length=1, max_length=4, description="cables from its hook"
    )
    azimuth: float = Field(0.0, description="the cable's heading from its attachment point [rad]")
    spread: float = Field(
        0.5, ge=0, lt=1.4, description="the cable's angle from the vertical at the start [rad] (one cable)"
    )
    position: Vec3 | None = Field(None, description="CG at the start [m]; default: from azimuth and spread")
    rotor_diameter: float | None = Field(
        None, gt=0, description="rotor diameter [m]; default sqrt(2) l (the largest that do not overlap)"
    )
    rotor_failure: RotorFailure | None = Field(None, description="the loss of one rotor")

    @property
    def diameter(self) -> float:
        return self.rotor_diameter if self.rotor_diameter is not None else math.sqrt(2.0) * self.params.l

    @property
    def reach(self) -> float:
        """Radius of the disc that holds the vehicle's rotors [m]: l + D / 2."""
        return self.params.l + 0.5 * self.diameter


class PayloadSpec(BaseModel):
    """The payload: a point mass or a rigid body (a box of ``size`` for the drawing and the checks)."""

    model_config = _STRICT
    kind: Literal["point", "rigid"] = Field("point", description="point mass or rigid body")
    mass: float = Field(1.5, gt=0, description="mass m_P [kg]")
    inertia: Vec3 | None = Field(None, description="principal inertia [kg m^2]; default: the box's")
    size: Vec3 = Field((0.2, 0.2, 0.1), description="box dimensions (x, y, z) [m] (rigid)")
    drag_area: float = Field(0.0, ge=0, description="S_P: drag = -1/2 rho S_P |v| v [m^2]")
    rho: float = Field(1.2, gt=0, description="air density [kg/m^3]")
    rotational_damping: float = Field(0.0, ge=0, description="k_W: torque -k_W W [N m s]")
    position: Vec3 = Field((0.0, 0.0, 2.0), description="CG at the start [m]")
    yaw: float = Field(0.0, description="yaw at the start [rad]")

    @property
    def principal_inertia(self) -> tuple[float, float, float]:
        if self.inertia is not None:
            return self.inertia
        a, b, c = self.size
        m = self.mass / 12.0
        return (m * (b * b + c * c), m * (a * a + c * c), m * (a * a + b * b))


class CoopGains(BaseModel):
    """The cooperative controller's gains (docs/cooperative.md, the controllers)."""

    model_config = _STRICT
    payload_omega: float = Field(2.0, gt=0, description="payload position loop's natural frequency [rad/s]")
    payload_zeta: float = Field(1.0, gt=0, description="its damping ratio")
    payload_ki: float = Field(0.3, ge=0, description="its integral gain [1/s^3]")
    attitude_omega: float = Field(2.0, gt=0, description="payload attitude loop [rad/s] (rigid)")
    vehicle_omega: float = Field(2.5, gt=0, description="each vehicle's hook loop [rad/s]")
    vehicle_zeta: float = Field(0.9, gt=0, description="its damping ratio")
    inner_omega: float = Field(5.0, gt=0, description="each vehicle's attitude loop [rad/s]")
    inner_zeta: float = Field(0.9, gt=0, description="its damping ratio")
    tension_floor: float = Field(0.2, ge=0, description="least share of m_P g / n a cable is asked [-]")
    tilt_max: float = Field(0.6, gt=0, lt=1.4, description="largest tilt asked of a vehicle [rad]")
    detection_delay: float = Field(0.1, ge=0, description="a rotor loss is detected this long after [s]")
    regroup_delay: float = Field(
        5.0,
        ge=0,
        description="the others regroup this long after a detected loss (the failed one leaves) [s]",
    )
    regroup_time: float = Field(6.0, gt=0, description="the formation regroups over this [s] after a loss")


class CoopController(BaseModel):
    """``[controller]``: the cooperative controller or the decentralized baseline."""

    model_config = _STRICT
    kind: Literal["cooperative", "decentralized"] = Field("cooperative", description="which controller")
    gains: CoopGains = Field(default_factory=CoopGains)
    flc_gains: FLCGains = Field(
        default_factory=lambda: FLCGains(Ki=0.3, integral_max=3.0),
        description=(
            "the decentralized FLCs' gains (their integrals start at the formation's static pull) and the "
            "failed vehicle's"
        ),
    )


class CoopWind(BaseModel):
    """``[wind]``: a steady air velocity on every body."""

    model_config = _STRICT
    steady: Vec3 = Field((0.0, 0.0, 0.0), description="air velocity, world frame [m/s]")


class CoopLimits(BaseModel):
    model_config = _STRICT
    set_down_vz: float = Field(0.5, gt=0, description="max sink rate of a gentle payload touchdown [m/s]")
    att_max: float = Field(math.radians(80), gt=0, lt=math.pi / 2, description="|phi|, |theta| [rad]")
    bound: float = Field(1e4, gt=0, description="any |state| beyond this counts as divergence")


TrajectorySpec = Annotated[Union[HoldSpec, RouteSpec, SquareSpec], Field(discriminator="kind")]  # noqa: UP007


class CoopScenario(BaseModel):
    """A cooperative-transport set-up: vehicles, cables, payload, its reference, the controller."""

    model_config = _STRICT
    name: str = Field("custom", description="short name")
    description: str = Field("", description="one line for `slung scenarios`")
    duration: float = Field(..., gt=0, le=3600, description="simulated time [s]")
    dt: float = Field(1e-3, gt=0, le=0.01, description="RK4 step [s]")
    control_period: float = Field(1e-3, gt=0, description="controller sample period [s]")
    log_period: float = Field(0.02, gt=0, description="logging period [s]")
    vehicles: list[CoopVehicle] = Field(..., description="the vehicles, 1-6")
    payload: PayloadSpec = Field(default_factory=PayloadSpec)
    trajectory: TrajectorySpec = Field(default_factory=HoldSpec, description="the payload's reference")
    controller: CoopController = Field(default_factory=CoopController)
    wind: CoopWind = Field(default_factory=CoopWind)
    limits: CoopLimits = Field(default_factory=CoopLimits)
    antiswing: AntiSwingSpec = Field(
        default_factory=AntiSwingSpec,
        description="an input shaper (zv, zvd, zvdd, ei) of the payload's reference (mode: the pendulum's)",
    )
    restitution: float = Field(0.0, ge=0, le=1, description="e of a cable's snap")
    title: str = Field("", description="the report's heading")

    @model_validator(mode="after")
    def _check(self) -> CoopScenario:
        n = len(self.vehicles)
        if self.antiswing.enabled and not self.antiswing.shaper:
            raise ValueError("antiswing.method: a shaper of the payload's reference (zv, zvd, zvdd, ei) here")
        if not 1 <= n <= MAX_VEHICLES:
            raise ValueError(f"vehicles: {n} given, 1 to {MAX_VEHICLES} allowed")
        m = sum(len(v.cables) for v in self.vehicles)
        if m > MAX_CABLES:
            raise ValueError(f"vehicles.cables: {m} cables in all, at most {MAX_CABLES}")
        for name in ("control_period", "log_period"):
            ratio = getattr(self, name) / self.dt
            if abs(ratio - round(ratio)) > 1e-9 * ratio or round(ratio) < 1:
                raise ValueError(f"{name} must be a whole multiple of dt = {self.dt} s")
        half = np.array(self.payload.size) / 2.0
        for i, v in enumerate(self.vehicles):
            for j, c in enumerate(v.cables):
                s = np.array(c.attach)
                if self.payload.kind == "point" and np.any(s != 0.0):
                    raise ValueError(
                        f"vehicles.{i}.cables.{j}.attach: a point payload has its cables at (0, 0, 0)"
                    )
                if np.any(np.abs(s) > half * (1.0 + 1e-9)):
                    raise ValueError(
                        f"vehicles.{i}.cables.{j}.attach: {tuple(s)} is outside the payload "
                        f"(a box of {self.payload.size} m about its centre)"
                    )
            if len(v.cables) > 1 and v.position is None and not _sling_symmetric(v, self.payload.kind):
                raise ValueError(f"vehicles.{i}: a sling of unequal legs needs an explicit position")
            if v.rotor_failure is not None and v.rotor_failure.time >= self.duration:
                raise ValueError(f"vehicles.{i}.rotor_failure.time: after the run's end ({self.duration} s)")
        if sum(v.rotor_failure is not None for v in self.vehicles) > 1:
            raise ValueError("vehicles.rotor_failure: one rotor failure per run")
        if n == 1 and self.vehicles[0].rotor_failure is not None:
            raise ValueError("vehicles.0.rotor_failure: needs other vehicles to take its share (n >= 2)")
        starts = self.start_positions()
        for i, v in enumerate(self.vehicles):
            for j, (c, a) in enumerate(zip(v.cables, self.attachments_world(i), strict=True)):
                hook = starts[i] + np.array(v.params.hook_offset)
                d = float(np.linalg.norm(a - hook))
                if abs(d - c.length) > TAUT_TOL * c.length + 1e-9:
                    raise ValueError(
                        f"vehicles.{i}.cables.{j}: not at its length at the start (the hook {d:.4f} m from "
                        f"its attachment point, the cable {c.length} m): every cable must start taut"
                    )
            if starts[i][2] < 0.0:
                raise ValueError(f"vehicles.{i}.position: starts below the ground (z < 0)")
        for i in range(n):
            for j in range(i + 1, n):
                gap = float(np.linalg.norm(starts[i] - starts[j]))
                need = self.vehicles[i].reach + self.vehicles[j].reach
                if gap < need:
                    raise ValueError(
                        f"vehicles.{j}: starts {gap:.3f} m from vehicles.{i}, closer than their rotors "
                        f"allow ({need:.3f} m)"
                    )
        if self.payload.position[2] - self._payload_depth() < 0.0:
            raise ValueError("payload.position: starts below the ground")
        return self

    def _payload_depth(self) -> float:
        return 0.0 if self.payload.kind == "point" else 0.5 * self.payload.size[2]

    def payload_rotation(self) -> np.ndarray:
        """The payload's attitude at the start (level, its yaw)."""
        c, s = math.cos(self.payload.yaw), math.sin(self.payload.yaw)
        return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])

    def attachments_world(self, i: int) -> list[np.ndarray]:
        """Vehicle i's cables' attachment points at the start [m] (world)."""
        R, r = self.payload_rotation(), np.array(self.payload.position)
        return [r + R @ np.array(c.attach) for c in self.vehicles[i].cables]

    def start_positions(self) -> list[np.ndarray]:
        """Every vehicle's CG at the start [m] (level vehicles)."""
        out = []
        for i, v in enumerate(self.vehicles):
            hook = np.array(v.params.hook_offset)
            if v.position is not None:
                out.append(np.array(v.position, dtype=float))
                continue
            attach = self.attachments_world(i)
            if len(v.cables) == 1:
                a, L = attach[0], v.cables[0].length
                d = np.array(
                    [
                        math.sin(v.spread) * math.cos(v.azimuth),
                        math.sin(v.spread) * math.sin(v.azimuth),
                        math.cos(v.spread),
                    ]
                )
                out.append(a + L * d - hook)
            else:  # a symmetric sling: the hook above the attachment points' centroid
                centre = np.mean(attach, axis=0)
                r = float(np.linalg.norm(attach[0] - centre))
                L = v.cables[0].length
                out.append(centre + np.array([0.0, 0.0, math.sqrt(max(L * L - r * r, 0.0))]) - hook)
        return out

    def pendulum_mode(self) -> tuple[float, float]:
        """(period [s], damping) of the payload's swing below a formation that moves as one
        body: a pendulum of the cables' mean vertical drop at the start, undamped."""
        starts = self.start_positions()
        drops = []
        for i, v in enumerate(self.vehicles):
            hook = starts[i] + np.array(v.params.hook_offset)
            drops += [hook[2] - a[2] for a in self.attachments_world(i)]
        ell = float(np.mean(drops))
        return 2.0 * math.pi * math.sqrt(ell / self.vehicles[0].params.g), 0.0

    def reference(self) -> Reference:
        """The payload's reference."""
        return self.trajectory.build(self.duration)

    @classmethod
    def from_dict(cls, data: dict[str, Any], source: str = "scenario") -> CoopScenario:
        try:
            return cls.model_validate(data)
        except ValidationError as exc:
            raise ScenarioError(f"{source}: " + format_validation_error(exc)) from None


def _sling_symmetric(v: CoopVehicle, kind: str) -> bool:
    """A sling whose legs are all equally long and whose attachment points are equally far from
    their centroid (its hook then hangs above the centroid)."""
    lengths = {round(c.length, 12) for c in v.cables}
    s = np.array([c.attach for c in v.cables])
    r = np.linalg.norm(s - s.mean(axis=0), axis=1)
    return len(lengths) == 1 and bool(np.allclose(r, r[0])) and kind == "rigid"


def bundled_coop() -> list[str]:
    """Names of the bundled cooperative scenarios."""
    files = resources.files("slung.scenarios").joinpath("coop").iterdir()
    return sorted(f.name[:-5] for f in files if f.name.endswith(".toml"))


def is_cooperative(name_or_path: str | Path) -> bool:
    """Whether a scenario name or file is a cooperative one (bundled, or a file with ``[[vehicles]]``)."""
    s = str(name_or_path)
    if s in bundled_coop():
        return True
    path = Path(s)
    if path.suffix == ".toml" and path.exists():
        try:
            return "vehicles" in tomllib.loads(path.read_text())
        except (OSError, tomllib.TOMLDecodeError):
            return False
    return False


def load_coop(name_or_path: str | Path) -> CoopScenario:
    """A bundled cooperative scenario by name, or a cooperative scenario TOML file by path."""
    s = str(name_or_path)
    if s in bundled_coop():
        text = resources.files("slung.scenarios").joinpath("coop", f"{s}.toml").read_text()
        data = tomllib.loads(text)
        data.setdefault("name", s)
        return CoopScenario.from_dict(data, source=f"bundled scenario {s}")
    path = Path(s)
    if path.exists():
        data = read_toml(path, "scenario")
        data.setdefault("name", path.stem)
        return CoopScenario.from_dict(data, source=str(path))
    raise ScenarioError(f"unknown cooperative scenario {s!r}{did_you_mean(s, bundled_coop())}")
