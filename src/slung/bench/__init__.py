"""``slung bench``: a fixed, versioned suite of task families for slung-load controllers, every
built-in and any user controller or policy scored on it (docs/bench.md).

    import slung.bench as bench
    ds = bench.run(["flc", "flc-zvd"], tasks=["transport"], seeds=20, report=True, out="bench/")
    print(bench.leaderboard(bench.scores(ds)))
"""

from slung.bench.entrants import ENTRANTS, Entrant, EntrantError, controller_entrant, policy_entrant, resolve
from slung.bench.families import FAMILIES, SUITE_VERSION, Family, task_rng
from slung.bench.run import QUICK, REPORT_FIRST, TUNE_SEEDS, BenchError, load_bench, run, seed_range, write
from slung.bench.score import BASELINE, SCORED, leaderboard, relative, scores

__all__ = [
    "BASELINE",
    "ENTRANTS",
    "FAMILIES",
    "QUICK",
    "REPORT_FIRST",
    "SCORED",
    "SUITE_VERSION",
    "TUNE_SEEDS",
    "BenchError",
    "Entrant",
    "EntrantError",
    "Family",
    "controller_entrant",
    "leaderboard",
    "load_bench",
    "policy_entrant",
    "relative",
    "resolve",
    "run",
    "scores",
    "seed_range",
    "task_rng",
    "write",
]
