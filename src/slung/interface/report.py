"""``slung reproduce``: every thesis scenario, its figures, metrics.json and a report.html.

The report is one self-contained HTML file (figures embedded as base64 PNG) listing, for each
scenario, the thesis figure numbers each figure group corresponds to, the metrics table and the
departures from the thesis.
"""

from __future__ import annotations

import base64
import html
import json
import os
import shutil
from collections.abc import Callable
from concurrent.futures import ThreadPoolExecutor, as_completed
from pathlib import Path

from slung.interface.bench_report import bench_section
from slung.interface.cable_report import CABLE_SCENARIOS, cable_section
from slung.interface.coop_report import coop_section
from slung.interface.nn_report import nn_section
from slung.interface.plots import ANALYSIS_FIGURES, COMPARE_FIGURES, FIGURES
from slung.interface.real_sensing import real_section
from slung.interface.report_animations import Animations
from slung.interface.report_figures import FigurePool, run_metrics, write_run, write_text
from slung.interface.robustness import ROBUSTNESS_SWEEPS, robustness_tables, run_robustness
from slung.interface.wind_report import authority_section
from slung.scenarios.schema import Scenario, ScenarioError, bundled, load
from slung.simulation.metrics import UNITS, format_metrics
from slung.simulation.result import Result

__all__ = [
    "DEPARTURES",
    "SUMMARY_COLUMNS",
    "building_folder",
    "reproduce",
    "results_markdown",
    "run_metrics",
    "thesis_scenarios",
    "write_run",
]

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
    "FLC limits the thesis does not have: the position error's velocity demand is clipped at v_max "
    "(2 m/s) and the altitude error's at vz_max (1.5 m/s), and the commanded angles pass through a "
    "rate- and acceleration-limited command filter (1 rad/s, 1.2 rad/s²) that keeps them within "
    "the vehicle's torque authority; the NN-FLC has the same limits.",
    "The yaw reference passes through the same kind of filter (0.5 rad/s, 40 % of the hover yaw "
    "torque), and under saturation the mixer gives up yaw torque first, keeping collective thrust "
    "and roll/pitch torque (as PX4 does): the thesis feeds psi_d straight in, and a 90° yaw step "
    "then saturates the rotors and lifts the vehicle 1.8 m off its altitude.",
    "NN-FLC: the nominal hover thrust M g is added to nu_z as a feed-forward (hover_feedforward, "
    "on by default), and the outer loop takes the mass from the thrust, M = u / g near hover "
    "(mass_free_outer), instead of the nominal mass of eq. 4.19. Outside the thesis's scenarios the "
    "product's NN-FLC also adds M z_ref_dd (climb_feedforward) and tunes its attitude channels at "
    "their own rate F_attitude = 0.3 (docs/controllers.md); the thesis's scenarios fly its one rate F = 10.",
    "Anti-swing: the gain is dimensionless, k L (the thesis's 0.4 L has the dimension m² read "
    "literally, C5), and the product's default preset (k = 0.2, tau = 0.1 T_L, with a velocity "
    "term) replaces the thesis's k = 0.4, tau = 0.32 T_L, which swings more than no anti-swing in "
    "this closed loop (docs/antiswing.md); the thesis preset stays for reproduction.",
    "Fault tolerance: the thesis's yaw-free strategy with rotor 2 dead needs negative roll torque, "
    "which only rotor 4 can give by pushing down: the thesis fault scenarios declare rotor 4 "
    "reversible (2 N of reverse thrust), which the thesis never states; with push-only rotors "
    "the product flies the spinning relaxed hover instead (docs/fault.md).",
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


ROBUSTNESS_INTRO = (
    "Two sweeps of the square with the load (square-flc-load, flown from 5 m), 20 draws each, "
    "every draw flown under every anti-swing setting (the same draws: the ratios compare run by "
    "run with no anti-swing). Angles in degrees, times in seconds, the tracking error in metres; "
    "definitions above. For the shapers, the reference (and so the quasi-static angle and the "
    "tracking error) is the shaped route; the swing peak is comparable across all."
)
ROBUSTNESS_TEXT = {
    "antiswing-robustness": (
        "Loads, cables and legs not tuned on, known to the controller: load mass uniform in "
        "0.5-1.5 kg, cable in 1-3 m, legs in 6-10 s; the shapers tuned on each run's identified "
        "swing mode, the feedback's default gains chosen on 1 kg / 2 m."
    ),
    "antiswing-uncertainty": (
        "The controller, the feedback and the shapers all assume 1 kg on 2 m; the true cable is "
        "2 m +- 20 %, the load 1 kg +- 50 %, legs 6-10 s (the tracking error here is mostly the "
        "FLC's altitude offset from the wrong mass: it has no integral)."
    ),
}

_CSS = """body{font-family:sans-serif;max-width:980px;margin:2em auto;color:#222}
table{border-collapse:collapse;margin:.5em 0}td,th{border:1px solid #bbb;padding:2px 8px;text-align:left}
figure{margin:1em 0}img{max-width:100%}figcaption{font-size:.9em;color:#555}
section{border-top:2px solid #ddd;margin-top:2em}"""


SUMMARY_COLUMNS = (
    ("status", "status", None),
    ("rms_error", "RMS error [m]", 1.0),
    ("max_error", "max error [m]", 1.0),
    ("swing_rms", "swing RMS [°]", "deg"),
    ("swing_qs_rms", "quasi-static RMS [°]", "deg"),
    ("excess_swing_rms", "excess swing RMS [°]", "deg"),
    ("swing_peak_ratio", "peak / quasi-static peak", 1.0),
    ("after_stop_residual", "after-stop residual [°]", "deg"),
    ("settle_time_0p5deg", "settle to 0.5° [s]", 1.0),
    ("time_at_thrust_limit", "at a thrust limit [s]", 1.0),
    ("time_saturated", "saturated, in all [s]", 1.0),
)
"""(metric, heading, scale) of the summary tables: the report's and docs/results.md."""


def _cell(metrics: dict, key: str, scale: float | str | None) -> str:
    value = metrics.get(key)
    if value is None:
        return "—"
    if scale is None:
        return str(value)
    if scale == "deg":
        import math

        value = math.degrees(value)
    return f"{value:.3f}"


def results_markdown(
    summary: dict[str, dict],
    thesis: list[str],
    others: list[str],
    robustness: str | None = None,
    nn: str | None = None,
    real: str | None = None,
    cable: str | None = None,
    coop: str | None = None,
    bench: str | None = None,
    authority: str | None = None,
) -> str:
    """docs/results.md: the summary tables of ``slung reproduce``, one row per scenario."""
    head = "| scenario | " + " | ".join(h for _, h, _ in SUMMARY_COLUMNS) + " |\n"
    head += "|---" * (len(SUMMARY_COLUMNS) + 1) + "|\n"

    def table(names: list[str]) -> str:
        rows = "".join(
            f"| {n} | " + " | ".join(_cell(summary[n], k, sc) for k, _, sc in SUMMARY_COLUMNS) + " |\n"
            for n in names
        )
        return head + rows

    return (
        "# Results\n\n"
        "Generated by `slung reproduce` (its `results.md`); a test checks that this copy matches the "
        "code, so the numbers quoted in README and docs come from here. Definitions "
        "(`slung/simulation/metrics.py`): errors are 3D distances to the nominal reference over the "
        "whole run; "
        "swing is the cable's angle from the vertical; the quasi-static angle is that of "
        "a_ref + g e3 + D(v_ref)/m_L (D the load's drag when on), where a load that followed the "
        "reference without oscillating would hang; excess swing is |swing - quasi-static|; the "
        "peak ratio is the peak swing over the peak quasi-static angle; the after-stop residual is "
        "the largest swing from 3 s after each stop to the end of its hover (dwells ≥ 5 s), "
        "averaged over the stops; settle is the longest time after a stop until the swing stays "
        "below 0.5°; at a thrust limit is the time a working rotor sat at its upper, lower or "
        "reverse limit; saturated, in all is the total time the mixer could not deliver the "
        "command (SATURATED needs one stretch over 2 s: shorter ones leave the status as it is).\n\n"
        "## The thesis scenarios\n\n" + table(thesis) + "\n## Beyond the thesis\n\n" + table(others)
        + (f"\n## Robustness\n\n{ROBUSTNESS_INTRO}\n\n{robustness}" if robustness else "")
        + (f"\n## The NN-FLC: what the network learns\n\n{nn}" if nn else "")
        + (f"\n## Real rotors and sensors\n\n{real}" if real else "")
        + (f"\n## Slack cables\n\n{cable}" if cable else "")
        + (f"\n## Cooperative transport\n\n{coop}" if coop else "")
        + (f"\n## The bench (quick subset)\n\n{bench}" if bench else "")
        + (f"\n## Wind authority\n\n{authority}" if authority else "")
    )  # fmt: skip


Stage = Callable[[str, float, int], None]
"""Progress of ``slung reproduce``: (what is being done, how much of it is done, of how many)."""


def reproduce(
    out: str | Path,
    names: list[str] | None = None,
    stage: Stage | None = None,
    animations: bool = True,
) -> Path:
    """Run the thesis scenarios into ``out`` (figures, report sections) and every other bundled
    scenario (metrics only); writes report.html, metrics.json and results.md (and, with
    ``animations``, the GIFs of ``report_animations.ANIMATIONS`` in out/animations); returns the path of
    report.html.

    The report is built in a hidden folder beside ``out`` and swapped in only when complete: an
    error or Ctrl-C leaves ``out`` as it was (a previous report whole, or nothing)."""
    out = Path(out).resolve()
    if out.exists() and (not out.is_dir() or (any(out.iterdir()) and not (out / "report.html").exists())):
        raise ScenarioError(
            f"--out {out}: exists and is not a slung report (no report.html); it would be replaced: "
            "choose a new folder"
        )
    build = building_folder(out)
    if build.exists():  # left by a process that was killed
        shutil.rmtree(build)
    try:
        _build(build, names, stage or (lambda what, done, total: None), animations, previous=out)
        _swap(build, out)
    finally:
        shutil.rmtree(build, ignore_errors=True)
    return out / "report.html"


def building_folder(out: str | Path) -> Path:
    """The hidden folder beside ``out`` that :func:`reproduce` builds the report in."""
    out = Path(out).resolve()
    return out.with_name(f".{out.name}.building")


def _swap(build: Path, out: Path) -> None:
    """Put the finished ``build`` folder in the place of ``out`` (two renames)."""
    old = out.with_name(f".{out.name}.old")
    if old.exists():
        shutil.rmtree(old)
    if out.exists():
        out.rename(old)
    build.rename(out)
    shutil.rmtree(old, ignore_errors=True)


def _build(out: Path, names: list[str] | None, stage: Stage, animations: bool, previous: Path) -> None:
    from slung.sweep.execute import warm

    out.mkdir(parents=True)
    names = names if names is not None else thesis_scenarios()
    scenarios = {name: load(name) for name in names}
    for sc in list(scenarios.values()):  # runs a comparison needs, even if not asked for
        for other in sc.report.compare:
            scenarios.setdefault(other, load(other))
    known = set(FIGURES) | set(COMPARE_FIGURES) | set(ANALYSIS_FIGURES)
    for sc in scenarios.values():
        unknown = sorted(set(sc.report.thesis_figures) - known)
        if unknown:
            raise ScenarioError(f"{sc.name}: report.thesis_figures: unknown figure group(s) {unknown}")
    others = [n for n in bundled() if n not in names]
    for name in others:
        scenarios.setdefault(name, load(name))
    kinds = {}
    for sc in scenarios.values():
        kinds.setdefault(sc.controller.kind, sc)
    for k, sc in enumerate(kinds.values()):  # numba compiles each loop once (cached afterwards)
        stage("compiling the kernels (numba; only the first time)", k, len(kinds))
        warm(sc)
    results = _run_all(scenarios, stage)
    anims = Animations(results, out, previous) if animations else None  # rendered beside the rest
    figures = None
    try:
        figures = FigurePool(_figure_jobs(out, names, others, scenarios, results))  # drawn beside the rest
        _write_all(out, names, others, scenarios, results, stage, anims, figures)
    finally:
        if figures is not None:
            figures.stop()
        if anims is not None:
            anims.stop()


def _run_all(scenarios: dict[str, Scenario], stage: Stage) -> dict[str, Result]:
    """Every scenario's run, a thread per core (the compiled loop releases the GIL), in order."""
    from slung.simulation import simulate
    from slung.simulation.loop import general_only

    general_only()  # many kinds of run: one loop with every path, not a variant first
    n = len(scenarios)
    results: dict[str, Result] = {}
    pool = ThreadPoolExecutor(os.cpu_count() or 1)
    try:
        futures = {pool.submit(simulate, sc): name for name, sc in scenarios.items()}
        for done, future in enumerate(as_completed(futures)):
            stage(f"scenario {futures[future]}", done, n)
            results[futures[future]] = future.result()
    finally:
        pool.shutdown(wait=False, cancel_futures=True)
    return {name: results[name] for name in scenarios}


def _figure_jobs(
    out: Path, names: list[str], others: list[str], scenarios: dict[str, Scenario], results: dict[str, Result]
) -> list[tuple[str, tuple]]:
    """Each run section's job for :class:`FigurePool`: its run, folder, comparisons, analyses."""
    jobs = []
    for name in (n for part in _sections(names, others, scenarios) for n in part):
        sc = scenarios[name]
        runs = None
        if sc.report.compare:
            runs = {_label(sc): results[name]}
            runs.update({_label(scenarios[o]): results[o] for o in sc.report.compare})
        analysis = [g for g in sc.report.thesis_figures if g in ANALYSIS_FIGURES]
        jobs.append((name, (results[name], out / name, runs, _compare_groups(sc), sc, analysis)))
    return jobs


def _sections(
    names: list[str], others: list[str], scenarios: dict[str, Scenario]
) -> tuple[list[str], list[str], list[str], list[str]]:
    """The report's run sections in order: the thesis's, the disturbed, the compared, the slack."""
    disturbed = [n for n in others if scenarios[n].wind is not None]
    compared = [n for n in others if scenarios[n].report.compare and scenarios[n].wind is None]
    slack = [n for n in CABLE_SCENARIOS if n in others and n not in disturbed and n not in compared]
    return names, disturbed, compared, slack


def _write_all(
    out: Path, names: list[str], others: list[str], scenarios: dict[str, Scenario],
    results: dict[str, Result], stage: Stage, anims: Animations | None, pool: FigurePool,
) -> None:  # fmt: skip
    """The sweeps, the NN study, every section (its figures from ``pool``) and the report's files."""
    rob_md, rob_html, rob_figures = [], [], []
    for sweep_name in ROBUSTNESS_SWEEPS:
        ds, figs, spec = run_robustness(
            sweep_name, out / "robustness" / sweep_name,
            lambda d, f, n, sweep_name=sweep_name: stage(f"sweep {sweep_name}", d, n),
        )  # fmt: skip
        md, tbl = robustness_tables(ds, next(iter(spec.vary.grid)), spec.runs, spec.output.metrics)
        text = ROBUSTNESS_TEXT[sweep_name]
        rob_md.append(f"### {sweep_name}\n\n{text}\n\n{md}")
        rob_html.append(f"<h3>{sweep_name}</h3><p>{html.escape(text)}</p>{tbl}")
        rob_figures += figs
    nn_md, nn_html, nn_figures = nn_section(out, lambda done, total: stage("the NN-FLC study", done, total))
    real_md, real_html, real_figures = real_section(
        out / "real", lambda done, total: stage("real rotors and sensors", done, total), results
    )
    summary = {}
    cable_md, cable_html = cable_section(results)
    coop_md, coop_html, coop_metrics, coop_figs = coop_section(
        lambda d, n: stage("cooperative transport", d, n), out / "coop"
    )
    coop_imgs = "".join(
        f"<figure>{_img(p)}<figcaption>{html.escape(p.parent.name)}</figcaption></figure>" for p in coop_figs
    )
    bench_md, bench_html = bench_section(out / "bench", lambda d, n: stage("the bench (quick subset)", d, n))
    auth_md, auth_html, auth_fig = authority_section(
        out / "wind-authority", lambda d, n: stage("wind authority", d, n)
    )
    figures = pool.wait(lambda done, total: stage("figures", done, total))
    parts = _sections(names, others, scenarios)
    sections, wind_sections, compare_sections, slack_sections = (
        [_section(scenarios[n], results[n], figures[n]) for n in part] for part in parts
    )
    _, disturbed, compared, _ = parts
    for name in [*names, *others]:
        summary[name] = {"status": results[name].status.name, **results[name].metrics()}
    units = {k: UNITS.get(k, "") for m in summary.values() for k in m if k != "status"}
    write_text(
        out / "metrics.json",
        json.dumps({"units": units, "scenarios": summary, "cooperative": coop_metrics}, indent=2),
    )
    write_text(
        out / "results.md",
        results_markdown(
            summary, names, others, "\n".join(rob_md), nn_md, real_md, cable_md, coop_md, bench_md, auth_md
        ),
    )

    def table(rows: list[str]) -> str:
        head = "".join(f"<th>{html.escape(h)}</th>" for _, h, _ in SUMMARY_COLUMNS)
        body = "".join(
            f'<tr><td><a href="#{html.escape(n)}">{html.escape(n)}</a></td>'
            + "".join(f"<td>{html.escape(_cell(summary[n], k, sc))}</td>" for k, _, sc in SUMMARY_COLUMNS)
            + "</tr>"
            for n in rows
        )
        return f"<table><tr><th>scenario</th>{head}</tr>{body}</table>"

    anim_html = ""
    if anims is not None:
        anims.wait(lambda done, total: stage("animations (GIF)", done, total))
        anim_html = anims.html()
    auth_block = (
        f"<h3>Wind authority</h3>{auth_html}<figure>{_img(auth_fig)}"
        "<figcaption>where authority ends</figcaption></figure>"
    )
    nn_caption = "learned output against the model error: the full network, each case on the square"
    departures = "".join(f"<li>{html.escape(d)}</li>" for d in DEPARTURES)
    doc = f"""<!doctype html><html><head><meta charset="utf-8"><title>slung — thesis reproduction</title>
<style>{_CSS}</style></head><body>
<h1>slung — reproduction of the thesis's chapter 5</h1>
<p>G. Ahmed, <i>Neural Network Adaptive Control of Unmanned Vehicle with Slung Load</i> (2013).
Figure groups: {", ".join(FIGURES)}. Angles in degrees, lengths in metres.</p>
<p>Swing metrics: the quasi-static angle is where a load that followed the reference without
oscillating would hang (a_ref + g e3 + drag); excess swing is the swing beyond it; the
after-stop residual is the largest swing from 3 s after each stop to the end of its hover,
averaged over the stops (definitions: docs/results.md).</p>
{table(names)}
{anim_html}
<h2>Departures from the thesis</h2><ul>{departures}</ul>
<h2>Beyond the thesis (metrics only)</h2>{table(others)}
{"".join(sections)}
<section id="antiswing-methods"><h2>Anti-swing during transport (beyond the thesis)</h2>
<p>Every anti-swing method on the same route: the delayed feedback (thesis and default gains)
and the ZV, ZVD and EI input shapers of the reference, tuned on the closed loop's identified
swing mode (they delay the route by their length: 1.25 s for ZV, 2.5 s for ZVD and EI).
Robustness to loads, cables and timings they were not tuned on: the Robustness section.
Method, sources and the full table: docs/antiswing.md.</p>{table(compared)}</section>
{"".join(compare_sections)}
<section id="disturbances"><h2>Disturbances (beyond the thesis)</h2>
<p>Steady wind, 1 - cos gusts and Dryden / von Kármán turbulence (MIL-F-8785C low altitude,
discretized exactly, so the intensity does not depend on the step), evaluated at the vehicle and,
through Taylor's frozen field, at the load; the vehicle's drag acts on its air-relative velocity
and the load's quadratic drag on its own. The FLC's optional outer-loop integral action holds
position in a steady wind. Model, sources, equations and tests: docs/wind.md.</p>
<p>In moderate turbulence on a 5 m/s mean wind the thesis's outer loop is blown off the route;
the FLC's wind gains (a stiffer outer loop with integral action and room to tilt) hold it; the
anti-swing does not cut the swing there (the swing is mostly the load trailing in the wind) and
costs tracking; the thesis's NN-FLC loses its attitude in the gust.</p>
{table(disturbed)}
{auth_block}</section>
{"".join(wind_sections)}
<section id="robustness"><h2>Robustness (beyond the thesis): the anti-swing methods</h2>
<p>{html.escape(ROBUSTNESS_INTRO)}</p>{"".join(rob_html)}
{"".join(f"<figure>{_img(p)}<figcaption>{html.escape(p.stem)}</figcaption></figure>" for p in rob_figures)}
</section>
<section id="slack"><h2>Slack cables: pick up, set down, drop, dive (beyond the thesis)</h2>{cable_html}
</section>
{"".join(slack_sections)}
<section id="coop"><h2>Cooperative transport (beyond the thesis)</h2>{coop_html}
{coop_imgs}
</section>
<section id="bench"><h2>The bench, quick subset (beyond the thesis)</h2>{bench_html}</section>
<section id="real"><h2>Real rotors and sensors (beyond the thesis)</h2>{real_html}
{"".join(f"<figure>{_img(p)}<figcaption>{html.escape(p.stem)}</figcaption></figure>" for p in real_figures)}
</section>
<section id="nn-learning"><h2>The NN-FLC: what the network learns (beyond the thesis)</h2>{nn_html}
{"".join(f"<figure>{_img(p)}<figcaption>{nn_caption}</figcaption></figure>" for p in nn_figures)}
</section>
</body></html>"""
    write_text(out / "report.html", doc)


def _compare_groups(sc: Scenario) -> list[str]:
    """The comparison figures a scenario names (all of them if it names none)."""
    named = [g for g in sc.report.thesis_figures if g in COMPARE_FIGURES]
    return named or list(COMPARE_FIGURES)
