"""What the NN-FLC's network earns: every uncertainty case with every learning ablation and the
classical baselines, on the bundled square and on a figure-eight none of them was set up on.

Methods: the product network (``nn.outer``, ``F_attitude``: docs/controllers.md) with
``learning`` full / output / bias / off; the thesis's network (inner loop only, one rate F);
the FLC on the same nominal model; the FLC with outer-loop and altitude integral action.
Metrics per run: status, position RMS (the engine's ``rms_error``: RMS over the flight of the
distance between the CG and the reference), attitude RMS (RMS of the distance of (phi, theta)
from the outer loop's commands (phi_d, theta_d)), and for the networks
:func:`slung.analysis.nn.learning_metrics` (learned output against the model error it is meant
to cancel, per channel, from 10 s on).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

import numpy as np

from slung._threads import thread_map
from slung.analysis.nn import learning_metrics
from slung.scenarios.schema import Scenario, load

__all__ = ["CASES", "METHODS", "ROUTES", "case_scenario", "run_study", "stressed_correlation"]

CASES = {
    "param-change-nnflc": ("mass x 2", ("z",)),
    "inertia-change-nnflc": ("inertias x 2", ("phi", "theta")),
    "drag-nnflc": ("body drag x 3", ("x", "y")),
    "load-unmodelled-nnflc": ("unmodelled 1 kg load", ("x", "y")),
    "wind-nnflc": ("3 m/s wind + light turbulence", ("x", "y")),
}
"""Bundled case -> (what differs, the channels it stresses)."""

PRODUCT_NN = {"outer": True, "F_attitude": 2.0, "climb_feedforward": True}
METHODS = ("full", "output", "bias", "off", "thesis NN", "FLC", "FLC + integral")
ROUTES = ("square", "eight")
EIGHT = {"kind": "eight", "size": 4.0, "period": 20.0, "loops": 2, "ramp": 4.0, "altitude": 5.0,
         "start_altitude": 5.0, "takeoff_duration": 5.0, "dwell": 5.0, "final_hover": 15.0,
         "t_start": 1.0}  # fmt: skip
"""The cross-check route: two loops of a faster figure-eight (no case was set up on it)."""


def case_scenario(case: str, method: str, route: str = "square") -> Scenario:
    """The bundled ``case`` flown by ``method`` on ``route`` (same plant, nominal model, limits)."""
    data = load(case).model_dump()
    ctrl = data["controller"]
    nn = {**ctrl["gains"]["nn"]}
    base = {"vz_max": 3.0}
    nominal = ctrl.get("nominal", {})
    if method in ("full", "output", "bias", "off"):
        nn.update(PRODUCT_NN, learning=method)
        data["controller"] = {"kind": "nnflc", "nominal": nominal, "gains": {**base, "nn": nn}}
    elif method == "thesis NN":
        nn.update(outer=False, F_attitude=None, climb_feedforward=False, learning="full")
        data["controller"] = {"kind": "nnflc", "nominal": nominal, "gains": {**base, "nn": nn}}
    elif method == "FLC":
        data["controller"] = {"kind": "flc", "nominal": nominal, "gains": base}
    elif method == "FLC + integral":
        data["controller"] = {"kind": "flc", "nominal": nominal, "gains": {**base, "Ki": 0.5, "Ki_z": 0.5}}
    else:
        raise ValueError(f"unknown method {method!r} (methods: {', '.join(METHODS)})")
    if route == "eight":
        data["trajectory"] = dict(EIGHT)
        data["duration"] = 70.0
    elif route != "square":
        raise ValueError(f"unknown route {route!r} (routes: {', '.join(ROUTES)})")
    data["name"] = f"{case} [{method}, {route}]"
    return Scenario.from_dict(data)


def _attitude_rms(result) -> float:
    e2 = (result["phi"] - result["phi_d"]) ** 2 + (result["theta"] - result["theta_d"]) ** 2
    return float(np.sqrt(np.mean(e2)))


def run_study(
    cases: tuple[str, ...] = tuple(CASES), methods: tuple[str, ...] = METHODS,
    routes: tuple[str, ...] = ROUTES, on_run: Callable[[str], None] | None = None, threads: int = 2,
    keep: dict[tuple[str, str, str], Any] | None = None,
) -> list[dict[str, Any]]:  # fmt: skip
    """One row per (case, route, method): status, position and attitude RMS [m, rad], and the
    learning metrics for the networks. Runs fly in ``threads`` threads (the compiled loop
    releases the GIL; the rows are the same for any count). ``keep``: a dict whose keys name
    runs to keep; their (scenario, result) pairs are stored there."""
    from slung.simulation import simulate

    keys = [(case, route, method) for case in cases for route in routes for method in methods]

    def one(key: tuple[str, str, str]) -> dict[str, Any]:
        case, route, method = key
        sc = case_scenario(case, method, route)
        if on_run is not None:
            on_run(sc.name)
        r = simulate(sc)
        row: dict[str, Any] = {
            "case": case, "route": route, "method": method, "status": r.status.name,
            "position_rms": r.metrics()["rms_error"], "attitude_rms": _attitude_rms(r),
        }  # fmt: skip
        if sc.controller.kind == "nnflc":
            row.update(learning_metrics(r, sc))
        if keep is not None and key in keep:
            keep[key] = (sc, r)
        return row

    if threads <= 1:
        return [one(k) for k in keys]
    return thread_map(one, keys, threads)


def stressed_correlation(row: dict[str, Any]) -> float:
    """The smallest learned-vs-true correlation over the channels the row's case stresses (nan
    when the method has no such output, e.g. the thesis network's x, y)."""
    keys = [f"corr_{c}" for c in CASES[row["case"]][1]]
    return min(row[k] for k in keys) if all(k in row for k in keys) else math.nan
