"""Monte Carlo and parameter sweeps over a scenario (docs/sweeps.md): the sweep file
(:class:`SweepSpec`, :func:`load_sweep_spec`), one run rebuilt alone (:func:`scenario_of`),
running them in threads or on Dask (:func:`run_sweep`) into a store that survives a kill,
and the result as one ``xarray.Dataset`` (:func:`load_sweep`).

The runner and the store (which import xarray, 0.3 s) load on first use, so that reading a
sweep file (``slung scenarios`` lists the bundled ones) does not import them."""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Any

from slung.sweep.spec import SweepSpec, load_sweep_spec, scenario_of

if TYPE_CHECKING:
    from slung.sweep.runner import run_sweep
    from slung.sweep.store import load_sweep

__all__ = ["SweepSpec", "load_sweep", "load_sweep_spec", "run_sweep", "scenario_of"]

_LAZY = {"run_sweep": "slung.sweep.runner", "load_sweep": "slung.sweep.store"}


def __getattr__(name: str) -> Any:  # as the package's own (slung/__init__.py)
    if name not in _LAZY:
        raise AttributeError(f"module 'slung.sweep' has no attribute {name!r}")
    value = getattr(importlib.import_module(_LAZY[name]), name)
    globals()[name] = value
    return value
