"""slung: a quadrotor with a cable-suspended load, the thesis controllers, fast simulation.

Public API (imported lazily, so ``slung --help`` stays quick)::

    slung.Params, slung.simulate, slung.load_result, slung.SimStatus, slung.Result,
    slung.Scenario, slung.scenarios (load / bundled), slung.plant
"""

from __future__ import annotations

import importlib
from typing import Any

from slung._cache_guard import ensure_fresh_cache

ensure_fresh_cache()  # before any kernel loads a possibly stale compiled cache (about 1 ms)

__all__ = [
    "Params",
    "ParamsError",
    "Result",
    "Scenario",
    "ScenarioError",
    "SimStatus",
    "load_result",
    "plant",
    "scenarios",
    "simulate",
]

_LAZY = {
    "Params": ("slung.params", "Params"),
    "ParamsError": ("slung.params", "ParamsError"),
    "Result": ("slung.simulation.result", "Result"),
    "load_result": ("slung.simulation.result", "load_result"),
    "Scenario": ("slung.scenarios.schema", "Scenario"),
    "ScenarioError": ("slung.scenarios.schema", "ScenarioError"),
    "SimStatus": ("slung.status", "SimStatus"),
    "simulate": ("slung.simulation", "simulate"),
    "scenarios": ("slung.scenarios", None),
    "plant": ("slung.plant", None),
}


def __getattr__(name: str) -> Any:
    if name not in _LAZY:
        raise AttributeError(f"module 'slung' has no attribute {name!r}")
    module, attr = _LAZY[name]
    mod = importlib.import_module(module)
    value = mod if attr is None else getattr(mod, attr)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(__all__)
