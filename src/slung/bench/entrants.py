"""Who flies the bench: the built-in controllers and anti-swing methods, the LQR designed in
python-control, and any user controller or Gymnasium policy.

An :class:`Entrant` either changes a task's scenario (``apply``: a built-in, a method, gains),
builds a controller object for it (``controller``: flown by ``slung.simulate``), or is a
``policy`` (obs -> action) flown through the Gymnasium env's action modes on the env families.
"""

from __future__ import annotations

import copy
import importlib
import importlib.util
import inspect
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from slung.bench.families import FAMILIES
from slung.control.flc import WIND_GAINS
from slung.params import Params
from slung.scenarios.schema import Scenario

__all__ = [
    "ENTRANTS",
    "Entrant",
    "builtin_names",
    "controller_entrant",
    "policy_entrant",
    "resolve",
]


class EntrantError(ValueError):
    """An entrant that cannot be flown (one line)."""


@dataclass(frozen=True)
class Entrant:
    """One contestant of the bench.

    ``apply(data) -> data``: the task's scenario data as this entrant flies it; ``controller(sc)``:
    a controller object for the validated scenario (None: the scenario's own); ``policy(obs) ->
    action``: flown in the env (``action`` its mode) on the env families; ``families``: the
    families it enters (None: every scenario family but rotor-failure, and the env families if it
    has a policy)."""

    name: str
    description: str
    apply: Callable[[dict[str, Any]], dict[str, Any]] | None = None
    controller: Callable[[Scenario], Any] | None = None
    policy: Callable[[np.ndarray], Any] | None = None
    action: str = "residual"
    families: tuple[str, ...] | None = None
    needs: str | None = None
    """The optional extra it needs (``control``, ``gym``), or None."""

    def missing(self) -> str | None:
        """``pip install 'slung[extra]'`` when the extra it needs is not installed, else None."""
        if self.needs is None:
            return None
        module = {"control": "control", "gym": "gymnasium"}[self.needs]
        try:
            found = importlib.util.find_spec(module) is not None
        except (ImportError, ValueError):
            found = False
        return None if found else f"pip install 'slung[{self.needs}]'"

    def enters(self, family: str, env: bool) -> bool:
        if self.families is not None:
            return family in self.families
        if FAMILIES[family].coop:  # only the cooperative entrants, which name it
            return False
        if env:
            return self.policy is not None
        return self.policy is None and family != "rotor-failure"

    def scenario(self, data: dict[str, Any]) -> dict[str, Any]:
        """The task's scenario data as this entrant flies it."""
        return self.apply(copy.deepcopy(data)) if self.apply is not None else data


def _controller(kind: str, **extra: Any) -> Callable[[dict[str, Any]], dict[str, Any]]:
    """Fly the task with the built-in ``kind`` (the task's nominal-model overrides kept)."""

    def apply(data: dict[str, Any]) -> dict[str, Any]:
        nominal = data.get("controller", {}).get("nominal")
        data["controller"] = {"kind": kind, **copy.deepcopy(extra)}
        if nominal is not None:
            data["controller"]["nominal"] = nominal
        return data

    return apply


def _with(
    base: Callable[[dict[str, Any]], dict[str, Any]],
    then: Callable[[dict[str, Any]], dict[str, Any]] | None = None,
    **sections: Any,
) -> Callable[..., dict[str, Any]]:
    """``base``, then ``then``, then the given top-level sections (``trajectory`` entries merged in)."""

    def apply(data: dict[str, Any]) -> dict[str, Any]:
        data = base(data)
        if then is not None:
            data = then(data)
        for key, value in sections.items():
            if key == "trajectory":
                data["trajectory"] = {**data["trajectory"], **value}
            else:
                data[key] = copy.deepcopy(value)
        return data

    return apply


WIND_CABLE_FF = 0.5
"""``cable_ff`` of ``flc-wind-zvdd``: the middle of the range (0.3-0.7) that lost no task the
wind gains complete on the turbulence tuning seeds 0-99 (docs/bench.md)."""

PLAN_GAINS = {"tilt_rate_max": 2.0, "tilt_acc_max": 2.0}
"""The command filter a load-path plan needs (docs/antiswing.md)."""


def _load_route(data: dict[str, Any]) -> dict[str, Any]:
    """The task's vehicle route as the load's route (the points a cable length and the hook
    below), flown with ``plan = "load"``."""
    params = Params(**{**data.get("params", {}), **data.get("controller", {}).get("nominal", {})})
    drop = params.L - params.hook_offset[2]  # where the controller's model hangs the load
    traj = data["trajectory"]
    if traj.get("kind") != "route" or traj.get("pickup") or traj.get("set_down"):
        return data  # the schema refuses a plan it cannot make, in one line
    lower = lambda p: [p[0], p[1], round(p[2] - drop, 6)]  # noqa: E731
    data["trajectory"] = {
        **traj,
        "plan": "load",
        "start": lower(traj["start"]),
        "waypoints": [lower(w) for w in traj["waypoints"]],
    }
    return data


def _zero_residual(obs: np.ndarray) -> np.ndarray:
    """The FLC under the env's residual mode, unchanged."""
    return np.zeros(4)


def _lqr(sc: Scenario) -> Any:
    from slung.bench.lqr import LQRController

    return LQRController(sc.nominal_params)


SCENARIO_FAMILIES = tuple(name for name, f in FAMILIES.items() if not f.env and not f.coop)
COOP_FAMILIES = tuple(name for name, f in FAMILIES.items() if f.coop)


def _coop(kind: str) -> Callable[[dict[str, Any]], dict[str, Any]]:
    """Fly a cooperative task with the cooperative controller ``kind``."""

    def apply(data: dict[str, Any]) -> dict[str, Any]:
        data["controller"] = {"kind": kind}
        return data

    return apply


NNFLC_AUG_GAINS = {"nn": {"model": "nominal"}}
"""The NN-FLC as an augmentation of the FLC (docs/controllers.md)."""
_flc = _controller("flc")
_nnflc = _controller("nnflc")
ENTRANTS: dict[str, Entrant] = {
    e.name: e
    for e in (
        Entrant(
            "flc",
            "the thesis FLC, no anti-swing (also on rotor-failure, where it has no fault law)",
            _flc,
            families=SCENARIO_FAMILIES,
        ),
        Entrant(
            "flc-i",
            "the FLC with integral action (Ki = 0.3 /s^3 on x, y, z)",
            _controller("flc", gains={"Ki": 0.3, "Ki_z": 0.3}),
        ),
        Entrant(
            "flc-wind", "the FLC with its wind gains (docs/wind.md)", _controller("flc", gains=WIND_GAINS)
        ),
        Entrant(
            "flc-wind-zvdd",
            "the FLC with its wind gains, half the swing's pull compensated (cable_ff) and a ZVDD "
            "shaper (docs/controllers.md)",
            _with(
                _controller("flc", gains={**WIND_GAINS, "cable_ff": WIND_CABLE_FF}),
                antiswing={"enabled": True, "method": "zvdd"},
            ),
        ),
        Entrant("nnflc", "the NN-FLC (online network on the FLC)", _nnflc),
        Entrant(
            "nnflc-aug",
            "the NN-FLC on the FLC's nominal model, its network learning the model's error",
            _controller("nnflc", gains=NNFLC_AUG_GAINS),
        ),
        Entrant(
            "flc-tdf", "the FLC with the default delayed feedback", _with(_flc, antiswing={"enabled": True})
        ),
        Entrant(
            "nnflc-tdf",
            "the NN-FLC with the default delayed feedback",
            _with(_nnflc, antiswing={"enabled": True}),
        ),
        Entrant(
            "flc-zv", "the FLC with a ZV shaper", _with(_flc, antiswing={"enabled": True, "method": "zv"})
        ),
        Entrant(
            "flc-zvd", "the FLC with a ZVD shaper", _with(_flc, antiswing={"enabled": True, "method": "zvd"})
        ),
        Entrant(
            "flc-zvdd",
            "the FLC with a ZVDD shaper",
            _with(_flc, antiswing={"enabled": True, "method": "zvdd"}),
        ),
        Entrant(
            "flc-ei", "the FLC with an EI shaper", _with(_flc, antiswing={"enabled": True, "method": "ei"})
        ),
        Entrant(
            "coop",
            "the cooperative controller: one payload loop, its force shared over the cables "
            "(docs/cooperative.md)",
            _coop("cooperative"),
            families=COOP_FAMILIES,
        ),
        Entrant(
            "coop-decentralized",
            "each vehicle an FLC on its own share of the payload's reference (docs/cooperative.md)",
            _coop("decentralized"),
            families=COOP_FAMILIES,
        ),
        Entrant(
            "flc-plan",
            "the FLC on the load-path plan (differential flatness) of the task's route, "
            "lowered to where the load hangs",
            _with(_controller("flc", gains=PLAN_GAINS), _load_route),
        ),
        Entrant(
            "lqr",
            "an LQR on the hover linearization, designed with python-control (200 Hz)",
            _with(_flc, control_period=0.005),
            controller=_lqr,
            needs="control",
        ),
        Entrant(
            "ftc",
            "the FLC, then the thesis fault-tolerant law after a rotor loss",
            _controller("ftc", detection_delay=0.1),
            families=("rotor-failure",),
        ),
        Entrant(
            "relaxed",
            "the FLC, then the relaxed hover after a rotor loss",
            _controller("relaxed", detection_delay=0.1),
            families=("rotor-failure",),
        ),
        Entrant("flc-env", "the FLC through the env (zero residual)", policy=_zero_residual, needs="gym"),
    )
}
"""The built-in entrants, by name."""


def builtin_names() -> list[str]:
    return list(ENTRANTS)


def controller_entrant(name: str, make: Callable[[Scenario], Any] | Any, description: str = "") -> Entrant:
    """An entrant flying a user controller on the scenario families: ``make(scenario)`` returns
    a controller (``init``/``step`` or a ``CompiledController``), or pass the controller itself."""
    factory = make if not hasattr(make, "step") else (lambda sc: make)
    return Entrant(name, description or f"user controller {name}", controller=factory)


def policy_entrant(
    name: str, policy: Callable[[np.ndarray], Any], action: str = "residual", description: str = ""
) -> Entrant:
    """An entrant flying ``policy(obs) -> action`` (4 numbers in [-1, 1]) through the env's
    ``action`` mode (residual, rates, thrusts) on the env families."""
    from slung.envs.config import ACTIONS

    if action not in ACTIONS:
        raise EntrantError(f"entrant {name}: action mode {action!r} is not one of {', '.join(ACTIONS)}")
    return Entrant(
        name, description or f"user policy {name} ({action})", policy=policy, action=action, needs="gym"
    )


def _import(ref: str) -> Any:
    """``module:attr`` or ``path/to/file.py:attr``."""
    where, _, attr = ref.rpartition(":")
    if not where or not attr:
        raise EntrantError(
            f"entrant {ref!r}: not a built-in ({', '.join(ENTRANTS)}) nor module:name / file.py:name"
        )
    try:
        if where.endswith(".py"):
            path = Path(where)
            if not path.is_file():
                raise EntrantError(f"entrant {ref!r}: no file {where}")
            spec = importlib.util.spec_from_file_location(f"slung_bench_user_{path.stem}", path)
            module = importlib.util.module_from_spec(spec)  # type: ignore[arg-type]
            spec.loader.exec_module(module)  # type: ignore[union-attr]
        else:
            module = importlib.import_module(where)
    except EntrantError:
        raise
    except Exception as exc:  # a user's module that fails to import: its error, on one line
        raise EntrantError(
            f"entrant {ref!r}: importing {where} failed: {type(exc).__name__}: {exc}"
        ) from None
    if not hasattr(module, attr):
        raise EntrantError(f"entrant {ref!r}: {where} has no {attr!r}")
    return getattr(module, attr)


def resolve(ref: str | Entrant, action: str | None = None) -> Entrant:
    """An entrant from a built-in name, ``module:name``/``file.py:name`` (an Entrant, a
    controller, a controller class taking the nominal ``Params``, or a policy callable), or an
    :class:`Entrant` itself."""
    if isinstance(ref, Entrant):
        return ref
    if ref in ENTRANTS:
        return ENTRANTS[ref]
    obj = _import(ref)
    name = ref.rpartition(":")[2]
    if isinstance(obj, Entrant):
        return obj
    if hasattr(obj, "step") and not inspect.isclass(obj):
        return controller_entrant(name, obj)
    if inspect.isclass(obj) and hasattr(obj, "step"):
        return controller_entrant(name, lambda sc: obj(sc.nominal_params))
    if callable(obj):
        return policy_entrant(name, obj, action or getattr(obj, "action_mode", "residual"))
    raise EntrantError(f"entrant {ref!r}: neither a controller (init/step), a controller class nor a policy")
