"""Fly a cooperative-transport scenario: build the flat arrays once from the validated scenario,
run the compiled loop (``coop.loop``), collect an xarray dataset with ``vehicle``, ``cable`` and
``rotor`` dimensions and the metrics (docs/cooperative.md, "Results")."""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np

from slung.control.antiswing import NAP, AntiSwing
from slung.control.fault_tolerant import FaultTolerantController
from slung.control.flc import NCP_FLC, NS_FLC, S_IX, S_IY, FLCController
from slung.coop.control import NCS, NRD, coop_gains_array
from slung.coop.loop import (
    E_FLAND,
    E_GAP,
    E_JMAX,
    E_NLOG,
    E_SAT,
    E_SLACK,
    E_SNAPS,
    E_STATUS,
    E_TEND,
    E_TVZ,
    L_ATT,
    L_BOUND,
    L_E,
    L_HALF,
    L_RIGID,
    L_VZ,
    NCL,
    NES,
    coop_loop,
)
from slung.coop.schema import CoopScenario
from slung.plant import layout as ix
from slung.plant.cooperative import (
    C_ATT,
    C_L,
    C_ON,
    C_VEH,
    NC,
    NPAY,
    NPP,
    PP_DRAG,
    PP_G,
    PP_J,
    PP_KW,
    PP_M,
    PP_WIND,
    S_Q,
    S_R,
    S_V,
    S_W,
    scratch_size,
)
from slung.plant.model import params_array, rotation
from slung.scenarios.schema import ScenarioError
from slung.status import SimStatus
from slung.trajectory import Reference

if TYPE_CHECKING:
    import xarray as xr

__all__ = ["CoopResult", "simulate_coop"]

OK_STATUSES = (SimStatus.COMPLETED,)


@dataclass
class CoopResult:
    """A cooperative run: its scenario, status and dataset (``vehicle``, ``cable``, ``rotor``)."""

    scenario: CoopScenario
    status: SimStatus
    data: xr.Dataset
    counters: dict[str, float] = field(default_factory=dict)

    @property
    def ok(self) -> bool:
        return self.status in OK_STATUSES

    @property
    def message(self) -> str:
        """The status in words."""
        return self.status.name

    @property
    def dataset(self) -> xr.Dataset:
        """The run's dataset (as ``Result.dataset``)."""
        return self.data

    def metrics(self) -> dict[str, float | int | None]:
        return json.loads(self.data.attrs["metrics"])

    def to_csv(self, path) -> None:
        """Every logged variable as CSV columns over time: per vehicle ``x_0``, per cable
        ``tension_0``, per vehicle and rotor ``thrust_0_1`` (written through a temporary file)."""
        from pathlib import Path

        import pandas as pd

        ds = self.data
        cols = {"time": ds.time.values}
        for name, var in ds.data_vars.items():
            if var.dims == ("time",):
                cols[name] = var.values
            elif var.dims in (("time", "vehicle"), ("time", "cable")):
                for j in range(var.shape[1]):
                    cols[f"{name}_{j}"] = var.values[:, j]
            elif var.dims == ("time", "vehicle", "rotor"):
                for j in range(var.shape[1]):
                    for r in range(var.shape[2]):
                        cols[f"{name}_{j}_{r + 1}"] = var.values[:, j, r]
        path = Path(path)
        tmp = path.with_name(f".{path.name}.part")
        pd.DataFrame(cols).to_csv(tmp, index=False)
        tmp.replace(path)

    def save(self, path) -> None:
        from pathlib import Path

        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        tmp = path.with_name(f".{path.name}.part")
        self.data.to_netcdf(tmp)
        tmp.replace(path)


def _quaternion_yaw(psi: float) -> np.ndarray:
    return np.array([math.cos(psi / 2), 0.0, 0.0, math.sin(psi / 2)])


def _static_forces(
    sc: CoopScenario, C: np.ndarray, starts: list[np.ndarray], attitude: bool, drop: int
) -> np.ndarray:
    """The cable forces (m, 3) [N] that hold the payload at rest (world; payload body axes with
    ``attitude``): along the start's cable directions, or with vehicle ``drop`` gone and a point
    payload, along the directions of the remaining vehicles evenly re-spaced about the payload
    (same spread). Minimum norm; refused in one line if they cannot all pull."""
    m = C.shape[0]
    g = sc.vehicles[0].params.g
    R0 = sc.payload_rotation()
    r0 = np.array(sc.payload.position)
    q = np.zeros((m, 3))
    rho = np.zeros((m, 3))
    keep = [k for k in range(m) if int(C[k, C_VEH]) != drop]
    for k in keep:
        i = int(C[k, C_VEH])
        a = r0 + R0 @ C[k, C_ATT : C_ATT + 3]
        h = starts[i] + np.array(sc.vehicles[i].params.hook_offset)
        q[k] = (h - a) / np.linalg.norm(h - a)
        rho[k] = a - r0
    if drop >= 0 and sc.payload.kind == "point":
        az = np.array([math.atan2(q[k, 1], q[k, 0]) for k in keep])
        order = np.argsort(az)
        n_keep = len(keep)
        base = np.angle(np.mean(np.exp(1j * (az[order] - 2 * np.pi * np.arange(n_keep) / n_keep))))
        for j, o in enumerate(order):
            k = keep[o]
            spread = math.acos(max(-1.0, min(1.0, q[k, 2])))
            b = base + 2 * np.pi * j / n_keep
            q[k] = [math.sin(spread) * math.cos(b), math.sin(spread) * math.sin(b), math.cos(spread)]
    rows = 6 if attitude else 3
    A = np.zeros((rows, len(keep)))
    for j, k in enumerate(keep):
        A[:3, j] = q[k]
        if attitude:
            A[3:, j] = np.cross(rho[k], q[k])
    W = np.zeros(rows)
    W[2] = sc.payload.mass * g
    T, *_ = np.linalg.lstsq(A, W, rcond=1e-4)  # no weight on what the cables barely reach (yaw)
    if np.linalg.norm(A @ T - W) > 1e-6 * W[2] or np.any(T < 0.0):
        what = "without the failed vehicle" if drop >= 0 else "at the start"
        raise ScenarioError(
            f"vehicles: the cables cannot hold the payload at rest {what} (a cable would push)"
        )
    mu = np.zeros((m, 3))
    for j, k in enumerate(keep):
        mu[k] = T[j] * q[k]
        if attitude:
            mu[k] = R0.T @ mu[k]
    return mu


def _trim(sc: CoopScenario, Z: np.ndarray, C: np.ndarray, mu: np.ndarray, attitude: bool) -> None:
    """Tilt every vehicle whose start is derived (no explicit ``position``) into its hover
    under the static cable forces: thrust along m g e3 + sum mu, the hook where it was."""
    R0 = sc.payload_rotation()
    for i, v in enumerate(sc.vehicles):
        if v.position is not None:
            continue
        f = v.params.m * v.params.g * np.array([0.0, 0.0, 1.0])
        for k in range(C.shape[0]):
            if int(C[k, C_VEH]) == i:
                f = f + (R0 @ mu[k] if attitude else mu[k])
        b3 = f / np.linalg.norm(f)
        phi, theta = math.asin(-b3[1]), math.atan2(b3[0], b3[2])
        x = Z[i * ix.NX : (i + 1) * ix.NX]
        hook = x[:3] + np.array(v.params.hook_offset)
        x[ix.PHI], x[ix.THETA] = phi, theta
        x[:3] = hook - rotation(phi, theta, 0.0) @ np.array(v.params.hook_offset)


def prepare(sc: CoopScenario, reference: Reference | None = None, offP=None, offV=None) -> dict:
    """The loop's arguments (a dict), built once from the scenario. ``reference``, ``offP``,
    ``offV``: a table and offsets other than the scenario's own (the single-vehicle conversion)."""
    n = len(sc.vehicles)
    cables = [(i, c) for i, v in enumerate(sc.vehicles) for c in v.cables]
    m = len(cables)
    starts = sc.start_positions()
    P = np.zeros((n, ix.NP))
    wind = np.array(sc.wind.steady, dtype=float)
    for i, v in enumerate(sc.vehicles):
        p = params_array(v.params)
        p[ix.P_LOAD] = 0.0
        p[ix.P_ML] = 0.0
        if np.any(wind != 0.0):
            p[ix.P_DISTURBED] = 1.0
            p[ix.P_DIST + ix.D_WV : ix.P_DIST + ix.D_WV + 3] = wind
        P[i] = p
    C = np.zeros((m, NC))
    for k, (i, c) in enumerate(cables):
        C[k, C_VEH], C[k, C_L], C[k, C_ATT : C_ATT + 3], C[k, C_ON] = i, c.length, c.attach, 1.0
    pay = sc.payload
    pp = np.zeros(NPP)
    pp[PP_M], pp[PP_DRAG], pp[PP_G] = pay.mass, 0.5 * pay.rho * pay.drag_area, sc.vehicles[0].params.g
    pp[PP_J : PP_J + 3] = pay.principal_inertia
    pp[PP_KW] = pay.rotational_damping
    pp[PP_WIND : PP_WIND + 3] = wind
    pn = pp.copy()
    pn[PP_WIND : PP_WIND + 3] = 0.0  # the controller does not know the wind
    Z = np.zeros(n * ix.NX + NPAY)
    for i in range(n):
        Z[i * ix.NX : i * ix.NX + 3] = starts[i]
    ip = n * ix.NX
    Z[ip + S_R : ip + S_R + 3] = pay.position
    Z[ip + S_Q : ip + S_Q + 4] = _quaternion_yaw(pay.yaw)
    attitude = pay.kind == "rigid" and n >= 2
    failures = [(i, v.rotor_failure) for i, v in enumerate(sc.vehicles) if v.rotor_failure is not None]
    fv = failures[0][0] if failures else -1
    g = sc.controller.gains
    MU = np.zeros((2, m, 3))
    MU[0] = _static_forces(sc, C, starts, attitude, -1)
    MU[1] = _static_forces(sc, C, starts, attitude, fv) if fv >= 0 else MU[0]
    _trim(sc, Z, C, MU[0], attitude)
    floor = g.tension_floor * pay.mass * pp[PP_G] / m
    cc = coop_gains_array(g, sc.control_period, attitude, floor)
    cs = np.zeros(NCS)
    fail_time = np.full((n, 4), np.inf)
    t_detect = math.inf
    if fv >= 0:
        rf = failures[0][1]
        fail_time[fv, rf.rotor - 1] = rf.time
        t_detect = rf.time + g.detection_delay
    from slung.coop.control import CS_LAM, CS_TDET

    cs[CS_TDET] = t_detect
    cs[CS_LAM] = 1.0
    table_ref = reference if reference is not None else sc.reference()
    offP = np.zeros(3) if offP is None else np.asarray(offP, dtype=float)
    if offV is None:
        offV = np.array([starts[i] - np.array(pay.position) for i in range(n)])
    flc_c = np.zeros((n, NCP_FLC))
    flc_s = np.zeros((n, NS_FLC))
    for i, v in enumerate(sc.vehicles):
        nominal = v.params.replace(m_L=pay.mass / n, load_attached=True)
        fg = sc.controller.flc_gains
        flc_c[i] = FLCController(nominal, fg, sc.control_period).parameters()
        if fg.Ki > 0.0:  # the integrals start at the static pull's horizontal part: hover is a trim
            pull = sum((MU[0][k] for k in range(m) if int(C[k, C_VEH]) == i), np.zeros(3))
            if attitude:
                pull = sc.payload_rotation() @ pull
            flc_s[i, S_IX : S_IY + 1] = pull[:2] / (nominal.total_mass * fg.Ki)
    if fv >= 0:
        v = sc.vehicles[fv]
        rf = v.rotor_failure
        ftc = FaultTolerantController(
            v.params.replace(load_attached=False),
            sc.controller.flc_gains.model_copy(update={"Ki": 0.0, "Ki_z": 0.0}),  # the law has no integral
            sc.control_period, rf.rotor,
            rf.time, g.detection_delay,
        )  # fmt: skip
        ftc_c, ftc_s = ftc.parameters(), ftc.init(v.params)
    else:
        from slung.control.fault_tolerant import NCP_FTC, NS_FTC

        ftc_c, ftc_s = np.zeros(NCP_FTC), np.zeros(NS_FTC)
    leave_at = np.zeros(3)  # where the failed vehicle is lowered (filled by coop.loop._leave)
    lim = np.zeros(NCL)
    lim[L_VZ], lim[L_ATT], lim[L_BOUND] = sc.limits.set_down_vz, sc.limits.att_max, sc.limits.bound
    lim[L_HALF : L_HALF + 3] = np.array(pay.size) / 2
    lim[L_RIGID] = 1.0 if pay.kind == "rigid" else 0.0
    lim[L_E] = sc.restitution
    reach = np.array([v.reach for v in sc.vehicles])
    n_steps = round(sc.duration / sc.dt)
    log_every = round(sc.log_period / sc.dt)
    nl = n_steps // log_every + 2
    es = np.zeros(NES)
    es[E_GAP] = math.inf
    shaper = np.zeros(NAP)
    if sc.antiswing.enabled:
        mode = sc.pendulum_mode()
        shaper = AntiSwing(sc.antiswing, sc.vehicles[0].params, sc.control_period, mode).parameters()
    return {
        "Z": Z, "P": P, "C": C, "pp": pp, "pn": pn, "dt": sc.dt, "n_steps": n_steps,
        "ctrl_every": round(sc.control_period / sc.dt), "log_every": log_every, "table": table_ref.table,
        "offP": offP, "offV": offV, "kind": 0 if sc.controller.kind == "cooperative" else 1, "cc": cc,
        "MU": MU, "cs": cs, "rd": np.zeros((n, NRD)), "flc_c": flc_c, "flc_s": flc_s,
        "fail_time": fail_time, "fail_vehicle": fv, "ftc_c": ftc_c, "ftc_s": ftc_s, "leave_at": leave_at,
        "lim": lim, "reach": reach, "es": es, "lt": np.zeros(nl), "lZ": np.zeros((nl, len(Z))),
        "lT": np.zeros((nl, m)), "lmu": np.zeros((nl, m)), "lthr": np.zeros((nl, n, 4)),
        "lref": np.zeros((nl, 6)), "w": np.zeros(scratch_size(n, m) + len(Z)), "shaper": shaper,
    }  # fmt: skip


ARGS = (
    "Z", "P", "C", "pp", "pn", "dt", "n_steps", "ctrl_every", "log_every", "table", "offP", "offV", "kind",
    "cc", "MU", "cs", "rd", "flc_c", "flc_s", "fail_time", "fail_vehicle", "ftc_c", "ftc_s", "leave_at",
    "lim", "reach", "es", "lt", "lZ", "lT", "lmu", "lthr", "lref", "w", "shaper",
)  # fmt: skip


def simulate_coop(sc: CoopScenario, reference: Reference | None = None, offP=None, offV=None) -> CoopResult:
    """Fly the scenario (module docstring); the result's dataset and metrics."""
    a = prepare(sc, reference, offP, offV)
    C0 = a["C"].copy()
    coop_loop(*(a[k] for k in ARGS))
    return _collect(sc, a, C0)


def _collect(sc: CoopScenario, a: dict, C0: np.ndarray) -> CoopResult:
    import xarray as xr  # here, not at import: 0.3 s of `slung scenarios` otherwise

    from slung.coop.metrics import coop_metrics

    es = a["es"]
    nl = int(es[E_NLOG])
    n, m = a["P"].shape[0], a["C"].shape[0]
    t = a["lt"][:nl]
    Zl = a["lZ"][:nl]
    ip = n * ix.NX
    data = {}
    for j, name in enumerate(ix.STATE_NAMES):  # the vehicles' states (their load entries stay 0)
        if j not in (ix.PHIL, ix.THETAL, ix.DPHIL, ix.DTHETAL):
            data[name] = (("time", "vehicle"), Zl[:, [i * ix.NX + j for i in range(n)]])
    data["thrust"] = (("time", "vehicle", "rotor"), a["lthr"][:nl])
    for j, name in enumerate(("xP", "yP", "zP")):
        data[name] = (("time",), Zl[:, ip + S_R + j])
    for j, name in enumerate(("vxP", "vyP", "vzP")):
        data[name] = (("time",), Zl[:, ip + S_V + j])
    for j, name in enumerate(("qwP", "qxP", "qyP", "qzP")):
        data[name] = (("time",), Zl[:, ip + S_Q + j])
    for j, name in enumerate(("WxP", "WyP", "WzP")):
        data[name] = (("time",), Zl[:, ip + S_W + j])
    for j, name in enumerate(("x_ref", "y_ref", "z_ref", "vx_ref", "vy_ref", "vz_ref")):
        data[name] = (("time",), a["lref"][:nl, j])
    data["tension"] = (("time", "cable"), a["lT"][:nl])
    data["tension_asked"] = (("time", "cable"), a["lmu"][:nl])
    ds = xr.Dataset(
        data,
        coords={"time": t, "vehicle": np.arange(n), "cable": np.arange(m), "rotor": np.arange(1, 5)},
    )
    ds["cable_vehicle"] = (("cable",), C0[:, C_VEH].astype(int))
    ds["cable_length"] = (("cable",), C0[:, C_L])
    ds["cable_attach"] = (("cable", "axis"), C0[:, C_ATT : C_ATT + 3])
    units = {"x": "m", "y": "m", "z": "m", "phi": "rad", "theta": "rad", "psi": "rad", "tension": "N",
             "tension_asked": "N", "thrust": "N", "xP": "m", "yP": "m", "zP": "m"}  # fmt: skip
    for k, u in units.items():
        ds[k].attrs["units"] = u
    status = SimStatus(int(es[E_STATUS]))
    counters = {
        "snaps": es[E_SNAPS], "snap_impulse_max": es[E_JMAX], "saturated_steps": es[E_SAT],
        "clearance_min": es[E_GAP], "slack_steps": es[E_SLACK], "failed_vehicle_landed": es[E_FLAND],
        "t_end": es[E_TEND], "touchdown_vz": es[E_TVZ],
    }  # fmt: skip
    metrics = coop_metrics(sc, ds, counters, status)
    ds.attrs.update(
        scenario=sc.model_dump_json(), status=status.name, metrics=json.dumps(metrics), kind="cooperative"
    )
    return CoopResult(sc, status, ds, counters)
