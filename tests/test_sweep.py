"""Sweeps: the file is validated before anything runs, every run replays alone, threads and
Dask give the same numbers, a killed sweep resumes to the same dataset, failures are data."""

from __future__ import annotations

import os
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
import xarray as xr

import slung
from slung.scenarios.schema import ScenarioError
from slung.sweep import SweepSpec, load_sweep, load_sweep_spec, run_sweep, scenario_of
from slung.sweep.spec import validate_runs

DATA = Path(__file__).parent / "data"
SMALL = DATA / "sweep-small.toml"


def _spec(**changes) -> SweepSpec:
    import tomllib

    data = {**tomllib.loads(SMALL.read_text()), "name": "t", **changes}
    spec = SweepSpec.model_validate(data)
    validate_runs(spec)
    return spec


def _same(a: xr.Dataset, b: xr.Dataset) -> None:
    assert list(a["run"].values) == list(b["run"].values)
    assert set(a.data_vars) == set(b.data_vars)
    for name in a.data_vars:
        x, y = a[name].values, b[name].values
        if x.dtype.kind in "fc":
            np.testing.assert_array_equal(x, y, err_msg=name)  # bit for bit (NaN == NaN)
        else:
            assert list(x.ravel()) == list(y.ravel()), name


@pytest.fixture(scope="module")
def reference(tmp_path_factory) -> xr.Dataset:
    """The small sweep, uninterrupted, in process with 2 threads."""
    return run_sweep(load_sweep_spec(SMALL), tmp_path_factory.mktemp("ref"), threads=2)


def test_the_sweep_expands_to_grid_times_draws_with_replayable_seeds(reference):
    spec = load_sweep_spec(SMALL)
    assert spec.n_runs == 6 and spec.keys == ["antiswing.enabled", "params.m_L", "params.L"]
    o = [spec.overrides(i) for i in range(6)]
    assert [x["antiswing.enabled"] for x in o] == [False] * 3 + [True] * 3
    assert o[1] == spec.overrides(1) and o[1]["params.m_L"] != o[2]["params.m_L"]
    assert o[4]["params.m_L"] == o[1]["params.m_L"]  # the same draws at every grid point
    assert all(0.5 <= x["params.m_L"] <= 1.5 for x in o)
    # any run alone gives the numbers of the sweep
    for i in (1, 4):
        r = slung.simulate(scenario_of(spec, i))
        assert r.params.m_L == pytest.approx(o[i]["params.m_L"], rel=0, abs=0)
        assert reference["rms_error"].sel(run=i).item() == r.metrics()["rms_error"]
        assert reference["status"].sel(run=i).item() == r.status.name
    assert reference["params.m_L"].values.tolist() == [x["params.m_L"] for x in o]


def test_the_dataset_has_a_run_dimension_overrides_metrics_and_traces(reference):
    ds = reference
    assert ds.sizes == {"run": 6, "trace_time": 61} and ds.attrs["complete"] == 1
    assert bool(ds["ok"].all()) and ds["rms_error"].dims == ("run",)
    assert ds["trace_time"].values[-1] == pytest.approx(6.0)
    # the traces are the runs' own states, decimated
    r = slung.simulate(scenario_of(load_sweep_spec(SMALL), 3))
    k = np.searchsorted(r.time, 3.0)
    assert ds["trace_phiL"].sel(run=3).values[30] == pytest.approx(r["phiL"][k], abs=1e-7)


def test_bad_keys_and_values_name_themselves_before_anything_runs(tmp_path):
    with pytest.raises(ScenarioError, match=r"params\.m_LL"):
        _spec(set={"params.m_LL": 1.0})
    with pytest.raises(ScenarioError, match=r"run 0 .*params\.m_L = -1.0.*m_L"):
        _spec(vary={"random": {"params.m_L": {"uniform": [-1.0, -1.0]}}})
    with pytest.raises(ValueError, match="exactly one of"):
        _spec(vary={"random": {"params.L": {"uniform": [1, 2], "normal": [1, 0.1]}}})
    with pytest.raises(ValueError, match="must not share keys"):
        _spec(set={"params.L": 2.0})
    with pytest.raises(ScenarioError, match="the load would start"):  # a 4 m cable from 3 m up
        _spec(set={"params.L": 4.0}, vary={})
    bad = tmp_path / "bad.toml"
    bad.write_text('base = "square-flc-load"\nrunz = 3\n')
    proc = subprocess.run([sys.executable, "-m", "slung.interface.cli", "sweep", str(bad), "-o",
                           str(tmp_path / "o")], capture_output=True, text=True, timeout=60)  # fmt: skip
    assert proc.returncode == 2 and proc.stderr.count("\n") == 1 and "runz" in proc.stderr
    assert not (tmp_path / "o").exists()  # nothing written


def test_threads_give_the_same_numbers_and_a_failed_run_is_data(tmp_path, reference):
    one = run_sweep(load_sweep_spec(SMALL), tmp_path / "one", threads=1)
    _same(one, reference)
    # the thesis's literal error sign diverges: a status in the dataset, the sweep goes on
    spec = _spec(vary={"grid": {"controller.gains.thesis_error_sign": [False, True]}})
    ds = run_sweep(spec, tmp_path / "fail", threads=2)
    assert ds.sizes["run"] == 6
    assert ds["ok"].values.tolist() == [True] * 3 + [False] * 3
    assert set(ds["status"].values[3:]) <= {"ATTITUDE_LIMIT", "DIVERGED", "CRASHED", "CABLE_LIMIT"}


def test_a_store_is_not_overwritten_and_resumes_only_the_same_sweep(tmp_path, reference):
    spec = load_sweep_spec(SMALL)
    run_sweep(spec, tmp_path / "s", threads=2)
    with pytest.raises(ScenarioError, match="--resume"):
        run_sweep(spec, tmp_path / "s")
    _same(run_sweep(spec, tmp_path / "s", resume=True), reference)  # nothing left to do
    with pytest.raises(ScenarioError, match="different sweep"):
        run_sweep(_spec(seed=6), tmp_path / "s", resume=True)
    with pytest.raises(ScenarioError, match="not a sweep store"):
        load_sweep(tmp_path)


def test_a_killed_sweep_resumes_to_the_same_dataset(tmp_path):
    """SIGKILL after the first of three chunks is stored (60 s flights: ~0.15 s a chunk)."""
    slow = tmp_path / "slow.toml"
    slow.write_text(SMALL.read_text().replace("duration = 6.0", "duration = 60.0"))
    out = tmp_path / "killed"
    cmd = [sys.executable, "-m", "slung.interface.cli", "sweep", str(slow), "-o", str(out), "--no-figures",
           "--threads", "1"]  # fmt: skip
    proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True)
    try:
        deadline = time.monotonic() + 120.0
        while not list((out / "chunks").glob("chunk-*.nc")) and time.monotonic() < deadline:
            time.sleep(0.005)
        os.killpg(proc.pid, signal.SIGKILL)
    finally:
        proc.wait(timeout=30)
    stored = len(list((out / "chunks").glob("chunk-*.nc")))
    assert 1 <= stored < 3, "killed after the first chunk, before the last"
    spec = load_sweep_spec(slow)
    _same(run_sweep(spec, out, resume=True, threads=2), run_sweep(spec, tmp_path / "whole", threads=2))


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def test_a_real_dask_cluster_gives_the_same_numbers(tmp_path, reference):
    port = _free_port()
    address = f"tcp://127.0.0.1:{port}"
    bindir = Path(sys.executable).parent
    env = {**os.environ, "DASK_DISTRIBUTED__WORKER__DAEMON": "False"}
    quiet = {
        "stdout": subprocess.DEVNULL,
        "stderr": subprocess.DEVNULL,
        "start_new_session": True,
        "env": env,
    }
    dask = str(bindir / "dask")
    scheduler = [dask, "scheduler", "--host", "127.0.0.1", "--port", str(port), "--no-dashboard"]
    workers = [
        dask,
        "worker",
        address,
        "--nworkers",
        "2",
        "--nthreads",
        "1",
        "--no-dashboard",
        "--host",
        "127.0.0.1",
    ]
    procs = [subprocess.Popen(scheduler, **quiet)]
    try:
        procs.append(subprocess.Popen(workers, **quiet))
        from distributed import Client

        with Client(address, timeout="60s") as client:
            client.wait_for_workers(2, timeout=90)
        ds = run_sweep(load_sweep_spec(SMALL), tmp_path / "dask", scheduler=address)
        _same(ds, reference)
    finally:
        for p in reversed(procs):
            try:
                os.killpg(p.pid, signal.SIGTERM)
            except ProcessLookupError:
                pass
        for p in procs:
            try:
                p.wait(timeout=20)
            except subprocess.TimeoutExpired:
                os.killpg(p.pid, signal.SIGKILL)
                p.wait(timeout=10)


def test_without_dask_the_scheduler_option_says_what_to_install(tmp_path, monkeypatch):
    monkeypatch.setitem(sys.modules, "dask.distributed", None)
    with pytest.raises(ScenarioError, match=r"pip install 'slung\[dask\]'"):
        run_sweep(load_sweep_spec(SMALL), tmp_path / "x", scheduler="tcp://127.0.0.1:1")


def test_a_thousand_runs_with_10_hz_traces_stay_under_a_gigabyte(tmp_path):
    spec = _spec(set={"duration": 60.0}, runs=2, vary={"random": {"params.m_L": {"uniform": [0.8, 1.2]}}})
    run_sweep(spec, tmp_path / "size", threads=2)
    size = sum(p.stat().st_size for p in (tmp_path / "size" / "chunks").glob("*.nc"))
    assert size / 2 * 1000 < 1e9


def test_the_cli_writes_figures_of_the_sweep(tmp_path):
    proc = subprocess.run([sys.executable, "-m", "slung.interface.cli", "sweep", str(SMALL), "-o",
                           str(tmp_path / "cli")], capture_output=True, text=True, timeout=240)  # fmt: skip
    assert proc.returncode == 0, proc.stderr
    assert "6 runs" in proc.stdout and "6 ok, 0 failed" in proc.stdout
    figs = {p.name for p in (tmp_path / "cli" / "figures").glob("*.png")}
    assert "box_rms_error.png" in figs and "scatter_rms_error_vs_params.m_L.png" in figs


def test_a_two_dimensional_grid_gets_a_success_rate_map(tmp_path):
    from slung.interface.sweep_plots import save_sweep_figures

    grid = {"antiswing.enabled": [False, True], "controller.gains.thesis_error_sign": [False, True]}
    spec = _spec(runs=1, vary={"grid": grid})
    ds = run_sweep(spec, tmp_path / "g", threads=2)
    assert ds["ok"].values.tolist() == [True, False, True, False]
    paths = save_sweep_figures(ds, tmp_path / "f", ["rms_error"], list(grid), [])
    assert {p.name for p in paths} == {"box_rms_error.png", "success_rate.png"}


def test_an_unreachable_scheduler_leaves_no_store_and_the_retry_runs(tmp_path, monkeypatch):
    import socket

    from slung.sweep import runner

    monkeypatch.setattr(runner, "CONNECT_TIMEOUT", "1s")
    with socket.socket() as s:  # a port with nothing listening
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    spec = load_sweep_spec(SMALL)
    with pytest.raises(ScenarioError, match="cannot reach the Dask scheduler"):
        run_sweep(spec, tmp_path / "sw", scheduler=f"tcp://127.0.0.1:{port}")
    assert not (tmp_path / "sw").exists()
    # a store whose sweep stopped before its first chunk (an older slung, a kill) is reused
    (tmp_path / "sw" / "chunks").mkdir(parents=True)
    (tmp_path / "sw" / "sweep.json").write_text('{"name": "other", "digest": "x"}')
    ds = run_sweep(spec, tmp_path / "sw", threads=1)
    assert ds.sizes["run"] == spec.n_runs
    with pytest.raises(ScenarioError, match="already holds sweep"):  # one with results is not
        run_sweep(spec, tmp_path / "sw", threads=1)


def test_every_metric_and_trace_of_the_dataset_carries_its_unit(reference):
    ds = reference
    metrics = [v for v in ds.data_vars if v not in ("status", "ok", "message") and not v.startswith("trace_")]
    assert metrics and all(ds[v].attrs["units"] for v in metrics)
    assert ds["swing_rms"].attrs["units"] == "rad" and ds["rms_error"].attrs["units"] == "m"
    traces = [v for v in ds.data_vars if v.startswith("trace_")]
    assert traces and all(ds[v].attrs["units"] in ("m", "rad") for v in traces)


def test_grid_settings_read_as_short_labels():
    from slung.sweep.spec import setting_label

    assert setting_label('{"enabled": true, "method": "zvd"}') == "zvd"
    assert setting_label('{"enabled": false}') == "off"
    assert setting_label('{"enabled": true, "method": "tdf", "preset": "thesis"}') == "tdf, preset=thesis"
    assert setting_label(True) == "True" and setting_label(0.5) == "0.5"


def test_the_robustness_table_names_each_setting_by_its_label():
    import numpy as np
    import xarray as xr

    from slung.interface.robustness import robustness_tables

    grid = ['{"enabled": false}', '{"enabled": true, "method": "zvd"}']
    ds = xr.Dataset(
        {"ok": ("run", np.ones(4, bool)), "swing_rms": ("run", np.array([0.02, 0.03, 0.01, 0.01]))},
        coords={"antiswing": ("run", np.array([grid[0], grid[0], grid[1], grid[1]], dtype=object))},
    )
    md, _ = robustness_tables(ds, "antiswing", 2, ["swing_rms"])
    rows = [r.split(" | ")[0].strip("| ") for r in md.splitlines()[2:]]
    assert rows == ["off", "zvd"] and "{" not in md


def test_a_store_of_the_first_layout_reads_the_same(tmp_path, reference):
    """Chunk files pack their metrics and traces (layout 2); a store written before, one
    variable per metric and trace, still loads to the same dataset, and so does a mix."""
    out = tmp_path / "old"
    run_sweep(_spec(output={"trace_rate": 10.0, "chunk": 3}), out, threads=2)
    paths = sorted((out / "chunks").glob("chunk-*.nc"))
    assert len(paths) == 2
    with xr.open_dataset(paths[0], engine="h5netcdf") as ds:
        ds = ds.load()
    assert ds.attrs["layout"] == 2 and ds["metric_value"].dims == ("run", "metric")
    old = ds.drop_vars(["metric_value", "trace", "metric", "trace_var"])
    for j, name in enumerate(ds["metric"].values):
        old[str(name)] = ("run", ds["metric_value"].values[:, j])
    for j, v in enumerate(ds["trace_var"].values):
        old[f"trace_{v}"] = (("run", "trace_time"), ds["trace"].values[:, j])
    old.attrs = {"sweep": ds.attrs["sweep"], "base": ds.attrs["base"]}
    paths[0].unlink()
    old.to_netcdf(paths[0], engine="h5netcdf")
    loaded = load_sweep(out)
    _same(loaded, reference)
    assert loaded["antiswing.enabled"].dtype == bool
    assert loaded["antiswing.enabled"].values.tolist() == reference["antiswing.enabled"].values.tolist()
    assert loaded["trace_phiL"].dtype == np.float32


def test_the_slurm_example_asks_for_one_single_threaded_worker_per_core_with_its_budget(capsys):
    """examples/sweep_on_slurm.py (docs/sweeps.md's cluster recipe): a node's job is one worker
    process per core with the per-core memory budget; without dask-jobqueue it says what to
    install, exit 2; a bad budget is one line, exit 2."""
    import importlib.util

    path = Path(__file__).parents[1] / "examples" / "sweep_on_slurm.py"
    mod_spec = importlib.util.spec_from_file_location("sweep_on_slurm", path)
    example = importlib.util.module_from_spec(mod_spec)
    mod_spec.loader.exec_module(example)
    opts = example.cluster_options(16, "1GiB", "02:00:00", "compute")
    assert opts == {
        "cores": 16,
        "processes": 16,
        "memory": "16GiB",
        "walltime": "02:00:00",
        "queue": "compute",
    }
    assert example.cluster_options(4, "800MiB", "01:00:00", None)["memory"] == "3200MiB"
    assert example.main([str(SMALL), "out", "--memory-per-core", "lots"]) == 2
    assert "--memory-per-core must be like 1GiB" in capsys.readouterr().err
    try:
        import dask_jobqueue  # noqa: F401
    except ImportError:
        assert example.main([str(SMALL), "out", "--print-job-script"]) == 2
        assert "pip install dask-jobqueue" in capsys.readouterr().err
    else:
        assert example.main([str(SMALL), "out", "--cores", "4", "--print-job-script"]) == 0
        script = capsys.readouterr().out
        assert "--nworkers 4" in script and "--nthreads 1" in script and "--memory-limit 1.00GiB" in script
