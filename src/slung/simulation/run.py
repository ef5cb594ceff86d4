"""``simulate`` = ``prepare`` (a validated scenario -> the flat arrays of one run) ->
``run`` (the compiled loop) -> ``collect`` (the :class:`Result`); each usable on its own."""

from __future__ import annotations

import dataclasses
import functools
import json
import math
import os
import weakref
from collections.abc import Callable
from dataclasses import dataclass
from importlib.metadata import PackageNotFoundError, version
from pathlib import Path

import numpy as np

from slung.control.antiswing import A_ON, A_SHAPER, AntiSwing, hold_reference, shape_input, shape_reference
from slung.control.base import NAUX, Controller
from slung.control.compiled import CompiledController
from slung.control.registry import kind_of
from slung.plant import layout as ix
from slung.plant.actuators import actuator_arrays
from slung.plant.cable import C_MFREE, CS_MODE, carries
from slung.plant.load import to_hook_angles
from slung.plant.model import params_array, with_disturbance
from slung.scenarios.schema import Limits, Scenario, ScenarioError, load
from slung.sensing.ekf import E_ON, X_XH, estimator_arrays
from slung.sensing.sensors import NMEAS, latency_steps, sensor_arrays
from slung.simulation.cable_task import cable_metrics, cable_setup, delivery_verdict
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
    LOGS,
    NES,
    Logs,
    LoopState,
    Model,
    Scratch,
    Timing,
    loop_for,
    loop_for_run,
    new_logs,
    new_scratch,
)
from slung.simulation.metrics import compute_metrics
from slung.simulation.result import UNITS, Result
from slung.simulation.step import LIMITS
from slung.simulation.swing_mode import fit_swing_mode, release_scenario
from slung.status import SimStatus
from slung.trajectory import REF_NAMES, Reference
from slung.trajectory.segments import evaluate_into
from slung.wind import WindField

__all__ = [
    "Prepared",
    "Summary",
    "build_controller",
    "build_reference",
    "check_initial",
    "collect",
    "identify_swing_mode",
    "initial_state",
    "prepare",
    "run",
    "simulate",
    "summarize",
    "task_verdict",
    "wind_field",
]


@functools.cache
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
    """The scenario's reference trajectory (with ``plan = "load"``, the vehicle's, planned from
    the load's path on the controller's nominal parameters)."""
    tr = sc.trajectory
    delivery = getattr(tr, "pickup", None) is not None or getattr(tr, "set_down", None) is not None
    ref = tr.build(sc.duration, sc.hang) if delivery else tr.build(sc.duration)
    if getattr(sc.trajectory, "plan", "vehicle") == "load":
        from slung.trajectory.load_plan import plan_vehicle

        p = sc.nominal_params
        drag = 0.5 * p.rho * p.S_L if p.load_drag else 0.0
        ref = plan_vehicle(ref, p.m, p.m_L, p.L, p.g, p.hook_offset[2], drag, end=sc.duration + 1.0)
    return ref


ESTIMATE_UNITS = {**ix.STATE.units, "b_gx": "rad/s", "b_gy": "rad/s", "b_gz": "rad/s",
                  "b_ax": "m/s^2", "b_ay": "m/s^2", "b_az": "m/s^2"}  # fmt: skip
"""The EKF's 22 states and their units (the plant's 16, then the IMU's biases)."""
LOG_FLOATS = LOGS.size - LOGS.fields["aux"].width + NAUX
"""float64 values logged per sample (time, state, inputs, thrusts, load force, reference,
controller outputs, anti-swing corrections, air at the vehicle and the load)."""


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
    if sc.wind is not None and (sc.wind.gust or sc.wind.turbulence is not None):
        need += 3 * 8 * round(sc.duration / sc.dt)  # the wind table, on the run's step
    have = _available_memory()
    if need > have:
        raise ScenarioError(
            f"duration: {sc.duration:g} s logged every {sc.log_period:g} s needs about "
            f"{need / 2**30:.3g} GiB of memory, more than the {have / 2**30:.3g} GiB available; "
            "shorten duration or raise log_period"
        )


def check_initial(x0: np.ndarray, sc: Scenario) -> None:
    """Refuse an initial state that is not finite or starts the vehicle or the load underground."""
    from slung.plant.model import load_position

    if x0.shape != (ix.NX,):
        raise ScenarioError(f"initial state must have {ix.NX} entries, got shape {x0.shape}")
    bad = [n for n, v in zip(ix.STATE_NAMES, x0, strict=True) if not math.isfinite(v)]
    if bad:
        raise ScenarioError(f"initial state: non-finite value in {', '.join(bad)}")
    if x0[ix.Z] < 0.0:
        raise ScenarioError("initial state: the vehicle cannot start below the ground (z < 0)")
    if sc.params.load_attached and sc.limits.ground and sc.pickup_load is None:
        held = sc.params.replace(L=sc.params.L - sc.initial.load_slack)  # the load where it starts
        z_load = load_position(x0, held)[2]
        if z_load <= 0.0:
            raise ScenarioError(
                f"initial state: the load would start at z = {z_load:.3f} m, on or below the ground; "
                "start higher (z > L + hook drop), or start the route with the load resting "
                "(trajectory.pickup)"
            )


@dataclass
class Prepared:
    """One run, ready for the compiled loop: the validated inputs and the named bundles of
    flat arrays (``simulation.loop``) the loop reads and advances."""

    scenario: Scenario
    controller: Controller
    reference: Reference
    model: Model
    timing: Timing
    state: LoopState
    scratch: Scratch
    logs: Logs

    @property
    def done(self) -> bool:
        return self.state.es[ES_DONE] != 0.0


def _limits_array(lim: Limits) -> np.ndarray:
    """The limits array (``simulation.step.LIMITS``: its fields are Limits' names)."""
    return np.array([float(getattr(lim, name)) for name in LIMITS.field_names])


def prepare(
    scenario: Scenario | str | Path,
    *,
    controller: Controller | None = None,
    reference: Reference | None = None,
    x0: np.ndarray | None = None,
) -> Prepared:
    """Validate and build everything one run needs, once (see :func:`simulate`)."""
    sc = scenario if isinstance(scenario, Scenario) else load(scenario)
    ctrl = controller if controller is not None else build_controller(sc)
    if reference is not None:
        ref = reference
    elif getattr(sc.trajectory, "plan", "vehicle") == "load":  # checked, stretched if it must be
        from slung.simulation.plan_check import feasible_plan

        sc, ref, k = feasible_plan(sc, build_reference)
        ref = dataclasses.replace(ref, plan_stretch=k)
    else:
        ref = build_reference(sc)
    x = initial_state(sc) if x0 is None else np.array(x0, dtype=float)
    check_initial(x, sc)
    dt = sc.dt
    n_steps = round(sc.duration / dt)
    log_every = round(sc.log_period / dt)
    n_log = n_steps // log_every + 2
    _check_log_memory(sc, n_log)
    kind = kind_of(ctrl)
    compiled = kind >= 0 or isinstance(ctrl, CompiledController)
    c = ctrl.kernel_parameters() if compiled else np.zeros(0)
    fail_time = np.full(4, np.inf)
    if sc.rotor_failure is not None:
        rotor, time = sc.rotor_failure
        fail_time[rotor - 1] = time
    mode = None
    if sc.antiswing.shaper and (sc.antiswing.period is None or sc.antiswing.damping is None):
        mode = identify_swing_mode(sc)
    shaper = AntiSwing(sc.antiswing, sc.nominal_params, sc.control_period, mode)
    p = params_array(sc.params)
    wind = wind_field(sc)
    if wind.on:  # the air at t = 0, at vehicle and load; gusts and turbulence the loop writes each step
        p = with_disturbance(p, wind=wind.at(0.0)[0])
    act, ast = actuator_arrays(sc.actuators, p, dt)
    sens, ss = sensor_arrays(sc.sensors, dt)
    est, xe = estimator_arrays(
        sc.estimator, params_array(sc.nominal_params), x, ast, sens, latency_steps(sens), dt
    )
    cable, cs = cable_setup(sc, p, x, kind >= 0)
    if kind >= 0 and p[ix.P_CABLE] != 0.0:
        c = c.copy()  # its mass follows the cable's state in this run (the controller's array is shared)
    if kind >= 0 and sc.params.load_attached and cs[CS_MODE] != 0.0:
        c[0] = cable[C_MFREE]  # the built-in's mass: the load is not carried at the start
    model = Model(
        p, c, np.ascontiguousarray(ref.table, dtype=float), fail_time, _limits_array(sc.limits),
        shaper.parameters(), wind.params, np.ascontiguousarray(wind.table), act, sens, est, cable,
    )  # fmt: skip
    timing = Timing(max(kind, 0) if compiled else -1, dt, n_steps, round(sc.control_period / dt), log_every)
    es = np.zeros(NES)
    es[ES_ON_GROUND] = 1.0 if (sc.limits.ground and x[ix.Z] <= 0.0) else 0.0
    cstate = np.ascontiguousarray(ctrl.init(sc.nominal_params), dtype=float)
    xh = xe[X_XH : X_XH + ix.NX].copy() if est[E_ON] != 0.0 else np.zeros(ix.NX)
    state = LoopState(
        x, cstate, es, np.zeros(4), np.zeros(NAUX), shaper.init(), np.zeros(4), ast, ss, np.zeros(NMEAS),
        xe, xh, cs,
    )  # fmt: skip
    logs = new_logs(n_log, NAUX, rotors=sc.actuators is not None, estimate=est[E_ON] != 0.0)
    return Prepared(sc, ctrl, ref, model, timing, state, new_scratch(), logs)


def wind_field(sc: Scenario) -> WindField:
    """The air ``sc`` flies in, sampled on its step (its table reaching back far enough for the
    load's delay downwind: a cable length and 1 m at the floor airspeed, and 1 s)."""
    floor = sc.wind.airspeed_min if sc.wind is not None else 1.0
    return WindField(sc.wind, sc.duration, sc.dt, margin=(sc.params.L + 1.0) / floor + 1.0)


def identify_swing_mode(sc: Scenario) -> tuple[float, float]:
    """(damped period [s], damping ratio) of the swing mode of ``sc``'s controller flying its
    nominal model (``simulation.swing_mode``), cached per controller and nominal model."""
    key = {
        "params": sc.nominal_params.model_dump(mode="json"),
        "controller": sc.controller.model_dump(mode="json"),
        "dt": sc.dt,
        "control_period": sc.control_period,
    }
    return _identify(json.dumps(key, sort_keys=True))


@functools.lru_cache(maxsize=64)
def _identify(key: str) -> tuple[float, float]:
    r = simulate(release_scenario(json.loads(key)))
    return fit_swing_mode(r.time, r["phiL"], r.status.ok, r.status.name.lower())


def run(prep: Prepared, progress: Callable[[float], None] | None = None) -> Prepared:
    """Advance a prepared run to its end in the compiled loop (in place); returns it.

    ``progress`` is called with the completed fraction (0..1) now and then.
    """
    m, tm, st, s, logs = prep.model, prep.timing, prep.state, prep.scratch, prep.logs
    es, duration = st.es, prep.scenario.duration
    ctrl = prep.controller
    est, hyb = m.est[E_ON] != 0.0, m.p[ix.P_CABLE] != 0.0
    if isinstance(ctrl, CompiledController):
        loop = _user_loop(ctrl, est, hyb)
    else:  # (tm.kind is PYTHON for a Python controller)
        loop = loop_for_run(tm.kind, est, hyb)
    if tm.kind >= 0:
        chunk = tm.n_steps if progress is None else max(1, tm.n_steps // 50)
        while es[ES_DONE] == 0.0:
            loop(m, tm, st, s, logs, -1, int(es[ES_K]) + chunk)
            if progress is not None:
                progress(min(es[ES_K] * tm.dt, duration) / duration)
        return prep
    ref_now = np.empty(12)
    cstate = st.cstate
    # the loop stops at each control sample after the measurements and the estimate there
    # (k_stop = -1: the first call only measures at t = 0)
    loop(m, tm, st, s, logs, -1, tm.n_steps)
    while es[ES_DONE] == 0.0:
        k = int(es[ES_K])
        t = k * tm.dt
        evaluate_into(m.ref_table, t, ref_now)
        if m.shaper[A_SHAPER] != 0.0:
            shape_input(m.shaper, m.ref_table, t, ref_now, np.empty(12), st.cor)
        xc = (st.xh if est else st.x).copy()
        if carries(m.p, m.cable, st.cs):
            shape_reference(m.shaper, st.shaper_state, xc, ref_now, st.cor)
        else:  # as in the compiled loop: no load inputs, the delayed feedback held
            xc[[ix.PHIL, ix.THETAL, ix.DPHIL, ix.DTHETAL]] = 0.0
            if m.shaper[A_ON] != 0.0 and m.shaper[A_SHAPER] == 0.0:
                hold_reference(st.cor, ref_now)
        cstate, cmd = _checked(ctrl.step(cstate, t, xc, ref_now.copy()), t)
        st.cmd[:] = cmd
        loop(m, tm, st, s, logs, k, tm.n_steps)
        if progress is not None:
            progress(min(es[ES_K] * tm.dt, duration) / duration)
    return prep


def _checked(out: object, t: float) -> tuple[object, np.ndarray]:
    """A Python controller's ``(state, cmd)``, or a one-line error saying what is wrong."""
    contract = (
        "a Python controller's step must return (state, cmd) with cmd = (u [N], tau_p, tau_q, tau_r [N m])"
    )
    if not isinstance(out, tuple | list) or len(out) != 2:
        raise ValueError(f"{contract}; at t = {t:g} s it returned {type(out).__name__}")
    try:
        cmd = np.asarray(out[1], dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"{contract}; at t = {t:g} s cmd is not numbers: {out[1]!r}") from None
    if cmd.shape != (4,):
        raise ValueError(f"{contract}; at t = {t:g} s cmd has shape {cmd.shape}, not (4,)")
    return out[0], cmd


_USER_LOOPS: weakref.WeakKeyDictionary[CompiledController, dict[tuple[bool, bool], Callable[..., None]]] = (
    weakref.WeakKeyDictionary()
)


def _user_loop(ctrl: CompiledController, estimator: bool, hybrid: bool) -> Callable[..., None]:
    """The compiled loop around a user's kernel, built once per controller object and the
    stages its runs take (``loop.loop_for``)."""
    loops = _USER_LOOPS.setdefault(ctrl, {})
    key = (bool(estimator), bool(hybrid))
    if key not in loops:
        loops[key] = loop_for(ctrl.dispatch_step, *key)
    return loops[key]


@dataclass(frozen=True)
class Summary:
    """A finished run without its dataset (what a sweep keeps; :func:`summarize`)."""

    status: SimStatus
    message: str
    metrics: dict[str, float]
    columns: dict[str, np.ndarray]
    """The logged signals by their dataset names [SI units], ``time`` [s] included (views
    into the run's logs; the hook-frame angles and the estimate's deviations left out)."""


def _ending(prep: Prepared) -> tuple[SimStatus, str, dict[str, float], int]:
    """(status, its message (with the delivery's reason), the engine's counters [s], logged
    samples)."""
    sc, ctrl, es, logs = prep.scenario, prep.controller, prep.state.es, prep.logs
    dt = prep.timing.dt
    n = int(es[ES_NLOG])
    status = SimStatus(int(es[ES_STATUS]))
    if hasattr(ctrl, "explain"):  # a controller may know better why a run was lost
        status = ctrl.explain(status, float(logs.t[n - 1]), logs.t[:n], logs.aux[:n])
    counters = {
        "time_at_thrust_limit": es[ES_LIM_N] * dt,
        "time_saturated": es[ES_SAT_N] * dt,
        "saturation_longest": es[ES_SAT_MAX] * dt,
        "off_track_longest": es[ES_TRK_MAX] * dt,
    }
    status = task_verdict(status, counters, sc.limits)
    status, reason = delivery_verdict(sc, status, prep.state.cs)
    message = f"{status.message} Here: {reason}." if reason else status.message
    return status, message, counters, n


def _run_metrics(
    prep: Prepared, columns: dict[str, np.ndarray], counters: dict[str, float]
) -> dict[str, float]:
    """Every metric of a finished run from its logged columns (``simulation.metrics``, the
    cable's and the load plan's)."""
    sc = prep.scenario
    m = compute_metrics(columns, sc.params, prep.reference.dwells, counters)
    if sc.params.load_attached:
        m.update(cable_metrics(sc, prep.state.cs, prep.timing.dt))
        if prep.reference.load_plan is not None:
            m["plan_stretch"] = prep.reference.plan_stretch
    return m


def _signals(prep: Prepared) -> dict[str, str]:
    return dict(getattr(prep.controller, "signals", {})) if prep.timing.kind >= 0 else {}


def collect(prep: Prepared) -> Result:
    """The :class:`Result` of a run that :func:`run` has finished: dataset, status, metrics."""
    sc = prep.scenario
    status, message, counters, n = _ending(prep)
    data, units = _columns(sc, n, prep.logs, _signals(prep), prep.reference.load_plan, full=True)
    metrics = _run_metrics(prep, {"time": prep.logs.t[:n], **data}, counters)
    return _to_result(sc, status, message, prep.logs.t[:n], data, units, prep.reference.dwells, metrics)


def summarize(prep: Prepared) -> Summary:
    """What :func:`collect` would say of a finished run (the same status, message and
    metrics), without building its dataset: a few milliseconds less per run, for sweeps."""
    status, message, counters, n = _ending(prep)
    data, _ = _columns(prep.scenario, n, prep.logs, _signals(prep), prep.reference.load_plan, full=False)
    columns = {"time": prep.logs.t[:n], **data}
    return Summary(status, message, _run_metrics(prep, columns, counters), columns)


def simulate(
    scenario: Scenario | str | Path,
    *,
    controller: Controller | None = None,
    reference: Reference | None = None,
    x0: np.ndarray | None = None,
    progress: Callable[[float], None] | None = None,
) -> Result:
    """Run one scenario and return its :class:`Result`: ``collect(run(prepare(...)))``.

    scenario: a :class:`Scenario`, a bundled name or a TOML path. Keyword options replace the
    scenario's controller (any object with ``init``/``step``, or a
    :class:`~slung.control.CompiledController`), reference or initial state; ``progress`` is
    called with the completed fraction (0..1) now and then.
    A crash or divergence is a result (see ``result.status``), not an exception; invalid
    input raises :class:`ScenarioError` with one clear line.
    """
    prep = prepare(scenario, controller=controller, reference=reference, x0=x0)
    return collect(run(prep, progress))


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


def _columns(
    sc: Scenario,
    n: int,
    logs: Logs,
    signals: dict[str, str],
    load_plan: Reference | None,
    full: bool,
) -> tuple[dict[str, np.ndarray], dict[str, str]]:
    """The logged signals by name and their units; ``full``: with the hook-frame angles and
    the estimate's standard deviations (which no metric reads)."""
    (
        t_log,
        x_log,
        u_log,
        T_log,
        F_log,
        ref_log,
        aux_log,
        cor_log,
        wind_log,
        omega_log,
        xh_log,
        pd_log,
        cab_log,
    ) = (a[:n] for a in logs)
    data: dict[str, np.ndarray] = {}
    for i, name in enumerate(ix.STATE_NAMES):
        data[name] = x_log[:, i]
    for i, name in enumerate(ix.INPUT_NAMES):
        data[name] = u_log[:, i]
    for i in range(4):
        data[f"T{i + 1}"] = T_log[:, i]
    for i, name in enumerate(("Fx", "Fy", "Fz")):
        data[name] = F_log[:, i]
    for i in range(omega_log.shape[1]):
        data[f"omega{i + 1}"] = omega_log[:, i]
    units = dict(UNITS)
    if xh_log.shape[1]:  # the estimate and its covariance's diagonal (as standard deviations)
        for i, name in enumerate(ix.STATE_NAMES):
            data[f"{name}_est"] = xh_log[:, i]
            units[f"{name}_est"] = ix.STATE.units[name]
        if full:
            for i, (name, unit) in enumerate(ESTIMATE_UNITS.items()):
                data[f"{name}_sd"] = np.sqrt(np.maximum(pd_log[:, i], 0.0))
                units[f"{name}_sd"] = unit
    if sc.params.load_attached:
        if full:
            hook = to_hook_angles(x_log)
            for i, name in enumerate(("phiL_H", "thetaL_H", "dphiL_H", "dthetaL_H")):
                data[name] = hook[:, i]
        data["tension"] = cab_log[:, 0]
        data["cable_state"] = cab_log[:, 1]
        for i, c in enumerate("xyz"):
            data[f"{c}L"] = cab_log[:, 2 + i]
    for i, name in enumerate(REF_NAMES):
        data[name] = ref_log[:, i]
    for i, (name, unit) in enumerate(signals.items()):
        data[name] = aux_log[:, i]
        units[name] = unit
    if sc.antiswing.enabled:
        data["x_cor"] = cor_log[:, 0]
        data["y_cor"] = cor_log[:, 1]
    if sc.wind is not None:
        for i, name in enumerate(("wind_x", "wind_y", "wind_z", "wind_L_x", "wind_L_y", "wind_L_z")):
            data[name] = wind_log[:, i]
    if load_plan is not None:  # plan = "load": the load's planned path and where it went
        planned = load_plan.sample(t_log)
        for i, c in enumerate("xyz"):
            data[f"{c}L_plan"] = planned[:, i]
            data[f"v{c}L_plan"] = planned[:, 4 + i]
            data[f"a{c}L_plan"] = planned[:, 8 + i]
    return data, units


def _to_result(
    sc: Scenario,
    status: SimStatus,
    message: str,
    t_log: np.ndarray,
    data: dict[str, np.ndarray],
    units: dict[str, str],
    dwells: tuple[tuple[float, float], ...],
    metrics: dict[str, float],
) -> Result:
    attrs = {
        "status": status.name,
        "status_message": message,
        "params": json.dumps(sc.params.model_dump()),
        "scenario": sc.model_dump_json(),
        "slung_version": _version(),
        "dwells": json.dumps([list(d) for d in dwells]),
        "metrics": json.dumps(metrics),
    }
    return Result.from_columns(t_log, data, units, attrs)
