"""Real rotors, sensors and the EKF in the flight: the ideal limits, the estimator's accuracy and
consistency, the one flight step shared with the Gymnasium kernel, the layouts, bad input."""

from __future__ import annotations

import itertools
import json

import numpy as np
import pytest
from scipy.stats import chi2
from typer.testing import CliRunner

import slung
from slung.interface.cli import app
from slung.layout import LAYOUTS
from slung.plant import layout as ix
from slung.scenarios.schema import Scenario, ScenarioError, load
from slung.sensing.ekf import NE, X_P, X_XH
from slung.simulation.loop import run_loop
from slung.simulation.run import prepare

REAL = {
    "actuators": {"tau_motor": 0.03},
    "sensors": {
        "imu": {"gyro_bias": (0.003, -0.002, 0.004), "accel_bias": (0.04, -0.03, 0.05)},
        "position": {"kind": "mocap"},
        "encoder": {},
    },
    "estimator": {"kind": "ekf"},
}


def _square(duration: float, **extra) -> Scenario:
    data = load("square-flc-load").model_dump()
    data.update(duration=duration, **extra)
    data.pop("report")
    return Scenario.from_dict(data)


def test_rotors_with_no_lag_fly_exactly_the_ideal_rotors():
    """[actuators] with tau_motor = 0, no slew limit and no latency is the instant-thrust model."""
    ideal = slung.simulate(_square(30.0))
    lagless = slung.simulate(_square(30.0, actuators={"tau_motor": 0.0}))
    for name in ("x", "z", "phi", "phiL", "u", "tau_p"):
        scale = max(float(np.max(np.abs(ideal[name]))), 1.0)
        assert np.max(np.abs(ideal[name] - lagless[name])) <= 1e-9 * scale, name
    lag = slung.simulate(_square(30.0, actuators={"tau_motor": 0.08}))
    assert np.max(np.abs(lag["theta"] - ideal["theta"])) > 1e-3  # and a lag is felt (the first leg)
    assert np.max(np.abs(lag["z"] - ideal["z"])) > 1e-3
    assert "omega1" in lag.dataset and lag.dataset["omega1"].attrs["units"] == "rad/s"


def test_the_ekf_tracks_the_state_from_the_sensors_on_the_square():
    """Everything real (30 ms rotors, IMU with biases, motion capture, encoder, EKF): the estimate
    is within its targets and the flight within reach of the ideal one (40 s of the square)."""
    ideal = slung.simulate(_square(40.0))
    real = slung.simulate(_square(40.0, **REAL))
    ds = real.dataset
    assert real.status.ok

    def rms(name: str) -> float:
        return float(np.sqrt(np.mean((ds[f"{name}_est"] - ds[name]).values ** 2)))

    assert max(rms(n) for n in ("x", "y", "z")) < 0.01  # 1 cm
    assert max(rms(n) for n in ("phiL", "thetaL")) < np.radians(0.3)
    m_real, m_ideal = (json.loads(r.dataset.attrs["metrics"]) for r in (real, ideal))
    assert m_real["rms_error"] < 0.03
    assert m_real["excess_swing_rms"] < 1.2 * m_ideal["excess_swing_rms"]
    for n in ("x_sd", "phiL_sd", "b_ax_sd"):
        assert ds[n].attrs["units"] and float(ds[n][-1]) < float(ds[n][0])  # it learned
    # without the encoder the swing is still estimated, from the vehicle's motion
    data = {**REAL, "sensors": {k: v for k, v in REAL["sensors"].items() if k != "encoder"}}
    blind = slung.simulate(_square(40.0, **data)).dataset
    e = np.sqrt(np.mean((blind["phiL_est"] - blind["phiL"]).values ** 2))
    assert e < np.radians(1.0)
    # and the filter is what does it: the bare model without any swing measurement drifts off
    assert e < 0.5 * float(np.sqrt(np.mean(blind["phiL"].values ** 2)))


def _nees(seed: int, times: list[float]) -> np.ndarray:
    rng = np.random.default_rng(seed)
    sens = {
        "imu": {"seed": seed, "gyro_bias": tuple(rng.normal(0, 0.005, 3)),
                "accel_bias": tuple(rng.normal(0, 0.05, 3))},
        "position": {"kind": "mocap", "seed": seed + 1},
        "encoder": {"seed": seed + 2},
    }  # fmt: skip
    prep = prepare(_square(max(times), actuators={"tau_motor": 0.03}, sensors=sens,
                           estimator={"kind": "ekf", "seed": seed + 3}))  # fmt: skip
    m, tm, st, s, logs = prep.model, prep.timing, prep.state, prep.scratch, prep.logs
    veh = [ix.X, ix.Y, ix.Z, ix.VX, ix.VY, ix.VZ, ix.PHI, ix.THETA, ix.PSI]
    swing = [ix.PHIL, ix.THETAL, ix.DPHIL, ix.DTHETAL]
    out = []
    for t in times:
        run_loop(m, tm, st, s, logs, -1, round(t / tm.dt))
        e = st.xe[X_XH : X_XH + ix.NX] - st.x
        P = st.xe[X_P : X_P + NE * NE].reshape(NE, NE)
        out.append([e[i] @ np.linalg.solve(P[np.ix_(i, i)], e[i]) for i in (veh, swing)])
    return np.array(out)


def test_the_ekf_is_consistent_over_50_seeds():
    """The average NEES of the vehicle's 9 states and the swing's 4, over 50 seeds (IMU biases
    drawn from the filter's prior), lies in the two-sided 95 % chi-square band at each check
    time. Seeds and route differ from those the process noises were chosen on."""
    times = [4.0, 8.0, 12.0]
    nees = np.mean([_nees(1000 + 10 * k, times) for k in range(50)], axis=0)
    for j, n in enumerate((9, 4)):
        lo, hi = chi2.ppf([0.025, 0.975], 50 * n) / 50
        assert np.all((nees[:, j] > lo) & (nees[:, j] < hi)), (n, nees[:, j], lo, hi)


@pytest.mark.parametrize(
    ("extra", "field"),
    [
        ({"actuators": {"tau_motor": -0.01}}, "actuators.tau_motor"),
        ({"sensors": {"imu": {"gyro_noise": -1.0}, "position": {}}, "estimator": {"kind": "ekf"}},
         "sensors.imu.gyro_noise"),
        ({"sensors": {"imu": {"rate": 300.0}, "position": {}}, "estimator": {"kind": "ekf"}},
         "sensors.imu.rate"),
        ({"sensors": {"encoder": {}, "position": {}}}, "sensors.position"),
        ({"sensors": {"imu": {}}, "estimator": {"kind": "ekf"}}, "sensors.position"),
        ({"estimator": {"kind": "ekf"}}, "sensors.position"),
        ({"sensors": {"position": {"latency": 0.0005}}, "estimator": {"kind": "ekf"}},
         "sensors.position.latency"),
        ({"actuators": {"latency": 0.0015}}, "actuators.latency"),
    ],
)  # fmt: skip
def test_bad_sensing_input_is_one_line_naming_the_field_exit_2_nothing_written(tmp_path, extra, field):
    data = load("hover").model_dump()
    data.pop("report")
    data.update(extra)
    with pytest.raises(ScenarioError, match=field.replace(".", r"\.")):
        Scenario.from_dict(data)
    path = tmp_path / "bad.toml"
    path.write_text("duration = 5.0\n" + _toml(extra))
    out = tmp_path / "out"
    res = CliRunner().invoke(app, ["run", str(path), "--out", str(out)])
    assert res.exit_code == 2, res.output
    lines = [ln for ln in res.output.strip().splitlines() if ln.strip()]
    assert len(lines) == 1 and field in lines[0] and "Traceback" not in res.output
    assert not out.exists()


def _toml(tables: dict, prefix: str = "") -> str:
    """The nested tables of a scenario's extra settings as TOML (strings, numbers, tuples)."""
    out = ""
    for name, table in tables.items():
        keys = {k: v for k, v in table.items() if not isinstance(v, dict)}
        out += f"[{prefix}{name}]\n" + "".join(f"{k} = {json.dumps(v)}\n" for k, v in keys.items())
        out += _toml({k: v for k, v in table.items() if isinstance(v, dict)}, f"{prefix}{name}.")
    return out


def test_the_env_and_simulate_fly_the_same_step_through_a_touchdown():
    """The same rotor thrusts through the Gymnasium kernel and through simulate (a Python
    controller asking for them): the same states, and the same ending when the load reaches the
    ground (both on the rod cable, the env's)."""
    from slung.envs.env import SlungLoadEnv

    env = SlungLoadEnv(task="hover", action="thrusts", perturbation=(0.0, 0.0, 0.0), altitude=2.6,
                       params=slung.Params(k_t=0.0), episode_time=10.0)  # fmt: skip
    env.reset(seed=0)
    x0 = env.state.copy()
    t_hover = 3.0 * 9.81 / 4.0
    plan = [t_hover * (0.97 if k < 40 else 1.0) for k in range(400)]  # sink, then hold the thrust
    states, end = [], None
    for thrust in plan:
        _, _, terminated, _, info = env.step(np.full(4, 2.0 * thrust / 15.0 - 1.0))
        states.append(env.state.copy())
        if terminated:
            end = info["status"].name
            break
    assert end is not None, "the load never reached the ground"
    period = 1.0 / env.config.control_rate
    p = slung.Params(k_t=0.0)
    gamma = slung.plant.mixer_matrix(p.l, p.d)

    class Thrusts:
        def init(self, params):
            return None

        def step(self, state, t, x, ref):
            k = min(int(t / period + 1e-9), len(plan) - 1)
            return state, gamma @ np.full(4, plan[k])

    data = load("hover").model_dump()
    data.pop("report")
    data.update(duration=len(states) * period, log_period=period, params=p.model_dump())
    data["initial"] = {"position": tuple(x0[:3])}
    data["limits"] = {"track_max": 1e3}  # the thrusts fly no reference: judge the ending alone
    data["cable"] = {"model": "rod"}  # the env's cable: the run ends at the load's touch
    r = slung.simulate(Scenario.from_dict(data), controller=Thrusts(), x0=x0)
    sim = np.stack([r[n] for n in ix.STATE_NAMES], axis=1)[1:]
    n = min(len(sim), len(states))
    assert np.max(np.abs(sim[:n] - np.array(states[:n]))) < 1e-9
    assert r.status.name == end


def test_no_two_fields_of_any_layout_overlap_and_every_logged_signal_has_a_unit():
    import slung.envs.kernel
    import slung.sensing.ekf

    names = {lay.array for lay in LAYOUTS}
    assert {"plant params", "plant state", "limits", "engine state", "flc params", "sensor params",
            "estimator state", "env scratch", "actuator params"} <= names  # fmt: skip
    for lay in LAYOUTS:
        assert not lay.overlaps(), (lay.array, lay.overlaps())
        offsets = sorted((f.offset, f.stop) for f in lay.fields.values())
        assert all(a[1] == b[0] for a, b in itertools.pairwise(offsets)), lay.array  # no gap
    # the arrays the builders fill are the size their layouts declare (a builder writing a
    # field its layout lacks, or a layout the kernels outgrew, fails here)
    from slung.control.flc import FLC_PARAMS, FLC_STATE, FLCController
    from slung.plant.actuators import ACT_PARAMS, NAS, ActuatorsSpec, actuator_arrays
    from slung.sensing.ekf import ESTIMATOR_PARAMS, ESTIMATOR_STATE
    from slung.sensing.sensors import SENSOR_PARAMS

    sc = _square(2.0, **REAL)
    prep = prepare(sc)
    assert prep.model.p.size == ix.PARAMS.size and prep.state.x.size == ix.STATE.size
    assert prep.model.act.size == ACT_PARAMS.size and prep.model.sens.size == SENSOR_PARAMS.size
    assert prep.model.est.size == ESTIMATOR_PARAMS.size and prep.state.xe.size > ESTIMATOR_STATE.size
    assert actuator_arrays(ActuatorsSpec(latency=0.003), prep.model.p, 1e-3)[1].size == NAS + 4 * 3
    f = FLCController(sc.nominal_params, sc.controller.gains, sc.control_period)
    assert f.parameters().size == FLC_PARAMS.size and f.init(sc.nominal_params).size == FLC_STATE.size
    ds = slung.simulate(sc).dataset
    missing = [v for v in ds.data_vars if not ds[v].attrs.get("units")]
    assert not missing, missing


def test_the_env_observes_the_estimate_when_the_ekf_is_on():
    """With sensors and the EKF the env's observation is the estimate: close to the truth, not
    equal to it; Gymnasium's own checker still passes."""
    from gymnasium.utils.env_checker import check_env

    from slung.envs.env import SlungLoadEnv
    from slung.envs.kernel import OBS_NAMES

    real = {"actuators": {"tau_motor": 0.03}, "sensors": {"imu": {}, "position": {}, "encoder": {}},
            "estimator": {"kind": "ekf"}}  # fmt: skip
    env = SlungLoadEnv(task="hover", action="residual", **real)
    check_env(env, skip_render_check=True)
    obs, _ = env.reset(seed=5)
    diffs = []
    for k in range(100):
        obs, _, terminated, truncated, _ = env.step(np.zeros(4))
        assert not (terminated or truncated)
        goal = np.array([0.0, 0.0, env.config.altitude])
        true_e = goal - env.state[:3]
        diffs.append(np.abs(obs[:3] - true_e).max())
        i = OBS_NAMES.index("phiL")
        if k >= 50:  # past the start-up transient of the estimate (it starts 1 deg off)
            assert abs(obs[i] - env.state[ix.PHIL]) < np.radians(0.5)
    assert 1e-6 < max(diffs) < 0.01  # an estimate: within a cm, never the truth itself
