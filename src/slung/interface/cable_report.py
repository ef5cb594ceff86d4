"""The "Slack cables" section of ``slung reproduce``: the bundled pick-up, set-down, drop and dive
flown on the hybrid cable, their cable metrics, and the legacy rod on the same tasks."""

from __future__ import annotations

import html
from collections.abc import Mapping

from slung.scenarios.schema import Scenario, ScenarioError, load

__all__ = ["CABLE_SCENARIOS", "cable_section"]

CABLE_SCENARIOS = (
    "pickup-deliver-flc", "pickup-deliver-flc-swingfree", "pickup-deliver-nnflc", "drop-snap", "fast-descent",
)  # fmt: skip
"""The bundled scenarios whose cable goes slack."""
INTRO = (
    "The cable pulls and never pushes (docs/physics.md, the hybrid cable): taut, the coupled model; "
    "slack, two free bodies; a snap taut is an impulse along the cable (inelastic here, e = 0), "
    "located inside the step; the load rests on the ground under its normal force and Coulomb "
    "friction. Slack time [s]: time on a slack cable; snaps: slack-to-taut impulses, the largest "
    "[N s]; peak tension over m_L g; lift-off: the first time the load left the ground [s] and "
    "the peak tension within 2 s after it over m_L g; set-down: the load's sink rate at its last "
    "touchdown [m/s] and its distance from the spot at the end [m]; least tension [N] (the rod's "
    "negative where it pushed, with the steps it pushed)."
)
COLUMNS = (
    ("status", "status"), ("slack_time", "slack [s]"), ("snaps", "snaps"),
    ("snap_impulse_max", "largest snap [N s]"), ("tension_max", "peak T / m_L g"),
    ("lift_off_time", "lift-off [s]"), ("lift_off_tension_max", "lift-off peak T / m_L g"),
    ("set_down_vz", "set-down sink [m/s]"), ("set_down_error", "set-down error [m]"),
    ("tension_min", "least T [N]"), ("rod_push_steps", "rod pushes [steps]"),
    ("rms_error", "tracking RMS [m]"),
)  # fmt: skip


def _cell(key: str, value: object, weight: float) -> str:
    if value is None:
        return "—"
    if not isinstance(value, float):
        return str(value)
    if key in ("tension_max", "lift_off_tension_max"):
        return f"{value / weight:.3f}"
    if key in ("snaps", "rod_push_steps"):
        return f"{value:.0f}"
    return f"{value:.3f}"


def _rod(name: str) -> tuple[str, dict]:
    """The scenario flown on the legacy rod cable: its metrics, or the one line refusing it."""
    from slung.simulation import simulate

    data = load(name).model_dump()
    data["cable"] = {"model": "rod"}
    try:
        r = simulate(Scenario.from_dict(data))
    except ScenarioError as exc:
        return str(exc).split(": ", 1)[-1], {}
    return "", {"status": r.status.name, **r.metrics()}


def cable_section(results: Mapping) -> tuple[str, str]:
    """(markdown, html) of the section, from the runs ``slung reproduce`` has flown (by name)."""
    rows = []
    flown = [n for n in CABLE_SCENARIOS if n in results]
    if not flown:
        return "", ""
    for name in flown:
        r = results[name]
        sc = load(name)
        rows.append((name, sc.params.m_L * sc.params.g, {"status": r.status.name, **r.metrics()}))
    notes = []
    for name in ("fast-descent", "pickup-deliver-flc"):
        if name not in results:
            continue
        sc = load(name)
        why, metrics = _rod(name)
        if metrics:
            rows.append((f"{name}, rod cable", sc.params.m_L * sc.params.g, metrics))
        else:
            notes.append(f"{name} on the rod cable is refused: {why}")
    head = ["scenario"] + [h for _, h in COLUMNS]
    body = [[n] + [_cell(k, m.get(k), w) for k, _ in COLUMNS] for n, w, m in rows]
    md = INTRO + "\n\n| " + " | ".join(head) + " |\n" + "|---" * len(head) + "|\n"
    md += "".join("| " + " | ".join(r) + " |\n" for r in body)
    md += "".join(f"\n{n}.\n" for n in notes)
    cells = "".join("<tr>" + "".join(f"<td>{html.escape(c)}</td>" for c in r) + "</tr>" for r in body)
    tbl = "<table><tr>" + "".join(f"<th>{html.escape(h)}</th>" for h in head) + f"</tr>{cells}</table>"
    page = f"<p>{html.escape(INTRO)}</p>{tbl}" + "".join(f"<p>{html.escape(n)}.</p>" for n in notes)
    return md, page
