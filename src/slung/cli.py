"""The ``slung`` command line (typer). Heavy modules are imported inside the commands."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Annotated

import typer

app = typer.Typer(
    add_completion=False,
    no_args_is_help=True,
    help="Simulate a quadrotor carrying a slung load and fly it with the thesis controllers.",
)


def _fail(msg: str) -> None:
    typer.secho(f"error: {msg}", fg=typer.colors.RED, err=True)
    raise typer.Exit(2)


@app.command()
def run(
    scenario: Annotated[str, typer.Argument(help="bundled scenario name or a scenario TOML file")],
    out: Annotated[Path, typer.Option("--out", "-o", help="output folder")] = Path("runs/latest"),
) -> None:
    """Run one scenario and write DIR/result.nc."""
    from slung.params import ParamsError
    from slung.simulation import simulate

    try:
        result = simulate(scenario)
    except ParamsError as exc:  # ScenarioError is a ParamsError
        _fail(str(exc))
        return
    try:
        path = result.save(Path(out) / "result.nc")
    except OSError as exc:
        _fail(f"cannot write the result into {out}: {exc}")
        return
    status = result.status
    colour = typer.colors.GREEN if status.ok else typer.colors.YELLOW
    typer.secho(f"{status.name.lower()}: {status.message}", fg=colour)
    for key, value in result.metrics().items():
        if key == "max_swing":
            typer.echo(f"  {key:>20}: {math.degrees(value):.3f} deg")
        else:
            unit = "s" if key == "t_end" else ("N" if "thrust" in key else "m")
            typer.echo(f"  {key:>20}: {value:.4g} {unit}")
    typer.echo(f"  wrote {path}")


@app.command()
def scenarios() -> None:
    """List the bundled scenarios."""
    from slung.scenario import describe_bundled

    for name, desc in describe_bundled():
        typer.echo(f"{name:<16} {desc}")


def main() -> None:
    """Console-script entry point."""
    app()


if __name__ == "__main__":  # pragma: no cover
    main()
