"""Cooperative transport flown (slung.coop): the n = 1 case against today's engine, hover as an
equilibrium, the bundled cases' targets, the cooperative controller against the decentralized
baseline, results' dimensions, and bad input."""

from __future__ import annotations

import math

import numpy as np
import pytest
from typer.testing import CliRunner

from slung.coop import CoopScenario, bundled_coop, load_coop, simulate_coop
from slung.coop.convert import from_single
from slung.interface.cli import app
from slung.scenarios.schema import ScenarioError, load
from slung.simulation import simulate


def _with(name: str, **changes) -> CoopScenario:
    data = load_coop(name).model_dump()
    for key, value in changes.items():
        node = data
        *path, last = key.split(".")
        for p in path:
            node = node[int(p)] if p.isdigit() else node[p]
        node[last] = value
    return CoopScenario.from_dict(data, source=name)


def test_a_single_vehicle_scenario_is_the_one_vehicle_case_to_the_same_numbers():
    """square-flc-load as one vehicle on one cable to a point payload, flown by the FLC
    (decentralized, the whole load its share): its vehicle and load equal today's engine's over
    the 120 s square to 1e-9 (the coupled model against maximal coordinates: 5e-12 measured)."""
    sc = load("square-flc-load")
    single = simulate(sc).dataset
    csc, kw = from_single(sc)
    coop = simulate_coop(csc, **kw).data
    assert coop.sizes["time"] == single.sizes["time"]
    assert np.allclose(coop.time, single.time, atol=1e-12)
    for a, b in (("x", "x"), ("y", "y"), ("z", "z"), ("phi", "phi"), ("theta", "theta")):
        assert np.abs(coop[a].values[:, 0] - single[b].values).max() < 1e-9, a
    for a, b in (("xP", "xL"), ("yP", "yL"), ("zP", "zL")):
        assert np.abs(coop[a].values - single[b].values).max() < 1e-9, a
    assert np.ptp(single.xL.values) > 3.0  # it did fly the square


@pytest.mark.parametrize("name", ["coop3-point-square", "coop4-plate-route", "sling2-beam"])
def test_the_start_is_a_hover_equilibrium(name):
    """Holding the start, the cooperative controller keeps every body still: the payload within
    1e-6 m of its start over 3 s (the vehicles start trimmed under their cables' static pull)."""
    sc = load_coop(name)
    sc = _with(name, duration=3.0, trajectory={"kind": "hold", "start": list(sc.payload.position)})
    r = simulate_coop(sc)
    assert r.ok
    assert r.metrics()["payload_max_error"] < 1e-6


def test_coop3_point_square_meets_its_targets_and_beats_the_baseline():
    """Three vehicles, 1.5 kg, the square: payload RMS <= 0.05 m, no slack, rotor discs at least 2
    rotor diameters apart; the decentralized baseline tracks worse (RMS at least 1.25x)."""
    sc = load_coop("coop3-point-square")
    m = simulate_coop(sc).metrics()
    assert m["status"] == "COMPLETED"
    assert m["payload_rms_error"] <= 0.05
    assert m["slack_time"] == 0.0
    assert m["clearance_min"] >= 2 * sc.vehicles[0].diameter
    base = simulate_coop(_with("coop3-point-square", **{"controller.kind": "decentralized"})).metrics()
    assert base["payload_rms_error"] >= 1.25 * m["payload_rms_error"]


def test_coop4_plate_route_holds_position_and_attitude():
    """Four vehicles, the 2 kg plate by its corners: position RMS <= 0.05 m, attitude RMS <= 2 deg;
    with its attitude loop off (the gain near zero) the plate tilts further."""
    m = simulate_coop(load_coop("coop4-plate-route")).metrics()
    assert m["status"] == "COMPLETED"
    assert m["payload_rms_error"] <= 0.05
    assert math.degrees(m["payload_attitude_rms"]) <= 2.0
    weak = simulate_coop(_with("coop4-plate-route", **{"controller.gains.attitude_omega": 0.05})).metrics()
    assert weak["payload_attitude_rms"] > 1.5 * m["payload_attitude_rms"]


def test_the_results_have_vehicle_cable_and_rotor_dimensions():
    r = simulate_coop(_with("sling2-beam", duration=2.0))
    ds = r.data
    assert ds.sizes["vehicle"] == 1 and ds.sizes["cable"] == 2 and ds.sizes["rotor"] == 4
    assert ds.tension.dims == ("time", "cable") and ds.thrust.dims == ("time", "vehicle", "rotor")
    # the sling's legs each carry half the beam's weight over the cosine of their half-angle
    beta = math.asin(0.5 / 1.0)
    assert np.allclose(ds.tension.values[0], 1.0 * 9.81 / (2 * math.cos(beta)), rtol=1e-6)


@pytest.mark.parametrize("kind", ["cooperative", "decentralized"])
def test_a_rotor_loss_lets_the_failed_vehicle_go_and_the_others_carry_on(kind):
    """coop4-rotor-failure: at the detection the failed vehicle's cable is let go (no tension from
    then on), it lands on three rotors, and the other three carry the payload to the route's end
    (COMPLETED: never dropped, struck or collided); with 2 N of reverse thrust on its rotor 4
    (not enough to right the tilt it held against its cable) the cooperative run is lost."""
    sc = _with("coop4-rotor-failure", **{"controller.kind": kind})
    r = simulate_coop(sc)
    m = r.metrics()
    assert m["status"] == "COMPLETED" and m["failed_vehicle_landed"]
    t = r.data.time.values
    after = t > 20.0 + sc.controller.gains.detection_delay + 0.05
    assert np.all(r.data.tension.values[after, 1] == 0.0)
    assert np.all(r.data.tension.values[~after & (t < 19.9), 1] > 1.0)
    assert np.all(r.data.zP.values > 1.0)
    if kind == "cooperative":
        weak = _with("coop4-rotor-failure", **{"vehicles.1.params.thrust_reverse_max": 2.0})
        assert simulate_coop(weak).status.name == "CRASHED"


@pytest.mark.parametrize(
    ("change", "words"),
    [
        ({"vehicles": []}, "vehicles: 0 given"),
        ({"vehicles": [{"azimuth": 1.0 * i} for i in range(7)]}, "vehicles: 7 given"),
        ({"vehicles.0.cables": [{"length": 2.0, "attach": [0.3, 0.0, 0.0]}]}, "attach"),
        ({"vehicles.0.position": [0.0, 0.0, 3.0]}, "not at its length at the start"),
        ({"vehicles.1.azimuth": 0.05}, "closer than their rotors allow"),
        (
            {
                "vehicles.0.rotor_failure": {"rotor": 1, "time": 5.0},
                "vehicles.1.rotor_failure": {"rotor": 2, "time": 6.0},
            },
            "one rotor failure per run",
        ),
    ],
)
def test_bad_input_is_one_line_naming_the_field(change, words):
    with pytest.raises(ScenarioError) as err:
        _with("coop3-point-square", **change)
    assert words in str(err.value) and "\n" not in str(err.value)


def test_a_plate_attachment_outside_the_plate_is_refused():
    with pytest.raises(ScenarioError, match="outside the payload"):
        _with("coop4-plate-route", **{"vehicles.0.cables": [{"length": 2.0, "attach": [0.7, 0.5, 0.0]}]})


def test_the_cli_flies_a_cooperative_scenario_and_refuses_bad_input(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text("duration = 5.0\n[[vehicles]]\nposition = [0.0, 0.0, 9.0]\n")
    res = CliRunner().invoke(app, ["run", str(bad), "--out", str(tmp_path / "o")])
    assert res.exit_code == 2
    assert "not at its length at the start" in res.output and len(res.output.strip().splitlines()) == 1
    res = CliRunner().invoke(
        app, ["run", "sling2-beam", "--out", str(tmp_path / "s"), "--no-figures", "--csv"]
    )
    assert res.exit_code == 0 and (tmp_path / "s" / "result.nc").exists()
    import pandas as pd

    table = pd.read_csv(tmp_path / "s" / "result.csv")
    assert {"time", "xP", "x_0", "tension_1", "thrust_0_4"} <= set(table.columns) and len(table) > 4000
    assert set(bundled_coop()) == {
        "coop3-point-square",
        "coop4-plate-route",
        "coop4-rotor-failure",
        "sling2-beam",
    }


def test_a_sweep_varies_per_vehicle_and_payload_fields(tmp_path):
    """A sweep over a cooperative base: a vehicle's mass (a list index in the key) and the
    payload's mass on a grid of both controllers; each run equals simulate_coop of its scenario."""
    from slung.sweep import load_sweep, load_sweep_spec, run_sweep, scenario_of

    f = tmp_path / "s.toml"
    f.write_text(
        'base = "coop3-point-square"\nruns = 2\nseed = 1\n[set]\nduration = 6.0\n'
        '[vary.random]\n"vehicles.2.params.m" = { uniform = [1.6, 2.4] }\n'
        '"payload.mass" = { uniform = [1.0, 2.0] }\n'
        '[vary.grid]\n"controller.kind" = ["cooperative", "decentralized"]\n'
    )
    spec = load_sweep_spec(f)
    run_sweep(spec, tmp_path / "out", threads=1)
    ds = load_sweep(tmp_path / "out")
    assert ds.sizes["run"] == 4 and bool(ds.ok.all())
    assert len(set(ds["vehicles.2.params.m"].values[:2])) == 2
    sc = scenario_of(spec, 3)
    assert (
        sc.vehicles[2].params.m == ds["vehicles.2.params.m"].values[3]
        and sc.controller.kind == "decentralized"
    )
    assert ds.payload_rms_error.values[3] == simulate_coop(sc).metrics()["payload_rms_error"]
    bad = tmp_path / "b.toml"
    bad.write_text('base = "coop3-point-square"\n[set]\n"vehicles.5.params.m" = 2.0\n')
    with pytest.raises(ScenarioError, match=r"vehicles has entries 0\.\.2"):
        load_sweep_spec(bad)


def test_animate_draws_a_cooperative_run(tmp_path):
    """`slung animate` of a cooperative result: a GIF with every vehicle, cable and the plate."""
    r = simulate_coop(_with("coop4-plate-route", duration=3.0))
    r.save(tmp_path / "result.nc")
    res = CliRunner().invoke(app, ["animate", str(tmp_path / "result.nc"), "--out", str(tmp_path / "f.gif")])
    assert res.exit_code == 0, res.output
    from PIL import Image

    im = Image.open(tmp_path / "f.gif")
    assert im.n_frames == 31
    frame = np.asarray(im.convert("RGB"))
    blue = (frame[..., 2] > 150) & (frame[..., 0] < 80) & (frame[..., 1] < 80)
    red = (frame[..., 0] > 150) & (frame[..., 1] < 80) & (frame[..., 2] < 80)
    assert blue.sum() > 40 and red.sum() > 10  # the vehicles' arms and the plate are drawn


def test_a_shaper_on_the_payloads_reference_cuts_the_swing():
    """ZVD on the payload's reference (tuned on the formation's pendulum): the payload's peak swing
    on coop3-point-square falls by at least 15 % under both controllers (measured: 40 % cooperative,
    23 % decentralized)."""
    for kind in ("cooperative", "decentralized"):
        base = simulate_coop(_with("coop3-point-square", **{"controller.kind": kind})).metrics()
        shaped = _with(
            "coop3-point-square", **{"controller.kind": kind}, antiswing={"enabled": True, "method": "zvd"}
        )
        m = simulate_coop(shaped).metrics()
        assert m["status"] == "COMPLETED"
        assert m["payload_swing_max"] <= 0.85 * base["payload_swing_max"], kind


@pytest.mark.parametrize("name", sorted(bundled_coop()))
def test_show_prints_a_cooperative_scenario_that_reads_back_the_same(name, tmp_path):
    res = CliRunner().invoke(app, ["show", name, "--out", str(tmp_path / "s.toml")])
    assert res.exit_code == 0, res.output
    assert load_coop(tmp_path / "s.toml").model_dump(exclude={"name"}) == load_coop(name).model_dump(
        exclude={"name"}
    )
