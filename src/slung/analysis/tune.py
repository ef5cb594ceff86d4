"""Tuning the delayed-feedback anti-swing (``slung tune antiswing``): the gain k, the delay
tau / T_L and the velocity term for a scenario's closed loop.

1. The linear model (b) (``slung.analysis``) over a grid of (k, tau / T_L), with and without the
   velocity term: the point of fastest swing decay starts each search.
2. Nelder-Mead in simulation from there, on the cost
   J = excess swing RMS / none's + 0.5 after-stop residual / none's,
   plus 10 for a run that fails its task or tracks worse than ``track_max`` (0.15 m RMS); with
   ``robust = N`` the cost is the mean over N draws of load mass x U(0.5, 1.5) and cable
   x U(0.8, 1.2) that the controller does not know (it keeps the scenario's nominal values).
The result: the tuned (k, tau, velocity), its cost against none's (1.5 by construction) and the
default preset's, and the ``[antiswing]`` table to paste.
"""

from __future__ import annotations

import math
import os
from collections.abc import Callable
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from typing import Any

import numpy as np

from slung.analysis.antiswing import closed_loop_root
from slung.scenarios.schema import Scenario

__all__ = ["TuneResult", "linear_start", "tune_antiswing"]

TRACK_MAX = 0.15
"""Tracking RMS above this [m] is penalised."""


@dataclass(frozen=True)
class TuneResult:
    k: float
    tau: float  # fraction of T_L
    velocity: bool
    cost: float
    cost_default: float
    metrics: dict[str, dict[str, float]]  # none / default / tuned: mean metrics over the draws
    evaluations: int

    def toml(self) -> str:
        return (
            '[antiswing]\nenabled = true\nmethod = "tdf"\n'
            f"k = {self.k:.4f}\ntau = {self.tau:.4f}   # fraction of T_L\n"
            f"velocity = {str(self.velocity).lower()}\n"
        )


def linear_start(sc: Scenario, velocity: bool) -> tuple[float, float, float]:
    """(k, tau / T_L, Re s_max [1/s]) of fastest decay of model (b) for the scenario's nominal
    parameters and FLC gains over k in 0.05..0.6, tau / T_L in 0..0.6."""
    p = sc.nominal_params
    gains = getattr(sc.controller, "gains", None)
    best = (0.0, 0.0, math.inf)
    for k in np.linspace(0.05, 0.6, 12):
        for f in np.linspace(0.0, 0.6, 13):
            re = closed_loop_root(float(k), float(f) * p.T_L, velocity, p, gains).real
            if re < best[2]:
                best = (float(k), float(f), float(re))
    return best


def _draws(sc: Scenario, robust: int, seed: int) -> list[Scenario]:
    if robust <= 0:
        return [sc]
    rng = np.random.default_rng(seed)
    nominal = {"m_L": sc.nominal_params.m_L, "L": sc.nominal_params.L}
    out = []
    for _ in range(robust):
        data = sc.model_dump(mode="json")
        data["params"] = {**data["params"], "m_L": nominal["m_L"] * rng.uniform(0.5, 1.5),
                          "L": nominal["L"] * rng.uniform(0.8, 1.2)}  # fmt: skip
        data["controller"] = {
            **data["controller"],
            "nominal": {**data["controller"].get("nominal", {}), **nominal},
        }
        out.append(Scenario.from_dict(data, source=f"{sc.name} (a robust draw)"))
    return out


def _with(sc: Scenario, antiswing: dict[str, Any]) -> Scenario:
    data = sc.model_dump(mode="json")
    data["antiswing"] = antiswing
    return Scenario.from_dict(data, source=sc.name)


def tune_antiswing(
    sc: Scenario, robust: int = 0, seed: int = 0, max_evals: int = 40,
    progress: Callable[[str], None] | None = None, threads: int | None = None,
) -> TuneResult:  # fmt: skip
    """Tune the TDF for ``sc`` (see the module's docstring)."""
    from slung.control.flc import FLCGains
    from slung.simulation import simulate

    if not isinstance(getattr(sc.controller, "gains", None), FLCGains):
        raise ValueError(
            f"{sc.name}: tuning needs the FLC or the NN-FLC (their linear model), not '{sc.controller.kind}'"
        )
    if not sc.params.load_attached:
        raise ValueError(f"{sc.name}: no load is attached: nothing swings")
    draws = _draws(sc, robust, seed)
    pool = ThreadPoolExecutor(threads or os.cpu_count() or 1)

    def flown(antiswing: dict[str, Any]) -> list[tuple[bool, dict[str, float]]]:
        runs = pool.map(lambda d: simulate(_with(d, antiswing)), draws)
        return [(r.status.ok, r.metrics()) for r in runs]

    try:
        none = flown({"enabled": False})
        if any(not ok for ok, _ in none):
            raise ValueError(f"{sc.name}: the flight fails without anti-swing; nothing to tune against")

        def cost(runs: list[tuple[bool, dict[str, float]]]) -> float:
            total = 0.0
            for (ok, m), (_, m0) in zip(runs, none, strict=True):
                total += m["excess_swing_rms"] / m0["excess_swing_rms"]
                total += 0.5 * m["after_stop_residual"] / max(m0["after_stop_residual"], 1e-9)
                if not ok or m["rms_error"] > TRACK_MAX:
                    total += 10.0
            return total / len(runs)

        evals = 0
        best: tuple[float, float, float, bool] = (math.inf, 0.0, 0.0, False)
        from scipy.optimize import minimize

        for velocity in (False, True):
            k0, f0, re = linear_start(sc, velocity)
            if progress is not None:
                progress(
                    f"linear model, velocity {velocity}: k = {k0:.2f}, tau = {f0:.2f} T_L, Re s = {re:.3f}"
                )

            def f(z: np.ndarray, velocity: bool = velocity) -> float:
                nonlocal evals, best
                k, tau = float(np.clip(z[0], 0.0, 0.9)), float(np.clip(z[1], 0.0, 1.0))
                evals += 1
                c = cost(flown({"enabled": True, "method": "tdf", "k": k, "tau": tau, "velocity": velocity}))
                if c < best[0]:
                    best = (c, k, tau, velocity)
                return c

            simplex = [[k0, f0], [k0 + 0.08, f0], [k0, f0 + 0.08]]
            minimize(
                f,
                np.array([k0, f0]),
                method="Nelder-Mead",
                options={"maxfev": max_evals, "initial_simplex": simplex},
            )
        c, k, tau, velocity = best
        default = flown({"enabled": True, "method": "tdf", "preset": "default"})
        tuned = flown({"enabled": True, "method": "tdf", "k": k, "tau": tau, "velocity": velocity})
    finally:
        pool.shutdown(cancel_futures=True)

    def mean(runs: list[tuple[bool, dict[str, float]]]) -> dict[str, float]:
        keys = ("excess_swing_rms", "after_stop_residual", "swing_peak", "rms_error")
        return {key: float(np.mean([m[key] for _, m in runs])) for key in keys}

    return TuneResult(k, tau, velocity, c, cost(default), {"none": mean(none), "default": mean(default),
                      "tuned": mean(tuned)}, evals)  # fmt: skip
