"""The command line: run, scenarios, clear errors."""

from __future__ import annotations

import subprocess
import sys

from typer.testing import CliRunner

import slung
from slung.cli import app

runner = CliRunner()


def test_run_hover_writes_result(tmp_path):
    res = runner.invoke(app, ["run", "hover", "--out", str(tmp_path)])
    assert res.exit_code == 0, res.output
    assert "completed" in res.output and "max_position_error" in res.output
    r = slung.load_result(tmp_path / "result.nc")
    assert r.status is slung.SimStatus.COMPLETED
    assert r.time[-1] == 20.0


def test_scenarios_lists_bundled_with_descriptions():
    res = runner.invoke(app, ["scenarios"])
    assert res.exit_code == 0
    assert "hover" in res.output and "takeoff" in res.output and "Take off" in res.output


def test_bad_scenario_is_one_line_error(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text("duration = 5.0\n[params]\nm = -3.0\n")
    res = runner.invoke(app, ["run", str(bad), "--out", str(tmp_path)])
    assert res.exit_code == 2
    assert "params.m: must be > 0" in res.output
    assert "Traceback" not in res.output
    res = runner.invoke(app, ["run", "no-such-scenario"])
    assert res.exit_code == 2 and "unknown scenario" in res.output


def test_help_does_not_import_the_numerics():
    code = "import sys, slung.cli; print('numba' in sys.modules, 'xarray' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False False"
