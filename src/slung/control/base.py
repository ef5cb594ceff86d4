"""The controller contract. This module knows none of the controllers that fulfil it.

A controller is sampled every ``control_period`` with zero-order hold. All its memory lives in
an explicit state array: ``init(params) -> state`` and ``step(state, t, x, ref) -> (state, cmd)``,
with ``cmd = (u [N], tau_p, tau_q, tau_r [N m])`` before the mixer and thrust limits. An
optional ``signals`` mapping names the auxiliary outputs it logs, with their units.

A compiled controller's kernel has the signature ``step(c, state, t, x, ref, cmd, aux)``:
``c`` its flat parameter array, ``state`` its state (updated in place), ``t`` [s], ``x`` the 16
plant states, ``ref`` the 12 reference entries (``slung.trajectory.REF_NAMES``), ``cmd`` the 4
outputs and ``aux`` the ``NAUX`` logged signals (written in place). The built-ins
(``control/registry.py``) run it inside the compiled loop; so does a user's
:class:`~slung.control.compiled.CompiledController`.

Every built-in's scenario table (``[controller]``) is a :class:`ControllerSpec` subclass with
a ``kind`` literal, its ``gains`` and a ``build`` method.
"""

from __future__ import annotations

from typing import Any, ClassVar, Protocol, runtime_checkable

import numpy as np
from pydantic import BaseModel, ConfigDict, Field

from slung.params import Params

__all__ = ["EXTERNAL", "NAUX", "Controller", "ControllerSpec", "RotorFailureInfo"]

EXTERNAL = -1
"""``kind`` of a controller sampled from Python."""

NAUX = 20
"""Auxiliary controller outputs logged each sample (e.g. phi_d, theta_d)."""

RotorFailureInfo = tuple[int, float]
"""(rotor number 1..4, failure time [s]) of a scenario's rotor failure."""


@runtime_checkable
class Controller(Protocol):
    """What :func:`slung.simulate` needs of a controller."""

    def init(self, params: Params) -> np.ndarray: ...

    def step(
        self, state: np.ndarray, t: float, x: np.ndarray, ref: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray]: ...


class ControllerSpec(BaseModel):
    """Base of the ``[controller]`` tables: the nominal-parameter overrides every controller has.

    Subclasses add ``kind: Literal[...]`` and ``gains`` and implement :meth:`build`;
    ``needs_rotor_failure`` marks a controller that exists to tolerate one.
    """

    model_config = ConfigDict(frozen=True, extra="forbid", allow_inf_nan=False)
    needs_rotor_failure: ClassVar[bool] = False
    controller: ClassVar[type]
    """The controller class :meth:`build` makes: ``controller(nominal, gains, control_period)``."""

    nominal: dict[str, Any] = Field(
        default_factory=dict,
        description="overrides of the plant parameters that the controller believes (its own copy)",
    )

    def check_rotor_failure(self, failure: RotorFailureInfo | None) -> None:
        """Raise ValueError when the scenario's rotor failure does not suit this controller."""
        if self.needs_rotor_failure and failure is None:
            raise ValueError(f"controller: kind '{self.kind}' needs an events.rotor_failure to tolerate")

    def check_timing(self, control_period: float) -> None:
        """Raise ValueError when a gain's period does not suit the control period [s]."""

    def build(self, nominal: Params, control_period: float, failure: RotorFailureInfo | None) -> Controller:
        """The controller on its nominal parameters (``failure``: the scenario's rotor failure)."""
        return self.controller(nominal, self.gains, control_period)


NOMINAL_FIELDS = (
    ("M", 1, "kg"),  # total mass m + m_L
    ("g", 1, "m/s^2"),
    ("Ixx", 1, "kg m^2"),
    ("Iyy", 1, "kg m^2"),
    ("Izz", 1, "kg m^2"),
    ("k_t", 1, "N s/m"),
    ("k_r", 1, "N m s/rad"),
)
"""The nominal model a built-in's parameter array starts with (``slung.layout`` fields)."""
