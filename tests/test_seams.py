"""The seams: the disturbance input, prepare/run/collect, a user's compiled controller."""

from __future__ import annotations

import numpy as np
import pytest
from numba import njit

import slung
from conftest import random_state, variant
from slung import Params
from slung.control import CompiledController
from slung.control.flc import FLCController, flc_step
from slung.plant import dynamics, hover_input, params_array, with_disturbance
from slung.plant import layout as ix
from slung.simulation.run import collect, prepare, run


@pytest.mark.parametrize("load_drag", [True, False])
def test_wind_is_galilean(load_drag):
    """Velocity derivatives with wind w and vehicle and load at rest equal those with no wind
    and vehicle and load moving at -w (drag acts on the air-relative velocity)."""
    p = Params(load_drag=load_drag)
    w = np.array([3.0, -1.5, 0.5])
    x = np.zeros(16)
    x[ix.Z] = 5.0
    x[ix.PHI], x[ix.THETA], x[ix.PHIL] = 0.05, -0.03, 0.1
    u = hover_input(p)
    windy = dynamics(0.0, x, u, p, wind=np.concatenate([w, w]))
    moving = x.copy()
    moving[ix.VX : ix.VZ + 1] = -w  # the load moves with the vehicle (no angular rates)
    still = dynamics(0.0, moving, u, p)
    vel = slice(ix.VX, ix.DTHETAL + 1)
    assert windy[vel] == pytest.approx(still[vel], rel=1e-12, abs=1e-12)
    assert not np.allclose(windy[vel], dynamics(0.0, x, u, p)[vel])  # the wind does act


def test_wind_at_the_load_pushes_the_load_and_force_torque_add_up():
    p = Params()
    x = np.zeros(16)
    x[ix.Z] = 5.0
    u = hover_input(p)
    calm = dynamics(0.0, x, u, p)
    gust = dynamics(0.0, x, u, p, wind=[0, 0, 0, 4.0, 0, 0])  # air at the load only
    assert gust[ix.DPHIL] > calm[ix.DPHIL] + 0.1  # phiL swings toward +x, downwind
    f = np.array([1.0, -2.0, 0.5, 0.0, 0.0, 0.3])
    pushed = dynamics(0.0, x, u, Params(load_attached=False), force=f)
    free = dynamics(0.0, x, u, Params(load_attached=False))
    m, Izz = p.m, p.Izz
    assert pushed[ix.VX : ix.VZ + 1] - free[ix.VX : ix.VZ + 1] == pytest.approx(f[:3] / m, rel=1e-12)
    assert pushed[ix.R] - free[ix.R] == pytest.approx(f[5] / Izz, rel=1e-12)


def test_no_disturbance_is_exactly_the_plant():
    rng = np.random.default_rng(3)
    p = Params()
    pa = params_array(p)
    assert with_disturbance(pa) is pa
    for _ in range(5):
        x = random_state(rng)
        u = rng.uniform(0, 30, 4)
        assert np.array_equal(
            dynamics(0.0, x, u, p), dynamics(0.0, x, u, p, wind=np.zeros(6), force=np.zeros(6))
        )


def test_bad_disturbance_shapes_are_clear_errors():
    with pytest.raises(ValueError, match="wind must be 3 or 6"):
        dynamics(0.0, np.zeros(16), np.zeros(4), Params(), wind=[1.0, 2.0])
    with pytest.raises(ValueError, match="force must be 3"):
        dynamics(0.0, np.zeros(16), np.zeros(4), Params(), force=[np.nan, 0, 0])


def test_prepare_run_collect_is_simulate():
    sc = variant("square-flc-load", duration=20.0)
    prep = prepare(sc)
    assert not prep.done and prep.timing.n_steps == 20_000
    r = collect(run(prep))
    assert prep.done
    assert r.dataset.equals(slung.simulate(sc).dataset)  # same values (attrs aside)


@njit
def _pd_hover(c, state, t, x, ref, cmd, aux):
    """A small controller of the test suite's own: PD on altitude and attitude, no outer loop."""
    m, g, kp, kd, katt = c[0], c[1], c[2], c[3], c[4]
    cmd[0] = m * (g + kp * (ref[2] - x[2]) - kd * x[10])
    cmd[1] = -katt * x[3] - 0.5 * katt * x[11]
    cmd[2] = -katt * x[4] - 0.5 * katt * x[12]
    cmd[3] = -x[13]
    state[0] += 1.0  # samples taken
    aux[0] = ref[2] - x[2]


def test_a_users_compiled_controller_runs_in_the_loop_like_from_python():
    sc = variant("hover", duration=5.0, params={"load_attached": False},
                 initial={"position": (0.0, 0.0, 4.0)})  # fmt: skip
    c = np.array([sc.params.m, sc.params.g, 4.0, 4.0, 20.0])
    ctrl = CompiledController(_pd_hover, c, np.zeros(1), signals={"z_error": "m"})
    fast = slung.simulate(sc, controller=ctrl)
    assert fast.status is slung.SimStatus.COMPLETED
    assert fast["z"][-1] == pytest.approx(5.0, abs=0.02)  # it climbed the metre
    assert fast.dataset["z_error"].attrs["units"] == "m"
    assert fast["z_error"][-1] == pytest.approx(5.0 - fast["z"][-1], abs=1e-3)

    class FromPython:  # the same kernel through the Python path
        def init(self, params):
            return np.zeros(1)

        def step(self, state, t, x, ref):
            return ctrl.step(state, t, x, ref)

    slow = slung.simulate(sc, controller=FromPython())
    for name in ("x", "z", "phi", "u", "T1"):
        assert np.array_equal(fast[name], slow[name]), name


def test_the_flc_as_a_compiled_controller_equals_the_built_in():
    sc = variant("square-flc-load", duration=30.0)
    builtin = slung.simulate(sc)
    flc = FLCController(sc.nominal_params, sc.controller.gains, sc.control_period)
    user = CompiledController(flc_step, flc.parameters(), flc.init(sc.nominal_params), signals=flc.signals)
    r = slung.simulate(sc, controller=user)
    for name in ("x", "y", "z", "phiL", "T1", "theta_d"):
        assert np.array_equal(r[name], builtin[name]), name


def test_compiled_controller_needs_a_compiled_step():
    with pytest.raises(TypeError, match=r"numba\.njit"):
        CompiledController(lambda c, s, t, x, r, cmd, aux: None, np.zeros(1))


@pytest.mark.parametrize(
    ("returned", "match"),
    [((None, [1.0, 2.0, 3.0]), r"cmd has shape \(3,\), not \(4,\)"), ([1.0, 2.0, 3.0, 4.0], "returned list"),
     ((None, ["a", 0, 0, 0]), "cmd is not numbers")],
)  # fmt: skip
def test_a_python_controller_breaking_the_contract_gets_one_line(returned, match):
    class Wrong:
        def init(self, params):
            return np.zeros(0)

        def step(self, state, t, x, ref):
            return returned

    with pytest.raises(ValueError, match=match) as exc:
        slung.simulate("hover", controller=Wrong())
    assert "\n" not in str(exc.value) and "(state, cmd)" in str(exc.value)


@pytest.mark.parametrize(
    "name",
    [
        "square-flc-load-plan",
        "pickup-deliver-flc",
        "square-flc-load-real",
        "hover-wind-load",
        "square-nnflc-load-turbulence",
    ],
)
def test_summarize_says_what_collect_says(name):
    """A sweep's and the bench's runs are summarized without their dataset: the same status,
    message, every metric (exactly) and the logged columns as the Result's."""
    from slung.scenarios.schema import load
    from slung.simulation.run import summarize

    prep = run(prepare(load(name)))
    s, r = summarize(prep), collect(prep)
    assert (s.status, s.message) == (r.status, r.message)
    assert s.metrics == r.metrics()
    assert len(s.metrics) >= 10
    for key in ("time", "x", "phiL", "z_ref", "T1", "cable_state"):
        np.testing.assert_array_equal(s.columns[key], r[key])


def test_a_run_read_through_its_metrics_and_signals_never_imports_xarray(tmp_path):
    """A result builds its Dataset on first use: a fresh process that flies and reads status,
    metrics and signals has not imported xarray (nor scipy.optimize); the Dataset, once asked
    for, holds the very arrays read before (the time, an index, a copy), saves and loads back."""
    import subprocess
    import sys

    code = f"""
import sys
import slung
from slung.scenarios.schema import load
r = slung.simulate(load("hover").model_copy(update={{"duration": 0.2}}))
x, t, m = r["x"], r.time, r.metrics()
assert r.status.name == "COMPLETED" and t.size == x.size > 1 and "rms_error" in m
print(sorted(k for k in ("xarray", "pandas", "dask", "scipy.optimize") if k in sys.modules))
ds = r.dataset
assert ds["x"].values is x and (ds["time"].values == t).all() and ds.attrs["status"] == "COMPLETED"
assert r["x"] is x and "xarray" in sys.modules
back = slung.load_result(r.save({str(tmp_path / "r.nc")!r}))
assert (back["x"] == x).all() and back.metrics() == m
"""
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == "[]"
