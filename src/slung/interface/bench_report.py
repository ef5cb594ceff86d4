"""The report's bench section: the quick subset of ``slung bench`` on report seeds."""

from __future__ import annotations

import html
from collections.abc import Callable
from pathlib import Path

__all__ = ["BENCH_INTRO", "bench_section"]

BENCH_INTRO = (
    "`slung bench` (docs/bench.md) flies every built-in entrant on tasks drawn by seed from fixed "
    "families; here its quick subset on report seeds, without the entrants that need an optional "
    "extra (the LQR, the env's policies; the full suite: `slung bench --report`). "
    "Success: status ok (COMPLETED or DELIVERED: in limits, on track, not saturated). Each cell: "
    "success % / median RMS 3D position error to the reference [m], a failed task counting as +inf."
)


def bench_section(out: Path, progress: Callable[[int, int], None]) -> tuple[str, str]:
    """The bench's quick subset: (markdown, HTML) of its summary leaderboard; its files in ``out``."""
    from slung.bench import QUICK, leaderboard, run, scores
    from slung.bench.page import tables_html

    ds = run(QUICK["entrants"], QUICK["tasks"], seeds=QUICK["seeds"], report=True, out=out, progress=progress)
    board = leaderboard(scores(ds)).split("\n#### ")[0].rstrip()
    html_table = tables_html(board)
    link = '<p><a href="bench/index.html">every family\'s table and figures</a></p>'
    return f"{BENCH_INTRO}\n\n{board}\n", f"<p>{html.escape(BENCH_INTRO)}</p>{html_table}{link}"
