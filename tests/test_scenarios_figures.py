"""Every bundled scenario runs headless and every figure function writes a file."""

from __future__ import annotations

import json

import pytest

import slung
from golden import GOLDEN, figures, gains_of, mismatches, perturbed, snapshot
from slung.interface.plots import (
    ANALYSIS_FIGURES,
    COMPARE_FIGURES,
    FIGURES,
    save_analysis,
    save_comparisons,
    save_figures,
)
from slung.scenarios.schema import Scenario, bundled, describe_bundled, load, read_bundled

GOLDEN_DATA = json.loads(GOLDEN.read_text())


@pytest.mark.parametrize("name", bundled())
def test_bundled_scenario_runs(name):
    sc = load(name)
    assert sc.description
    r = slung.simulate(sc)
    if sc.report.expect_failure:
        assert not r.status.ok, name
    else:
        assert r.status.ok, (name, r.message)
        if sc.params.load_attached and sc.cable.model != "rod":  # the cable never pushes
            assert r.metrics()["tension_min"] >= 0.0, name
        if r.status is slung.SimStatus.COMPLETED:  # to its end (a stretched plan's is later)
            flown = json.loads(r.dataset.attrs["scenario"])["duration"]
            assert r.time[-1] == pytest.approx(flown) and flown >= sc.duration
        else:  # a route that lands (or sets its load down) ends there
            set_down = getattr(sc.trajectory, "set_down", None)
            assert getattr(sc.trajectory, "land_duration", 0.0) > 0.0 or set_down.then == "land"
    for group in sc.report.thesis_figures:
        assert group in FIGURES or group in COMPARE_FIGURES or group in ANALYSIS_FIGURES
    for other in sc.report.compare:
        assert other in bundled()
    # a refactor keeps every bundled result: to 1e-9, or within the run's own measured
    # sensitivity where it is chaotic (tests/golden.py)
    assert mismatches(snapshot(r), GOLDEN_DATA[name]) == []


@pytest.mark.parametrize("name", bundled())
def test_golden_catches_a_1e_6_change_of_a_gain(name):
    """The per-run margins still catch a real change: one of the controller's gains
    (tests/golden.py gains_of: position, altitude, yaw, command filter) × (1 + 1e-6) fails the
    golden comparison on every bundled run but the hover equilibrium, where no gain acts."""
    data = read_bundled(name)
    base = figures(snapshot(slung.simulate(Scenario.from_dict(data))))
    largest = 0.0
    for gain in gains_of(load(name)):
        changed = snapshot(slung.simulate(Scenario.from_dict(perturbed(data, gain, 1e-6))))
        if mismatches(changed, GOLDEN_DATA[name]):
            return
        moved = figures(changed)
        largest = max(largest, *(abs(v - base[k]) / max(1.0, abs(base[k])) for k, v in moved.items()))
    assert name == "hover" and largest < 1e-15, (name, largest)  # at rest on its hold point throughout
    assert [base[f"final_state.{n}"] for n in "xyz"] == pytest.approx([0.0, 0.0, 5.0], abs=1e-12)


def test_every_figure_function_writes_a_file(tmp_path):
    r = slung.simulate("square-flc-load")
    nn = slung.simulate("eight-nnflc")
    paths = save_figures(r, tmp_path / "load") + save_figures(nn, tmp_path / "nn")
    paths += save_figures(slung.simulate("fault-midflight"), tmp_path / "fault")
    paths += save_figures(slung.simulate("hover-wind-load"), tmp_path / "wind", ["wind"])
    paths += save_comparisons({"FLC": r, "NN-FLC": nn}, tmp_path / "cmp")
    paths += save_analysis(load("square-flc-antiswing"), tmp_path / "an", ANALYSIS_FIGURES)
    assert {p.stem for p in paths} == set(FIGURES) | set(COMPARE_FIGURES) | set(ANALYSIS_FIGURES)
    assert len(paths) == len({p.parent.name + p.stem for p in paths})
    for p in paths:
        assert p.stat().st_size > 10_000
        assert p.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert not list(tmp_path.glob("**/*.part"))


def test_no_load_figures_without_a_load(tmp_path):
    r = slung.simulate("takeoff")
    stems = {p.stem for p in save_figures(r, tmp_path)}
    assert "load_angles" not in stems and "tracking_3d" in stems


def test_scenario_listing_has_one_line_each():
    listing = dict(describe_bundled())
    assert {"square-flc", "eight-flc", "square-flc-load", "eight-flc-load"} <= set(listing)
    assert all(desc and "\n" not in desc for desc in listing.values())
