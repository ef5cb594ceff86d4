"""``slung reproduce``: every thesis scenario, its figures, metrics.json and a report.html.

The report is one self-contained HTML file (figures embedded as base64 PNG) listing, for each
scenario, the thesis figure numbers each figure group corresponds to, the metrics table and the
departures from the thesis.
"""

from __future__ import annotations

import base64
import html
import json
from collections.abc import Callable
from pathlib import Path

from slung.metrics import format_metrics
from slung.plots import (
    ANALYSIS_FIGURES,
    COMPARE_FIGURES,
    FIGURES,
    save_analysis,
    save_comparisons,
    save_figures,
)
from slung.result import Result
from slung.scenario import Scenario, bundled, load

__all__ = ["DEPARTURES", "reproduce", "thesis_scenarios", "write_run"]

DEPARTURES = (
    "Body-rate rotational drag -k_r·w throughout; the thesis mixes it with Euler-rate drag (U2).",
    "Generalized torques W^T·τ_B in the Euler-angle equations and u = F_z/(cφ cθ) (U3).",
    "Gyroscopic rotor momentum h = I_r(Ω2 + Ω4 - Ω1 - Ω3), the sign implied by the mixer's yaw row (U5).",
    "Mixer columns are rotor thrusts (N), d is a torque/thrust ratio in metres, rotor positions "
    "explicit (U6); b, d, thrust limits and the hook offset are assumed values.",
    "The load model is rewritten for the z-up, forward-left-up frames of the vehicle model; the "
    "thesis's FRD transcription would hang the load above the vehicle (L1).",
    "Load drag opposes the load's velocity (the thesis's sign injects energy) and is switchable (L2).",
    "All eight accelerations of vehicle and load are solved together; the thesis's load force "
    "contains the vehicle's own acceleration, an algebraic loop (L4).",
    "Load angles are measured in inertial axes; hook-frame angles are an exact output (L5).",
    "FLC: one error sign e = x_d - x in the inner loop (the thesis's 4.18 is positive feedback as "
    "printed, C1), unscaled generalized coordinates (C2), m + m_L and a thrust floor in the outer "
    "loop (C3); the commanded angles pass through a command filter that gives their derivatives.",
    "Trajectories are smooth (minimum-jerk legs, a lemniscate whose speed ramps up and down); the "
    "thesis gives no sizes, speeds or timings, so these are the product's choices.",
)


def _figure_key(sc: Scenario) -> tuple[float, str]:
    """Sort key: the scenario's first thesis figure (5.1 < 5.10 < 5.17), then its name."""
    numbers = [n for nums in sc.report.thesis_figures.values() for n in nums]
    first = min((tuple(int(p) for p in n.split(".")) for n in numbers), default=(99, 999))
    return (first[0] * 1000 + first[1], sc.name)


def thesis_scenarios() -> list[str]:
    """Bundled scenarios marked as part of the thesis reproduction, in thesis-figure order."""
    scenarios = [load(n) for n in bundled()]
    return [sc.name for sc in sorted((sc for sc in scenarios if sc.report.thesis), key=_figure_key)]


def write_run(result: Result, out: Path) -> list[Path]:
    """result.nc, metrics.json and the figures of one run into ``out``."""
    out.mkdir(parents=True, exist_ok=True)
    result.save(out / "result.nc")
    metrics = {"status": result.status.name, **result.metrics()}
    tmp = out / ".metrics.json.part"
    tmp.write_text(json.dumps(metrics, indent=2))
    tmp.replace(out / "metrics.json")
    return save_figures(result, out)


def _img(path: Path) -> str:
    data = base64.b64encode(path.read_bytes()).decode("ascii")
    return f'<img src="data:image/png;base64,{data}" alt="{html.escape(path.stem)}">'


def _label(sc: Scenario) -> str:
    return sc.report.label or sc.name


def _section(sc: Scenario, result: Result, figures: list[Path]) -> str:
    rows = "".join(
        f"<tr><td>{html.escape(k)}</td><td>{html.escape(v)}</td></tr>"
        for k, v in format_metrics(result.metrics())
    )
    status = html.escape(f"{result.status.name.lower()}: {result.message}")
    if sc.report.expect_failure:
        status += " <i>(expected: this scenario demonstrates the failure)</i>"
    parts = [
        f'<section id="{html.escape(sc.name)}"><h2>{html.escape(sc.report.title or sc.name)}</h2>',
        f"<p>{html.escape(sc.description)}</p><p><b>Status</b> — {status}</p>",
        f"<table><tr><th>metric</th><th>value</th></tr>{rows}</table>",
    ]
    for path in figures:
        nums = sc.report.thesis_figures.get(path.stem, [])
        label = ("thesis Figs " + ", ".join(nums)) if nums else "beyond the thesis"
        parts.append(
            f"<figure>{_img(path)}<figcaption>{html.escape(path.stem)} — {label}</figcaption></figure>"
        )
    parts.append("</section>")
    return "\n".join(parts)


_CSS = """body{font-family:sans-serif;max-width:980px;margin:2em auto;color:#222}
table{border-collapse:collapse;margin:.5em 0}td,th{border:1px solid #bbb;padding:2px 8px;text-align:left}
figure{margin:1em 0}img{max-width:100%}figcaption{font-size:.9em;color:#555}
section{border-top:2px solid #ddd;margin-top:2em}"""


def reproduce(
    out: str | Path,
    names: list[str] | None = None,
    on_start: Callable[[str], None] | None = None,
    progress: Callable[[float], None] | None = None,
) -> Path:
    """Run the thesis scenarios into ``out``; returns the path of report.html."""
    from slung.simulation import simulate

    out = Path(out)
    names = names if names is not None else thesis_scenarios()
    scenarios = {name: load(name) for name in names}
    for sc in list(scenarios.values()):  # runs a comparison needs, even if not asked for
        for other in sc.report.compare:
            scenarios.setdefault(other, load(other))
    results: dict[str, Result] = {}
    for name, sc in scenarios.items():
        if on_start is not None:
            on_start(name)
        results[name] = simulate(sc, progress=progress)
    sections, summary = [], {}
    for name in names:
        sc, result = scenarios[name], results[name]
        figures = write_run(result, out / name)
        if sc.report.compare:
            runs = {_label(sc): result, **{_label(scenarios[o]): results[o] for o in sc.report.compare}}
            figures += save_comparisons(runs, out / name, _compare_groups(sc))
        analysis = [g for g in sc.report.thesis_figures if g in ANALYSIS_FIGURES]
        if analysis:
            figures += save_analysis(sc, out / name, analysis)
        summary[name] = {"status": result.status.name, **result.metrics()}
        sections.append(_section(sc, result, figures))
    (out / "metrics.json").write_text(json.dumps(summary, indent=2))
    table = "".join(
        f'<tr><td><a href="#{html.escape(n)}">{html.escape(n)}</a></td><td>{html.escape(m["status"])}</td>'
        f"<td>{m['rms_error']:.3f}</td><td>{m['max_error']:.3f}</td>"
        f"<td>{_deg(m.get('residual_swing'))}</td></tr>"
        for n, m in summary.items()
    )
    departures = "".join(f"<li>{html.escape(d)}</li>" for d in DEPARTURES)
    doc = f"""<!doctype html><html><head><meta charset="utf-8"><title>slung — thesis reproduction</title>
<style>{_CSS}</style></head><body>
<h1>slung — reproduction of the thesis's chapter 5</h1>
<p>G. Ahmed, <i>Neural Network Adaptive Control of Unmanned Vehicle with Slung Load</i> (2013).
Figure groups: {", ".join(FIGURES)}. Angles in degrees, lengths in metres.</p>
<table><tr><th>scenario</th><th>status</th><th>RMS error [m]</th><th>max error [m]</th>
<th>residual swing [deg]</th></tr>{table}</table>
<h2>Departures from the thesis</h2><ul>{departures}</ul>
{"".join(sections)}
</body></html>"""
    path = out / "report.html"
    tmp = out / ".report.html.part"
    tmp.write_text(doc)
    tmp.replace(path)
    return path


def _compare_groups(sc: Scenario) -> list[str]:
    """The comparison figures a scenario names (all of them if it names none)."""
    named = [g for g in sc.report.thesis_figures if g in COMPARE_FIGURES]
    return named or list(COMPARE_FIGURES)


def _deg(value: float | None) -> str:
    import math

    return "—" if value is None else f"{math.degrees(value):.2f}"
