"""The command line: run, scenarios, clear errors."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

import slung
from slung.interface.cli import app

runner = CliRunner()


def test_run_hover_writes_result(tmp_path):
    res = runner.invoke(app, ["run", "hover", "--out", str(tmp_path)])
    assert res.exit_code == 0, res.output
    assert "completed" in res.output and "rms_error" in res.output
    r = slung.load_result(tmp_path / "result.nc")
    assert r.status is slung.SimStatus.COMPLETED
    assert r.time[-1] == 20.0
    metrics = json.loads((tmp_path / "metrics.json").read_text())
    assert metrics["status"] == "COMPLETED" and metrics["metrics"]["rms_error"] == r.metrics()["rms_error"]
    assert metrics["units"]["rms_error"] == "m" and metrics["units"]["swing_rms"] == "rad"
    assert set(metrics["units"]) == set(metrics["metrics"]) and all(metrics["units"].values())
    assert (tmp_path / "position.png").exists()


def test_plot_rewrites_figures(tmp_path):
    assert runner.invoke(app, ["run", "takeoff", "--out", str(tmp_path), "--no-figures"]).exit_code == 0
    assert not (tmp_path / "position.png").exists()
    res = runner.invoke(app, ["plot", str(tmp_path / "result.nc"), "--out", str(tmp_path / "f")])
    assert res.exit_code == 0, res.output
    assert (tmp_path / "f" / "position.png").exists()
    res = runner.invoke(app, ["plot", str(tmp_path / "missing.nc")])
    assert res.exit_code == 2 and "cannot read" in res.output


def test_reproduce_writes_report(tmp_path):
    from slung.interface.report import thesis_scenarios
    from slung.scenarios.schema import bundled, load

    res = runner.invoke(app, ["reproduce", "--out", str(tmp_path)])
    assert res.exit_code == 0, res.output
    html = (tmp_path / "report.html").read_text()
    assert "Departures from the thesis" in html and "data:image/png;base64" in html
    summary = json.loads((tmp_path / "metrics.json").read_text())
    assert summary["units"]["excess_swing_rms"] == "rad" and all(summary["units"].values())
    summary = summary["scenarios"]
    assert set(summary) == set(bundled())  # every bundled scenario, the thesis's with figures
    # every figure the scenarios claim for the thesis is in the report, captioned with its numbers
    numbers = set()
    for name in thesis_scenarios():
        for group, nums in load(name).report.thesis_figures.items():
            assert (tmp_path / name / f"{group}.png").stat().st_size > 10_000, (name, group)
            if nums:
                assert f"{group} — thesis Figs {', '.join(nums)}" in html, (name, group)
            numbers.update(nums)
    assert {f"5.{i}" for i in range(1, 96)} <= numbers  # all of chapter 5
    assert summary["square-flc-load"]["swing_qs_rms"] > 0.0 and "after-stop residual" in html
    assert "Disturbances" in html and (tmp_path / "hover-wind-load" / "wind.png").exists()
    # the animations are linked (not embedded) and decode to one frame per 0.1 s of their window
    from PIL import Image

    from slung.interface.report_animations import ANIMATIONS

    for name, ((t0, t1), _) in ANIMATIONS.items():
        assert f'href="animations/{name}.gif"' in html
        with Image.open(tmp_path / "animations" / f"{name}.gif") as gif:
            assert gif.n_frames == round((t1 - t0) * 10) + 1 and gif.size == (480, 270)
    # the committed results table is what the code produces: README and docs quote it
    committed = (Path(__file__).parents[1] / "docs" / "results.md").read_text()
    assert (tmp_path / "results.md").read_text() == committed, "docs/results.md is stale: copy it"


def test_scenarios_lists_bundled_with_descriptions():
    res = runner.invoke(app, ["scenarios"])
    assert res.exit_code == 0
    assert "hover" in res.output and "takeoff" in res.output and "Take off" in res.output


def test_show_writes_a_bundled_sweep_that_loads_back_as_itself(tmp_path):
    """`slung sweep my-sweep.toml` needs a file to start from: `slung show` writes a bundled
    sweep's own (commented) file, which loads back as the same sweep."""
    from slung.sweep import load_sweep_spec

    out = tmp_path / "my-sweep.toml"
    res = runner.invoke(app, ["show", "antiswing-robustness", "--out", str(out)])
    assert res.exit_code == 0, res.output
    mine, bundled = load_sweep_spec(out), load_sweep_spec("antiswing-robustness")
    assert mine.n_runs == bundled.n_runs == 120 and mine.grid_points == bundled.grid_points
    assert mine.overrides(77) == bundled.overrides(77) and "# " in out.read_text()
    assert not list(tmp_path.glob(".*.part"))


def test_listing_the_scenarios_imports_neither_xarray_nor_pandas():
    """The listing reads the bundled tables (the cooperative ones too) and nothing that builds a
    result: xarray and pandas (0.3 s of its start) stay unimported, in a fresh process."""
    import subprocess
    import sys

    code = """
import sys
from slung.interface.cli import app
app(["scenarios"], standalone_mode=False)
print(sorted(k for k in ("xarray", "pandas") if k in sys.modules))
"""
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300)
    assert out.returncode == 0, out.stderr
    assert "(cooperative)" in out.stdout and out.stdout.strip().splitlines()[-1] == "[]"


def _relaxed(change: str) -> str:
    from importlib import resources

    text = (
        resources.files("slung.scenarios").joinpath("bundled", "fault-square-unidirectional.toml").read_text()
    )
    return text.replace("[params]", f"[params]\n{change}", 1)


@pytest.mark.parametrize(
    ("text", "needle"),
    [
        ("duration = 5.0\n[params]\nm = -3.0\n", "params.m: must be > 0"),
        ("duration = 5.0\n[params]\nL = -2.0\n", "params.L: must be > 0"),
        ("duration = 5.0\nspeed = 3\n", "speed: unknown key"),
        ("duration = [5.0\n", "cannot read scenario"),
        ("duration = 5.0\n[controller]\nkind = 'pid'\n", "controller"),
        # inputs that once hung or ended in a traceback
        ("duration = 0.0004\n", "duration: must be at least one step"),
        ("duration = 5.0\n[params]\ng = 0.0\n[controller]\nkind = 'flc'\n", "needs gravity (g > 0)"),
        ("duration = 5.0\n[params]\ng = 0.0\n[antiswing]\nenabled = true\n", "antiswing: needs gravity"),
        ("duration = 5.0\n[controller]\nkind = 'nnflc'\n[controller.gains.nn]\nseed = -1\n", "seed"),
        (_relaxed("k_r = 0.0"), "needs rotational drag (params.k_r > 0)"),
        (_relaxed("I_r = 0.0"), "no stabilising LQR gain"),
        ("duration = 1e9\n[initial]\nposition = [0.0, 0.0, 5.0]\n", "shorten duration or raise log_period"),
        ("duration = 5.0\n[controller]\nkind = 'nnflc'\ngains = { Ki = 0.3 }\n", "no outer-loop integral"),
        ("duration = 5.0\n[wind]\nsteady = [1.0, 0.0]\n", "wind.steady"),
        ("duration = 5.0\n[wind.turbulence]\nseverity = 'extreme'\n", "wind.turbulence.severity"),
    ],
)
def test_bad_scenario_is_one_line_error_and_writes_nothing(tmp_path, text, needle):
    bad = tmp_path / "bad.toml"
    bad.write_text(text)
    out = tmp_path / "out"
    res = runner.invoke(app, ["run", str(bad), "--out", str(out)])
    assert res.exit_code == 2, res.output
    assert needle in res.output
    assert res.output.strip().count("\n") == 0 and "Traceback" not in res.output
    assert not out.exists()


def test_zero_gravity_runs_with_a_controller_of_ones_own():
    """g = 0 is a legitimate plant (docs/design.md): with an external controller it runs."""

    class Idle:
        def init(self, params):
            return np.zeros(0)

        def step(self, state, t, x, ref):
            return state, np.zeros(4)

    sc = slung.Scenario.from_dict(
        {"duration": 1.0, "params": {"g": 0.0, "load_attached": False},
         "initial": {"position": [0, 0, 5], "velocity": [1, 0, 0]}}
    )  # fmt: skip
    r = slung.simulate(sc, controller=Idle())
    assert r.status is slung.SimStatus.COMPLETED
    assert r["z"][-1] == 5.0  # nothing pulls it down
    tau = r.params.m / r.params.k_t  # linear drag only: x = v0 tau (1 - exp(-t / tau))
    assert r["x"][-1] == pytest.approx(tau * (1.0 - np.exp(-1.0 / tau)), rel=1e-9)


def test_dynamics_with_a_dict_for_params_is_a_clear_type_error():
    with pytest.raises(TypeError, match=r"params must be a slung\.Params"):
        slung.plant.dynamics(0.0, np.zeros(16), np.zeros(4), {})


def test_unknown_scenario_name_is_one_line_error(tmp_path):
    res = runner.invoke(app, ["run", "no-such-scenario", "--out", str(tmp_path / "o")])
    assert res.exit_code == 2 and "unknown scenario" in res.output
    assert not (tmp_path / "o").exists()


def test_help_does_not_import_the_numerics():
    code = "import sys, slung.interface.cli; print('numba' in sys.modules, 'xarray' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False False"


def test_csv_export_has_every_variable_with_units_and_the_same_numbers(tmp_path):
    res = runner.invoke(app, ["run", "hover", "--out", str(tmp_path / "h"), "--no-figures", "--csv"])
    assert res.exit_code == 0, res.output
    r = slung.load_result(tmp_path / "h" / "result.nc")
    lines = (tmp_path / "h" / "result.csv").read_text().splitlines()
    assert lines[0].startswith("# slung") and "status COMPLETED" in lines[0]
    head = lines[1].split(",")
    assert head[:3] == ["time [s]", "x [m]", "y [m]"] and "phiL [rad]" in head and "T1 [N]" in head
    assert len(head) == 1 + len(r.dataset.data_vars) and len(lines) == 2 + r.time.size
    data = np.loadtxt(tmp_path / "h" / "result.csv", delimiter=",", skiprows=2)
    np.testing.assert_allclose(data[:, head.index("phiL [rad]")], r["phiL"], rtol=1e-9, atol=1e-15)
    out = tmp_path / "again.csv"
    res = runner.invoke(app, ["export", str(tmp_path / "h" / "result.nc"), "--csv", str(out)])
    assert res.exit_code == 0 and out.read_text() == (tmp_path / "h" / "result.csv").read_text()
    bad = runner.invoke(app, ["export", str(tmp_path / "missing.nc"), "--csv", str(out)])
    assert bad.exit_code == 2 and "cannot read" in bad.output


def test_reproduce_interrupted_leaves_the_old_report_and_no_process(tmp_path):
    """Ctrl-C while the sweeps run and the GIFs render: one line, exit 130 within 2 s, the old
    report untouched, no half-built folder, no side process left behind."""
    import signal
    import time

    out = tmp_path / "report"
    out.mkdir()
    (out / "report.html").write_text("the old report")

    def children(pid: int) -> set[str]:  # this reproduce's own side processes (not other tests')
        pgrep = ["pgrep", "-P", str(pid)]
        return set(subprocess.run(pgrep, capture_output=True, text=True).stdout.split())

    def alive(pid: str) -> bool:
        try:
            state = Path(f"/proc/{pid}/status").read_text()
        except OSError:
            return False
        return "State:\tZ" not in state  # a zombie has exited

    exe = Path(sys.executable).with_name("slung")
    proc = subprocess.Popen([str(exe), "reproduce", "--out", str(out)], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)  # fmt: skip
    building = tmp_path / ".report.building"
    deadline = time.monotonic() + 120
    while not (building / "robustness").exists() and proc.poll() is None and time.monotonic() < deadline:
        time.sleep(0.05)
    kids = children(proc.pid)
    assert (building / "animations" / ".runs").exists() and kids  # the GIFs' process
    proc.send_signal(signal.SIGINT)
    t0 = time.monotonic()
    _, err = proc.communicate(timeout=30)
    assert time.monotonic() - t0 < 2.0
    assert proc.returncode == 130
    assert err.strip().splitlines() == [f"interrupted: {out} is as it was"]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["report"]
    assert [p.name for p in out.iterdir()] == ["report.html"]
    assert (out / "report.html").read_text() == "the old report"
    time.sleep(0.2)
    assert not [k for k in kids if alive(k)]


def test_a_mistyped_scenario_name_gets_a_suggestion_not_a_list():
    res = runner.invoke(app, ["run", "square-flc-lod"])
    assert res.exit_code == 2
    assert "did you mean 'square-flc-load'" in res.output and "eight-flc" not in res.output


def test_a_mistyped_sweep_base_names_the_file(tmp_path):
    f = tmp_path / "study.toml"
    f.write_text('base = "square-flc-lod"\nruns = 2\n[vary.random]\n"params.m_L" = {uniform = [0.5, 1.5]}\n')
    res = runner.invoke(app, ["sweep", str(f), "--out", str(tmp_path / "sw")])
    assert res.exit_code == 2
    assert f"{f}: base = 'square-flc-lod'" in res.output and "did you mean 'square-flc-load'" in res.output
    res = runner.invoke(app, ["sweep", "antiswing-robustnes"])
    assert res.exit_code == 2 and "did you mean 'antiswing-robustness'" in res.output


def test_the_scenario_listing_keeps_one_column_for_long_names():
    out = runner.invoke(app, ["scenarios"]).output
    lines = [ln for ln in out.splitlines() if not ln.startswith("bundled")]
    starts = {len(ln) - len(ln.split("  ", 1)[1].lstrip()) for ln in lines}
    assert len(starts) == 1  # every description starts in the same column
    assert "bundled" in runner.invoke(app, ["sweep", "--help"]).output


def test_the_default_output_folders_are_ignored_by_git():
    """The users' output folders at the root are ignored, and nothing of the package is (a
    ``sweeps/`` rule once hid the bundled sweeps from git)."""
    root = Path(__file__).parents[1]
    ignored = (root / ".gitignore").read_text().split()
    assert {"/runs/", "/sweeps/", "/report/"} <= set(ignored)
    git = subprocess.run(["git", "-C", str(root), "rev-parse", "--is-inside-work-tree"], capture_output=True)
    if git.returncode != 0:
        pytest.skip("not a git checkout")
    for path, want in (("runs/a", 0), ("sweeps/my/x", 0), ("report/report.html", 0),
                       ("src/slung/scenarios/sweeps/real-tolerance.toml", 1)):  # fmt: skip
        res = subprocess.run(["git", "-C", str(root), "check-ignore", "-q", path])
        assert res.returncode == want, (path, res.returncode)


def test_reproduce_refuses_to_replace_a_folder_that_is_not_a_report(tmp_path):
    (tmp_path / "notes.txt").write_text("mine")
    res = runner.invoke(app, ["reproduce", "--out", str(tmp_path)])
    assert res.exit_code == 2 and "is not a slung report" in res.output
    assert (tmp_path / "notes.txt").read_text() == "mine" and len(list(tmp_path.iterdir())) == 1


def test_reproduce_into_a_folder_that_cannot_be_made_is_one_line(tmp_path):
    blocker = tmp_path / "a-file"
    blocker.write_text("not a folder")
    res = runner.invoke(app, ["reproduce", "--out", str(blocker / "sub")])
    assert res.exit_code == 2 and "cannot write the report there" in res.output
    assert "Traceback" not in res.output and len(res.output.strip().splitlines()) == 1
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a-file"]
