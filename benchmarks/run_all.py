"""Every speed figure the README claims, measured on this machine, beside the README's value.

Run:  python benchmarks/run_all.py          (about 2 minutes: engine, env, sweep)
      python benchmarks/run_all.py --full   (adds a cold `slung reproduce`, the test suite and
                                             an MP4: about 10 more minutes)

The README's figures were measured on the project's development machine (its line below the
table says which); a shared, older or busier machine is slower. Prints figures only; nothing
is asserted (speed lives in benchmarks, not in tests).
"""

from __future__ import annotations

import os
import platform
import shutil
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).parent))

ROOT = Path(__file__).parents[1]

README_MACHINE = "2-core Intel Xeon VM (Sapphire Rapids class, AVX-512), Python 3.11, idle"
"""Where the README's figures were measured."""

CLAIMS: list[tuple[str, float, str, bool]] = [
    ("plant RK4 step (open loop)", 0.7, "us", False),
    ("closed loop, FLC + load", 1.1, "us/step", False),
    ("closed loop, NN-FLC + outer network", 1.6, "us/step", False),
    ("cooperative loop, 3 vehicles + payload", 4.7, "us/step", False),
    ("vector env, 64 envs (residual)", 120e3, "env steps/s", True),
    ("single env, gym.make (residual)", 30e3, "env steps/s", True),
    ("sweep, 1000 x 60 s flights, 2 threads", 38.0, "s", False),
    ("slung reproduce, cold cache", 265.0, "s", False),
    ("pytest, the whole suite", 320.0, "s", False),
    ("MP4, 60 s flight at 25 fps", 39.0, "s", False),
]
"""(figure, the README's value, unit, higher is better); the last three need --full."""


def _machine() -> str:
    cpu = platform.processor() or "?"
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")
    import numba

    return (f"{cpu}, {os.cpu_count()} cores, Python {platform.python_version()}, numba {numba.__version__}, "
            f"load average {load:.2f} at the start")  # fmt: skip


def _engine() -> dict[str, float]:
    import bench_engine as be

    import slung

    _, flc = be.marginal_us_per_step(slung, be.flc_scenario())
    _, nn = be.marginal_us_per_step(slung, be.nn_scenario(outer=True))
    return {CLAIMS[0][0]: be.plant_us_per_step(), CLAIMS[1][0]: flc, CLAIMS[2][0]: nn}


def _coop() -> dict[str, float]:
    from slung.coop import load_coop
    from slung.coop.loop import coop_loop
    from slung.coop.run import ARGS, prepare

    sc = load_coop("coop3-point-square")
    best = float("inf")
    for _ in range(4):  # the first loads the kernels
        a = prepare(sc)
        t0 = time.perf_counter()
        coop_loop(*(a[k] for k in ARGS))
        best = min(best, time.perf_counter() - t0)
    return {CLAIMS[3][0]: best / round(sc.duration / sc.dt) * 1e6}


def _env() -> dict[str, float]:
    import bench_env
    import gymnasium as gym

    a = np.zeros(4, dtype=np.float32)
    vec = bench_env._vector(gym.make_vec("slung/SlungLoad-v0", num_envs=64), np.tile(a, (64, 1)), 300)
    single = bench_env._single(gym.make("slung/SlungLoad-v0"), a, 2000)
    return {CLAIMS[4][0]: vec, CLAIMS[5][0]: single}


def _sweep() -> dict[str, float]:
    import bench_sweep

    bench_sweep.timed(bench_sweep.spec(2), threads=2)
    return {CLAIMS[6][0]: bench_sweep.timed(bench_sweep.spec(1000), 1, threads=2)}


def _wall(cmd: list[str], env: dict[str, str] | None = None, cwd: Path | None = None) -> float:
    t0 = time.perf_counter()
    subprocess.run(cmd, check=True, env=env, cwd=cwd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    return time.perf_counter() - t0


def _full() -> dict[str, float]:
    import slung
    from slung.interface.animate import animate
    from slung.scenarios.schema import Scenario, load

    out: dict[str, float] = {}
    with tempfile.TemporaryDirectory() as d:
        cache = Path(d) / "numba-cache"  # cold: nothing compiled yet
        env = {**os.environ, "NUMBA_CACHE_DIR": str(cache)}
        slung_exe = str(Path(sys.executable).with_name("slung"))
        out[CLAIMS[7][0]] = _wall([slung_exe, "reproduce", "--out", str(Path(d) / "report")], env)
        shutil.rmtree(cache, ignore_errors=True)
        out[CLAIMS[8][0]] = _wall([sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider"], cwd=ROOT)
        data = load("square-flc-load").model_dump()
        data["duration"] = 60.0
        r = slung.simulate(Scenario.from_dict(data))
        t0 = time.perf_counter()
        animate(r, Path(d) / "f.mp4", fps=25.0)
        out[CLAIMS[9][0]] = time.perf_counter() - t0
    return out


def main() -> None:
    full = "--full" in sys.argv
    print(f"machine: {_machine()}")
    stages: list[Callable[[], dict[str, float]]] = [_engine, _coop, _env, _sweep] + ([_full] if full else [])
    measured: dict[str, float] = {}
    for stage in stages:
        measured.update(stage())
    print("\n| figure | README | measured here | here / README |\n|---|---|---|---|")
    for name, claimed, unit, higher in CLAIMS:
        if name not in measured:
            print(f"| {name} | {claimed:g} {unit} | (--full) | |")
            continue
        v = measured[name]
        shown = f"{v / 1e3:.1f} k {unit}" if v >= 1e4 else f"{v:.3g} {unit}"
        claim = f"{claimed / 1e3:g} k {unit}" if claimed >= 1e4 else f"{claimed:g} {unit}"
        speed = v / claimed if higher else claimed / v
        print(f"| {name} | {claim} | {shown} | {speed:.2f}x {'faster' if speed >= 1 else 'slower'} |")
    print(f"\nREADME's figures: {README_MACHINE}.")


if __name__ == "__main__":
    main()
