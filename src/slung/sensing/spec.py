"""The ``[sensors]`` and ``[estimator]`` tables of a scenario (validated, unknown keys rejected).

Defaults are published figures (docs/sensing.md): the IMU's white-noise densities are RotorPy's
(``rotorpy/sensors/imu.py``: accelerometer 0.038 m/s^2/sqrt(Hz), gyroscope 0.01 rad/s/sqrt(Hz)),
its bias random walks Kalibr's example IMU (ADIS16448: accelerometer 3.0e-3 m/s^3/sqrt(Hz),
gyroscope 1.94e-5 rad/s^2/sqrt(Hz)); motion capture 0.5 mm and 5 mm/s at 100 Hz; RTK GNSS
2 cm and 5 cm/s at 10 Hz with 50 ms latency; a hook encoder 0.5 deg at 100 Hz.
"""

from __future__ import annotations

import math
from typing import Literal

from pydantic import BaseModel, ConfigDict, Field, model_validator

__all__ = ["EncoderSpec", "EstimatorSpec", "IMUSpec", "PositionSpec", "SensorsSpec", "check_sensing"]

_STRICT = ConfigDict(frozen=True, extra="forbid", allow_inf_nan=False)
Vec3 = tuple[float, float, float]


class IMUSpec(BaseModel):
    """``[sensors.imu]``: gyroscope and accelerometer at the CG, body axes (Kalibr's noise model:
    white noise of density N gives samples of std N / sqrt(dt_s); the bias walks by N_b sqrt(dt_s))."""

    model_config = _STRICT
    rate: float = Field(1000.0, gt=0, description="sample rate [Hz] (a whole number of steps per sample)")
    gyro_noise: float = Field(0.01, ge=0, description="gyroscope white-noise density [rad/s/sqrt(Hz)]")
    accel_noise: float = Field(0.038, ge=0, description="accelerometer white-noise density [m/s^2/sqrt(Hz)]")
    gyro_bias_walk: float = Field(1.94e-5, ge=0, description="gyroscope bias random walk [rad/s^2/sqrt(Hz)]")
    accel_bias_walk: float = Field(
        3.0e-3, ge=0, description="accelerometer bias random walk [m/s^3/sqrt(Hz)]"
    )
    gyro_bias: Vec3 = Field((0.0, 0.0, 0.0), description="gyroscope bias at t = 0 [rad/s]")
    accel_bias: Vec3 = Field((0.0, 0.0, 0.0), description="accelerometer bias at t = 0 [m/s^2]")
    latency: float = Field(0.0, ge=0, description="delay from sample to use [s], whole steps")
    seed: int = Field(1, ge=0, description="seed of the IMU's noise")


_POSITION_DEFAULTS = {  # rate [Hz], position [m], velocity [m/s], attitude [rad] (0: none), latency [s]
    "mocap": (100.0, 0.0005, 0.005, math.radians(0.1), 0.0),
    "gnss": (10.0, 0.02, 0.05, 0.0, 0.05),
}


class PositionSpec(BaseModel):
    """``[sensors.position]``: the position fix (and velocity; motion capture also gives the
    attitude) with white noise per sample; defaults by ``kind``."""

    model_config = _STRICT
    kind: Literal["mocap", "gnss"] = Field("mocap", description="motion capture or RTK GNSS")
    rate: float | None = Field(None, gt=0, description="fix rate [Hz] (mocap 100, gnss 10)")
    position_noise: float | None = Field(None, ge=0, description="std per fix [m] (mocap 5e-4, gnss 0.02)")
    velocity_noise: float | None = Field(None, ge=0, description="std per fix [m/s] (mocap 5e-3, gnss 0.05)")
    attitude_noise: float | None = Field(
        None, ge=0, description="std of roll, pitch, yaw per fix [rad] (mocap 0.1 deg; 0: not used)"
    )
    latency: float | None = Field(None, ge=0, description="delay [s], whole steps (mocap 0, gnss 0.05)")
    seed: int = Field(2, ge=0, description="seed of the fix's noise")

    def resolved(self) -> tuple[float, float, float, float, float]:
        """(rate [Hz], position, velocity, attitude noise, latency [s]) with the kind's defaults."""
        d = _POSITION_DEFAULTS[self.kind]
        given = (self.rate, self.position_noise, self.velocity_noise, self.attitude_noise, self.latency)
        return tuple(v if v is not None else dv for v, dv in zip(given, d, strict=True))  # type: ignore[return-value]


class EncoderSpec(BaseModel):
    """``[sensors.encoder]``: the cable's two angles at the hook, in hook (body-parallel) axes."""

    model_config = _STRICT
    rate: float = Field(100.0, gt=0, description="sample rate [Hz]")
    noise: float = Field(math.radians(0.5), ge=0, description="std of each angle per sample [rad]")
    latency: float = Field(0.0, ge=0, description="delay [s], whole steps")
    seed: int = Field(3, ge=0, description="seed of the encoder's noise")


class SensorsSpec(BaseModel):
    """``[sensors]``: what the vehicle measures (each table present = that sensor on)."""

    model_config = _STRICT
    imu: IMUSpec | None = Field(None, description="gyroscope and accelerometer")
    position: PositionSpec | None = Field(None, description="motion capture or GNSS")
    encoder: EncoderSpec | None = Field(None, description="cable-angle encoder at the hook")
    noise_scale: float = Field(
        1.0, ge=0, description="multiplies every sensor's noise and bias walk (0: noiseless sensors)"
    )

    @property
    def any(self) -> bool:
        return self.imu is not None or self.position is not None or self.encoder is not None


class EstimatorSpec(BaseModel):
    """``[estimator]``: what the controllers are fed. ``truth``: the true state (no sensors);
    ``ekf``: an extended Kalman filter over the vehicle, the swing and the IMU biases
    (docs/sensing.md)."""

    model_config = _STRICT
    kind: Literal["truth", "ekf"] = Field("truth", description="the true state, or the EKF's estimate")
    period: float = Field(0.01, gt=0, description="covariance and update period [s] (whole steps)")
    accel_process: float = Field(
        0.1, ge=0, description="process noise on the vehicle's acceleration [m/s^2/sqrt(Hz)]"
    )
    angular_process: float = Field(
        0.02, ge=0, description="process noise on the body rates [rad/s^2/sqrt(Hz)]"
    )
    swing_process: float = Field(
        0.001, ge=0, description="process noise on the load's swing [rad/s^2/sqrt(Hz)]"
    )
    initial_sigma: tuple[float, float, float, float, float, float] = Field(
        (0.01, 0.05, math.radians(1.0), 0.05, math.radians(1.0), 0.05),
        description=(
            "initial std of position [m], velocity [m/s], attitude [rad], rates [rad/s], load angles "
            "[rad], load rates [rad/s]"
        ),
    )
    seed: int = Field(
        4, ge=0, description="seed of the initial estimate's error (drawn from the initial std)"
    )
    bias_sigma: tuple[float, float] = Field(
        (0.005, 0.05), description="initial std of the gyroscope [rad/s] and accelerometer [m/s^2] biases"
    )

    @model_validator(mode="after")
    def _check(self) -> EstimatorSpec:
        for name in ("initial_sigma", "bias_sigma"):
            if any(not s > 0.0 for s in getattr(self, name)):
                raise ValueError(f"{name}: every entry must be > 0")
        return self


def check_sensing(sens: SensorsSpec | None, est: EstimatorSpec, dt: float, load_attached: bool) -> None:
    """Sensors need the EKF (the truth would ignore them), the EKF a position fix, an encoder a
    load; every rate and latency is a whole number of steps dt [s]. Raises ValueError."""
    if sens is not None and sens.any and est.kind == "truth":
        on = [n for n in ("imu", "position", "encoder") if getattr(sens, n) is not None]
        raise ValueError(
            f"sensors.{on[0]}: enabled, but estimator.kind = 'truth' feeds the controller the true "
            "state and would ignore it; set [estimator] kind = 'ekf' (or remove the sensor)"
        )
    if est.kind == "ekf" and (sens is None or sens.position is None):
        raise ValueError(
            "estimator.kind = 'ekf' needs a position source: add [sensors.position] "
            "(kind = 'mocap' or 'gnss')"
        )
    if sens is not None and sens.encoder is not None and not load_attached:
        raise ValueError("sensors.encoder: no load is attached (params.load_attached): nothing to measure")

    def whole(seconds: float, what: str) -> None:
        n = seconds / dt
        if abs(n - round(n)) > 1e-9 * max(n, 1.0) or (what.endswith("rate") and round(n) < 1):
            raise ValueError(f"{what}: must give a whole number of steps dt = {dt} s ({seconds:g} s)")

    if est.kind == "ekf":
        whole(est.period, "estimator.period")
    if sens is None:
        return
    if sens.imu is not None:
        whole(1.0 / sens.imu.rate, "sensors.imu.rate")
        whole(sens.imu.latency, "sensors.imu.latency")
    if sens.position is not None:
        rate, *_, latency = sens.position.resolved()
        whole(1.0 / rate, "sensors.position.rate")
        whole(latency, "sensors.position.latency")
    if sens.encoder is not None:
        whole(1.0 / sens.encoder.rate, "sensors.encoder.rate")
        whole(sens.encoder.latency, "sensors.encoder.latency")
