"""The FLC + load loop's step, stage by stage: what each compiled stage costs alone, in a
tight compiled loop over the arrays of a real run (the bundled square with the 1 kg load),
against the whole loop's marginal cost per step.

Run:  python benchmarks/bench_stages.py
Prints figures only; nothing here is asserted. A stage timed alone runs hot in the cache and
without the loop's branches around it, so the stages need not add up to the whole step: the
remainder is the loop's own work (mixer, counters, limits, ground rules, branches).
"""

from __future__ import annotations

import time

import numpy as np
from numba import njit

from slung.control.dispatch import controller_step
from slung.plant.coupled import deriv_h
from slung.plant.integrate import rk4_step
from slung.plant.rotors import net_rotor_momentum
from slung.scenarios.schema import load
from slung.simulation.loop import _log
from slung.simulation.run import prepare, run
from slung.trajectory.segments import evaluate_into

N = 200_000
REPEATS = 5


@njit
def _n_deriv(n, x, u, h, p, out):
    s = 0.0
    for _ in range(n):
        s += deriv_h(x, u, h, p, out)
    return s


@njit
def _n_rk4(n, x, u, h, p, dt, xn, k1, k2, k3, k4, xt):
    s = 0.0
    for _ in range(n):
        s += rk4_step(x, u, h, p, dt, xn, k1, k2, k3, k4, xt)
    return s


@njit
def _n_ref(n, table, dt, out):
    s = 0.0
    for k in range(n):
        evaluate_into(table, (k % 60_000) * dt, out)
        s += out[0]
    return s


@njit
def _n_ctrl(n, kind, c, state, x, ref, cmd, aux, dt):
    s = 0.0
    for k in range(n):
        controller_step(kind, c, state, k * dt, x, ref, cmd, aux)
        s += cmd[0]
    return s


@njit
def _n_log(n, st, s, p, logs):
    m = logs.t.shape[0]
    for k in range(n):
        _log(k % m, 0.0, st, s, p, logs)


@njit
def _n_gyro(n, p, u):
    s = 0.0
    for _ in range(n):
        s += net_rotor_momentum(p, u[0], u[1], u[2], u[3])
    return s


def _ns(fn, *args) -> float:
    fn(10, *args)  # compile
    best = float("inf")
    for _ in range(REPEATS):
        t0 = time.perf_counter()
        fn(N, *args)
        best = min(best, time.perf_counter() - t0)
    return best / N * 1e9


def whole_step_ns(duration: float = 60.0) -> float:
    """Marginal ns per step of the whole loop: a run minus one half as long (fixed costs cancel)."""

    def loop_time(d: float) -> float:
        sc = load("square-flc-load").model_copy(update={"duration": d})
        best = float("inf")
        for _ in range(REPEATS):
            prep = prepare(sc)
            t0 = time.perf_counter()
            run(prep)
            best = min(best, time.perf_counter() - t0)
        return best

    loop_time(1.0)
    return (loop_time(duration) - loop_time(duration / 2)) / (duration / 2 / 1e-3) * 1e9


def main() -> None:
    prep = run(prepare(load("square-flc-load").model_copy(update={"duration": 5.0})))
    m, tm, st, s, logs = prep.model, prep.timing, prep.state, prep.scratch, prep.logs
    x, u, p, dt = st.x.copy(), s.u.copy(), m.p, tm.dt
    h = net_rotor_momentum(p, u[0], u[1], u[2], u[3])
    sc = s
    stages = {
        "one derivative (deriv_h)": _ns(_n_deriv, x, u, h, p, sc.k1),
        "RK4 step (4 derivatives)": _ns(_n_rk4, x, u, h, p, dt, sc.xn, sc.k1, sc.k2, sc.k3, sc.k4, sc.xt),
        "gyroscopic momentum": _ns(_n_gyro, p, u),
        "reference (evaluate_into)": _ns(_n_ref, m.ref_table, dt, sc.ref),
        "controller (FLC sample)": _ns(
            _n_ctrl, tm.kind, m.c.copy(), st.cstate.copy(), x, sc.ref.copy(), st.cmd.copy(), st.aux.copy(), dt
        ),
        "log one sample (_log)": _ns(_n_log, st, s, p, logs),
    }
    whole = whole_step_ns()
    print("slung loop stages: FLC + 1 kg load, square, dt = 1 ms (ns per call, best of 5)")
    for name, ns in stages.items():
        print(f"  {name:28s}: {ns:7.1f} ns")
    per_step = (
        stages["RK4 step (4 derivatives)"]
        + stages["gyroscopic momentum"]
        + stages["reference (evaluate_into)"]
        + stages["controller (FLC sample)"]
        + stages["log one sample (_log)"] / round(prep.scenario.log_period / dt)
    )
    print(f"  whole loop, marginal per step : {whole:7.1f} ns")
    print(f"  stages per step (log 1 in {round(prep.scenario.log_period / dt)}) : {per_step:7.1f} ns")
    print(f"  the loop's own work (rest)    : {whole - per_step:7.1f} ns")


if __name__ == "__main__":
    np.seterr(all="ignore")
    main()
