"""The full bench: every built-in entrant on every family at 20 report seeds (target: within
10 minutes on 2 cores). Prints the wall time, tasks per second, the cost per entrant and per
family, and the plant steps per second of the scenario tasks.

Run:  python benchmarks/bench_suite.py [--seeds 20] [--out bench-full]
"""

from __future__ import annotations

import argparse
import time

import slung.bench as bench


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--seeds", type=int, default=20)
    ap.add_argument("--out", default=None)
    args = ap.parse_args()
    bench.run(["flc"], ["transport"], seeds=1, report=True)  # compile outside the timing
    t0 = time.perf_counter()
    ds = bench.run(seeds=args.seeds, report=True, out=args.out)
    wall = time.perf_counter() - t0
    n = ds.sizes["task"]
    print(f"full suite: {n} tasks, {args.seeds} seeds per family, {wall:.1f} s wall "
          f"({n / wall:.1f} tasks/s); target 600 s")  # fmt: skip
    for by in ("entrant", "family"):
        cost = ds["wall_s"].groupby(by).sum().to_series().sort_values(ascending=False)
        print(f"thread seconds by {by}: " + ", ".join(f"{k} {v:.1f}" for k, v in cost.items()))
    print(bench.leaderboard(bench.scores(ds)).split("\n#### ")[0])


if __name__ == "__main__":
    main()
