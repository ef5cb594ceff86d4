"""Result figures, one named function per thesis figure group (matplotlib, Agg when headless).

Each function takes a :class:`~slung.simulation.result.Result` and returns a matplotlib Figure. Angles are
shown in degrees; everything else in SI units. ``FIGURES`` maps group names to functions, so
``slung plot`` and ``slung reproduce`` iterate over it.
"""

from __future__ import annotations

import itertools
from collections.abc import Callable, Iterable
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

if TYPE_CHECKING:
    from matplotlib.figure import Figure

    from slung.simulation.result import Result

__all__ = [
    "ANALYSIS_FIGURES",
    "COMPARE_FIGURES",
    "FIGURES",
    "attitude",
    "compare_3d",
    "compare_load_angles",
    "compare_load_force",
    "compare_position",
    "compare_xy",
    "load_angles",
    "load_force",
    "nn_weights",
    "position",
    "rotor_thrusts",
    "save_analysis",
    "save_comparisons",
    "save_figures",
    "save_png",
    "stability_chart",
    "tracking_3d",
    "tracking_xy",
    "wind",
    "yaw_rate",
]

_REF = {"color": "0.35", "linestyle": "--", "linewidth": 1.2}


def _plt() -> Any:
    """matplotlib.pyplot on a headless backend (unless inline in a notebook)."""
    import matplotlib

    if matplotlib.get_backend().lower() not in ("agg", "module://matplotlib_inline.backend_inline"):
        matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _figure(rows: int = 1, height: float = 3.2, **kw: Any) -> tuple[Figure, Any]:
    plt = _plt()
    fig, axes = plt.subplots(rows, 1, figsize=(8.5, height * rows), squeeze=False, sharex=True, **kw)
    return fig, axes[:, 0]


def _legend(ax: Any, **kw: Any) -> None:
    """A small legend outside the axes, to their right, so that it never covers the data."""
    ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0.0, fontsize=8, **kw)


def _panel(ax: Any, ylabel: str, legend: bool = True) -> None:
    """A time-series panel's label, grid and legend (outside, on the right)."""
    ax.set_ylabel(ylabel)
    ax.grid(alpha=0.3)
    if legend:
        _legend(ax)


def _title(fig: Figure, result: Result, what: str) -> None:
    fig.suptitle(f"{result.scenario.get('name', '')}: {what}", fontsize=11)
    if not _column_layout(fig):
        fig.tight_layout()


_CHAR_IN = 0.6 * 10.0 / 72.0
"""Width of one tick-label character at the default 10 pt font [in] (a digit is 0.55-0.6 em)."""


def _column_layout(fig: Figure) -> bool:
    """Lay out a figure of one column of plain axes (legends outside on the right, a suptitle)
    with margins measured from its tick labels' text and its legends' boxes, instead of
    ``tight_layout``'s full pass over every tick label's rendered extent (a scenario's eight
    figures 2.83 -> 2.49 s on a 2-core AMD EPYC). Returns False, leaving the figure alone, for
    any other figure."""
    axes = fig.axes
    if not axes or any(ax.name != "rectilinear" or ax.get_title() for ax in axes):
        return False
    if any(ax.get_subplotspec() is None or ax.get_subplotspec().get_gridspec().ncols != 1 for ax in axes):
        return False
    w, h = fig.get_size_inches()
    chars = 0
    for ax in axes:
        lo, hi = ax.get_ylim()
        shown = [v for v in ax.get_yticks() if lo <= v <= hi] or [0.0]
        chars = max(chars, *(len(t) for t in ax.yaxis.get_major_formatter().format_ticks(shown)))
    left = chars * _CHAR_IN + (0.42 if any(ax.get_ylabel() for ax in axes) else 0.15)
    renderer = fig.canvas.get_renderer()
    legends = [ax.get_legend() for ax in axes if ax.get_legend() is not None]
    right = max((leg.get_window_extent(renderer).width / fig.dpi for leg in legends), default=0.0) + 0.2
    top = 0.45 if fig.get_suptitle() else 0.15
    bottom = 0.55 if axes[-1].get_xlabel() else 0.35
    gap = 0.3 if len(axes) > 1 else 0.0
    rows_h = (h - top - bottom - gap * (len(axes) - 1)) / len(axes)
    fig.subplots_adjust(
        left=left / w, right=1.0 - right / w, top=1.0 - top / h, bottom=bottom / h, hspace=gap / rows_h
    )
    return True


def load_track(result: Result) -> np.ndarray:
    """The load's logged position [m], shape (n, 3) (where the cable put it, or where it lay on a
    slack cable); from the states for results saved before it was logged."""
    if "xL" in result.dataset:
        return np.column_stack([result["xL"], result["yL"], result["zL"]])
    from slung.plant.model import load_positions

    return load_positions(_states(result), result.params)


def cable(result: Result) -> Figure:
    """The cable: its tension against the load's weight, its state (taut, slack, taut with the
    load on the ground) and the load's height (docs/physics.md, the hybrid cable)."""
    from slung.plant.cable import RELEASED, SLACK, TAUT, TETHER

    fig, axes = _figure(3, 2.3)
    t = result.time
    p = result.params
    axes[0].plot(t, result["tension"], color="C2", label="tension")
    axes[0].axhline(p.m_L * p.g, label="m_L g", **_REF)
    _panel(axes[0], "tension [N]")
    axes[1].step(t, result["cable_state"], where="post", color="C3")
    axes[1].set_yticks([TAUT, SLACK, TETHER, RELEASED], ["taut", "slack", "taut, load\non ground", "let go"])
    axes[1].grid(alpha=0.3)
    axes[2].plot(t, result["zL"], color="C1", label="load height")
    _panel(axes[2], "z_L [m]")
    axes[-1].set_xlabel("time [s]")
    _title(fig, result, "cable tension and state")
    return fig


def tracking_3d(result: Result) -> Figure:
    """3D track of the vehicle against the reference (thesis Figs 5.1, 5.9, ...)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig = plt.figure(figsize=(7.5, 6.0))
    ax = fig.add_subplot(projection="3d")
    ax.plot(result["x_ref"], result["y_ref"], result["z_ref"], label="reference", **_REF)
    ax.plot(result["x"], result["y"], result["z"], label="vehicle", color="C0")
    if result.params.load_attached:
        lp = load_track(result)[:: max(1, result.time.size // 800)]
        ax.plot(lp[:, 0], lp[:, 1], lp[:, 2], label="load", color="C3", linewidth=0.8)
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_zlabel("z [m]")
    _legend(ax)
    _title(fig, result, "3D tracking")
    return fig


def tracking_xy(result: Result) -> Figure:
    """XY view of the track against the reference (thesis Figs 5.2, 5.10, ...)."""
    fig, (ax,) = _figure(1, 5.5)
    ax.plot(result["x_ref"], result["y_ref"], label="reference", **_REF)
    ax.plot(result["x"], result["y"], label="vehicle", color="C0")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_aspect("equal", adjustable="datalim")
    ax.grid(alpha=0.3)
    _legend(ax)
    _title(fig, result, "XY tracking")
    return fig


def attitude(result: Result) -> Figure:
    """phi, theta, psi with the outer loop's phi_d, theta_d (thesis Figs 5.3-5.5, ...)."""
    fig, axes = _figure(3, 2.4)
    t = result.time
    for ax, name, cmd, label in zip(
        axes, ("phi", "theta", "psi"), ("phi_d", "theta_d", "psi_ref"), ("φ", "θ", "ψ"), strict=True
    ):
        if cmd in result.dataset:
            ax.plot(t, np.degrees(result[cmd]), label=f"{label} commanded", **_REF)
        ax.plot(t, np.degrees(result[name]), label=label, color="C0")
        _panel(ax, f"{label} [deg]")
    axes[-1].set_xlabel("time [s]")
    _title(fig, result, "attitude")
    return fig


def position(result: Result) -> Figure:
    """x, y, z against the reference (thesis Figs 5.6-5.8, ...)."""
    fig, axes = _figure(3, 2.4)
    t = result.time
    for ax, name in zip(axes, ("x", "y", "z"), strict=True):
        ax.plot(t, result[f"{name}_ref"], label=f"{name} reference", **_REF)
        ax.plot(t, result[name], label=name, color="C0")
        _panel(ax, f"{name} [m]")
    axes[-1].set_xlabel("time [s]")
    _title(fig, result, "position")
    return fig


def load_angles(result: Result) -> Figure:
    """Load swing angles phiL, thetaL, inertial and hook-frame (thesis Figs 5.43-5.44, ...), and
    the swing from the vertical against the quasi-static angle of the reference."""
    from slung.simulation.metrics import logged_wind, planned_motion, quasi_static_angle, swing_angle

    fig, axes = _figure(3, 2.4)
    t = result.time
    acc, vel = planned_motion(result.dataset)
    axes[2].plot(t, np.degrees(swing_angle(result["phiL"], result["thetaL"])), color="C3", label="swing")
    qs = quasi_static_angle(acc, vel, result.params, logged_wind(result.dataset))
    axes[2].plot(t, np.degrees(qs), **_REF, label="quasi-static")
    _panel(axes[2], "from vertical [deg]")
    for ax, name, label in zip(axes[:2], ("phiL", "thetaL"), ("φ_L", "θ_L"), strict=True):
        ax.plot(t, np.degrees(result[name]), label=f"{label} (inertial)", color="C3")
        if f"{name}_H" in result.dataset:
            ax.plot(t, np.degrees(result[f"{name}_H"]), label=f"{label} (hook frame)", color="C1",
                    linewidth=0.8, alpha=0.8)  # fmt: skip
        _panel(ax, f"{label} [deg]")
    axes[-1].set_xlabel("time [s]")
    _title(fig, result, "load swing angles")
    return fig


def load_force(result: Result) -> Figure:
    """Force of the load on the vehicle, inertial axes (thesis Figs 5.45-5.47, ...)."""
    fig, axes = _figure(3, 2.3)
    t = result.time
    for ax, name in zip(axes, ("Fx", "Fy", "Fz"), strict=True):
        ax.plot(t, result[name], color="C2")
        ax.set_ylabel(f"{name} [N]")
        ax.grid(alpha=0.3)
    axes[-1].set_xlabel("time [s]")
    _title(fig, result, "load force on the vehicle")
    return fig


def rotor_thrusts(result: Result) -> Figure:
    """Rotor thrusts T1..T4 with the thrust limit."""
    fig, (ax,) = _figure(1, 3.6)
    t = result.time
    for i in range(1, 5):
        ax.plot(t, result[f"T{i}"], label=f"T{i}", linewidth=1.0)
    ax.axhline(result.params.thrust_max, color="k", linestyle=":", label="limit")
    ax.set_xlabel("time [s]")
    ax.set_ylabel("thrust [N]")
    ax.grid(alpha=0.3)
    _legend(ax)
    _title(fig, result, "rotor thrusts")
    return fig


def yaw_rate(result: Result) -> Figure:
    """Yaw rate r and psi_dot after a rotor failure, with the spin d u / k_r of C6."""
    fig, axes = _figure(2, 2.6)
    t = result.time
    p = result.params
    axes[0].plot(t, result["r"], label="r (body)", color="C0")
    axes[0].plot(t, p.d * result["u"] / p.k_r, label="d u / k_r", **_REF)
    axes[0].set_ylabel("yaw rate [rad/s]")
    _legend(axes[0])
    axes[0].grid(alpha=0.3)
    for mode in ("ftc_mode", "relaxed_mode"):
        if mode in result.dataset:
            axes[1].plot(t, result[mode], color="C3")
    axes[1].set_ylabel("fault-tolerant mode")
    axes[1].set_xlabel("time [s]")
    axes[1].grid(alpha=0.3)
    _title(fig, result, "yaw rate after the rotor failure")
    return fig


def wind(result: Result) -> Figure:
    """Air velocity at the vehicle and at the load, world frame (docs/wind.md)."""
    fig, axes = _figure(3, 2.3)
    t = result.time
    for ax, c in zip(axes, "xyz", strict=True):
        ax.plot(t, result[f"wind_{c}"], label="at the vehicle", color="C0")
        ax.plot(t, result[f"wind_L_{c}"], label="at the load", color="C1", linewidth=0.8)
        _panel(ax, f"air {c} [m/s]")
    axes[-1].set_xlabel("time [s]")
    _title(fig, result, "wind")
    return fig


def nn_weights(result: Result) -> Figure:
    """Frobenius norms of the NN-FLC's weights W and V over time."""
    fig, axes = _figure(2, 2.6)
    t = result.time
    for ax, name in zip(axes, ("W_norm", "V_norm"), strict=True):
        ax.plot(t, result[name], color="C4")
        ax.set_ylabel(f"|{name[0]}|_F")
        ax.grid(alpha=0.3)
    axes[-1].set_xlabel("time [s]")
    _title(fig, result, "network weight norms")
    return fig


# --- comparisons of several runs (label -> result) ---


MAX_LINES = 4
"""Most runs drawn on one axes; more are split into small multiples, the first run (the
baseline) repeated in grey in each."""


def _compare_title(what: str, results: dict[str, Result]) -> str:
    """``what: a vs b`` for two runs; ``what: N runs`` for more (their names are in the legends)."""
    if len(results) <= 2:
        title = f"{what}: " + " vs ".join(results)
        if len(title) <= 70:
            return title
    return f"{what}: {len(results)} runs"


def _groups(results: dict[str, Result]) -> list[list[tuple[int, str, Result]]]:
    """(colour index, label, run) per axes: all together when few, else the baseline (first) in
    every group with at most ``MAX_LINES - 1`` others."""
    items = [(k, label, r) for k, (label, r) in enumerate(results.items())]
    if len(items) <= MAX_LINES:
        return [items]
    first, rest = items[0], items[1:]
    n = -(-len(rest) // (MAX_LINES - 1))
    bounds = np.linspace(0, len(rest), n + 1).round().astype(int)  # sizes differ by one at most
    return [[first, *rest[a:b]] for a, b in itertools.pairwise(bounds)]


def _colour(k: int, grouped: bool) -> str:
    """Run ``k``'s colour: C0, C1, … ; in small multiples the baseline grey and the others
    never grey (C7 is matplotlib's grey)."""
    if not grouped:
        return f"C{k}"
    return "0.6" if k == 0 else ("C0", "C1", "C2", "C3", "C4", "C5", "C6", "C8", "C9")[(k - 1) % 9]


def _compare_series(
    results: dict[str, Result], names: tuple[str, ...], ylabels: tuple[str, ...], title: str,
    scale: float = 1.0, reference: bool = False,
) -> Figure:  # fmt: skip
    """One panel per signal, one line per run (label -> result); with more than ``MAX_LINES``
    runs, one column of panels per group of runs (:func:`_groups`), the legend above each."""
    groups = _groups(results)
    if len(groups) == 1:
        fig, axes = _figure(len(names), 2.5)
        grid = [[ax] for ax in axes]
    else:
        size = (4.2 * len(groups), 2.6 * len(names) + 0.8)
        fig, grid = _plt().subplots(len(names), len(groups), figsize=size, squeeze=False, sharex=True,
                                    sharey="row")  # fmt: skip
    first = next(iter(results.values()))
    for row, (name, ylabel) in enumerate(zip(names, ylabels, strict=True)):
        for col, group in enumerate(groups):
            ax = grid[row][col]
            if reference:
                ax.plot(first.time, scale * first[f"{name}_ref"], label="reference", **_REF)
            for k, label, r in group:
                ax.plot(
                    r.time, scale * r[name], label=label, linewidth=1.0, color=_colour(k, len(groups) > 1)
                )
            _panel(ax, ylabel if col == 0 else "", legend=len(groups) == 1)
            if len(groups) > 1 and row == 0:
                ax.legend(loc="lower left", bbox_to_anchor=(0.0, 1.02), fontsize=7, frameon=False)
    for ax in grid[-1]:
        ax.set_xlabel("time [s]")
    axes = [row[0] for row in grid]
    fig.suptitle(_compare_title(title, results), fontsize=11)
    fig.tight_layout()
    return fig


def compare_position(results: dict[str, Result]) -> Figure:
    """x, y, z of several runs against the reference (thesis Figs 5.85-5.86)."""
    return _compare_series(results, ("x", "y", "z"), ("x [m]", "y [m]", "z [m]"), "position",
                           reference=True)  # fmt: skip


def compare_xy(results: dict[str, Result]) -> Figure:
    """XY tracks of several runs (thesis Fig. 5.95)."""
    groups = _groups(results)
    fig, axs = _plt().subplots(1, len(groups), figsize=(7.5 if len(groups) == 1 else 4.2 * len(groups), 5.5),
                               squeeze=False)  # fmt: skip
    first = next(iter(results.values()))
    for ax, group in zip(axs[0], groups, strict=True):
        ax.plot(first["x_ref"], first["y_ref"], label="reference", **_REF)
        for k, label, r in group:
            colour = _colour(k, len(groups) > 1)
            ax.plot(r["x"], r["y"], label=f"{label} ({r.status.name.lower()})", color=colour)
        ax.set_xlabel("x [m]")
        ax.set_aspect("equal", adjustable="datalim")
        ax.grid(alpha=0.3)
        if len(groups) == 1:
            _legend(ax)
        else:
            ax.legend(loc="lower left", bbox_to_anchor=(0.0, 1.02), fontsize=7, frameon=False)
    axs[0][0].set_ylabel("y [m]")
    fig.suptitle(_compare_title("XY tracking", results), fontsize=11)
    fig.tight_layout()
    return fig


def compare_3d(results: dict[str, Result]) -> Figure:
    """3D tracks of several runs (thesis Fig. 5.94)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    groups = _groups(results)
    fig = plt.figure(figsize=(7.5, 6.0) if len(groups) == 1 else (4.4 * len(groups), 5.2))
    first = next(iter(results.values()))
    for col, group in enumerate(groups):
        ax = fig.add_subplot(1, len(groups), col + 1, projection="3d")
        ax.plot(first["x_ref"], first["y_ref"], first["z_ref"], label="reference", **_REF)
        for k, label, r in group:
            colour = _colour(k, len(groups) > 1)
            ax.plot(r["x"], r["y"], r["z"], label=f"{label} ({r.status.name.lower()})", color=colour)
        ax.set_xlabel("x [m]")
        ax.set_ylabel("y [m]")
        ax.set_zlabel("z [m]")
        if len(groups) == 1:
            _legend(ax)
        else:
            ax.legend(loc="lower left", bbox_to_anchor=(0.0, 1.0), fontsize=7, frameon=False)
    fig.suptitle(_compare_title("3D tracking", results), fontsize=11)
    fig.tight_layout()
    return fig


def compare_load_angles(results: dict[str, Result]) -> Figure:
    """Load swing angles of several runs (thesis Figs 5.89-5.90, 5.93)."""
    return _compare_series(results, ("phiL", "thetaL"), ("φ_L [deg]", "θ_L [deg]"), "load swing",
                           scale=float(np.degrees(1.0)))  # fmt: skip


def compare_load_force(results: dict[str, Result]) -> Figure:
    """Horizontal load force on the vehicle of several runs (thesis Figs 5.87-5.88)."""
    return _compare_series(results, ("Fx", "Fy"), ("Fx [N]", "Fy [N]"), "load force")


def stability_chart(scenario: Any, n: int = 16) -> Figure:
    """Decay rate of the linearized closed loop over (k, tau / T_L), with and without the
    velocity correction; thesis preset and the product default marked (slung.analysis (b))."""
    from slung.analysis import stability_map
    from slung.control.antiswing import PRESETS

    params = scenario.nominal_params
    gains = scenario.controller.gains
    ks = np.linspace(0.0, 0.6, n)
    taus = np.linspace(0.0, 0.6, n)
    fig, axes = _figure(2, 3.6)
    for ax, vel in zip(axes, (False, True), strict=True):
        rates = stability_map(ks, taus, vel, params, gains)
        levels = np.linspace(-1.0, 0.4, 15)
        cs = ax.contourf(taus, ks, np.clip(rates, -1.0, 0.4), levels=levels, cmap="RdYlGn_r")
        ax.contour(taus, ks, rates, levels=[0.0], colors="k", linewidths=1.5)
        fig.colorbar(cs, ax=ax, label="Re s_max [1/s]")
        for name, pre in PRESETS.items():
            if pre["velocity"] == vel:
                ax.plot(pre["tau"], pre["k"], marker="*", markersize=14, color="k", linestyle="")
                ax.annotate(name, (pre["tau"], pre["k"]), textcoords="offset points", xytext=(6, 6))
        ax.set_ylabel("k")
        ax.set_title("with velocity correction" if vel else "position correction only", fontsize=10)
    axes[-1].set_xlabel("τ / T_L")
    fig.suptitle("anti-swing stability (black line: Re s = 0; green: faster decay)", fontsize=11)
    fig.tight_layout()
    return fig


def _states(result: Result) -> np.ndarray:
    from slung.plant import STATE_NAMES

    return np.stack([result[n] for n in STATE_NAMES], axis=1)


FIGURES: dict[str, Callable[[Result], Figure]] = {
    "tracking_3d": tracking_3d,
    "tracking_xy": tracking_xy,
    "attitude": attitude,
    "position": position,
    "load_angles": load_angles,
    "load_force": load_force,
    "rotor_thrusts": rotor_thrusts,
    "nn_weights": nn_weights,
    "yaw_rate": yaw_rate,
    "wind": wind,
    "cable": cable,
}
"""Figure groups of one run, by name."""

COMPARE_FIGURES: dict[str, Callable[[dict[str, Result]], Figure]] = {
    "compare_position": compare_position,
    "compare_xy": compare_xy,
    "compare_3d": compare_3d,
    "compare_load_angles": compare_load_angles,
    "compare_load_force": compare_load_force,
}
"""Figure groups comparing several runs (label -> result), by name."""

ANALYSIS_FIGURES: dict[str, Callable[[Any], Figure]] = {"stability_chart": stability_chart}
"""Figure groups computed from a scenario's linear model rather than a run."""

LOAD_FIGURES = ("load_angles", "load_force", "cable")


def save_figures(result: Result, out: str | Path, groups: Iterable[str] | None = None) -> list[Path]:
    """Write each figure group as ``out/<group>.png``; load figures only when a load is attached."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    names = list(groups) if groups is not None else list(FIGURES)
    if not result.params.load_attached:
        names = [n for n in names if n not in LOAD_FIGURES]
    if "tension" not in result.dataset:
        names = [n for n in names if n != "cable"]
    if "wind_x" not in result.dataset:
        names = [n for n in names if n != "wind"]
    if "W_norm" not in result.dataset:
        names = [n for n in names if n != "nn_weights"]
    if "ftc_mode" not in result.dataset and "relaxed_mode" not in result.dataset:
        names = [n for n in names if n != "yaw_rate"]
    return [save_png(FIGURES[name](result), out / f"{name}.png") for name in names]


def save_comparisons(
    results: dict[str, Result], out: str | Path, groups: Iterable[str] | None = None
) -> list[Path]:
    """Write each comparison group as ``out/<group>.png``."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    names = list(groups) if groups is not None else list(COMPARE_FIGURES)
    return [save_png(COMPARE_FIGURES[name](results), out / f"{name}.png") for name in names]


def save_analysis(scenario: Any, out: str | Path, groups: Iterable[str]) -> list[Path]:
    """Write each analysis group of a scenario as ``out/<group>.png``."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    return [save_png(ANALYSIS_FIGURES[name](scenario), out / f"{name}.png") for name in groups]


def save_png(fig: Figure, path: Path, dpi: int = 110, **kw: Any) -> Path:
    """Save ``fig`` as a PNG through a temporary file (never half-written) and close it.

    A figure laid out once by ``tight_layout`` keeps a placeholder layout engine, which makes
    ``savefig`` lay the whole figure out again before drawing it (about a fifth of the time):
    the engine is dropped first, and the picture is the same to the byte."""
    import matplotlib.pyplot as plt

    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.name}.part")
    fig.set_layout_engine(None)
    fig.savefig(tmp, dpi=dpi, format="png", **kw)
    plt.close(fig)
    tmp.replace(path)
    return path
