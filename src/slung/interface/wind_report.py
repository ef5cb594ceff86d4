"""The report's wind-authority section: the (mean wind x drag area) map of the wind gains."""

from __future__ import annotations

import html
import math
from collections.abc import Callable
from pathlib import Path

from slung.interface.tables import html_table, md_table

__all__ = ["AUTHORITY_INTRO", "authority_section"]

AUTHORITY_INTRO = (
    "Where the vehicle's authority in a steady wind ends (slung.analysis.wind_authority): the FLC "
    "with its wind gains holds a hover with 1 kg on 2 m for 40 s while the wind rises over 10 s, "
    "for each mean speed and load drag area. Cell: the mean tilt over the last 10 s [deg] when held, "
    "else the status. Closed form (the last column): the largest drag area whose steady tilt "
    "atan((k_t w + rho S_L w^2 / 2) / (M g)) stays within tilt_max = 40 deg (and the thrust within "
    "4 thrust_max)."
)


def authority_section(out: Path, progress: Callable[[int, int], None]) -> tuple[str, str, Path]:
    """(markdown, HTML, figure) of the wind-authority map; the figure written into ``out``."""
    from slung.analysis.wind_authority import authority_figure, authority_map

    progress(0, 1)
    ds = authority_map()
    progress(1, 1)
    fig = authority_figure(ds, out / "authority.png")
    head = ["mean wind [m/s]", *(f"S_L = {a:g} m²" for a in ds.area.values), "closed-form S_L max [m²]"]
    rows = []
    for i, v in enumerate(ds.speed.values):
        cells = [
            f"{math.degrees(ds.tilt.values[i, j]):.1f}" if ds.ok.values[i, j] else str(ds.status.values[i, j])
            for j in range(ds.area.size)
        ]
        limit = ds["limit"].values[i]
        rows.append([f"{v:g}", *cells, "∞" if math.isinf(limit) else f"{max(limit, 0.0):.3f}"])
    md, table = md_table(head, rows), html_table(head, rows)
    return f"{AUTHORITY_INTRO}\n\n{md}", f"<p>{html.escape(AUTHORITY_INTRO)}</p>{table}", fig
