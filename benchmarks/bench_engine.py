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


def marginal_us_per_step(slung, sc, make_controller=None) -> tuple[float, float]:
    """(end-to-end us/step of ``simulate``, marginal us/step): the marginal cost is the
    difference between a run and one twice as long, so the fixed cost of building the
    result (xarray, metrics) cancels."""
    from slung.scenarios.schema import Scenario

    def timed(duration: float) -> float:
        data = sc.model_dump()
        data["duration"] = duration
        s2 = Scenario.from_dict(data)
        ctrl = make_controller(s2) if make_controller else None
        slung.simulate(s2, controller=ctrl)  # compile (a user's kernel: once per process)
        return _best(lambda: slung.simulate(s2, controller=ctrl))

    t1 = timed(sc.duration)
    t2 = timed(2 * sc.duration)
    steps = round(sc.duration / sc.dt)
    return t1 / steps * 1e6, (t2 - t1) / steps * 1e6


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


def warm_start_seconds(repeats: int = 5) -> float:
    """Wall time of a second process (numba's cache and Python's bytecode cache warm: the
    first run writes them, PYTHONDONTWRITEBYTECODE is dropped): import, simulate a 1 s hover,
    exit; the best of ``repeats``."""
    code = (
        "import slung; from slung.scenarios.schema import load, Scenario; "
        "d = load('hover').model_dump(); d['duration'] = 1.0; slung.simulate(Scenario.from_dict(d))"
    )
    env = {k: v for k, v in os.environ.items() if k != "PYTHONDONTWRITEBYTECODE"}
    subprocess.run([sys.executable, "-c", code], check=True, env=env)  # make sure the caches are warm
    best = float("inf")
    for _ in range(repeats):
        t0 = time.perf_counter()
        subprocess.run([sys.executable, "-c", code], check=True, env=env)
        best = min(best, time.perf_counter() - t0)
    return best


def plant_us_per_step(n: int = 200_000) -> float:
    """us per open-loop RK4 step of the coupled plant (load swinging, off hover)."""
    import slung
    from slung.plant import hover_input, params_array
    from slung.simulation.loop import integrate_open_loop

    params = slung.Params()
    p = params_array(params)
    x0 = np.zeros(16)
    x0[2] = 10.0
    x0[6:8] = [0.2, -0.1]
    u = hover_input(params) + np.array([0.5, 0.01, -0.01, 0.001])
    integrate_open_loop(x0, u, p, 1e-3, 10)  # compile / load from cache
    return _best(lambda: integrate_open_loop(x0, u, p, 1e-3, n)) / n * 1e6


def flc_scenario():
    """The FLC on the square with the 1 kg load, 60 s."""
    from slung.scenarios.schema import Scenario, load

    data = load("square-flc-load").model_dump()
    data["duration"] = 60.0
    return Scenario.from_dict(data)


def real_scenario(**stages):
    """square-flc-load-real (60 s): rotors with a 30 ms lag, IMU at 1 kHz, motion capture and the
    hook encoder at 100 Hz, the EKF; ``stages`` replace its tables (e.g. ``sensors=...``)."""
    from slung.scenarios.schema import Scenario, load

    data = load("square-flc-load-real").model_dump()
    data.update(duration=60.0, **stages)
    return Scenario.from_dict(data)


def nn_scenario(outer: bool, model: bool = False):
    """The NN-FLC on the square with the load, 60 s: the thesis network, (``outer``) the
    product network with the outer 11-10-2 network, or (``model``) the network on the FLC's
    nominal model (the bench's nnflc-aug)."""
    from slung.scenarios.schema import Scenario, load

    data = load("square-nnflc").model_dump()
    data.update(duration=60.0)
    data["params"]["load_attached"] = True
    data["initial"] = {"position": (0.0, 0.0, 3.0)}
    data["trajectory"]["start_altitude"] = 3.0
    if outer:
        data["controller"]["gains"] = {"nn": {"outer": True, "F_attitude": 2.0}}
    if model:
        data["controller"]["gains"] = {"nn": {"model": "nominal"}}
    return Scenario.from_dict(data)


def main() -> None:
    import slung
    from slung.scenarios.schema import Scenario, load
    from slung.wind import WindField

    plant_us = plant_us_per_step()

    data = load("hover").model_dump()
    data.update(duration=60.0, log_period=0.01)
    data["initial"].update(position=(0.5, -0.5, 5.0), load_angles=(0.15, -0.1))
    hover = Scenario.from_dict(data)

    flc, nn, nn_outer = flc_scenario(), nn_scenario(False), nn_scenario(True)
    nn_model = nn_scenario(False, model=True)

    data = load("square-flc-load-turbulence").model_dump()
    data["duration"] = 60.0
    turbulent = Scenario.from_dict(data)  # the FLC's wind gains, the package's drag on
    data["wind"] = None
    still = Scenario.from_dict(data)
    wind_table_us = _best(lambda: WindField(turbulent.wind, 60.0, 1e-3)) / 60e3 * 1e6

    print("slung engine benchmark (dt = 1 ms, thesis vehicle with the 1 kg load, 60 s flights)")
    print(f"  plant RK4 step (open loop, I_r on)  : {plant_us:7.3f} us/step  "
          f"({1e-3 / (plant_us * 1e-6):,.0f}x real time)")  # fmt: skip
    print("  whole loop (end-to-end simulate() / marginal per step):")
    for label, sc in (("hover controller", hover), ("FLC, square with load", flc),
                      ("NN-FLC 21-10-4, square, load", nn),
                      ("  + outer network 11-10-2", nn_outer),
                      ("  on the FLC's model (nnflc-aug)", nn_model)):  # fmt: skip
        total, marginal = marginal_us_per_step(slung, sc)
        print(f"    {label:<32}: {total:6.3f} / {marginal:6.3f} us/step  "
              f"({total * 60:.1f} ms for 60 s, {total * 1e-3:.2e} s wall per simulated s)")  # fmt: skip
    real = real_scenario()
    lag_only = real_scenario(sensors=None, estimator={"kind": "truth"})
    for label, sc in (("FLC, square, rotor lag only", lag_only),
                      ("FLC, square, every stage real", real)):  # fmt: skip
        total, marginal = marginal_us_per_step(slung, sc)
        print(f"    {label:<32}: {total:6.3f} / {marginal:6.3f} us/step  "
              f"({1e3 / marginal:,.0f}x real time)")  # fmt: skip
    for label, sc in (("FLC, load with drag, still air", still),
                      ("  same, moderate turbulence + gust", turbulent)):  # fmt: skip
        total, marginal = marginal_us_per_step(slung, sc)
        print(f"    {label:<32}: {total:6.3f} / {marginal:6.3f} us/step  (wind table included)")
    print(f"    building the wind table           : {wind_table_us:6.3f} us per simulated step")
    from slung.control import CompiledController
    from slung.control.flc import FLCController, flc_step

    def user_flc(sc):  # the FLC's own kernel, handed in as a user's compiled controller
        f = FLCController(sc.nominal_params, sc.controller.gains, sc.control_period)
        return CompiledController(flc_step, f.parameters(), f.init(sc.nominal_params), f.signals)

    def python_flc(sc):  # the same kernel, sampled from Python each step
        f = FLCController(sc.nominal_params, sc.controller.gains, sc.control_period)

        class FromPython:
            def init(self, params):
                return f.init(params)

            def step(self, state, t, x, ref):
                return f.step(state, t, x, ref)

        return FromPython()

    short = Scenario.from_dict({**flc.model_dump(), "duration": 6.0})
    for label, sc, make in (("FLC as a CompiledController", flc, user_flc),
                            ("FLC from Python (6 s flight)", short, python_flc)):  # fmt: skip
        total, marginal = marginal_us_per_step(slung, sc, make)
        print(f"    {label:<32}: {total:6.3f} / {marginal:6.3f} us/step")
    print(f"  first-call compile (cold cache)     : {first_call_compile_seconds():7.2f} s")
    print(f"  second process start-up, warm cache : {warm_start_seconds():7.2f} s (import + 1 s hover)")


if __name__ == "__main__":
    main()
