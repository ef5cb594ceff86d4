"""Validated physical parameters of the quadrotor and its slung load.

Defaults are thesis Tables 3.1 (vehicle) and 3.2 (load) plus the assumed values of
assumed values (docs/physics.md, Parameters). Every field states its unit and its source. SI units throughout.
"""

from __future__ import annotations

import math
import tomllib
from pathlib import Path
from typing import Any

from pydantic import BaseModel, ConfigDict, Field, ValidationError, field_validator, model_validator

__all__ = ["Params", "ParamsError", "format_validation_error"]


class ParamsError(ValueError):
    """Invalid parameters or configuration; the message names the field and the rule."""


_NESTED = "invalid parameters: "


def format_validation_error(exc: ValidationError, prefix: str = "") -> str:
    """One line per problem: ``field: rule``, without pydantic's boilerplate."""
    lines = []
    for err in exc.errors():
        loc = ".".join(str(p) for p in err["loc"])
        msg = err["msg"]
        if err["type"] == "extra_forbidden":
            msg = "unknown key (not a parameter of this table)"
        msg = msg.removeprefix("Value error, ")
        if msg.startswith(_NESTED):  # a nested Params reports its own fields: re-root them
            for part in msg.removeprefix(_NESTED).split("; "):
                lines.append(f"{prefix}{loc}.{part}" if loc else f"{prefix}{part}")
            continue
        lines.append(f"{prefix}{loc}: {msg}" if loc else f"{prefix}{msg}")
    return "; ".join(lines)


def _positive(v: float, info: Any) -> float:
    if not v > 0.0:
        raise ValueError(f"must be > 0 (got {v})")
    return v


def _non_negative(v: float, info: Any) -> float:
    if not v >= 0.0:
        raise ValueError(f"must be >= 0 (got {v})")
    return v


class Params(BaseModel):
    """Vehicle and load parameters (immutable).

    Build with keyword overrides, ``Params(m=2.5)``, or from TOML with :meth:`from_toml`.
    Invalid values raise :class:`ParamsError` naming the field and the rule.
    """

    model_config = ConfigDict(frozen=True, extra="forbid", allow_inf_nan=False)

    # --- vehicle (thesis Table 3.1) ---
    m: float = Field(2.0, description="vehicle mass [kg] (thesis Table 3.1)")
    l: float = Field(0.205, description="arm length, CG to rotor hub [m] (thesis Table 3.1)")
    Ixx: float = Field(1.25, description="roll moment of inertia [kg m^2] (thesis Table 3.1)")
    Iyy: float = Field(1.25, description="pitch moment of inertia [kg m^2] (thesis Table 3.1)")
    Izz: float = Field(2.5, description="yaw moment of inertia [kg m^2] (thesis Table 3.1)")
    I_r: float = Field(3.36e-3, description="rotor moment of inertia [kg m^2] (thesis Table 3.1)")
    k_t: float = Field(0.95, description="translational drag coefficient [N s/m] (thesis Table 3.1)")
    k_r: float = Field(0.105, description="rotational drag coefficient [N m s/rad] (thesis Table 3.1)")
    g: float = Field(9.81, description="gravitational acceleration, >= 0 [m/s^2] (thesis Table 3.1)")
    b: float = Field(3.0e-5, description="rotor thrust coefficient T = b Omega^2 [N s^2/rad^2] (assumed)")
    d: float = Field(0.011, description="rotor yaw-torque to thrust ratio [m] (assumed)")
    thrust_max: float = Field(15.0, description="maximum thrust of one rotor [N] (assumed)")
    reversible: tuple[bool, bool, bool, bool] = Field(
        (False, False, False, False),
        description="rotors 1..4 whose motors can reverse and push down (assumed: none)",
    )
    thrust_reverse_max: float = Field(
        0.0, description="largest reverse (downward) thrust of a reversible rotor [N] (assumed)"
    )
    # --- load (thesis Table 3.2) ---
    m_L: float = Field(1.0, description="load mass [kg] (thesis Table 3.2)")
    L: float = Field(2.0, description="cable length, hook to load [m] (thesis Table 3.2)")
    rho: float = Field(1.2, description="air density [kg/m^3] (thesis Table 3.2)")
    S_L: float = Field(0.8, description="equivalent flat-plate area of the load [m^2] (thesis Table 3.2)")
    hook_offset: tuple[float, float, float] = Field(
        (0.0, 0.0, -0.1), description="hook position from the CG, body FLU axes [m] (assumed)"
    )
    load_drag: bool = Field(True, description="aerodynamic drag on the load on/off (physics.md L2)")
    load_attached: bool = Field(True, description="whether the slung load hangs from the hook")

    @field_validator("m", "l", "Ixx", "Iyy", "Izz", "b", "thrust_max", "m_L", "L")
    @classmethod
    def _check_positive(cls, v: float, info: Any) -> float:
        return _positive(v, info)

    @field_validator("g", "I_r", "k_t", "k_r", "d", "rho", "S_L", "thrust_reverse_max")
    @classmethod
    def _check_non_negative(cls, v: float, info: Any) -> float:
        return _non_negative(v, info)

    @model_validator(mode="after")
    def _check_reversible(self) -> Params:
        if any(self.reversible) and self.thrust_reverse_max == 0.0:
            raise ValueError(
                "thrust_reverse_max: a rotor is declared reversible, so give its reverse thrust (> 0)"
            )
        return self

    @model_validator(mode="after")
    def _check_hover_feasible(self) -> Params:
        weight = self.total_mass * self.g
        if 4.0 * self.thrust_max <= weight:
            raise ValueError(
                f"thrust_max: four rotors at {self.thrust_max} N cannot hover the "
                f"{self.total_mass:g} kg vehicle plus load (need > {weight / 4:.3f} N per rotor)"
            )
        return self

    def __init__(self, **data: Any) -> None:
        try:
            super().__init__(**data)
        except ValidationError as exc:
            raise ParamsError(_NESTED + format_validation_error(exc)) from None

    @property
    def total_mass(self) -> float:
        """Vehicle plus attached load [kg]."""
        return self.m + (self.m_L if self.load_attached else 0.0)

    @property
    def T_L(self) -> float:
        """Small-angle pendulum period of the load with the hook held, 2 pi sqrt(L/g) [s]
        (infinite without gravity: the load does not swing back)."""
        return 2.0 * math.pi * math.sqrt(self.L / self.g) if self.g > 0.0 else math.inf

    def replace(self, **changes: Any) -> Params:
        """A copy with some fields changed (validated again)."""
        return Params(**{**self.model_dump(), **changes})

    # --- TOML ---
    @classmethod
    def from_toml(cls, path: str | Path) -> Params:
        """Read parameters from a TOML file (a flat table of the fields; missing fields default)."""
        try:
            data = tomllib.loads(Path(path).read_text())
        except (OSError, tomllib.TOMLDecodeError) as exc:
            raise ParamsError(f"cannot read parameters from {path}: {exc}") from None
        return cls(**data)

    def to_toml(self) -> str:
        """The parameters as TOML text, one commented line per field."""
        lines = ["# slung parameters (SI units)"]
        for name, field in type(self).model_fields.items():
            lines.append(f"{name} = {_toml_value(getattr(self, name))}  # {field.description}")
        return "\n".join(lines) + "\n"

    def save(self, path: str | Path) -> None:
        """Write :meth:`to_toml` to ``path`` (atomically: a partial file is never left)."""
        path = Path(path)
        tmp = path.with_suffix(path.suffix + ".tmp")
        tmp.write_text(self.to_toml())
        tmp.replace(path)


def _toml_value(v: Any) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, (tuple, list)):
        return "[" + ", ".join(_toml_value(e) for e in v) + "]"
    return repr(float(v))
