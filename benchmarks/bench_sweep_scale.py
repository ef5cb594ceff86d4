"""A sweep at scale: 10,000 runs of 60 s with 10 Hz traces (the 13 trace variables), in process
on 2 threads: the store's size on disk, the process's peak memory, and ``load_sweep``'s time
(in a fresh process, as a user opening the store later would).

Run:  python benchmarks/bench_sweep_scale.py [--runs N]
The flights are the bundled square with the 1 kg load (mass drawn per run) at dt = 5 ms, so
that 10,000 of them take about two minutes on 2 cores: the store, the traces and the memory
are those of 60 s flights at any step (traces are kept at 10 Hz either way). Prints figures
only; nothing here is asserted.
"""

from __future__ import annotations

import resource
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from slung.sweep import SweepSpec, run_sweep

LOAD = """
import sys, time
t0 = time.perf_counter()
from slung.sweep import load_sweep
t1 = time.perf_counter()
ds = load_sweep(sys.argv[1])
t2 = time.perf_counter()
print(t1 - t0, t2 - t1, ds.nbytes, ds.sizes["run"])
"""


def main() -> None:
    runs = int(sys.argv[sys.argv.index("--runs") + 1]) if "--runs" in sys.argv else 10_000
    spec = SweepSpec(
        base="square-flc-load",
        runs=runs,
        seed=1,
        name=f"scale{runs}",
        set={"duration": 60.0, "dt": 0.005, "control_period": 0.005},
        vary={"random": {"params.m_L": {"uniform": [0.5, 1.5]}}},
        output={"trace_rate": 10.0},
    )
    out = Path(tempfile.mkdtemp(prefix="slung-scale-")) / "store"
    try:
        t0 = time.perf_counter()
        ds = run_sweep(spec, out, threads=2)
        wall = time.perf_counter() - t0
        peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024  # Linux: kB
        ok = int(ds["ok"].sum())
        del ds
        files = list((out / "chunks").glob("*.nc"))
        disk = sum(p.stat().st_size for p in files)
        load = subprocess.run(
            [sys.executable, "-c", LOAD, str(out)], capture_output=True, text=True, check=True
        )
        t_import, t_load, nbytes, n = load.stdout.split()
        print(
            f"slung sweep at scale: {runs} runs x 60 s (dt = 5 ms), 10 Hz traces of 13 variables, 2 threads"
        )
        print(f"  wall time            : {wall:7.1f} s ({ok} runs ok)")
        print(f"  store on disk        : {disk / 1e6:7.1f} MB in {len(files)} chunk files")
        print(f"  peak memory (RSS)    : {peak / 1e6:7.1f} MB (the sweep's process, its load_sweep included)")
        print(f"  load_sweep, fresh    : {float(t_load):7.2f} s for {n} runs ({int(nbytes) / 1e6:.0f} MB;")
        print(f"                         importing slung.sweep before it: {float(t_import):.2f} s)")
    finally:
        shutil.rmtree(out.parent, ignore_errors=True)


if __name__ == "__main__":
    main()
