"""The "Cooperative transport" section of ``slung reproduce``: every bundled cooperative scenario
flown by the cooperative controller and by the decentralized baseline, and the same on payloads,
routes and cables neither was tuned on (the cooperative gains were chosen on coop3-point-square
alone)."""

from __future__ import annotations

import html
import os
from collections.abc import Callable
from pathlib import Path

from slung._threads import thread_map
from slung.coop import CoopScenario, bundled_coop, load_coop, simulate_coop
from slung.interface.coop_plots import save_coop_figures

__all__ = ["UNSEEN", "coop_cases", "coop_section"]

INTRO = (
    "Several vehicles on their own cables to one payload, or one vehicle with a sling (docs/cooperative.md). "
    "Each case flown by the cooperative controller (payload loop, tension distribution with internal "
    "forces, each vehicle tracking its cable's direction) and by the decentralized baseline (each vehicle "
    "the thesis FLC with its share of the payload, its integral started at the formation's static pull). "
    "The cooperative gains were chosen on coop3-point-square; the cases marked unseen were tuned on by "
    "neither. The ZVD shaper is tuned on the payload's pendulum below the formation (2 pi sqrt(l / g), l "
    "the cables' mean drop) and delays the reference by a period, which the tracking error (against the "
    "nominal reference) counts. Tracking RMS, max [m]: |r_P - r_ref| over the run; attitude RMS [deg]: "
    "the plate's rotation "
    "from level at the reference yaw; swing [deg]: the largest angle from the vertical of the line from "
    "the vehicles' mean hook to the payload; tension spread: the largest (T_max - T_min) over the "
    "attached cables' share m_P g / m; slack [s]: time with an attached cable slack; clearance [m]: the "
    "least distance between two vehicles' rotor discs."
)
COLUMNS = (
    ("status", "status"), ("payload_rms_error", "RMS [m]"), ("payload_max_error", "max [m]"),
    ("payload_attitude_rms", "attitude RMS [deg]"), ("payload_swing_max", "swing [deg]"),
    ("tension_spread_max", "tension spread"), ("tension_min", "least T [N]"), ("slack_time", "slack [s]"),
    ("clearance_min", "clearance [m]"), ("saturation_time", "saturated [s]"),
)  # fmt: skip
DEGREES = ("payload_attitude_rms", "payload_swing_max")


def _variant(name: str, change: Callable[[dict], None]) -> CoopScenario:
    data = load_coop(name).model_dump()
    change(data)
    return CoopScenario.from_dict(data, source=name)


def _heavier(d: dict) -> None:
    d["payload"]["mass"] = 2.5
    d["trajectory"] = {
        "kind": "route", "start": [0.0, 0.0, 2.0],
        "waypoints": [[0.0, 0.0, 5.0], [6.0, -3.0, 5.0], [6.0, 4.0, 3.5]],
        "leg_durations": [6.0, 9.0, 10.0], "dwells": [5.0, 6.0, 12.0], "t_start": 1.0,
    }  # fmt: skip
    d["duration"] = 60.0


def _longer(d: dict) -> None:
    for v in d["vehicles"]:
        v["cables"] = [{**c, "length": 3.0} for c in v["cables"]]
    d["payload"]["mass"] = 3.0
    d["trajectory"] = load_coop("coop3-point-square").model_dump()["trajectory"]
    d["trajectory"]["leg_duration"] = 7.0
    d["duration"] = 90.0


def _six(d: dict) -> None:
    import math

    d["vehicles"] = [{"azimuth": 2 * math.pi * i / 6, "spread": 0.6} for i in range(6)]
    d["payload"]["mass"] = 4.0
    d["trajectory"]["side"] = 6.0


UNSEEN = {
    "coop3, 2.5 kg on an unseen route": ("coop3-point-square", _heavier),
    "coop4 plate, 3 kg on 3 m cables, the square": ("coop4-plate-route", _longer),
    "six vehicles, 4 kg, a 6 m square": ("coop3-point-square", _six),
}
"""Payloads, routes and cables the cooperative gains were not chosen on."""


def _zvd(d: dict) -> None:
    d["antiswing"] = {"enabled": True, "method": "zvd"}


def coop_cases() -> dict[str, CoopScenario]:
    """Every case of the section: the bundled ones, one with a shaper, then the unseen ones."""
    cases = {name: load_coop(name) for name in bundled_coop()}
    cases["coop3-point-square, ZVD shaper on the payload's reference"] = _variant("coop3-point-square", _zvd)
    for label, (name, change) in UNSEEN.items():
        cases[f"{label} (unseen)"] = _variant(name, change)
    return cases


def _cell(key: str, value: object) -> str:
    if value is None:
        return "—"
    if isinstance(value, bool):
        return "yes" if value else "no"
    if not isinstance(value, float):
        return str(value)
    if key in DEGREES:
        import math

        return f"{math.degrees(value):.2f}"
    return f"{value:.3f}"


def coop_section(
    progress: Callable[[float, int], None] | None = None, out: Path | None = None
) -> tuple[str, str, dict, list[Path]]:
    """(markdown, html, metrics by case and controller, figures) of the section; with ``out``, each
    bundled case's tracks figure under out/NAME-CONTROLLER/."""
    cases = coop_cases()
    jobs = [(label, kind) for label in cases for kind in ("cooperative", "decentralized")]
    done = [0]

    def fly(job: tuple[str, str]):
        label, kind = job
        data = cases[label].model_dump()
        data["controller"]["kind"] = kind
        r = simulate_coop(CoopScenario.from_dict(data, source=label))  # the loop releases the GIL
        done[0] += 1
        if progress is not None:
            progress(done[0], len(jobs))
        return r

    results = thread_map(fly, jobs, min(2, os.cpu_count() or 1))
    rows, metrics = [], {}
    figures: list[Path] = []
    for (label, kind), r in zip(jobs, results, strict=True):
        if out is not None and label in bundled_coop():
            figures.append(save_coop_figures(r, out / f"{label}-{kind}", tensions=False)[0])
        m = r.metrics()
        metrics[f"{label} / {kind}"] = m
        rows.append([label, kind] + [_cell(k, m.get(k)) for k, _ in COLUMNS])
    head = ["case", "controller"] + [h for _, h in COLUMNS]
    md = INTRO + "\n\n| " + " | ".join(head) + " |\n" + "|---" * len(head) + "|\n"
    md += "".join("| " + " | ".join(r) + " |\n" for r in rows)
    cells = "".join("<tr>" + "".join(f"<td>{html.escape(c)}</td>" for c in r) + "</tr>" for r in rows)
    tbl = "<table><tr>" + "".join(f"<th>{html.escape(h)}</th>" for h in head) + f"</tr>{cells}</table>"
    return md, f"<p>{html.escape(INTRO)}</p>{tbl}", metrics, figures
