"""Sweep throughput: coupled plant steps per second for FLC + load (60 s flights of the bundled
square with the 1 kg load, the load mass drawn at random), in process with 1 and 2 threads,
on a local Dask cluster of 2 single-threaded workers, and the wall time of 1000 x 60 s.

Run:  python benchmarks/bench_sweep.py [--quick]
Every figure is end to end: validating the runs, simulating, metrics, writing the store.
Prints figures only; nothing here is asserted.
"""

from __future__ import annotations

import shutil
import sys
import tempfile
import time
from pathlib import Path

from slung.sweep import SweepSpec, run_sweep
from slung.sweep.spec import validate_runs


def spec(runs: int) -> SweepSpec:
    s = SweepSpec(
        base="square-flc-load",
        runs=runs,
        seed=1,
        name=f"bench{runs}",
        set={"duration": 60.0},
        vary={"random": {"params.m_L": {"uniform": [0.5, 1.5]}}},
    )
    validate_runs(s)
    return s


def timed(s: SweepSpec, repeats: int = 1, **kw) -> float:
    best = float("inf")
    for _ in range(repeats):
        out = Path(tempfile.mkdtemp(prefix="slung-bench-"))
        try:
            t0 = time.perf_counter()
            ds = run_sweep(s, out / "store", **kw)
            best = min(best, time.perf_counter() - t0)
            assert int(ds["ok"].sum()) == s.n_runs
        finally:
            shutil.rmtree(out, ignore_errors=True)
    return best


def loop_alone(s: SweepSpec, threads: int, repeats: int = 2) -> float:
    """Wall time [s] of the compiled loops of the sweep's runs alone in ``threads`` threads:
    every run prepared beforehand, no result, metrics or store (the ceiling of a sweep)."""
    from slung._threads import thread_map
    from slung.simulation.run import prepare, run
    from slung.sweep.spec import scenario_of

    best = float("inf")
    base = s.base_data()
    for _ in range(repeats):
        preps = [prepare(scenario_of(s, i, base)) for i in range(s.n_runs)]
        t0 = time.perf_counter()
        thread_map(run, preps, threads)
        best = min(best, time.perf_counter() - t0)
    return best


def main() -> None:
    quick = "--quick" in sys.argv
    s = spec(100)
    steps = s.n_runs * 60_000
    timed(spec(2), threads=2)  # compile / load the kernels
    print("slung sweep benchmark: FLC + 1 kg load, square, 60 s flights at dt = 1 ms (60,000 steps each)")
    t1 = timed(s, 2, threads=1)
    t2 = timed(s, 2, threads=2)
    print(f"  in process, 1 thread   : {steps / t1 / 1e6:5.2f} M steps/s ({t1:5.2f} s for 100 runs)")
    print(f"  in process, 2 threads  : {steps / t2 / 1e6:5.2f} M steps/s ({t2:5.2f} s for 100 runs)")
    tl = loop_alone(s, 2)
    print(f"  the loops alone, 2 thr.: {steps / tl / 1e6:5.2f} M steps/s ({tl:5.2f} s): the sweep end to end")
    print(f"                           is {tl / t2:.2f}x the compiled loops alone")
    try:
        import distributed  # noqa: F401
    except ImportError:
        print("  Dask                   : not installed (pip install 'slung[dask]')")
    else:
        d = s if quick else spec(400)
        ref = t2 if quick else timed(d, 1, threads=2)
        td = timed(d, 1, workers=2)
        rate = d.n_runs * 60_000 / td / 1e6
        print(f"  Dask, 2 local workers  : {rate:5.2f} M steps/s ({td:5.2f} s for {d.n_runs} runs, cluster")
        print(f"                           start included: {td / ref:.2f}x in process's {ref:.2f} s)")
    if not quick:
        big = spec(1000)
        tb = timed(big, 1, threads=2)
        print(f"  1000 x 60 s, 2 threads : {tb:5.1f} s wall ({1000 * 60_000 / tb / 1e6:.2f} M steps/s)")


if __name__ == "__main__":
    main()
