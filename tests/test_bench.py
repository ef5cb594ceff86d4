"""slung bench: the families draw what they say, the split is enforced, a broken entrant scores
lower than the FLC, a task's numbers are simulate's, bad input is one line."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
import xarray as xr
from typer.testing import CliRunner

import slung
import slung.bench as bench
from slung.bench.families import A_MAX, FAMILIES, task_rng
from slung.interface.cli import app
from slung.scenarios.schema import Scenario
from slung.simulation.metrics import swing_angle
from slung.simulation.run import build_reference

runner = CliRunner()
SEEDS = range(30)


def _draw(family: str, seed: int) -> dict:
    return FAMILIES[family].draw(task_rng(family, seed))


@pytest.mark.parametrize("family", [f for f, fam in FAMILIES.items() if not fam.env and not fam.coop])
def test_every_scenario_family_draws_valid_tasks_the_same_way_every_time(family):
    datas = [_draw(family, s) for s in SEEDS]
    assert _draw(family, 7) == datas[7]  # a task is fixed by (family, seed)
    assert len({repr(d) for d in datas}) == len(datas)  # and seeds differ
    for d in datas:
        sc = Scenario.from_dict(d)
        t = np.arange(0.0, sc.duration, 0.01)
        acc = np.linalg.norm(build_reference(sc).sample(t)[:, 8:11], axis=1)
        assert acc.max() <= A_MAX * 1.001, (family, acc.max())  # no move beyond the vehicle


def test_the_transport_family_spans_its_routes_loads_and_cables():
    legs, lengths, periods, masses, cables = [], [], [], [], []
    for s in range(100):
        d = _draw("transport", s)
        traj, p = d["trajectory"], d["params"]
        pts = [traj["start"], *traj["waypoints"]]
        legs.append(len(traj["waypoints"]))
        for a, b, dur in zip(pts, pts[1:], traj["leg_durations"], strict=False):
            lengths.append(math.dist(a[:2], b[:2]))
            periods.append(dur / (2 * math.pi * math.sqrt(p["L"] / 9.81)))
        masses.append(p["m_L"])
        cables.append(p["L"])
        assert all(w >= 5.0 for w in traj["dwells"])  # every stop is a hover window
        assert traj["start"][2] - 0.1 - p["L"] > 1.4  # the load clears the ground
    assert set(legs) == {1, 2, 3}
    assert 3.0 <= min(lengths) < 4.0 and 19.0 < max(lengths) <= 20.0
    assert min(periods) >= 0.999 and min(periods) < 1.5  # 1 swing period and up
    assert 0.2 <= min(masses) < 0.3 and 1.4 < max(masses) <= 1.5
    assert 0.5 <= min(cables) < 0.7 and 3.8 < max(cables) <= 4.0


def test_the_disturbance_and_uncertainty_families_draw_their_ranges():
    for s in range(30):
        w = _draw("wind", s)["wind"]
        assert 1.0 <= np.hypot(*w["steady"][:2]) <= 6.0
        t = _draw("turbulence", s)["wind"]
        assert t["turbulence"]["severity"] == "moderate"
        u = _draw("uncertainty", s)
        nom, p = u["controller"]["nominal"], u["params"]
        assert 0.75 <= p["m"] / nom["m"] <= 1.25 and 0.6 <= p["m_L"] / nom["m_L"] <= 1.4
        f = _draw("rotor-failure", s)
        assert f["events"]["rotor_failure"]["rotor"] in (2, 4)
        assert f["events"]["rotor_failure"]["time"] <= 1.0 + f["trajectory"]["leg_durations"][0]
    assert _draw("unmodelled-load", 3)["controller"]["nominal"] == {"load_attached": False}


def test_the_cooperative_family_draws_formations_only_the_cooperative_entrants_fly(tmp_path):
    from slung.bench.entrants import ENTRANTS
    from slung.bench.families import COOP_A_MAX
    from slung.coop import simulate_coop
    from slung.coop.schema import CoopScenario

    counts, per_vehicle, spreads, cables = set(), [], [], []
    for s in SEEDS:
        d = _draw("cooperative", s)
        sc = CoopScenario.from_dict(d)
        n = len(sc.vehicles)
        counts.add(n)
        per_vehicle.append(sc.payload.mass / n)
        spreads += [math.degrees(v.spread) for v in sc.vehicles]
        cables += [c.length for v in sc.vehicles for c in v.cables]
        t = np.arange(0.0, sc.duration, 0.01)
        acc = np.linalg.norm(sc.reference().sample(t)[:, 8:11], axis=1)
        assert acc.max() <= COOP_A_MAX * 1.001
    assert counts == {2, 3, 4}
    assert 0.4 <= min(per_vehicle) and max(per_vehicle) <= 0.8
    assert 20.0 <= min(spreads) and max(spreads) <= 40.0 and 1.0 <= min(cables) and max(cables) <= 3.0
    # only the cooperative entrants enter it; every other built-in leaves it alone
    assert [e for e, ent in ENTRANTS.items() if ent.enters("cooperative", False)] == [
        "coop",
        "coop-decentralized",
    ]
    ds = bench.run(["coop", "flc"], ["cooperative", "climb"], seeds=2, out=tmp_path)
    assert set(zip(ds.entrant.values, ds.family.values, strict=True)) == {
        ("coop", "cooperative"),
        ("flc", "climb"),
    }
    # a task's numbers are simulate_coop's: the payload's RMS error and its largest swing
    r = simulate_coop(CoopScenario.from_dict(_draw("cooperative", 1)))
    row = ds.isel(task=int(np.flatnonzero((ds.entrant.values == "coop") & (ds.seed.values == 1))[0]))
    assert str(row["status"].values) == r.status.name
    assert float(row["rms_error"]) == pytest.approx(r.metrics()["payload_rms_error"], rel=1e-12)
    assert float(row["swing_peak"]) == pytest.approx(r.metrics()["payload_swing_max"], rel=1e-12)
    assert np.isnan(float(row["excess_swing_rms"]))
    assert "#### cooperative" in (tmp_path / "leaderboard.md").read_text()


def test_the_split_is_enforced():
    assert bench.seed_range(20, None, False) == range(20)
    assert bench.seed_range(20, None, True) == range(1000, 1020)
    for seeds, first, report in (
        (10, 50, True),
        (5, 999, True),
        (101, None, False),
        (10, 95, False),
        (0, None, False),
    ):
        with pytest.raises(bench.BenchError):
            bench.seed_range(seeds, first, report)
    res = runner.invoke(app, ["bench", "flc", "--report", "--first", "10", "--out", "x"])
    assert res.exit_code == 2 and "tuning seeds" in res.output and "Traceback" not in res.output


def test_a_broken_entrant_scores_lower_than_the_flc_and_a_task_is_simulates_run(tmp_path):
    def broken(data):  # the FLC with almost no damping in its outer loop
        data["controller"] = {"kind": "flc", "gains": {"Kd_o": 0.3}}
        return data

    ds = bench.run(["flc", bench.Entrant("broken", "underdamped FLC", broken)], ["transport"], seeds=4,
                   out=tmp_path)  # fmt: skip
    sc = bench.scores(ds)
    flc, bad = (sc.sel(entrant=e, family="transport") for e in ("flc", "broken"))
    assert float(flc["success"]) >= 0.75
    # ranked below it: less success, or as much and a median RMS error at least 1.5 times the FLC's
    assert float(bad["success"]) < float(flc["success"]) or (
        float(bad["success"]) == float(flc["success"])
        and float(bad["rms_error_median"]) > 1.5 * float(flc["rms_error_median"])
    )
    board = (tmp_path / "leaderboard.md").read_text().split("#### transport")[1]
    assert board.index("| flc |") < board.index("| broken |")
    # a task's numbers are exactly slung.simulate's of the entrant's scenario
    r = slung.simulate(Scenario.from_dict(_draw("transport", 2)))
    row = ds.isel(task=int(np.flatnonzero((ds.entrant.values == "flc") & (ds.seed.values == 2))[0]))
    for m in ("rms_error", "excess_swing_rms", "swing_peak", "after_stop_residual"):
        assert float(row[m]) == pytest.approx(r.metrics()[m], rel=1e-12, abs=1e-15)
    # the arrival: from then on near the goal and swinging less than 2 degrees, not just before
    t_arr = float(row["arrival_time"])
    late = r.time >= t_arr
    goal = np.array([r[k][-1] for k in ("x_ref", "y_ref", "z_ref")])
    d = np.linalg.norm(np.stack([r["x"], r["y"], r["z"]], 1) - goal, axis=1)
    near = (d < 0.2) & (swing_angle(r["phiL"], r["thetaL"]) < math.radians(2))
    assert near[late].all() and not near[np.flatnonzero(late)[0] - 1]
    # the files load back
    assert bench.load_bench(tmp_path).identical(ds)
    assert "| broken |" in (tmp_path / "leaderboard.md").read_text()
    assert (tmp_path / "index.html").read_text().count("<img") == 2


def test_a_failure_never_improves_a_score():
    ds = xr.Dataset(
        {"status": ("task", ["COMPLETED"] * 3 + ["CRASHED"]), "ok": ("task", [True, True, True, False]),
         "message": ("task", [""] * 4),
         **{m: ("task", [1.0, 2.0, 3.0, 0.0]) for m in bench.SCORED}},  # the crash had a small error
        coords={"entrant": ("task", ["a"] * 4), "family": ("task", ["f"] * 4),
                "seed": ("task", [0, 1, 2, 3])},
    )  # fmt: skip
    s = bench.scores(ds).sel(entrant="a", family="f")
    assert float(s["success"]) == 0.75
    assert float(s["rms_error_median"]) == 2.5 and math.isinf(float(s["rms_error_p90"]))
    assert math.isinf(float(s["rms_error_worst"]))


def test_a_users_policy_file_flies_the_env_families_and_a_bad_one_is_one_line(tmp_path):
    (tmp_path / "pol.py").write_text(
        "import numpy as np\n"
        "def zero(obs):\n    return np.zeros(4)\n"
        "def wrong(obs):\n    return np.zeros(3)\n"
        "def boom(obs):\n    raise RuntimeError('policy blew up')\n"
        "def far(obs):\n    return np.full(4, 1.0)\n"
        "class Raises:\n    def __init__(self, params):\n        pass\n"
        "    def init(self, params):\n        return np.zeros(0)\n"
        "    def step(self, state, t, x, ref):\n        raise RuntimeError('step exploded')\n"
    )
    res = runner.invoke(app, ["bench", f"{tmp_path}/pol.py:Raises", "--tasks", "climb", "--seeds", "1",
                              "--out", str(tmp_path / "r")])  # fmt: skip
    assert (
        res.exit_code == 0 and "1 tasks raised (status ERROR)" in res.output and "step exploded" in res.output
    )
    assert "| 0 |" in (tmp_path / "r" / "leaderboard.md").read_text().split("#### climb")[1].split("\n")[4]
    far = bench.run([f"{tmp_path}/pol.py:far"], ["hover-damp"], seeds=2)
    assert set(far["status"].values) <= {
        "MISSED_GOAL",
        "CRASHED",
        "ATTITUDE_LIMIT",
        "CABLE_LIMIT",
        "OUT_OF_ARENA",
    }
    assert not far["ok"].any()  # a policy that flies away from the goal is never a success
    ds = bench.run([f"{tmp_path}/pol.py:zero", "flc-env"], ["hover-damp"], seeds=2)
    a, b = (ds.where(ds.entrant == e, drop=True) for e in ("zero", "flc-env"))
    assert np.array_equal(a["rms_error"].values, b["rms_error"].values)  # zero residual = the FLC
    assert a["ok"].all()
    for args, text in (
        ([f"{tmp_path}/pol.py:wrong", "--tasks", "hover-damp"], "shape (3,)"),
        (
            [f"{tmp_path}/pol.py:boom", "--tasks", "hover-damp"],
            "the policy raised RuntimeError: policy blew up",
        ),
        (["flx"], "did you mean 'flc'"),
        (["flc", "--tasks", "windy"], "unknown task family"),
        ([f"{tmp_path}/pol.py:nothing"], "has no 'nothing'"),
        (["flc", "flc"], "given twice"),
        (["flc-env", "--tasks", "transport"], "no entrant enters"),
        (["coop", "flc", "--tasks", "transport"], "entrant coop enters none of these families (transport)"),
    ):
        res = runner.invoke(app, ["bench", *args, "--seeds", "1", "--out", str(tmp_path / "o")])
        assert res.exit_code == 2, (args, res.output)
        assert text in res.output and len(res.output.strip().splitlines()) == 1, res.output


def test_the_lqr_entrant_is_designed_in_python_control_and_holds_a_climb():
    pytest.importorskip("control")
    ds = bench.run(["lqr"], ["climb"], seeds=2)
    assert ds["ok"].all(), ds["message"].values
    assert float(ds["rms_error"].max()) < 0.5


def test_entrants_needing_a_missing_extra_are_left_out_or_refused_and_the_quick_subset_needs_none(
    monkeypatch,
):
    import importlib.util

    real = importlib.util.find_spec
    monkeypatch.setattr(
        importlib.util, "find_spec", lambda name, *a: None if name == "control" else real(name, *a)
    )
    assert bench.ENTRANTS["lqr"].missing() == "pip install 'slung[control]'"
    ds = bench.run(None, ["climb"], seeds=1)
    assert "lqr" not in set(ds["entrant"].values) and "flc" in set(ds["entrant"].values)
    with pytest.raises(
        bench.BenchError, match=r"lqr needs an optional extra: pip install 'slung\[control\]'"
    ):
        bench.run(["lqr"], ["climb"], seeds=1)
    assert all(bench.ENTRANTS[e].needs is None for e in bench.QUICK["entrants"])


def test_the_learning_baseline_trains_and_is_scored_as_a_policy(tmp_path, monkeypatch):
    pytest.importorskip("stable_baselines3")
    import importlib.util
    import sys

    script = Path(__file__).parents[1] / "examples" / "train_residual_ppo.py"
    spec = importlib.util.spec_from_file_location("train_residual_ppo", script)
    mod = importlib.util.module_from_spec(spec)
    sys.modules["train_residual_ppo"] = mod
    spec.loader.exec_module(mod)
    mod.train(0.05, str(tmp_path / "ppo.zip"))
    act = mod.policy_of(str(tmp_path / "ppo.zip"))
    a = np.asarray(act(np.zeros(20, dtype=np.float32)))
    assert a.shape == (4,) and np.all(np.abs(a) <= 1.0 + 1e-6)
    board = mod.score(str(tmp_path / "ppo.zip"), seeds=1)
    assert "| ppo-residual |" in board and "| flc-env |" in board


def test_the_relative_score_compares_task_by_task_over_the_tasks_the_baseline_completes():
    # flc completes seeds 0-2 (excess 1, 2, 4) and fails 3; "s" halves 0 and 1, fails 2, and
    # completes 3 (left out: no baseline there); "t" equals flc on every task
    ex = {"flc": [1.0, 2.0, 4.0, 9.0], "s": [0.5, 1.0, 0.1, 0.1], "t": [1.0, 2.0, 4.0, 9.0]}
    ok = {"flc": [True, True, True, False], "s": [True, True, False, True], "t": [True] * 4}
    ent = [e for e in ex for _ in range(4)]
    ds = xr.Dataset(
        {"ok": ("task", np.concatenate(list(ok.values()))),
         "excess_swing_rms": ("task", np.concatenate(list(ex.values())))},
        coords={"entrant": ("task", ent), "family": ("task", ["f"] * 12), "seed": ("task", [0, 1, 2, 3] * 3)},
    )  # fmt: skip
    rel = bench.relative(ds)
    assert list(rel["entrant"].values) == ["s", "t"]
    s, t = rel.sel(entrant="s", family="f"), rel.sel(entrant="t", family="f")
    assert float(s["n"]) == 3 and float(s["median"]) == 0.5 and math.isinf(float(s["p90"]))
    assert float(t["median"]) == 1.0 and float(t["worst"]) == 1.0
    full = ds.assign(status=("task", ["COMPLETED"] * 12), message=("task", [""] * 12))
    full = full.assign({m: ("task", np.ones(12)) for m in bench.SCORED if m != "excess_swing_rms"})
    board = bench.leaderboard(bench.scores(full), rel)
    assert "| s | 0.50 / fail |" in board and "| t | 1.00 / 1.00 |" in board


def test_the_air_forced_angle_is_the_closed_form_in_a_steady_wind_and_the_flown_quasi_static_peak():
    from slung.bench.feasibility import air_angle_peak

    m_L, S_L, w = 0.5, 0.1, 4.0
    hold = {
        "duration": 20.0, "params": {"m_L": m_L, "L": 1.0, "S_L": S_L, "load_drag": True},
        "trajectory": {"kind": "hold", "start": [0.0, 0.0, 5.0]}, "initial": {"position": [0.0, 0.0, 5.0]},
        "wind": {"steady": [0.0, w, 0.0], "ramp": 5.0},
    }  # fmt: skip
    p = Scenario.from_dict(hold, source="t").params
    exact = math.atan(0.5 * p.rho * S_L * w * w / (m_L * p.g))  # drag against weight
    assert air_angle_peak(hold) == pytest.approx(exact, rel=1e-9)
    hold["params"]["load_drag"] = False
    assert air_angle_peak(hold) == 0.0
    # in steady air it is the flown run's quasi-static peak (the swing metrics' own definition),
    # whatever the controller did; the bench records it per task
    ds = bench.run(["flc"], tasks=["wind"], seeds=1)
    data = _draw("wind", 0)
    flown = slung.simulate(Scenario.from_dict(data, source="t")).metrics()["swing_qs_peak"]
    assert air_angle_peak(data) == pytest.approx(flown, rel=1e-9)
    assert float(ds["air_angle_peak"].values[0]) == air_angle_peak(data) > math.radians(1.0)
