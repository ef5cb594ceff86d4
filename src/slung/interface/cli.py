"""The ``slung`` command line (typer). Heavy modules are imported inside the commands."""

from __future__ import annotations

import os
import signal
import sys
import threading
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import TYPE_CHECKING, Annotated

import typer

if TYPE_CHECKING:
    from slung.simulation.result import Result

app = typer.Typer(
    add_completion=False,
    no_args_is_help=True,
    help="Simulate a quadrotor carrying a slung load and fly it with the thesis controllers.",
)


def _fail(msg: str) -> None:
    typer.secho(f"error: {msg}", fg=typer.colors.RED, err=True)
    raise typer.Exit(2)


class _LazyProgress:
    """A transient progress bar that appears only once there is progress to show, so that an
    error found while a run is being prepared prints as one line."""

    def __init__(self) -> None:
        from rich.progress import BarColumn, Progress, TextColumn, TimeElapsedColumn

        self._bar = Progress(
            TextColumn("{task.description}"), BarColumn(), TimeElapsedColumn(), transient=True
        )
        self._task = self._bar.add_task("", total=1.0)
        self._started = False

    def __enter__(self) -> _LazyProgress:
        return self

    def __exit__(self, *exc: object) -> None:
        if self._started:
            self._bar.stop()

    def update(self, completed: float | None = None, description: str | None = None) -> None:
        if not self._bar.console.is_terminal:  # progress is for a person at a terminal only
            return
        if not self._started:
            self._bar.start()
            self._started = True
        self._bar.update(self._task, completed=completed, description=description)


def _read_result(path: Path) -> Result:
    """A saved result, or a one-line error."""
    from slung.simulation.result import load_result

    try:
        return load_result(path)
    except (OSError, ValueError, KeyError) as exc:
        _fail(f"cannot read {path}: {exc}")


def _progress() -> _LazyProgress:
    return _LazyProgress()


def _print_metrics(result) -> None:
    from slung.simulation.metrics import format_metrics

    status = result.status
    colour = typer.colors.GREEN if status.ok else typer.colors.YELLOW
    typer.secho(f"{status.name.lower()}: {result.message}", fg=colour)
    for key, value in format_metrics(result.metrics()):
        typer.echo(f"  {key:>22}: {value}")


@app.command()
def run(
    scenario: Annotated[str, typer.Argument(help="bundled scenario name or a scenario TOML file")],
    out: Annotated[Path, typer.Option("--out", "-o", help="output folder")] = Path("runs/latest"),
    figures: Annotated[bool, typer.Option(help="write the figures as PNG")] = True,
    csv: Annotated[bool, typer.Option("--csv", help="also write DIR/result.csv (every variable)")] = False,
) -> None:
    """Run one scenario: DIR/result.nc, DIR/metrics.json and the figures."""
    from slung.coop import is_cooperative
    from slung.interface.report_figures import write_run
    from slung.params import ParamsError
    from slung.scenarios.schema import load
    from slung.simulation import simulate

    if is_cooperative(scenario):
        _run_coop(scenario, Path(out), figures, csv)
        return
    try:
        sc = load(scenario)
        with _progress() as bar:
            result = simulate(sc, progress=lambda f: bar.update(completed=f, description=sc.name))
    except ParamsError as exc:  # ScenarioError is a ParamsError
        _fail(str(exc))
        return
    try:
        if figures:
            write_run(result, Path(out))
        else:
            result.save(Path(out) / "result.nc")
        if csv:
            result.to_csv(Path(out) / "result.csv")
    except OSError as exc:
        _fail(f"cannot write into {out}: {exc}")
        return
    _print_metrics(result)
    typer.echo(f"  wrote {Path(out) / 'result.nc'}" + (" and figures" if figures else ""))


def _run_coop(scenario: str, out: Path, figures: bool, csv: bool) -> None:
    """`slung run` of a cooperative scenario: DIR/result.nc, DIR/metrics.json, the figures, and
    with ``csv`` DIR/result.csv."""
    import json

    from slung.coop import load_coop, simulate_coop
    from slung.params import ParamsError

    try:
        sc = load_coop(scenario)
        result = simulate_coop(sc)
    except ParamsError as exc:
        _fail(str(exc))
        return
    try:
        result.save(out / "result.nc")
        (out / "metrics.json").write_text(json.dumps(result.metrics(), indent=2))
        if figures:
            from slung.interface.coop_plots import save_coop_figures

            save_coop_figures(result, out)
        if csv:
            result.to_csv(out / "result.csv")
    except OSError as exc:
        _fail(f"cannot write into {out}: {exc}")
        return
    typer.echo(f"{sc.name}: {result.status.name}")
    for key, value in result.metrics().items():
        typer.echo(f"  {key:>22}: {value if not isinstance(value, float) else f'{value:.4g}'}")
    typer.echo(f"  wrote {out / 'result.nc'}" + (" and figures" if figures else ""))


@app.command()
def plot(
    result_file: Annotated[Path, typer.Argument(help="a result.nc written by slung")],
    out: Annotated[Path | None, typer.Option("--out", "-o", help="folder (default: beside it)")] = None,
) -> None:
    """Write the figures of a saved result as PNG."""
    from slung.interface.plots import save_figures

    result = _read_result(result_file)
    paths = save_figures(result, out or result_file.parent)
    typer.echo(f"wrote {len(paths)} figures into {out or result_file.parent}")


@app.command()
def animate(
    result_file: Annotated[Path, typer.Argument(help="a result.nc written by slung")],
    out: Annotated[Path, typer.Option("--out", "-o", help="flight.mp4 or flight.gif")] = Path("flight.mp4"),
    fps: Annotated[
        float | None, typer.Option(min=0.1, help="frames per second of the file (default: 25 MP4, 10 GIF)")
    ] = None,
    speed: Annotated[float, typer.Option(min=0.01, help="simulated seconds per second of the file")] = 1.0,
    size: Annotated[
        str | None, typer.Option(help="frame size WIDTHxHEIGHT in pixels (default: 800x450 MP4, 480x270 GIF)")
    ] = None,
    follow: Annotated[bool, typer.Option(help="the camera follows the vehicle (else a fixed view)")] = True,
    start: Annotated[float | None, typer.Option(help="first frame's time [s] (default 0)")] = None,
    end: Annotated[float | None, typer.Option(help="last frame's time [s] (default: the run's end)")] = None,
) -> None:
    """Animate a saved run: MP4 (imageio-ffmpeg) or GIF; a 3-D view of the vehicle and the load
    beside traces of the swing, the tracking error and the rotor thrusts (a cooperative run: a 3-D
    view of every vehicle, cable and the payload)."""
    from slung.interface.animate import animate as render

    pixels = None
    if size is not None:
        try:
            w, h = (int(v) for v in size.lower().split("x"))
            pixels = (w, h)
        except ValueError:
            _fail(f"--size: WIDTHxHEIGHT in pixels, e.g. 800x450 (got {size!r})")
            return
    if _is_coop_file(result_file):
        _animate_coop(result_file, out, fps, start, end, speed, pixels)
        return
    result = _read_result(result_file)
    t0 = time.perf_counter()
    try:
        with _progress() as bar:
            render(result, out, fps=fps, follow=follow, start=start, end=end, speed=speed, size=pixels,
                   progress=lambda f: bar.update(completed=f, description=f"frames: {out.name}"))  # fmt: skip
    except (ImportError, ValueError, OSError) as exc:
        _fail(str(exc))
        return
    took = time.perf_counter() - t0
    typer.echo(f"wrote {out} ({result.time[-1]:.1f} s of flight, rendered in {took:.1f} s)")


def _is_coop_file(path: Path) -> bool:
    import xarray as xr

    try:
        with xr.open_dataset(path) as ds:
            return ds.attrs.get("kind") == "cooperative"
    except (OSError, ValueError):
        return False


def _animate_coop(path: Path, out: Path, fps, start, end, speed, pixels) -> None:
    """`slung animate` of a cooperative run."""
    import xarray as xr

    from slung.interface.coop_animate import animate_coop

    t0 = time.perf_counter()
    try:
        with xr.open_dataset(path) as ds:
            ds = ds.load()
        with _progress() as bar:
            animate_coop(
                ds, out, fps=fps, start=start, end=end, speed=speed, size=pixels,
                progress=lambda f: bar.update(completed=f, description=f"frames: {out.name}"),
            )  # fmt: skip
    except (ImportError, ValueError, OSError, KeyError) as exc:
        _fail(str(exc))
        return
    took = time.perf_counter() - t0
    typer.echo(f"wrote {out} ({float(ds.time[-1]):.1f} s of flight, rendered in {took:.1f} s)")


@app.command()
def export(
    result_file: Annotated[Path, typer.Argument(help="a result.nc written by slung")],
    csv: Annotated[Path, typer.Option("--csv", help="the CSV file to write")],
) -> None:
    """Export a saved result: every variable as CSV, units in the header."""
    result = _read_result(result_file)
    try:
        result.to_csv(csv)
    except OSError as exc:
        _fail(f"cannot write {csv}: {exc}")
        return
    typer.echo(f"wrote {csv} ({result.time.size} rows)")


@app.command()
def reproduce(
    out: Annotated[Path, typer.Option("--out", "-o", help="report folder (replaced when complete)")] = Path(
        "report"
    ),
    animations: Annotated[
        bool, typer.Option(help="GIFs of a few key flights, linked from the report")
    ] = True,
) -> None:
    """Run every thesis scenario (figures) and every other bundled one (metrics): report.html,
    metrics.json and results.md. Built aside and swapped in when complete: Ctrl-C leaves the old
    report as it was."""
    from rich.progress import BarColumn, Progress, TaskProgressColumn, TextColumn, TimeElapsedColumn

    from slung.interface.report import building_folder, thesis_scenarios
    from slung.interface.report import reproduce as run_all
    from slung.params import ParamsError
    from slung.scenarios.schema import bundled

    names = thesis_scenarios()
    total = len(bundled())
    t0 = time.perf_counter()
    bar = Progress(TextColumn("{task.description}"), BarColumn(), TaskProgressColumn(),
                   TimeElapsedColumn(), transient=True)  # fmt: skip
    task = bar.add_task("starting", total=1.0)
    seen: list[str] = []

    def stage(what: str, done: float, of: int) -> None:
        group = "the bundled scenarios" if what.startswith("scenario ") else what
        if not seen or seen[-1] != group:  # a new stage: the last one's line stays on the terminal
            if seen and bar.console.is_terminal:
                bar.console.print(f"{seen[-1]}: done at {time.perf_counter() - t0:.0f} s")
            seen.append(group)
        label = f"{what} ({min(int(done) + 1, of)}/{of})" if what.startswith("scenario ") else what
        bar.update(task, description=label, completed=done, total=max(of, 1))

    def cleanup() -> None:  # what the interrupted build leaves: its side processes, its folder
        import multiprocessing
        import shutil

        for child in multiprocessing.active_children():
            child.kill()
        shutil.rmtree(building_folder(out), ignore_errors=True)

    try:
        with _watched_interrupt(f"{out} is as it was", cleanup), bar:
            path = run_all(out, names, stage=stage, animations=animations)
    except ParamsError as exc:
        _fail(str(exc))
        return
    except OSError as exc:  # an --out that cannot be made or written (under a file, in /proc, full)
        _fail(f"--out {out}: cannot write the report there ({exc.strerror or exc})")
        return
    except KeyboardInterrupt:
        _fail_interrupted(f"{out} is as it was")
        return
    typer.echo(
        f"{len(names)} thesis scenarios with figures and {total - len(names)} more in "
        f"{time.perf_counter() - t0:.1f} s; report: {path}"
    )


_INTERRUPT = threading.Lock()
_REPORTED = threading.Event()
"""A Ctrl-C is reported once, by the command's own handler or by its watchdog (under the lock)."""


@contextmanager
def _watched_interrupt(what: str, cleanup: Callable[[], None]) -> Iterator[None]:
    """Ctrl-C raises KeyboardInterrupt as usual and starts a watchdog: if the process has not
    ended 1 s later (the interrupt was swallowed, say by a library's finalizer, or the unwinding
    or the exit hangs), the watchdog runs ``cleanup``, prints the same one line unless it was
    printed, and exits 130."""

    def watchdog() -> None:
        time.sleep(1.0)
        with _INTERRUPT:
            if not _REPORTED.is_set():
                cleanup()
                typer.secho(f"interrupted: {what}", fg=typer.colors.YELLOW, err=True)
                _REPORTED.set()
        sys.stdout.flush()
        sys.stderr.flush()
        os._exit(130)

    def handler(signum: int, frame: object) -> None:
        threading.Thread(target=watchdog, daemon=True).start()
        raise KeyboardInterrupt

    old = signal.signal(signal.SIGINT, handler)
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, old)


def _fail_interrupted(what: str) -> None:
    """One line, exit 130. Worker threads still finishing a run (or compiling its kernel) are
    not waited for: the process ends now (whatever they would make is discarded anyway)."""
    with _INTERRUPT:
        if _REPORTED.is_set():  # the watchdog said it and is ending the process
            time.sleep(10.0)
        typer.secho(f"interrupted: {what}", fg=typer.colors.YELLOW, err=True)
        _REPORTED.set()
    if any(t.is_alive() and not t.daemon for t in threading.enumerate() if t is not threading.main_thread()):
        sys.stdout.flush()
        sys.stderr.flush()
        os._exit(130)
    raise typer.Exit(130)


@app.command()
def sweep(
    file: Annotated[
        Path,
        typer.Argument(
            help="a sweep file (TOML, docs/sweeps.md) or a bundled sweep's name (`slung scenarios` lists)"
        ),
    ],
    out: Annotated[Path, typer.Option("--out", "-o", help="the sweep's store")] = Path("sweeps/latest"),
    resume: Annotated[bool, typer.Option(help="continue the sweep already in --out")] = False,
    threads: Annotated[int | None, typer.Option(min=1, help="in-process threads (default: cores)")] = None,
    scheduler: Annotated[
        str | None, typer.Option(help="address of a running Dask scheduler, tcp://host:8786")
    ] = None,
    workers: Annotated[
        int | None, typer.Option(min=1, help="start a local Dask cluster of N workers")
    ] = None,
    figures: Annotated[bool, typer.Option(help="write the figures as PNG into DIR/figures")] = True,
) -> None:
    """Run a Monte Carlo / grid sweep: DIR/chunks/*.nc as they finish, DIR/figures, a summary."""
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeRemainingColumn

    from slung.params import ParamsError
    from slung.sweep import load_sweep_spec, run_sweep

    if scheduler is not None and workers is not None:
        _fail("give --scheduler (an existing cluster) or --workers (a local one), not both")
        return
    try:
        spec = load_sweep_spec(file)
    except ParamsError as exc:
        _fail(str(exc))
        return
    t0 = time.perf_counter()
    columns = (BarColumn(), MofNCompleteColumn(), TextColumn("{task.fields[failed]} failed"))
    bar = Progress(TextColumn("{task.description}"), *columns, TimeRemainingColumn(), transient=True)
    task = bar.add_task(spec.name, total=spec.n_runs, failed=0)
    try:
        with bar:
            ds = run_sweep(spec, out, resume=resume, threads=threads, scheduler=scheduler, workers=workers,
                           progress=lambda d, f, n: bar.update(task, completed=d, failed=f))  # fmt: skip
    except ParamsError as exc:
        _fail(str(exc))
        return
    except OSError as exc:
        _fail(f"cannot write into {out}: {exc}")
        return
    n_ok = int(ds["ok"].sum())
    typer.echo(f"{spec.name}: {ds.sizes['run']} runs in {time.perf_counter() - t0:.1f} s, "
               f"{n_ok} ok, {ds.sizes['run'] - n_ok} failed; store: {out}")  # fmt: skip
    if figures:
        from slung.interface.sweep_plots import save_sweep_figures

        paths = save_sweep_figures(ds, out / "figures", spec.output.metrics, list(spec.vary.grid),
                                   list(spec.vary.random))  # fmt: skip
        typer.echo(f"  wrote {len(paths)} figures into {out / 'figures'}")


@app.command()
def bench(
    entrants: Annotated[
        list[str] | None,
        typer.Argument(
            help="built-in entrants (--list shows them), module:name or file.py:name; default: all built-ins"
        ),
    ] = None,
    tasks: Annotated[
        list[str] | None, typer.Option("--tasks", "-t", help="task families (default: all)")
    ] = None,
    seeds: Annotated[int, typer.Option(help="tasks per family")] = 20,
    first: Annotated[int | None, typer.Option(help="first seed (default: 0, or 1000 with --report)")] = None,
    report: Annotated[
        bool, typer.Option(help="fly the report seeds (1000 on) instead of the tuning seeds 0-99")
    ] = False,
    out: Annotated[Path, typer.Option("--out", "-o", help="bench.nc, leaderboard.md, index.html")] = Path(
        "bench"
    ),
    threads: Annotated[int | None, typer.Option(min=1, help="threads (default: cores)")] = None,
    action: Annotated[
        str | None, typer.Option(help="a user policy's env action mode (residual, rates, thrusts)")
    ] = None,
    list_: Annotated[
        bool, typer.Option("--list", help="list the families and the built-in entrants")
    ] = False,
) -> None:
    """Score controllers on the standard suite of slung-load tasks (docs/bench.md)."""
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeRemainingColumn

    from slung.bench import ENTRANTS, FAMILIES, BenchError, leaderboard, run, scores

    if list_:
        typer.echo("families:")
        for f in FAMILIES.values():
            typer.echo(f"  {f.name:16s} {f.description}")
        typer.echo("built-in entrants:")
        for e in ENTRANTS.values():
            typer.echo(f"  {e.name:16s} {e.description}")
        return
    t0 = time.perf_counter()
    bar = Progress(
        TextColumn("bench"), BarColumn(), MofNCompleteColumn(), TimeRemainingColumn(), transient=True
    )
    task = bar.add_task("bench", total=None)
    try:
        with _watched_interrupt("nothing was written", lambda: None), bar:
            ds = run(
                entrants or None,
                tasks or None,
                seeds=seeds,
                first=first,
                report=report,
                out=out,
                threads=threads,
                action=action,
                progress=lambda d, n: bar.update(task, completed=d, total=n),
            )
    except BenchError as exc:
        _fail(str(exc))
        return
    except OSError as exc:
        _fail(f"cannot write into {out}: {exc}")
        return
    except KeyboardInterrupt:
        _fail_interrupted("nothing was written")
        return
    typer.echo(leaderboard(scores(ds)).split("\n#### ")[0].rstrip())
    raised = [i for i, s in enumerate(ds["status"].values) if s == "ERROR"]
    if raised:
        i = raised[0]
        typer.echo(
            f"{len(raised)} tasks raised (status ERROR), e.g. {ds['entrant'].values[i]} on "
            f"{ds['family'].values[i]} seed {int(ds['seed'].values[i])}: {ds['message'].values[i]}"
        )
    typer.echo(
        f"{ds.sizes['task']} tasks in {time.perf_counter() - t0:.1f} s; "
        f"{out}/leaderboard.md, {out}/index.html, {out}/bench.nc, {out}/scores.nc"
    )


tune_app = typer.Typer(no_args_is_help=True, help="Tune a method for a scenario.")
app.add_typer(tune_app, name="tune")


@tune_app.command("antiswing")
def tune_antiswing_cmd(
    scenario: Annotated[str, typer.Argument(help="bundled scenario name or a scenario TOML file")],
    robust: Annotated[int, typer.Option(min=0, help="average over N draws of unknown load and cable")] = 0,
    seed: Annotated[int, typer.Option(min=0, help="seed of the robust draws")] = 0,
    max_evals: Annotated[int, typer.Option(min=4, help="simulations per search (two searches)")] = 40,
    out: Annotated[Path | None, typer.Option("--out", "-o", help="write the tuned scenario here")] = None,
) -> None:
    """Tune the delayed-feedback anti-swing (k, tau, velocity term) for a scenario's closed loop:
    linear model first, then simulation (docs/antiswing.md); prints the [antiswing] table."""
    import math
    import tomllib

    from slung.analysis.tune import tune_antiswing
    from slung.params import ParamsError
    from slung.scenarios.schema import load

    try:
        sc = load(scenario)
        result = tune_antiswing(sc, robust=robust, seed=seed, max_evals=max_evals, progress=typer.echo)
    except (ParamsError, ValueError) as exc:
        _fail(str(exc))
        return
    typer.echo(f"{result.evaluations} simulations; cost (1.5 = none): default {result.cost_default:.3f}, "
               f"tuned {result.cost:.3f}" + (f", mean over {robust} draws" if robust else ""))  # fmt: skip
    for name, m in result.metrics.items():
        deg = {k: math.degrees(m[k]) for k in ("excess_swing_rms", "after_stop_residual", "swing_peak")}
        typer.echo(f"  {name:>8}: excess swing {deg['excess_swing_rms']:.3f} deg, after-stop "
                   f"{deg['after_stop_residual']:.3f} deg, peak {deg['swing_peak']:.3f} deg, "
                   f"tracking {m['rms_error']:.3f} m")  # fmt: skip
    typer.echo(result.toml())
    if out is not None:
        from slung.scenarios.schema import Scenario
        from slung.scenarios.template import scenario_toml

        data = sc.model_dump(mode="json")
        data["antiswing"] = tomllib.loads(result.toml())["antiswing"]
        try:
            out.write_text(scenario_toml(Scenario.from_dict(data)))
        except OSError as exc:
            _fail(f"cannot write {out}: {exc}")
        typer.echo(f"wrote {out}")


@app.command()
def show(
    scenario: Annotated[str, typer.Argument(help="bundled scenario or sweep name, or a scenario TOML file")],
    out: Annotated[Path | None, typer.Option("--out", "-o", help="write it here instead of printing")] = None,
) -> None:
    """Print a scenario as a commented TOML file with every field (defaults included): a template
    to copy and edit (docs/scenarios.md lists the fields); a bundled sweep as its own file."""
    from slung.coop import is_cooperative, load_coop
    from slung.interface.files import write_text
    from slung.params import ParamsError
    from slung.scenarios.schema import bundled_text, load
    from slung.scenarios.template import coop_toml, scenario_toml
    from slung.sweep.spec import bundled_sweeps

    try:
        if scenario in bundled_sweeps():  # its own commented file (docs/sweeps.md lists the keys)
            text = bundled_text(scenario, "sweeps")
        elif is_cooperative(scenario):
            text = coop_toml(load_coop(scenario))
        else:
            text = scenario_toml(load(scenario))
    except ParamsError as exc:
        _fail(str(exc))
        return
    if out is None:
        typer.echo(text, nl=False)
        return
    try:
        write_text(out, text)
    except OSError as exc:
        _fail(f"cannot write {out}: {exc}")
    typer.echo(f"wrote {out}")


@app.command()
def scenarios() -> None:
    """List the bundled scenarios and sweeps."""
    from slung.scenarios.schema import describe_bundled
    from slung.sweep.spec import bundled_sweeps

    listing = describe_bundled()
    width = max(len(name) for name, _ in listing)
    for name, desc in listing:
        typer.echo(f"{name:<{width}}  {desc}")
    from slung.coop import bundled_coop, load_coop

    for name in bundled_coop():
        typer.echo(f"{name:<{width}}  {load_coop(name).description} (cooperative)")
    typer.echo("bundled sweeps (slung sweep NAME): " + ", ".join(bundled_sweeps()))


def main() -> None:
    """Console-script entry point.

    When the command is done (the last of the exit handlers, after every file is written and
    every worker stopped), the objects still alive are frozen out of the interpreter's final
    collections: those walk numba's hundred thousand objects again and again, about 0.25 s of
    every command's exit (docs/engine.md, "Start-up"). Only here, in a process slung owns: a
    library cannot know whether its user's objects need those collections."""
    import atexit
    import gc

    atexit.register(gc.freeze)  # registered first, so run last
    app()


if __name__ == "__main__":  # pragma: no cover
    main()
