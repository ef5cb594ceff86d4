"""Engine speed: µs per 1 ms RK4 step (plant alone, whole loop), compile and start-up times.

Run:  python benchmarks/bench_engine.py
Prints figures only; nothing here is asserted (speed lives in benchmarks, not in tests).
"""

from __future__ import annotations

import os
import subprocess
import sys
import time

import numpy as np

REPEATS = 5


def _best(fn, repeats: int = REPEATS) -> float:
    best = float("inf")
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t0)
    return best


def first_call_compile_seconds() -> float:
    """Compile time of the whole loop in a fresh process with the numba cache disabled."""
    code = (
        "import time, numba; t=time.perf_counter(); import slung; "
        "slung.simulate('hover'); print(time.perf_counter()-t)"
    )
    env = {**os.environ, "NUMBA_CACHE_DIR": os.path.join(os.getcwd(), ".bench_nocache")}
    subprocess.run([sys.executable, "-c", "import shutil,sys; shutil.rmtree(sys.argv[1], True)",
                    env["NUMBA_CACHE_DIR"]], check=True)  # fmt: skip
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, check=True)
    subprocess.run([sys.executable, "-c", "import shutil,sys; shutil.rmtree(sys.argv[1], True)",
                    env["NUMBA_CACHE_DIR"]], check=True)  # fmt: skip
    return float(out.stdout.strip().splitlines()[-1])


def warm_start_seconds() -> float:
    """Wall time of a second process (numba cache warm): import, simulate a 1 s hover."""
    code = (
        "import slung; from slung.scenario import load, Scenario; "
        "d = load('hover').model_dump(); d['duration'] = 1.0; slung.simulate(Scenario.from_dict(d))"
    )
    subprocess.run([sys.executable, "-c", code], check=True)  # make sure the cache is warm
    t0 = time.perf_counter()
    subprocess.run([sys.executable, "-c", code], check=True)
    return time.perf_counter() - t0


def main() -> None:
    import slung
    from slung.engine import integrate_open_loop
    from slung.plant import hover_input, params_array
    from slung.scenario import Scenario, load

    params = slung.Params()
    p = params_array(params)
    x0 = np.zeros(16)
    x0[2] = 10.0
    x0[6:8] = [0.2, -0.1]
    u = hover_input(params) + np.array([0.5, 0.01, -0.01, 0.001])
    n = 200_000
    integrate_open_loop(x0, u, p, 1e-3, 10)  # compile / load from cache
    t_plant = _best(lambda: integrate_open_loop(x0, u, p, 1e-3, n))
    plant_us = t_plant / n * 1e6

    data = load("hover").model_dump()
    data.update(duration=60.0, log_period=0.01)
    data["initial"].update(position=(0.5, -0.5, 5.0), load_angles=(0.15, -0.1))
    sc = Scenario.from_dict(data)
    slung.simulate(sc)
    t_loop = _best(lambda: slung.simulate(sc))
    loop_us = t_loop / 60_000 * 1e6

    flc = load("square-flc-load")
    slung.simulate(flc)
    t_flc = _best(lambda: slung.simulate(flc))
    flc_us = t_flc / round(flc.duration / flc.dt) * 1e6

    print("slung engine benchmark (dt = 1 ms, thesis vehicle with the 1 kg load)")
    print(
        f"  plant RK4 step (open loop, I_r on)  : {plant_us:7.3f} us/step  "
        f"({1e-3 / (plant_us * 1e-6):,.0f}x real time)"
    )
    print(f"  whole loop, hover controller, 60 s  : {loop_us:7.3f} us/step  ({t_loop * 1e3:.1f} ms wall, "
          f"{t_loop / 60:.2e} s wall per simulated s, {60 / t_loop:,.0f}x real time)")  # fmt: skip
    print(f"  whole loop, FLC, square-flc-load    : {flc_us:7.3f} us/step  ({t_flc * 1e3:.1f} ms wall for "
          f"{flc.duration:.0f} s, {t_flc / flc.duration:.2e} s wall per simulated s)")  # fmt: skip
    print(f"  first-call compile (cold cache)     : {first_call_compile_seconds():7.2f} s")
    print(f"  second process start-up, warm cache : {warm_start_seconds():7.2f} s (import + 1 s hover)")


if __name__ == "__main__":
    main()
