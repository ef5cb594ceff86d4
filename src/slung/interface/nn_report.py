"""The report's NN section: what the network earns, every case against its ablations and the
classical baselines (``slung.analysis.nn_study``), two tables and a figure of the learned
outputs against the model errors they are meant to cancel."""

from __future__ import annotations

import html
import math
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

from slung.analysis.nn import learning_target
from slung.analysis.nn_study import CASES, METHODS, ROUTES, run_study, stressed_correlation
from slung.interface.tables import html_table, md_table

__all__ = ["NN_INTRO", "nn_section"]

NN_INTRO = (
    "Every uncertainty case (bundled: the plant differs from the controller's model as the first "
    "column says) flown by the NN-FLC's product network (the thesis's inner network with its own "
    "attitude rate, plus the outer network) with each learning ablation — full: both layers tuned; "
    "output: the hidden layer fixed at its random start; bias: one adaptive constant per channel "
    "with the same law; off — by the thesis's network, by the FLC on the same nominal model, and by "
    "the FLC with integral action (Ki = Ki_z = 0.5), on the bundled square and on a faster "
    "figure-eight none of them was set up on. Position RMS: RMS over the flight of the distance "
    "between the CG and the reference [m]; a run that did not complete is marked with its status. "
    "Correlation: Pearson's, from 10 s on, between a channel's learned output and the model error "
    "it is meant to cancel (slung.analysis.nn.learning_target: the exact inner-loop terms with the "
    "load's force and moment and the air-relative drag, less the hover feed-forward; for x, y the "
    "outer loop's model error), over the channels the case stresses; residual: RMS of the target "
    "less the output, against the target's own RMS and, in brackets, its standard deviation. A "
    "correlation speaks only of the target's variation about its mean: where that is small "
    "against the mean (mass x 2: the unmodelled weight, 19.6 N, nearly constant), the output "
    "matches the level (the residual) while the correlation of the small wiggles can be negative."
)


def _pos(row: dict[str, Any]) -> str:
    v = f"{row['position_rms']:.4f}"
    return v if row["status"] == "COMPLETED" else f"{v} ({row['status'].lower().replace('_', ' ')})"


def _tables(rows: list[dict[str, Any]]) -> tuple[list[list[str]], list[list[str]]]:
    by = {(r["case"], r["route"], r["method"]): r for r in rows}
    tracking = [["case", "route", *METHODS]]
    learning = [["case", "route", "stressed", "corr full", "corr output", "corr bias",
                 "residual / target RMS (its std) (full)", "largest norm of W, V, W_o (full)"]]  # fmt: skip
    for case, (what, channels) in CASES.items():
        for route in ROUTES:
            tracking.append([what, route, *(_pos(by[case, route, m]) for m in METHODS)])
            full = by[case, route, "full"]
            corr = [stressed_correlation(by[case, route, m]) for m in ("full", "output", "bias")]
            res = ", ".join(
                f"{full[f'residual_rms_{c}']:.3f} / {full[f'target_rms_{c}']:.3f} "
                f"({full[f'target_std_{c}']:.3f})"
                for c in channels
            )
            norms = f"{full['W_max']:.2f}, {full['V_max']:.2f}, {full.get('W_outer_max', math.nan):.2f}"
            learning.append([what, route, ", ".join(channels), *(f"{c:+.2f}" for c in corr), res, norms])
    return tracking, learning


def _figure(kept: dict, path: Path) -> Path:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from slung.analysis.nn import CHANNELS, OUTER_CHANNELS
    from slung.interface.plots import save_png

    names = CHANNELS + OUTER_CHANNELS
    fig, axes = plt.subplots(len(CASES), 1, figsize=(9, 2.2 * len(CASES)), sharex=True)
    for ax, (case, (what, channels)) in zip(axes, CASES.items(), strict=True):
        sc, r = kept[case, "square", "full"]
        c = channels[0]
        target = learning_target(r, sc)[:, names.index(c)]
        unit = "m/s²" if c in OUTER_CHANNELS else ("N" if c == "z" else "N m")
        ax.plot(r.time, target, color="0.5", lw=1.0, label="model error (target)")
        ax.plot(r.time, r[f"nn_{c}"], color="C0", lw=0.9, label="learned output")
        ax.set_ylabel(f"{c} [{unit}]")
        ax.set_title(f"{what}: channel {c}", fontsize=9)
        if c == "z":  # the weight dominates; show its learning, not the offset of the start
            lo, hi = np.percentile(target, [1, 99])
            ax.set_ylim(min(lo, 0.0) - 1.0, hi + 1.0)
    axes[0].legend(loc="upper right", fontsize=8)
    axes[-1].set_xlabel("time [s]")
    fig.tight_layout()
    return save_png(fig, path, dpi=90)


def nn_section(out: Path, progress: Callable[[int, int], None] | None = None) -> tuple[str, str, list[Path]]:
    """(markdown, html, figures) of the NN section; the figure is written into ``out``;
    ``progress(runs started, runs in all)``."""
    kept: dict = dict.fromkeys(((case, "square", "full") for case in CASES), None)
    total = len(CASES) * len(ROUTES) * len(METHODS)
    started = []

    def on_run(name: str) -> None:
        started.append(name)
        if progress is not None:
            progress(len(started), total)

    rows = run_study(keep=kept, on_run=on_run)
    tracking, learning = _tables(rows)
    md = f"{NN_INTRO}\n\nPosition RMS [m]:\n\n{md_table(tracking[0], tracking[1:])}"
    md += f"\nLearning:\n\n{md_table(learning[0], learning[1:])}"
    body = f"<p>{html.escape(NN_INTRO)}</p><h3>Position RMS [m]</h3>{html_table(tracking[0], tracking[1:])}"
    body += f"<h3>Learning</h3>{html_table(learning[0], learning[1:])}"
    return md, body, [_figure(kept, out / "nn-learning" / "learned_vs_true.png")]
