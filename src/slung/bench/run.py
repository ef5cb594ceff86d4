"""Flying the bench: every entrant on every task it enters, in threads, into one dataset.

Each scenario task is ``slung.simulate``'s numbers for the entrant's scenario (prepare, the
compiled loop, then ``summarize``: the same status and metrics without building the dataset;
the loop releases the GIL, so tasks fly in parallel, as in a sweep); an env task is one Gymnasium
episode of the entrant's policy. A scenario the schema refuses for this entrant (a plan it
cannot fly, say) is the task's status ``REFUSED`` with its one-line reason, not the bench's end.
"""

from __future__ import annotations

import math
import os
import time
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np
import xarray as xr

from slung._threads import thread_map
from slung.bench.entrants import COOP_FAMILIES, ENTRANTS, Entrant, EntrantError, resolve
from slung.bench.families import FAMILIES, SUITE_VERSION, task_rng
from slung.bench.feasibility import air_angle_peak
from slung.bench.score import SCORED, leaderboard, relative, scores
from slung.scenarios.schema import Scenario, ScenarioError, did_you_mean
from slung.simulation.loop import general_only

__all__ = ["QUICK", "REPORT_FIRST", "TUNE_SEEDS", "BenchError", "load_bench", "run", "seed_range", "write"]

TUNE_SEEDS = 100
"""Seeds 0..99 are the tuning seeds."""
REPORT_FIRST = 1000
"""Reported scores use seeds from 1000 on."""
ARRIVE_DISTANCE = 0.2
"""arrival_time: the vehicle within this of the final reference point [m] ..."""
ARRIVE_SWING = math.radians(2.0)
"""... and the swing below this [rad], from then to the end."""
METRICS = tuple(SCORED)
GOAL_MISS = 0.5
"""An env episode that ends this far or farther from its goal [m] is MISSED_GOAL, not a success."""


class BenchError(ValueError):
    """Bad input to the bench (one line)."""


def seed_range(seeds: int, first: int | None, report: bool) -> range:
    """The seeds flown: tuning seeds 0..99, or report seeds from 1000 on (``report``)."""
    if seeds < 1:
        raise BenchError(f"--seeds {seeds}: give at least one seed per family")
    if report:
        first = REPORT_FIRST if first is None else first
        if first < REPORT_FIRST:
            clash = " overlaps the tuning seeds 0-99;" if first < TUNE_SEEDS else ""
            raise BenchError(f"--first {first}:{clash} reported scores use seeds from {REPORT_FIRST} on")
        return range(first, first + seeds)
    first = 0 if first is None else first
    if first < 0 or first + seeds > TUNE_SEEDS:
        raise BenchError(
            f"seeds {first}-{first + seeds - 1}: tuning uses seeds 0-{TUNE_SEEDS - 1}; "
            f"ask for --report to fly seeds from {REPORT_FIRST} on"
        )
    return range(first, first + seeds)


def _families(tasks: Sequence[str] | None) -> list[str]:
    if not tasks:
        return list(FAMILIES)
    for t in tasks:
        if t not in FAMILIES:
            raise BenchError(
                f"unknown task family {t!r}{did_you_mean(t, list(FAMILIES))} "
                f"(families: {', '.join(FAMILIES)})"
            )
    return list(dict.fromkeys(tasks))


def _entrants(entrants: Sequence[str | Entrant] | None, action: str | None) -> list[Entrant]:
    if not entrants:  # every built-in whose optional extra is installed
        return [e for e in ENTRANTS.values() if e.missing() is None]
    out = []
    for e in entrants:
        if isinstance(e, str) and ":" not in e and e not in ENTRANTS:
            raise BenchError(
                f"unknown entrant {e!r}{did_you_mean(e, list(ENTRANTS))} (built-ins: {', '.join(ENTRANTS)})"
            )
        try:
            out.append(resolve(e, action))
        except EntrantError as exc:
            raise BenchError(str(exc)) from None
    for e in out:
        if e.missing() is not None:
            raise BenchError(f"entrant {e.name} needs an optional extra: {e.missing()}")
    names = [e.name for e in out]
    twice = sorted({n for n in names if names.count(n) > 1})
    if twice:
        raise BenchError(f"entrant {twice[0]!r} given twice")
    return out


def _arrival(r: Mapping[str, np.ndarray]) -> float:
    """The first time from which the vehicle stays within ARRIVE_DISTANCE of the final
    reference point and the swing below ARRIVE_SWING [s]; inf if it never does. ``r``: the
    run's logged columns by name, ``time`` included."""
    from slung.simulation.metrics import swing_angle

    t = np.asarray(r["time"])
    pos = np.stack([np.asarray(r[k]) for k in ("x", "y", "z")], axis=1)
    goal = np.array([float(np.asarray(r[k])[-1]) for k in ("x_ref", "y_ref", "z_ref")])
    near = np.linalg.norm(pos - goal, axis=1) < ARRIVE_DISTANCE
    near &= swing_angle(np.asarray(r["phiL"]), np.asarray(r["thetaL"])) < ARRIVE_SWING
    return _settled_from(t, near, float(t[0]))


def _settled_from(t: np.ndarray, near: np.ndarray, start: float) -> float:
    """The first time from which ``near`` holds to the end (``start`` if always; inf if not at
    the end) [s]."""
    if not near[-1]:
        return math.inf
    away = np.flatnonzero(~near)
    return float(t[away[-1] + 1]) if away.size else start


def _fly(entrant: Entrant, data: dict[str, Any]) -> dict[str, Any]:
    from slung.simulation.run import prepare, run, summarize

    if "vehicles" in data:
        return _fly_coop(entrant, data)
    try:
        sc = Scenario.from_dict(entrant.scenario(data), source=entrant.name)
        ctrl = entrant.controller(sc) if entrant.controller is not None else None
        r = summarize(run(prepare(sc, controller=ctrl)))  # simulate's numbers, no dataset
    except ScenarioError as exc:  # the schema's one-line reason (e.g. a plan it cannot fly)
        return {"status": "REFUSED", "ok": False, "message": str(exc).splitlines()[0]}
    m = r.metrics
    out = {"status": r.status.name, "ok": bool(r.status.ok), "message": r.message}
    out.update({k: float(m.get(k, math.nan)) for k in METRICS if k != "arrival_time"})
    out["arrival_time"] = _arrival(r.columns) if r.status.ok else math.inf
    return out


def _fly_coop(entrant: Entrant, data: dict[str, Any]) -> dict[str, Any]:
    """A cooperative task: ``slung.coop.simulate_coop``. RMS error and peak swing are the
    payload's (its distance from its reference; the largest angle from the vertical of the line
    from the vehicles' mean hook to it), arrival the first time from which the payload stays
    within ARRIVE_DISTANCE of its final reference point; the single-load swing metrics do not
    apply (NaN)."""
    from slung.coop import simulate_coop
    from slung.coop.schema import CoopScenario

    try:
        r = simulate_coop(CoopScenario.from_dict(entrant.scenario(data), source=entrant.name))
    except ScenarioError as exc:
        return {"status": "REFUSED", "ok": False, "message": str(exc).splitlines()[0]}
    m, ds = r.metrics(), r.data
    out = {"status": r.status.name, "ok": bool(r.ok), "message": r.status.message}
    out.update({k: math.nan for k in METRICS})
    out["rms_error"] = float(m["payload_rms_error"])
    out["swing_peak"] = float(m["payload_swing_max"])
    pos = np.stack([ds[k].values for k in ("xP", "yP", "zP")], axis=1)
    goal = np.array([float(ds[k].values[-1]) for k in ("x_ref", "y_ref", "z_ref")])
    t = ds["time"].values
    near = np.linalg.norm(pos - goal, axis=1) < ARRIVE_DISTANCE
    out["arrival_time"] = _settled_from(t, near, float(t[0])) if r.ok else math.inf
    return out


def _episode(entrant: Entrant, data: dict[str, Any]) -> dict[str, Any]:
    """One env episode of ``entrant.policy``: status, RMS goal error, swing statistics."""
    from slung.envs.env import SlungLoadEnv
    from slung.simulation.metrics import swing_angle

    env = SlungLoadEnv(**data["config"], action=entrant.action)
    obs, _ = env.reset(seed=data["seed"], options=data["options"])
    err, swing, times = [], [], []
    status, done = "COMPLETED", False
    while not done:
        action = _action(entrant, obs)
        obs, _, terminated, truncated, info = env.step(action)
        err.append(float(np.linalg.norm(obs[0:3])))
        swing.append(float(swing_angle(obs[12], obs[13])))
        times.append(info["t"])
        done = terminated or truncated
        if terminated:
            status = info["status"].name
    e, s, t = np.array(err), np.array(swing), np.array(times)
    late = t >= t[-1] - 3.0
    if status == "COMPLETED" and e[-1] >= GOAL_MISS:
        status = "MISSED_GOAL"
    arrival = _settled_from(t, (e < ARRIVE_DISTANCE) & (s < ARRIVE_SWING), 0.0)
    ok = status == "COMPLETED"
    why = (
        f"{e[-1]:.2f} m from the goal at the end"
        if status == "MISSED_GOAL"
        else f"ended at t = {t[-1]:.2f} s"
    )
    return {
        "status": status,
        "ok": ok,
        "message": "" if ok else f"episode {why}",
        "rms_error": float(np.sqrt(np.mean(e**2))),
        "excess_swing_rms": math.nan,
        "swing_peak_ratio": math.nan,
        "swing_peak": float(s.max()),
        "after_stop_residual": float(s[late].max()),
        "arrival_time": arrival,
    }


def _action(entrant: Entrant, obs: np.ndarray) -> np.ndarray:
    try:
        a = np.asarray(entrant.policy(obs), dtype=float)  # type: ignore[misc]
    except (TypeError, ValueError) as exc:
        raise BenchError(f"entrant {entrant.name}: the policy's action is not numbers: {exc}") from None
    if a.shape != (4,):
        raise BenchError(
            f"entrant {entrant.name}: the policy returned an action of shape {a.shape}; "
            f"the '{entrant.action}' mode takes 4 numbers in [-1, 1]"
        )
    return a


def _check_policies(entrants: list[Entrant], families: list[str]) -> None:
    """A policy whose action does not fit its mode is refused before anything flies."""
    env_fams = [f for f in families if FAMILIES[f].env]
    for e in entrants:
        if e.policy is None or not any(e.enters(f, True) for f in env_fams):
            continue
        from slung.envs.env import SlungLoadEnv

        obs, _ = SlungLoadEnv(action=e.action).reset(seed=0)
        try:
            _action(e, obs)
        except BenchError:
            raise
        except Exception as exc:  # a user's policy that raises: one line before anything flies
            raise BenchError(f"entrant {e.name}: the policy raised {type(exc).__name__}: {exc}") from None


def run(
    entrants: Sequence[str | Entrant] | None = None,
    tasks: Sequence[str] | None = None,
    seeds: int = 20,
    first: int | None = None,
    report: bool = False,
    out: str | Path | None = None,
    threads: int | None = None,
    action: str | None = None,
    progress: Callable[[int, int], None] | None = None,
) -> xr.Dataset:
    """Fly ``entrants`` (built-in names, ``module:name``, :class:`Entrant`; default: every
    built-in whose optional extra is installed) on ``seeds`` tasks of each family in ``tasks``
    (default: all) and return the dataset (dimension ``task``: coordinates entrant, family,
    seed; status, ok, message, the scored metrics in SI units). ``report``: seeds from 1000 on
    (else the tuning seeds 0-99). ``out``: also write bench.nc, scores.nc, leaderboard.md and
    index.html there."""
    fams = _families(tasks)
    ents = _entrants(entrants, action)
    seed_list = seed_range(seeds, first, report)
    _check_policies(ents, fams)
    jobs = []
    air: dict[tuple[str, int], float] = {}
    for f in fams:
        fam = FAMILIES[f]
        for s in seed_list:
            data = fam.draw(task_rng(f, s))
            entered = [(e, f, s, data) for e in ents if e.enters(f, fam.env)]
            if entered and not (fam.env or fam.coop):
                air[(f, s)] = air_angle_peak(data)  # the task's, the same for every entrant
            jobs += entered
    if not jobs:
        raise BenchError(
            "no entrant enters these families (policies fly only the env families, the coop "
            "entrants only the cooperative one; slung bench --list says who flies what)"
        )
    named = ents if entrants else []  # asked for by name: each must fly something here
    idle = [e.name for e in named if not any(e.enters(f, FAMILIES[f].env) for f in fams)]
    if idle:
        raise BenchError(
            f"entrant {idle[0]} enters none of these families ({', '.join(fams)}); "
            "slung bench --list says who flies what"
        )
    if len(ents) > 1:  # many kinds of run: one loop with every path, not a variant first
        general_only()
    done = [0]
    t0 = time.perf_counter()

    def fly(job: tuple[Entrant, str, int, dict[str, Any]]) -> dict[str, Any]:
        e, f, _, data = job
        start = time.perf_counter()
        try:
            res = _episode(e, data) if FAMILIES[f].env else _fly(e, data)
        except BenchError:
            raise
        except Exception as exc:  # a user's controller that raises: its task's status
            res = {"status": "ERROR", "ok": False, "message": f"{type(exc).__name__}: {exc}"}
        res["wall_s"] = time.perf_counter() - start
        done[0] += 1
        if progress is not None:
            progress(done[0], len(jobs))
        return res

    results = thread_map(fly, jobs, threads or os.cpu_count() or 1)
    n = len(jobs)
    ds = xr.Dataset(
        {
            "status": ("task", [r["status"] for r in results]),
            "ok": ("task", np.array([r["ok"] for r in results], dtype=bool)),
            "message": ("task", [r["message"] for r in results]),
            **{m: ("task", np.array([r.get(m, math.nan) for r in results], dtype=float)) for m in METRICS},
            "wall_s": ("task", np.array([r["wall_s"] for r in results])),
            "air_angle_peak": ("task", np.array([air.get((j[1], j[2]), math.nan) for j in jobs])),
        },
        coords={
            "entrant": ("task", [j[0].name for j in jobs]),
            "family": ("task", [j[1] for j in jobs]),
            "seed": ("task", np.array([j[2] for j in jobs], dtype=np.int64)),
        },
        attrs={
            "suite_version": SUITE_VERSION,
            "seeds": f"{seed_list.start}-{seed_list.stop - 1}",
            "split": "report" if report else "tuning",
            "wall_s": round(time.perf_counter() - t0, 2),
            "tasks": n,
        },
    )
    for m, (_, unit, _) in SCORED.items():
        ds[m].attrs["units"] = {"deg": "rad"}.get(unit, unit)
    ds["air_angle_peak"].attrs.update(units="rad", long_name="air-forced load angle peak (bench.feasibility)")
    if out is not None:
        write(ds, out)
    return ds


def write(ds: xr.Dataset, out: str | Path) -> None:
    """bench.nc (the tasks), scores.nc, leaderboard.md and index.html (with its figures) in ``out``."""
    from slung.bench.page import html_page

    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    sc = scores(ds)
    for name, data in (("bench.nc", ds), ("scores.nc", sc)):
        tmp = out / f".{name}.tmp"
        data.to_netcdf(tmp, engine="h5netcdf")
        tmp.replace(out / name)
    (out / "leaderboard.md").write_text(leaderboard(sc, relative(ds)))
    (out / "index.html").write_text(html_page(ds, sc))


def load_bench(out: str | Path) -> xr.Dataset:
    """The task dataset a bench run wrote to ``out``."""
    path = Path(out) / "bench.nc"
    if not path.is_file():
        raise BenchError(f"{out}: no bench.nc (not a bench output folder)")
    with xr.open_dataset(path, engine="h5netcdf") as ds:
        return ds.load()


QUICK = {
    "tasks": ("transport", "yaw", "wind", "turbulence", "uncertainty", "rotor-failure", "real"),
    "seeds": 3,
    "entrants": tuple(
        name
        for name, e in ENTRANTS.items()
        if e.needs is None and not set(e.families or ()) & set(COOP_FAMILIES)
    ),
}
"""The quick subset ``slung reproduce`` runs on the report seeds: the built-ins that need no
optional extra (so that its numbers are the same whatever is installed)."""
