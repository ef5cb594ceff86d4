"""A slung sweep on a SLURM cluster through dask-jobqueue: the nodes are asked for as batch jobs
of single-threaded Dask workers, the sweep runs on them (the client, here, stores the chunks as
they complete) and the nodes are given back at the end, or on Ctrl-C.

Run:  python examples/sweep_on_slurm.py STUDY.toml OUT [--nodes 8] [--cores 16] [--queue NAME]
      [--memory-per-core 1GiB] [--walltime 02:00:00] [--resume] [--print-job-script]
Needs ``pip install "slung[dask]" dask-jobqueue`` on the submitting machine and slung on the
nodes. ``--print-job-script`` prints the batch script SLURM would be given and submits nothing.
The memory budget per worker (one per core) is docs/sweeps.md's: about 300 MB used by a worker
flying 60 s flights with 10 Hz traces, 1 GiB asked for.
"""

from __future__ import annotations

import argparse
import sys


def cluster_options(cores: int, memory_per_core: str, walltime: str, queue: str | None) -> dict:
    """SLURMCluster's options: one job per node, one single-threaded worker process per core."""
    count, unit = memory_per_core[:-3], memory_per_core[-3:]
    if unit not in ("MiB", "GiB") or not count.replace(".", "", 1).isdigit():
        raise ValueError(f"--memory-per-core must be like 1GiB or 800MiB, not {memory_per_core!r}")
    total = f"{float(count) * cores:g}{unit}"
    options = {"cores": cores, "processes": cores, "memory": total, "walltime": walltime}
    if queue:
        options["queue"] = queue
    return options


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("study")
    ap.add_argument("out")
    ap.add_argument("--nodes", type=int, default=8)
    ap.add_argument("--cores", type=int, default=16)
    ap.add_argument("--queue")
    ap.add_argument("--memory-per-core", default="1GiB")
    ap.add_argument("--walltime", default="02:00:00")
    ap.add_argument("--resume", action="store_true")
    ap.add_argument("--print-job-script", action="store_true")
    args = ap.parse_args(argv)
    try:
        options = cluster_options(args.cores, args.memory_per_core, args.walltime, args.queue)
    except ValueError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    try:
        from dask_jobqueue import SLURMCluster
    except ImportError:
        print("error: dask-jobqueue is not installed: pip install dask-jobqueue", file=sys.stderr)
        return 2
    import slung.sweep as sw

    spec = sw.load_sweep_spec(args.study)  # validated before any node is asked for
    with SLURMCluster(**options) as cluster:
        if args.print_job_script:
            print(cluster.job_script())
            return 0
        cluster.scale(jobs=args.nodes)
        ds = sw.run_sweep(spec, args.out, resume=args.resume, scheduler=cluster.scheduler_address)
    print(
        f"{int(ds['ok'].sum())}/{ds.sizes['run']} runs ok; the dataset: slung.sweep.load_sweep({args.out!r})"
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
