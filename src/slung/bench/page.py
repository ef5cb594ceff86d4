"""The bench's HTML page: the leaderboard's tables and its figures (PNG, embedded), one file."""

from __future__ import annotations

import base64
import html
import io
import math

import numpy as np
import xarray as xr

from slung.bench.score import leaderboard, relative

__all__ = ["figures", "html_page", "tables_html"]


def _png(fig: object) -> str:
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=90, bbox_inches="tight")  # type: ignore[attr-defined]
    import matplotlib.pyplot as plt

    plt.close(fig)  # type: ignore[arg-type]
    return base64.b64encode(buf.getvalue()).decode()


def figures(ds: xr.Dataset, sc: xr.Dataset) -> list[tuple[str, str]]:
    """(title, base64 PNG): the success map, then per family the RMS error and the excess swing
    of every task by entrant (failed tasks marked on the top edge)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    out = []
    ents, fams = [str(e) for e in sc["entrant"].values], [str(f) for f in sc["family"].values]
    fig, ax = plt.subplots(figsize=(1.0 + 0.7 * len(fams), 0.8 + 0.35 * len(ents)))
    val = np.ma.masked_invalid(100 * sc["success"].values)
    im = ax.imshow(val, cmap="RdYlGn", vmin=0, vmax=100, aspect="auto")
    for i in range(len(ents)):
        for j in range(len(fams)):
            if not np.ma.is_masked(val[i, j]):
                ax.text(j, i, f"{val[i, j]:.0f}", ha="center", va="center", fontsize=7)
    ax.set_xticks(range(len(fams)), fams, rotation=40, ha="right", fontsize=8)
    ax.set_yticks(range(len(ents)), ents, fontsize=8)
    fig.colorbar(im, ax=ax, label="success %")
    out.append(("Success rate (status ok) by entrant and family", _png(fig)))
    for f in fams:
        fig, axes = plt.subplots(1, 2, figsize=(10, 0.6 + 0.3 * len(ents)), sharey=True)
        for ax, (m, label, factor) in zip(
            axes,
            (
                ("rms_error", "RMS error [m]", 1.0),
                ("excess_swing_rms", "excess swing RMS [deg]", math.degrees(1.0)),
            ),
            strict=True,
        ):
            for i, e in enumerate(ents):
                sel = (ds["entrant"].values == e) & (ds["family"].values == f)
                v = ds[m].values[sel] * factor
                good = ds["ok"].values[sel] & np.isfinite(v)
                ax.scatter(v[good], np.full(good.sum(), i), s=10, color="tab:blue")
                if (~good).any():
                    ax.scatter(
                        np.full((~good).sum(), 1.0),
                        np.full((~good).sum(), i),
                        s=18,
                        marker="x",
                        color="tab:red",
                        transform=ax.get_yaxis_transform(),
                    )
            ax.set_xlabel(label)
            ax.grid(alpha=0.3)
        axes[0].set_yticks(range(len(ents)), ents, fontsize=8)
        fig.suptitle(f"{f}: every task (x on the right edge: failed or refused)", fontsize=9)
        out.append((f"{f}", _png(fig)))
    return out


def tables_html(md: str) -> str:
    """The leaderboard's markdown turned into HTML (its tables, headings and paragraphs)."""
    parts, rows = [], []

    def flush() -> None:
        if rows:
            head, body = rows[0], rows[2:]
            parts.append(
                "<table><tr>"
                + "".join(f"<th>{c}</th>" for c in head)
                + "</tr>"
                + "".join("<tr>" + "".join(f"<td>{c}</td>" for c in r) + "</tr>" for r in body)
                + "</table>"
            )
            rows.clear()

    for line in md.splitlines():
        if line.startswith("|"):
            rows.append([html.escape(c.strip()) for c in line.strip("|").split("|")])
            continue
        flush()
        if line.startswith("#### "):
            parts.append(f"<h3>{html.escape(line[5:])}</h3>")
        elif line.strip():
            parts.append(f"<p>{html.escape(line)}</p>")
    flush()
    return "\n".join(parts)


def html_page(ds: xr.Dataset, sc: xr.Dataset) -> str:
    figs = "\n".join(
        f'<h3>{html.escape(t)}</h3><img src="data:image/png;base64,{b}">' for t, b in figures(ds, sc)
    )
    return (
        "<!doctype html><html><head><meta charset='utf-8'><title>slung bench</title><style>"
        "body{font-family:sans-serif;margin:2em}table{border-collapse:collapse;font-size:12px}"
        "td,th{border:1px solid #ccc;padding:2px 6px;text-align:right}</style></head><body>"
        f"<h1>slung bench</h1>{tables_html(leaderboard(sc, relative(ds)))}"
        f"<h2>Figures</h2>{figs}</body></html>\n"
    )
