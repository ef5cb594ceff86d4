"""``simulate``: build the flat arrays from a validated scenario once, run the compiled loop."""

from __future__ import annotations

import json
import math
import os
from collections.abc import Callable
from importlib.metadata import PackageNotFoundError, version
from pathlib import Path

import numpy as np
import xarray as xr

from slung.control.antiswing import AntiSwing, shape_reference
from slung.control.base import NAUX, Controller
from slung.control.registry import kind_of
from slung.plant import layout as ix
from slung.plant.load import to_hook_angles
from slung.plant.model import params_array
from slung.scenarios.schema import Limits, Scenario, ScenarioError, load
from slung.simulation.loop import (
    ES_DONE,
    ES_K,
    ES_LIM_N,
    ES_NLOG,
    ES_ON_GROUND,
    ES_SAT_MAX,
    ES_SAT_N,
    ES_STATUS,
    ES_TRK_MAX,
    NES,
    NSCRATCH,
    run_loop,
)
from slung.simulation.metrics import compute_metrics
from slung.simulation.result import UNITS, Result
from slung.status import SimStatus
from slung.trajectory import REF_NAMES, Reference

__all__ = ["build_controller", "build_reference", "initial_state", "simulate", "task_verdict"]


def _version() -> str:
    try:
        return version("slung")
    except PackageNotFoundError:  # pragma: no cover - running from a source tree
        return "0+unknown"


def initial_state(sc: Scenario) -> np.ndarray:
    """The 16-entry initial state of a scenario (STATE_NAMES order)."""
    i = sc.initial
    return np.array(
        [*i.position, *i.attitude, *i.load_angles, *i.velocity, *i.rates, *i.load_rates],
        dtype=float,
    )


def build_controller(sc: Scenario) -> Controller:
    """The scenario's controller, on the controller's nominal parameters."""
    if not sc.nominal_params.g > 0.0:
        raise ScenarioError(
            f"controller: the built-in '{sc.controller.kind}' controller needs gravity (g > 0): it "
            "steers by tilting the thrust that carries the weight; without gravity pass a controller "
            "of your own (simulate(..., controller=...))"
        )
    try:
        return sc.controller.build(sc.nominal_params, sc.control_period, sc.rotor_failure)
    except ValueError as exc:  # e.g. a relaxed hover with no equilibrium for these parameters
        raise ScenarioError(f"controller: {exc}") from None


def build_reference(sc: Scenario) -> Reference:
    """The scenario's reference trajectory."""
    return sc.trajectory.build(sc.duration)


LOG_FLOATS = 1 + ix.NX + 4 + 4 + 3 + 12 + NAUX + 2
"""float64 values logged per sample (time, state, inputs, thrusts, load force, reference,
controller outputs, anti-swing corrections)."""


def _available_memory() -> int:
    """Bytes of memory available to this process now (MemAvailable; physical memory elsewhere)."""
    try:
        with open("/proc/meminfo") as f:
            for line in f:
                if line.startswith("MemAvailable:"):
                    return int(line.split()[1]) * 1024
    except OSError:  # pragma: no cover - not Linux
        pass
    try:  # pragma: no cover - not Linux
        return os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_AVPHYS_PAGES")
    except (ValueError, OSError, AttributeError):  # pragma: no cover
        return 2**63


def _check_log_memory(sc: Scenario, n_log: int) -> None:
    """Refuse a run whose logs (plus the result built from them, about 3x) cannot fit."""
    need = 3 * n_log * LOG_FLOATS * 8
    have = _available_memory()
    if need > have:
        raise ScenarioError(
            f"duration: {sc.duration:g} s logged every {sc.log_period:g} s needs about "
            f"{need / 2**30:.3g} GiB of memory, more than the {have / 2**30:.3g} GiB available; "
            "shorten duration or raise log_period"
        )


def _check_initial(x0: np.ndarray, sc: Scenario) -> None:
    from slung.plant.model import load_position

    if x0.shape != (ix.NX,):
        raise ScenarioError(f"initial state must have {ix.NX} entries, got shape {x0.shape}")
    bad = [n for n, v in zip(ix.STATE_NAMES, x0, strict=True) if not math.isfinite(v)]
    if bad:
        raise ScenarioError(f"initial state: non-finite value in {', '.join(bad)}")
    if x0[ix.Z] < 0.0:
        raise ScenarioError("initial state: the vehicle cannot start below the ground (z < 0)")
    if sc.params.load_attached and sc.limits.ground:
        z_load = load_position(x0, sc.params)[2]
        if z_load <= 0.0:
            raise ScenarioError(
                f"initial state: the load would start at z = {z_load:.3f} m, on or below the ground; "
                "the model has no resting load or slack cable, so start higher (z > L + hook drop)"
            )


def simulate(
    scenario: Scenario | str | Path,
    *,
    controller: Controller | None = None,
    reference: Reference | None = None,
    x0: np.ndarray | None = None,
    progress: Callable[[float], None] | None = None,
) -> Result:
    """Run one scenario and return its :class:`Result`.

    scenario: a :class:`Scenario`, a bundled name or a TOML path. Keyword options replace the
    scenario's controller (any object with ``init``/``step``), reference or initial state;
    ``progress`` is called with the completed fraction (0..1) now and then.
    A crash or divergence is a result (see ``result.status``), not an exception; invalid
    input raises :class:`ScenarioError` with one clear line.
    """
    sc = scenario if isinstance(scenario, Scenario) else load(scenario)
    ctrl = controller if controller is not None else build_controller(sc)
    ref = reference if reference is not None else build_reference(sc)
    x = initial_state(sc) if x0 is None else np.array(x0, dtype=float)
    _check_initial(x, sc)

    p = params_array(sc.params)
    dt = sc.dt
    n_steps = round(sc.duration / dt)
    ctrl_every = round(sc.control_period / dt)
    log_every = round(sc.log_period / dt)
    n_log = n_steps // log_every + 2
    _check_log_memory(sc, n_log)
    kind = kind_of(ctrl)
    c = ctrl.kernel_parameters() if kind >= 0 else np.zeros(0)
    cstate = np.ascontiguousarray(ctrl.init(sc.nominal_params), dtype=float)
    fail_time = np.full(4, np.inf)
    if sc.events.rotor_failure is not None:
        fail_time[sc.events.rotor_failure.rotor - 1] = sc.events.rotor_failure.time
    lim_spec = sc.limits
    lim = np.array(
        [
            lim_spec.att_max, lim_spec.cable_max, lim_spec.land_vz, lim_spec.land_vh,
            lim_spec.land_tilt, lim_spec.bound, 1.0 if lim_spec.ground else 0.0,
            lim_spec.load_set_down_vz, lim_spec.track_max,
        ]
    )  # fmt: skip
    es = np.zeros(NES)
    es[ES_ON_GROUND] = 1.0 if (lim_spec.ground and x[ix.Z] <= 0.0) else 0.0
    cmd = np.zeros(4)
    aux = np.zeros(NAUX)
    scratch = np.zeros(NSCRATCH)
    logs = (
        np.zeros(n_log), np.zeros((n_log, ix.NX)), np.zeros((n_log, 4)), np.zeros((n_log, 4)),
        np.zeros((n_log, 3)), np.zeros((n_log, 12)), np.zeros((n_log, NAUX)), np.zeros((n_log, 2)),
    )  # fmt: skip
    shaper = AntiSwing(sc.antiswing, sc.nominal_params, sc.control_period)
    shaper_par = shaper.parameters()
    shaper_state = shaper.init()
    cor = np.zeros(4)
    table = np.ascontiguousarray(ref.table, dtype=float)
    args = (p, kind, c, cstate, table, dt, n_steps, ctrl_every, log_every, fail_time, lim, es)
    shaping = (shaper_par, shaper_state, cor)

    if kind >= 0:
        chunk = n_steps if progress is None else max(1, n_steps // 50)
        while es[ES_DONE] == 0.0:
            run_loop(x, *args, cmd, aux, *shaping, -1, int(es[ES_K]) + chunk, scratch, *logs)
            if progress is not None:
                progress(min(es[ES_K] * dt, sc.duration) / sc.duration)
    else:
        ref_now = np.empty(12)
        from slung.trajectory.segments import evaluate_into

        while es[ES_DONE] == 0.0:
            k = int(es[ES_K])
            t = k * dt
            evaluate_into(table, t, ref_now)
            shape_reference(shaper_par, shaper_state, x, ref_now, cor)
            cstate, new_cmd = ctrl.step(cstate, t, x.copy(), ref_now.copy())
            cmd[:] = np.asarray(new_cmd, dtype=float)
            run_loop(x, *args, cmd, aux, *shaping, k, n_steps, scratch, *logs)
            if progress is not None:
                progress(min(es[ES_K] * dt, sc.duration) / sc.duration)
    n = int(es[ES_NLOG])
    status = SimStatus(int(es[ES_STATUS]))
    if hasattr(ctrl, "explain"):  # a controller may know better why a run was lost
        status = ctrl.explain(status, float(logs[0][n - 1]), logs[0][:n], logs[6][:n])
    counters = {
        "time_at_thrust_limit": es[ES_LIM_N] * dt,
        "time_saturated": es[ES_SAT_N] * dt,
        "saturation_longest": es[ES_SAT_MAX] * dt,
        "off_track_longest": es[ES_TRK_MAX] * dt,
    }
    status = task_verdict(status, counters, lim_spec)
    signals = dict(getattr(ctrl, "signals", {})) if kind >= 0 else {}
    return _to_result(sc, status, n, logs, signals, ref.dwells, counters)


def task_verdict(status: SimStatus, counters: dict[str, float], limits: Limits) -> SimStatus:
    """An ending that went as planned fails its task when the vehicle was off its reference
    longer than ``limits.track_time`` (TRACKING_LOST) or the command could not be delivered
    for longer than ``limits.saturation_time`` in a row (SATURATED)."""
    if not status.ok:
        return status
    if counters["off_track_longest"] > limits.track_time:
        return SimStatus.TRACKING_LOST
    if counters["saturation_longest"] > limits.saturation_time:
        return SimStatus.SATURATED
    return status


def _to_result(
    sc: Scenario,
    status: SimStatus,
    n: int,
    logs: tuple[np.ndarray, ...],
    signals: dict[str, str],
    dwells: tuple[tuple[float, float], ...],
    counters: dict[str, float],
) -> Result:
    t_log, x_log, u_log, T_log, F_log, ref_log, aux_log, cor_log = (a[:n] for a in logs)
    data: dict[str, np.ndarray] = {}
    for i, name in enumerate(ix.STATE_NAMES):
        data[name] = x_log[:, i]
    for i, name in enumerate(ix.INPUT_NAMES):
        data[name] = u_log[:, i]
    for i in range(4):
        data[f"T{i + 1}"] = T_log[:, i]
    for i, name in enumerate(("Fx", "Fy", "Fz")):
        data[name] = F_log[:, i]
    if sc.params.load_attached:
        hook = to_hook_angles(x_log)
        for i, name in enumerate(("phiL_H", "thetaL_H", "dphiL_H", "dthetaL_H")):
            data[name] = hook[:, i]
    for i, name in enumerate(REF_NAMES):
        data[name] = ref_log[:, i]
    units = dict(UNITS)
    for i, (name, unit) in enumerate(signals.items()):
        data[name] = aux_log[:, i]
        units[name] = unit
    if sc.antiswing.enabled:
        data["x_cor"] = cor_log[:, 0]
        data["y_cor"] = cor_log[:, 1]
    ds = xr.Dataset(
        {k: ("time", v, {"units": units.get(k, "")}) for k, v in data.items()},
        coords={"time": ("time", t_log, {"units": "s"})},
        attrs={
            "status": status.name,
            "status_message": status.message,
            "params": json.dumps(sc.params.model_dump()),
            "scenario": sc.model_dump_json(),
            "slung_version": _version(),
            "dwells": json.dumps([list(d) for d in dwells]),
        },
    )
    m = compute_metrics(ds, sc.params, dwells, counters)
    ds.attrs["metrics"] = json.dumps(m)
    return Result(ds)
