"""Scenarios: what to simulate, as validated TOML files (pydantic, unknown keys rejected).

A scenario names the plant parameters, the controller (with its own nominal parameters, which
may differ from the plant's), the reference, the initial state, the step sizes, events and
limits. Bundled scenarios live in ``slung/scenarios/bundled/*.toml``; ``load(name_or_path)`` reads one.
All quantities are SI, angles in radians.
"""

from __future__ import annotations

import math
import tomllib
from importlib import resources
from pathlib import Path
from typing import Annotated, Any, Literal, Union

from pydantic import BaseModel, ConfigDict, Field, ValidationError, model_validator

from slung.control.antiswing import AntiSwingSpec
from slung.control.hover import HoverSpec
from slung.control.registry import SPECS
from slung.params import Params, ParamsError, format_validation_error
from slung.plant.actuators import ActuatorsSpec
from slung.plant.cable import CableSpec
from slung.sensing.spec import EstimatorSpec, SensorsSpec, check_sensing
from slung.trajectory import Reference, eight, hold, route, square
from slung.trajectory.delivery import TAKE_UP, delivery_legs
from slung.wind import WindSpec

__all__ = ["Scenario", "ScenarioError", "bundled", "describe_bundled", "did_you_mean", "load"]

_STRICT = ConfigDict(frozen=True, extra="forbid", allow_inf_nan=False)
Vec3 = tuple[float, float, float]
Vec2 = tuple[float, float]


class ScenarioError(ParamsError):
    """A scenario that cannot be read or is invalid; the message names the field and the rule."""


class InitialState(BaseModel):
    """Initial state; the load angles are inertial (physics.md L5)."""

    model_config = _STRICT
    position: Vec3 = Field((0.0, 0.0, 0.0), description="CG position x, y, z [m]")
    velocity: Vec3 = Field((0.0, 0.0, 0.0), description="CG velocity [m/s]")
    attitude: Vec3 = Field((0.0, 0.0, 0.0), description="phi, theta, psi [rad]")
    rates: Vec3 = Field((0.0, 0.0, 0.0), description="body rates p, q, r [rad/s]")
    load_angles: Vec2 = Field((0.0, 0.0), description="phiL, thetaL [rad]")
    load_rates: Vec2 = Field((0.0, 0.0), description="dphiL, dthetaL [rad/s]")
    load_slack: float = Field(
        0.0, ge=0.0, description="the load starts this much nearer the hook than L, the cable slack [m]"
    )


ControllerSpec = Annotated[Union[SPECS], Field(discriminator="kind")]  # noqa: UP007
"""The ``[controller]`` table: one of the built-ins' specs (``slung.control.registry``)."""


class _TrajBase(BaseModel):
    model_config = _STRICT
    psi: float = Field(0.0, description="yaw reference [rad]")
    t_start: float = Field(0.0, ge=0, description="hold the start until this time [s]")


class _Plannable(_TrajBase):
    plan: Literal["vehicle", "load"] = Field(
        "vehicle",
        description=(
            "vehicle: the route is the vehicle's path (minimum-jerk legs); load: it is the "
            "load's path (C4 legs), the vehicle's reference planned from it (trajectory.load_plan)"
        ),
    )
    plan_check: Literal["stretch", "refuse", "off"] = Field(
        "stretch",
        description=(
            "plan = load: a plan the vehicle cannot fly (tilt, its rate and acceleration, thrust, "
            "cable angle) is stretched in time until it can, refused, or flown unchecked "
            "(simulation.plan_check)"
        ),
    )


class HoldSpec(_TrajBase):
    """Hold one point for the whole run."""

    kind: Literal["hold"] = "hold"
    start: Vec3 = Field((0.0, 0.0, 0.0), description="position to hold [m]")

    def build(self, duration: float) -> Reference:
        return hold(self.start, self.psi, duration)


class PickupSpec(BaseModel):
    """The route starts with its load at rest on the ground under the vehicle and lifts it."""

    model_config = _STRICT
    position: Vec2 | None = Field(
        None, description="where the load rests (x, y) [m]; default: under the hook at the start"
    )
    climb_speed: float = Field(0.1, gt=0, le=2.0, description="peak climb speed through the lift-off [m/s]")
    lift: float = Field(0.5, gt=0, description="height the load is lifted to before the route goes on [m]")


class SetDownSpec(BaseModel):
    """The route ends by setting its load down on a spot, then lands beside it or lets go and climbs."""

    model_config = _STRICT
    position: Vec2 = Field(..., description="the spot on the ground (x, y) [m]")
    tolerance: float = Field(0.1, gt=0, description="DELIVERED: the load at rest within this of the spot [m]")
    then: Literal["land", "climb"] = Field(
        "land", description="after the release: land beside it (the cable stays on), or let go and climb away"
    )
    descent_speed: float = Field(0.2, gt=0, le=2.0, description="peak sink rate of the lowering leg [m/s]")
    slack: float = Field(0.5, gt=0, description="the vehicle descends this far below the taut height [m]")
    aside: Vec2 = Field((0.8, 0.0), description="then = land: landing point from the spot (dx, dy) [m]")


class RouteSpec(_Plannable):
    """Minimum-jerk legs through waypoints, a hover after each, optionally a landing, a pick-up, a set-down.

    The pick-up and set-down legs are expanded by ``trajectory.delivery``."""

    kind: Literal["route"] = "route"
    start: Vec3 = Field((0.0, 0.0, 0.0), description="start position [m]")
    waypoints: list[Vec3] = Field(..., min_length=1, description="route waypoints [m]")
    leg_durations: list[float] = Field(..., description="duration of each leg [s]")
    dwells: list[float] = Field(..., description="hover after each leg [s]")
    land_duration: float = Field(0.0, ge=0, description="final vertical landing leg [s]; 0: none")
    land_altitude: float = Field(
        0.0,
        ge=0,
        description="CG height at touchdown [m] (with a rod cable: L + hook drop, to set the load down)",
    )
    pickup: PickupSpec | None = Field(None, description="start with the load on the ground and lift it")
    set_down: SetDownSpec | None = Field(None, description="end by setting the load down on a spot")

    @model_validator(mode="after")
    def _check_route(self) -> RouteSpec:
        n = len(self.waypoints)
        if len(self.leg_durations) != n or len(self.dwells) != n:
            raise ValueError("waypoints, leg_durations and dwells must have the same length")
        if any(not d > 0 for d in self.leg_durations) or any(d < 0 for d in self.dwells):
            raise ValueError("leg_durations must be > 0 s and dwells >= 0 s")
        if self.set_down is not None and self.land_duration > 0.0:
            raise ValueError("set_down ends the route (then = 'land' lands it): use land_duration = 0")
        if self.land_duration == 0.0 and self.dwells[-1] < 10.0 and self.set_down is None:
            raise ValueError("a route must end with a hover of at least 10 s (or a landing)")
        if (self.pickup or self.set_down) and self.plan == "load":
            raise ValueError("pickup and set_down are planned for the vehicle: use plan = 'vehicle'")
        return self

    def _legs(self, hang: float | None) -> tuple[list, list, list, float]:
        """(waypoints, leg durations, dwells, landing duration) with the pick-up and set-down
        legs expanded (``trajectory.delivery``)."""
        if self.pickup is None and self.set_down is None:
            return list(self.waypoints), list(self.leg_durations), list(self.dwells), self.land_duration
        if hang is None:
            raise ValueError("trajectory: a pickup or set_down needs the cable length (hang)")
        sd = self.set_down
        wps, durs, dws, land = delivery_legs(
            self.start, self.waypoints, self.leg_durations, self.dwells, hang,
            None if self.pickup is None else (self.pickup.climb_speed, self.pickup.lift),
            None if sd is None else (sd.position, sd.descent_speed, sd.slack, sd.then, sd.aside),
        )  # fmt: skip
        return wps, durs, dws, (self.land_duration if sd is None else land)

    def release_time(self, hang: float) -> float:
        """When the hook lets the cable go [s]: after a set-down's release hover when it climbs
        away (the last leg; the load stays on its spot), else never (inf)."""
        if self.set_down is None or self.set_down.then != "climb":
            return math.inf
        _, durs, dws, _ = self._legs(hang)
        return self.t_start + sum(durs[:-1]) + sum(dws[:-1])

    def build(self, duration: float, hang: float | None = None) -> Reference:
        """The reference; ``hang`` [m], the CG height at which the cable is taut with the load on
        the ground below (L + hook drop), is needed with a pickup or a set-down."""
        wps, durs, dws, land = self._legs(hang)
        return route(self.start, wps, durs, dws, self.psi, self.t_start, land,
                     self.land_altitude if self.set_down is None else 0.0, self.plan == "load")  # fmt: skip


class SquareSpec(_Plannable):
    """Thesis Fig. 5.1: take off, a square and its diagonal, hover."""

    kind: Literal["square"] = "square"
    side: float = Field(4.0, gt=0, description="side of the square [m]")
    altitude: float = Field(5.0, gt=0, description="flight altitude [m]")
    start_altitude: float = Field(0.0, ge=0, description="altitude at the start [m]")
    origin: Vec2 = Field((0.0, 0.0), description="first corner (x, y) [m]")
    leg_duration: float = Field(8.0, gt=0, description="duration of each side [s]")
    takeoff_duration: float = Field(5.0, gt=0, description="duration of the climb [s]")
    dwell: float = Field(10.0, ge=0, description="hover at each corner [s]")
    final_hover: float = Field(15.0, ge=10, description="hover after the last leg [s]")
    diagonal: bool = Field(True, description="fly the diagonal after the square")
    laps: int = Field(1, ge=1, description="times the square is flown before the diagonal")

    def build(self, duration: float) -> Reference:
        return square(self.side, self.altitude, self.leg_duration, self.dwell,
                      self.takeoff_duration, self.final_hover, self.origin, self.diagonal,
                      self.psi, self.t_start, self.start_altitude, self.laps,
                      self.plan == "load")  # fmt: skip


class EightSpec(_TrajBase):
    """Thesis Fig. 5.9: take off, a figure-eight (lemniscate of Gerono), hover."""

    kind: Literal["eight"] = "eight"
    size: float = Field(4.0, gt=0, description="half-length of the eight along x [m] (width: half)")
    period: float = Field(30.0, gt=0, description="time of one loop at cruise [s]")
    loops: int = Field(1, ge=1, description="number of loops")
    ramp: float = Field(6.0, gt=0, description="speed ramp-up and ramp-down time [s]")
    altitude: float = Field(5.0, gt=0, description="flight altitude [m]")
    start_altitude: float = Field(0.0, ge=0, description="altitude at the start [m]")
    centre: Vec2 = Field((0.0, 0.0), description="centre (x, y) [m]")
    takeoff_duration: float = Field(5.0, gt=0, description="duration of the climb [s]")
    dwell: float = Field(5.0, ge=0, description="hover before the eight [s]")
    final_hover: float = Field(15.0, ge=10, description="hover after the eight [s]")

    @model_validator(mode="after")
    def _check_ramp(self) -> EightSpec:
        if self.ramp > self.loops * self.period:
            raise ValueError("ramp must not exceed loops * period")
        return self

    def build(self, duration: float) -> Reference:
        return eight(self.size, self.period, self.loops, self.altitude, self.takeoff_duration,
                     self.dwell, self.final_hover, self.ramp, self.centre, self.psi, self.t_start,
                     self.start_altitude)  # fmt: skip


TrajectorySpec = Annotated[HoldSpec | RouteSpec | SquareSpec | EightSpec, Field(discriminator="kind")]


class ReportSpec(BaseModel):
    """How ``slung reproduce`` presents the scenario."""

    model_config = _STRICT
    thesis: bool = Field(False, description="part of the thesis reproduction")
    title: str = Field("", description="heading in the report")
    thesis_figures: dict[str, list[str]] = Field(
        default_factory=dict, description="figure group -> thesis figure numbers it reproduces"
    )
    label: str = Field("", description="legend label in comparisons (default: the name)")
    expect_failure: bool = Field(
        False, description="the scenario demonstrates a failure (its run is not expected to be ok)"
    )
    compare: list[str] = Field(default_factory=list, description="bundled scenarios to overlay on this one")


class RotorFailure(BaseModel):
    """A rotor that stops producing thrust from ``time`` on."""

    model_config = _STRICT
    rotor: int = Field(..., ge=1, le=4, description="rotor number 1..4 (physics.md U6)")
    time: float = Field(..., ge=0, description="failure time [s]")


class Events(BaseModel):
    model_config = _STRICT
    rotor_failure: RotorFailure | None = Field(None, description="complete loss of one rotor")


class Limits(BaseModel):
    """Run-ending limits and the touchdown thresholds (docs/engine.md)."""

    model_config = _STRICT
    att_max: float = Field(math.radians(80), gt=0, lt=math.pi / 2, description="|phi|, |theta| [rad]")
    cable_max: float = Field(math.radians(80), gt=0, lt=math.pi / 2, description="|load angle| [rad]")
    land_vz: float = Field(1.0, gt=0, description="max sink rate at touchdown for a landing [m/s]")
    land_vh: float = Field(1.0, gt=0, description="max horizontal speed at touchdown [m/s]")
    land_tilt: float = Field(math.radians(15), gt=0, description="max tilt at touchdown [rad]")
    bound: float = Field(1e6, gt=0, description="any |state| beyond this counts as divergence")
    ground: bool = Field(True, description="ground contact at z = 0 on/off")
    load_set_down_vz: float = Field(
        0.5, gt=0, description="max sink rate of the load at touchdown for a gentle set-down [m/s]"
    )
    track_max: float = Field(
        1.0, gt=0, description="position error beyond which the vehicle is off its reference [m]"
    )
    track_time: float = Field(
        2.0, ge=0, description="longest stretch off the reference (track_max) before TRACKING_LOST [s]"
    )
    saturation_time: float = Field(
        2.0, ge=0, description="longest stretch of undeliverable commands before SATURATED [s]"
    )


class Scenario(BaseModel):
    """A complete, validated simulation set-up."""

    model_config = _STRICT
    name: str = Field("custom", description="short name")
    description: str = Field("", description="one line for `slung scenarios`")
    duration: float = Field(..., gt=0, description="simulated time [s]")
    dt: float = Field(1e-3, gt=0, le=0.05, description="RK4 step [s]")
    control_period: float = Field(1e-3, gt=0, description="controller sample period [s]")
    log_period: float = Field(0.01, gt=0, description="logging period [s]")
    params: Params = Field(default_factory=Params, description="plant parameters")
    initial: InitialState = Field(default_factory=InitialState)
    controller: ControllerSpec = Field(default_factory=HoverSpec)
    trajectory: TrajectorySpec = Field(default_factory=HoldSpec)
    events: Events = Field(default_factory=Events)
    limits: Limits = Field(default_factory=Limits)
    antiswing: AntiSwingSpec = Field(default_factory=AntiSwingSpec)
    wind: WindSpec | None = Field(None, description="steady air, gusts, turbulence (docs/wind.md)")
    actuators: ActuatorsSpec | None = Field(None, description="rotor speed lag and limits (docs/sensing.md)")
    sensors: SensorsSpec | None = Field(None, description="IMU, position fix, encoder (docs/sensing.md)")
    estimator: EstimatorSpec = Field(
        default_factory=EstimatorSpec, description="truth or EKF (docs/sensing.md)"
    )
    cable: CableSpec = Field(default_factory=CableSpec, description="the cable: inextensible, elastic or rod")
    report: ReportSpec = Field(default_factory=ReportSpec)

    @model_validator(mode="after")
    def _check(self) -> Scenario:
        if round(self.duration / self.dt) < 1:
            raise ValueError(f"duration: must be at least one step dt = {self.dt} s (got {self.duration} s)")
        for name in ("control_period", "log_period"):
            ratio = getattr(self, name) / self.dt
            if abs(ratio - round(ratio)) > 1e-9 * ratio or round(ratio) < 1:
                raise ValueError(f"{name} must be a whole multiple of dt = {self.dt} s")
        if self.actuators is not None:
            ratio = self.actuators.latency / self.dt
            if abs(ratio - round(ratio)) > 1e-9 * max(ratio, 1.0):
                raise ValueError(f"actuators.latency must be a whole number of steps dt = {self.dt} s")
        self._check_sensing()
        self.controller.check_rotor_failure(self.rotor_failure)
        self.controller.check_timing(self.control_period)
        if self.antiswing.enabled and not self.params.load_attached:
            raise ValueError("antiswing: enabled, but no load is attached (params.load_attached)")
        if self.initial.load_slack > 0.0:
            if not self.params.load_attached or self.cable.model == "rod":
                raise ValueError(
                    "initial.load_slack: needs a load on a cable that can go slack (cable.model = "
                    "'inextensible' or 'elastic')"
                )
            if self.estimator.kind != "truth":
                raise ValueError(
                    "initial.load_slack: the EKF models a taut cable; fly a slack start with "
                    "estimator.kind = 'truth'"
                )
            if self.initial.load_slack >= self.params.L:
                raise ValueError(
                    f"initial.load_slack: must be less than the cable length L = {self.params.L:g} m"
                )
        if self.initial.position[2] < 0.0:
            raise ValueError("initial.position: the vehicle cannot start below the ground (z < 0)")
        try:
            nominal = self.params.replace(**self.controller.nominal)
        except ParamsError as exc:
            raise ValueError(f"controller.nominal: {exc}") from None
        if self.antiswing.enabled and not nominal.g > 0.0:
            raise ValueError(
                "antiswing: needs gravity (g > 0): its delay is a fraction of the pendulum period"
            )
        if getattr(self.trajectory, "plan", "vehicle") == "load":
            self._check_load_plan(nominal)
        self._check_delivery(nominal)
        return self

    @property
    def hang(self) -> float:
        """The CG height [m] at which the cable is taut with the load on the ground straight below
        the hook of a level vehicle: L + hook drop (the plant's parameters)."""
        return self.params.L - self.params.hook_offset[2]

    @property
    def pickup_load(self) -> tuple[float, float] | None:
        """Where the load of a pick-up rests (x, y) [m], or None."""
        pk = getattr(self.trajectory, "pickup", None)
        if pk is None:
            return None
        return pk.position if pk.position is not None else self._hook_xy()

    def _hook_xy(self) -> tuple[float, float]:
        """The hook's (x, y) [m] at the start, the vehicle level at its initial yaw."""
        hx, hy, _ = self.params.hook_offset
        c, s_ = math.cos(self.initial.attitude[2]), math.sin(self.initial.attitude[2])
        return (self.initial.position[0] + c * hx - s_ * hy, self.initial.position[1] + s_ * hx + c * hy)

    def _check_delivery(self, nominal: Params) -> None:
        """A pick-up or set-down needs a load, the ground, a cable that can go slack and the
        truth; a pick-up's load under the vehicle, a set-down the vehicle can lower onto."""
        tr = self.trajectory
        pk, sd = getattr(tr, "pickup", None), getattr(tr, "set_down", None)
        if pk is None and sd is None:
            return
        what = "trajectory.pickup" if pk is not None else "trajectory.set_down"
        if not self.params.load_attached:
            raise ValueError(f"{what}: no load is attached (params.load_attached)")
        if self.cable.model == "rod":
            raise ValueError(
                f"{what}: the rod cable cannot go slack; use cable.model = 'inextensible' or 'elastic'"
            )
        if not self.limits.ground:
            raise ValueError(f"{what}: needs the ground (limits.ground = true)")
        if self.estimator.kind != "truth":
            raise ValueError(
                f"{what}: the EKF models a taut cable; fly a pickup or set_down with estimator.kind = 'truth'"
            )
        if not nominal.g > 0.0:
            raise ValueError(f"{what}: needs gravity (g > 0)")
        hang = self.hang
        if pk is not None:
            i = self.initial
            if max(abs(a - b) for a, b in zip(i.position, tr.start, strict=True)) > 0.05:
                raise ValueError(
                    f"trajectory.pickup: the route starts at {list(tr.start)}; start the vehicle there "
                    f"(initial.position = {list(tr.start)})"
                )
            hook_z = i.position[2] + self.params.hook_offset[2]
            if not (0.0 < hook_z and i.position[2] < hang - TAKE_UP):
                raise ValueError(
                    f"trajectory.pickup: start the vehicle between {-self.params.hook_offset[2]:.3g} m and "
                    f"{hang - TAKE_UP:.3g} m high (initial.position z = {i.position[2]:g} m), so that the "
                    "cable to the load on the ground is slack"
                )
            under, hook_xy = self.pickup_load, self._hook_xy()
            if math.hypot(under[0] - hook_xy[0], under[1] - hook_xy[1]) > 0.05:
                raise ValueError(
                    f"trajectory.pickup.position: the load at {list(under)} is not under the vehicle's hook "
                    f"at {[round(v, 3) for v in hook_xy]}; start the vehicle over it"
                )
        if sd is not None:
            carry = tr.waypoints[-1][2]
            if carry < hang + 0.2:
                raise ValueError(
                    f"trajectory.set_down: the last waypoint is {carry:g} m high; the load hangs clear of "
                    f"the ground only above {hang + 0.2:.3g} m (L + hook drop + 0.2 m), so the spot "
                    "cannot be reached with the load hanging"
                )
            if sd.slack >= hang:
                raise ValueError(f"trajectory.set_down.slack: must be below the taut height {hang:.3g} m")
            reach = math.hypot(math.hypot(*sd.aside), hang - sd.slack + self.params.hook_offset[2])
            if sd.then == "land" and reach >= self.params.L - 0.2:
                raise ValueError(
                    f"trajectory.set_down.aside: moving {math.hypot(*sd.aside):.3g} m aside {sd.slack:g} m "
                    f"below the taut height puts the hook {reach:.3g} m from the load, and the "
                    f"{self.params.L:g} m cable would drag it; keep it within {self.params.L - 0.2:.3g} m"
                )
            end = tr.build(self.duration, hang).end_time
            if end > self.duration:
                raise ValueError(
                    f"duration: the set-down ends at t = {end:.1f} s, after the run's end "
                    f"({self.duration:g} s)"
                )

    def _check_sensing(self) -> None:
        check_sensing(self.sensors, self.estimator, self.dt, self.params.load_attached)

    def _check_load_plan(self, nominal: Params) -> None:
        """A load path needs a load, gravity, a hook on the body z axis and a vehicle that
        starts where the plan puts it (the load hanging still at the route's start)."""
        if not self.params.load_attached:
            raise ValueError("trajectory.plan = 'load': no load is attached (params.load_attached)")
        if not nominal.g > 0.0:
            raise ValueError("trajectory.plan = 'load': needs gravity (g > 0)")
        hx, hy, hz = nominal.hook_offset
        if hx != 0.0 or hy != 0.0:
            raise ValueError(
                "trajectory.plan = 'load': supports a hook on the body z axis only (hook_offset x, y = 0)"
            )
        gains = getattr(self.controller, "gains", None)
        slow = [
            f"{n} = {getattr(gains, n)}"
            for n in ("tilt_rate_max", "tilt_acc_max")
            if getattr(gains, n, 2.0) < 2.0
        ]
        if slow:
            raise ValueError(
                "trajectory.plan = 'load': the planned vehicle path turns faster than the command "
                f"filter's {', '.join(slow)} lets it (it then swings the load more, or diverges): set "
                "controller.gains tilt_rate_max = 2.0, tilt_acc_max = 2.0 (rad/s, rad/s^2; docs/antiswing.md)"
            )
        if getattr(self.trajectory, "land_duration", 0.0) > 0.0:
            raise ValueError(
                "trajectory.plan = 'load': a landing leg is not planned for the load; use land_duration = 0"
            )
        at0 = self.trajectory.build(self.duration)(0.0)
        start = (at0["x_ref"], at0["y_ref"], at0["z_ref"])
        want = (start[0], start[1], start[2] + nominal.L - hz)
        i = self.initial
        if max(abs(a - b) for a, b in zip(i.position, want, strict=True)) > 0.05 or any(i.load_angles):
            raise ValueError(
                f"trajectory.plan = 'load': the route starts the load at {[round(v, 3) for v in start]}; "
                f"start the vehicle above it, initial.position = {[round(v, 3) for v in want]}, with "
                "the load hanging still (load_angles = 0)"
            )

    @property
    def rotor_failure(self) -> tuple[int, float] | None:
        """(rotor, time [s]) of the scenario's rotor failure, or None."""
        f = self.events.rotor_failure
        return None if f is None else (f.rotor, f.time)

    @property
    def nominal_params(self) -> Params:
        """The parameters the controller believes: the plant's with ``controller.nominal``."""
        try:
            return self.params.replace(**self.controller.nominal)
        except ParamsError as exc:
            raise ScenarioError(f"controller.nominal: {exc}") from None

    @classmethod
    def from_dict(cls, data: dict[str, Any], source: str = "scenario") -> Scenario:
        try:
            return cls.model_validate(data)
        except ValidationError as exc:
            raise ScenarioError(f"{source}: " + format_validation_error(exc)) from None

    @classmethod
    def from_toml(cls, path: str | Path) -> Scenario:
        path = Path(path)
        data = read_toml(path, "scenario")
        data.setdefault("name", path.stem)
        return cls.from_dict(data, source=str(path))


def read_toml(path: str | Path, what: str) -> dict[str, Any]:
    """A TOML file's tables; one clear line (ScenarioError) if it cannot be read or parsed."""
    try:
        return tomllib.loads(Path(path).read_text())
    except (OSError, tomllib.TOMLDecodeError) as exc:
        raise ScenarioError(f"cannot read {what} {path}: {exc}") from None


def bundled(folder: str = "bundled") -> list[str]:
    """Names of the scenarios (or, with ``folder="sweeps"``, the sweeps) shipped with the package."""
    files = resources.files("slung.scenarios").joinpath(folder).iterdir()
    return sorted(f.name[:-5] for f in files if f.name.endswith(".toml"))


def bundled_text(name: str, folder: str = "bundled") -> str:
    """The text of a bundled file (``folder`` ``bundled``, ``sweeps`` or ``coop``), comments kept."""
    return resources.files("slung.scenarios").joinpath(folder, f"{name}.toml").read_text()


def read_bundled(name: str, folder: str = "bundled") -> dict[str, Any]:
    """The tables of a bundled file, its ``name`` set."""
    data = tomllib.loads(bundled_text(name, folder))
    data.setdefault("name", name)
    return data


def load(name_or_path: str | Path) -> Scenario:
    """A bundled scenario by name, or a scenario TOML file by path."""
    s = str(name_or_path)
    if s in bundled():
        return Scenario.from_dict(read_bundled(s), source=f"bundled scenario {s}")
    path = Path(s)
    if path.suffix == ".toml" or path.exists():
        if not path.exists():
            raise ScenarioError(f"no scenario file {path}")
        return Scenario.from_toml(path)
    raise ScenarioError(f"unknown scenario {s!r}{did_you_mean(s, bundled())}; `slung scenarios` lists them")


def did_you_mean(name: str, known: list[str]) -> str:
    """``" (did you mean 'x'?)"`` for the closest of ``known`` names, or ``""``."""
    import difflib

    close = difflib.get_close_matches(name, known, n=2, cutoff=0.6)
    return " (did you mean " + " or ".join(repr(c) for c in close) + "?)" if close else ""


def describe_bundled() -> list[tuple[str, str]]:
    """(name, one-line description) of each bundled scenario."""
    return [(n, load(n).description) for n in bundled()]
