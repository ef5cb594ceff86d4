"""NUMBA_DISABLE_JIT=1 runs the same code as plain Python and gives the same numbers."""

from __future__ import annotations

import os
import subprocess
import sys
import textwrap

import numpy as np

SCRIPT = textwrap.dedent(
    """
    import sys
    import numpy as np
    import slung
    from slung.scenarios.schema import Scenario, load
    from slung.simulation.loop import general_only

    general_only()  # every kind of run: one loop, as in the suite's own processes
    data = load("hover").model_dump()
    data.update(duration=0.3, log_period=0.001)
    data["initial"].update(position=(0.4, -0.2, 5.0), load_angles=(0.2, -0.1), rates=(0.1, 0.0, 0.2))
    data["events"] = {"rotor_failure": {"rotor": 3, "time": 0.2}}
    r = slung.simulate(Scenario.from_dict(data))
    rng = np.random.default_rng(0)
    xs = rng.uniform(-0.5, 0.5, (20, 16))
    us = rng.uniform(0.0, 30.0, (20, 4))
    p = slung.plant.params_array(slung.Params(I_r=3.36e-3))
    d = np.array([slung.plant.dynamics(0.0, x, u, p) for x, u in zip(xs, us)])
    runs = {}
    for kind in ("flc", "nnflc"):
        data = load("square-flc-load").model_dump()
        data.update(duration=0.3, log_period=0.001)
        data["controller"] = {"kind": kind}
        if kind == "nnflc":
            data["controller"]["gains"] = {"nn": {"hover_feedforward": False}}
        data["initial"] = {"position": (0.2, 0.1, 3.0), "load_angles": (0.1, 0.0)}
        rr = slung.simulate(Scenario.from_dict(data))
        runs[kind] = np.stack([rr[n] for n in ("x", "y", "z", "phi", "phiL", "u", "tau_p")])
    data = load("square-flc-load").model_dump()
    data.update(duration=0.4, log_period=0.001)
    data["trajectory"].update(t_start=0.0, takeoff_duration=0.1, altitude=3.0, leg_duration=0.2, dwell=0.05)
    data["antiswing"] = {"enabled": True, "method": "ei", "period": 0.2, "damping": 0.1}
    rr = slung.simulate(Scenario.from_dict(data))
    runs["shaper"] = np.stack([rr[n] for n in ("x", "x_ref", "vx_ref", "ax_ref", "x_cor", "theta")])
    data = load("fault-midflight").model_dump()
    data.update(duration=0.4, log_period=0.001)
    data["events"] = {"rotor_failure": {"rotor": 2, "time": 0.1}}
    data["controller"]["detection_delay"] = 0.05
    data["initial"] = {"position": (0.0, 0.0, 5.0)}
    rr = slung.simulate(Scenario.from_dict(data))
    runs["ftc"] = np.stack([rr[n] for n in ("x", "phi", "r", "u", "tau_p", "T4")])
    data["controller"] = {"kind": "relaxed", "detection_delay": 0.05}
    data["params"] = {"load_attached": False}
    rr = slung.simulate(Scenario.from_dict(data))
    runs["relaxed"] = np.stack([rr[n] for n in ("x", "phi", "r", "u", "tau_q", "T1")])
    data = load("hover-wind-load").model_dump()
    data.update(duration=0.4, log_period=0.001)
    data["wind"] = {"seed": 2, "steady": [3.0, 0.0, 0.0], "turbulence": {"severity": "light"},
                    "gust": [{"start": 0.1, "duration": 0.2, "amplitude": [0.0, 1.0, 0.0]}]}
    rr = slung.simulate(Scenario.from_dict(data))
    runs["wind"] = np.stack([rr[n] for n in ("x", "y", "phiL", "wind_x", "wind_L_y", "u")])
    data = load("square-flc-load").model_dump()
    data.update(duration=0.3, log_period=0.001)
    data["actuators"] = {"tau_motor": 0.03, "latency": 0.002}
    data["sensors"] = {"imu": {"gyro_bias": (0.01, 0.0, 0.0)}, "position": {"latency": 0.003},
                       "encoder": {"latency": 0.001}}
    data["estimator"] = {"kind": "ekf"}
    rr = slung.simulate(Scenario.from_dict(data))
    runs["real"] = np.stack([rr[n] for n in ("x", "phi", "phiL", "x_est", "phiL_est", "p_sd", "omega1", "u")])
    data = load("drop-snap").model_dump()
    data.update(duration=0.45, log_period=0.001)
    data["cable"] = {"restitution": 0.0}  # slack, then a snap taut (the hybrid cable's events)
    rr = slung.simulate(Scenario.from_dict(data))
    runs["cable"] = np.stack([rr[n] for n in ("z", "phi", "zL", "xL", "tension", "cable_state")])
    from slung.coop import CoopScenario, load_coop, simulate_coop

    coop = []
    for name, kind in (("coop4-rotor-failure", "cooperative"), ("coop4-plate-route", "decentralized")):
        data = load_coop(name).model_dump()
        data.update(duration=0.25, log_period=0.002)
        data["controller"]["kind"] = kind
        data["controller"]["gains"]["detection_delay"] = 0.05
        if name == "coop4-rotor-failure":
            data["vehicles"][1]["rotor_failure"]["time"] = 0.1
        ds = simulate_coop(CoopScenario.from_dict(data)).data
        coop.append(np.concatenate([ds.xP.values, ds.zP.values, ds.qxP.values, ds.x.values[:, 0],
                                    ds.phi.values[:, -1], ds.tension.values[:, 0]]))
    runs["coop"] = np.stack(coop)
    from slung.envs.vector import SlungLoadVectorEnv

    envs = []
    for mode in ("residual", "rates", "thrusts"):
        ve = SlungLoadVectorEnv(3, task="hover", action=mode, randomize={"wind_speed": (1.0, 3.0)})
        ve.reset(seed=4)
        envs.append(np.stack([ve.step(np.full((3, 4), 0.1))[0] for _ in range(3)]))
    runs["env"] = np.stack(envs)
    np.savez(sys.argv[1], x=np.stack([r[n] for n in slung.plant.STATE_NAMES]), T=r["T1"], d=d,
             env=runs["env"],
             status=int(r.status), flc=runs["flc"], nnflc=runs["nnflc"], ftc=runs["ftc"],
             relaxed=runs["relaxed"], wind=runs["wind"], shaper=runs["shaper"], real=runs["real"],
             cable=runs["cable"], coop=runs["coop"])
    """
)


def _run(tmp_path, disable: bool) -> dict:
    out = tmp_path / f"out_{int(disable)}.npz"
    env = {**os.environ, "NUMBA_DISABLE_JIT": "1" if disable else "0"}
    subprocess.run([sys.executable, "-c", SCRIPT, str(out)], check=True, env=env, timeout=240)
    return dict(np.load(out))


def test_jit_and_no_jit_agree(tmp_path):
    jit, plain = _run(tmp_path, False), _run(tmp_path, True)
    assert jit["status"] == plain["status"]
    for key in (
        "x",
        "T",
        "d",
        "flc",
        "nnflc",
        "ftc",
        "relaxed",
        "wind",
        "shaper",
        "env",
        "real",
        "cable",
        "coop",
    ):
        scale = np.max(np.abs(jit[key]))
        assert np.max(np.abs(jit[key] - plain[key])) <= 1e-12 * scale, key
    assert np.ptp(jit["x"][6]) > 0.01  # the case exercised the load dynamics
    assert np.ptp(jit["shaper"][4]) > 0.01  # and the shaper moved the reference
    assert np.ptp(jit["cable"][5]) > 0 and np.max(jit["cable"][4]) > 10.0  # and the cable snapped taut
