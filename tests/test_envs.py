"""The Gymnasium environments: Gymnasium's own checker, the physics they fly, episodes, draws."""

from __future__ import annotations

import math
import subprocess
import sys

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import slung
import slung.envs
from slung.envs.env import SlungLoadEnv
from slung.envs.kernel import OBS_NAMES
from slung.envs.vector import SlungLoadVectorEnv
from slung.plant import layout as ix
from slung.simulation.loop import integrate_open_loop

HOVER_T = 3.0 * 9.81 / 4.0  # per rotor, vehicle 2 kg + load 1 kg [N]
A_HOVER = 2.0 * HOVER_T / 15.0 - 1.0  # the thrusts action that gives it
STILL = {"perturbation": (0.0, 0.0, 0.0)}
NO_DRAG = slung.Params(k_t=0.0, load_drag=False)


def _obs(o: np.ndarray, name: str) -> float:
    return float(o[OBS_NAMES.index(name)])


@pytest.mark.parametrize("action", ["residual", "rates", "thrusts"])
@pytest.mark.parametrize("task", ["hover", "waypoint"])
def test_gymnasiums_own_checker_passes(task, action):
    env = gym.make("slung/SlungLoad-v0", task=task, action=action)
    check_env(env.unwrapped, skip_render_check=True)
    assert env.observation_space.is_bounded() and env.action_space.shape == (4,)


def test_the_thrusts_mode_flies_the_engines_own_plant():
    """A held action is held rotor thrusts: the env's flight equals slung's RK4 with those inputs."""
    env = SlungLoadEnv(task="hover", action="thrusts", perturbation=(0.3, 0.2, 0.2))
    env.reset(seed=3)
    x0 = env.state
    a = np.array([0.1, -0.05, 0.08, -0.02])
    for _ in range(10):
        env.step(a)
    thrusts = (a + 1.0) / 2.0 * 15.0
    u = slung.plant.mix(thrusts, slung.Params().l, slung.Params().d)
    ref = integrate_open_loop(x0, u, slung.plant.params_array(slung.Params()), 1e-3, 200)[-1]
    assert np.max(np.abs(env.state - ref)) < 1e-12
    assert np.ptp(env.state[ix.PHI : ix.PSI + 1]) > 1e-3  # it did turn


@pytest.mark.parametrize(
    ("action", "a"),
    [("thrusts", [A_HOVER] * 4), ("rates", [2 * 4 * HOVER_T / 60 - 1, 0, 0, 0]), ("residual", [0, 0, 0, 0])],
)  # fmt: skip
def test_hover_is_an_equilibrium_in_every_action_mode(action, a):
    env = SlungLoadEnv(task="hover", action=action, **STILL)
    env.reset(seed=0)
    x0 = env.state
    for _ in range(100):  # 2 s
        _, r, term, _, _ = env.step(np.array(a))
    assert not term and np.max(np.abs(env.state - x0)) < 1e-9
    assert r == pytest.approx(math.exp(-0.05 * float(np.sum(np.square(a)))), abs=1e-9)  # action cost only


def test_the_fl_cs_residual_damps_a_perturbed_start_that_open_loop_hover_thrust_does_not():
    """Zero residual: the FLC brings the vehicle back and the swing down; the same start with the
    hover thrust held (no feedback) drifts off."""

    def fly(action: str, a: list[float]) -> tuple[float, float, np.ndarray]:
        env = SlungLoadEnv(task="hover", action=action)
        obs, _ = env.reset(seed=5)
        ret = 0.0
        for _ in range(500):
            obs, r, term, trunc, _ = env.step(np.array(a))
            ret += r
            if term or trunc:
                break
        return ret, float(np.linalg.norm(obs[:3])), obs

    ret_flc, e_flc, obs = fly("residual", [0, 0, 0, 0])
    ret_open, e_open, _ = fly("thrusts", [A_HOVER] * 4)
    assert e_flc < 0.05 and math.hypot(_obs(obs, "phiL"), _obs(obs, "thetaL")) < math.radians(2)
    assert e_open > 1.0 and ret_flc > 1.3 * ret_open


def test_a_residual_moves_the_vehicle_the_way_it_points():
    env = SlungLoadEnv(task="hover", action="residual", **STILL)
    env.reset(seed=0)
    for _ in range(25):  # 0.5 s of +x residual acceleration
        obs, *_ = env.step(np.array([1.0, 0.0, 0.0, 0.0]))
    assert _obs(obs, "vx") > 0.2 and abs(_obs(obs, "vy")) < 0.01 * _obs(obs, "vx")  # gyro coupling only


def test_falling_terminates_with_a_penalty_and_time_truncates():
    env = SlungLoadEnv(task="hover", action="thrusts", params=NO_DRAG, **STILL)
    env.reset(seed=0)
    steps = 0
    while steps < 200:
        obs, r, term, trunc, info = env.step(-np.ones(4))
        steps += 1
        if term:
            break
    # the load 2.1 m below a CG at 5 m meets the ground after a free fall of 2.9 m: 0.77 s
    assert term and not trunc and info["status"] is slung.SimStatus.LOAD_GROUND_STRIKE
    assert steps == pytest.approx(math.sqrt(2 * 2.9 / 9.81) * 50, abs=1)
    assert r < 0.0 and env.observation_space.contains(obs)
    with pytest.raises(RuntimeError, match="reset"):
        env.step(np.zeros(4))
    env = SlungLoadEnv(task="hover", action="residual", episode_time=1.0)
    env.reset(seed=0)
    flags = [env.step(np.zeros(4))[2:4] for _ in range(50)]
    assert flags[-1] == (False, True) and not any(any(f) for f in flags[:-1])


def test_reset_draws_the_load_cable_wind_and_rotor_failure_from_the_seed():
    env = SlungLoadEnv(
        task="waypoint",
        randomize={"load_mass": (0.5, 1.5), "cable_length": (1.0, 3.0), "wind_speed": (0.0, 4.0),
                   "rotor_failure": 1.0},
    )  # fmt: skip
    eps = [env.reset(seed=s)[1] for s in (1, 2, 1)]
    assert eps[0]["load_mass"] == eps[2]["load_mass"] != eps[1]["load_mass"]
    for e in eps:
        assert 0.5 <= e["load_mass"] <= 1.5 and 1.0 <= e["cable_length"] <= 3.0
        assert np.linalg.norm(e["wind"]) <= 4.0 and e["rotor_failure"] in (1, 2, 3, 4)
        assert 2.0 <= np.linalg.norm(e["goal"][:2]) <= 6.0
    _, e = env.reset(seed=1, options={"load_mass": 2.0, "rotor_failure": False, "wind": [1.0, 2.0, 0.0]})
    assert e["load_mass"] == 2.0 and e["rotor_failure"] == 0 and list(e["wind"]) == [1.0, 2.0, 0.0]


def test_a_heavier_load_sinks_the_nominal_hover_thrust():
    env = SlungLoadEnv(task="hover", action="thrusts", params=NO_DRAG, **STILL)
    env.reset(seed=0, options={"load_mass": 1.5})
    for _ in range(50):
        obs, *_ = env.step(np.full(4, A_HOVER))
    # 0.5 kg unbalanced, no drag: a = 0.5 g / 3.5 for 1 s
    assert _obs(obs, "vz") == pytest.approx(-0.5 * 9.81 / 3.5, rel=1e-4)


def test_a_steady_wind_trails_the_held_load_at_the_drag_angle():
    env = SlungLoadEnv(task="hover", action="residual", episode_time=40.0, **STILL)
    env.reset(seed=0, options={"wind": [3.0, 0.0, 0.0]})
    for _ in range(2000):
        obs, _r, term, _trunc, _ = env.step(np.zeros(4))
    p = slung.Params()
    expected = math.atan(0.5 * p.rho * p.S_L * 3.0**2 / (p.m_L * p.g))  # 23.77 deg downwind
    assert not term and _obs(obs, "phiL") == pytest.approx(expected, abs=2e-3)
    assert abs(_obs(obs, "thetaL")) < 1e-4 and _obs(obs, "dphiL") == pytest.approx(0.0, abs=1e-3)


def test_a_rotor_fails_when_asked_and_the_observation_says_so():
    env = SlungLoadEnv(task="hover", action="residual", **STILL)
    obs, e = env.reset(seed=0, options={"rotor_failure": 2, "failure_time": 0.5})
    assert e["rotor_failure"] == 2 and _obs(obs, "failed2") == 0.0
    for k in range(200):
        obs, _r, term, _trunc, info = env.step(np.zeros(4))
        if k == 30:
            assert _obs(obs, "failed2") == 1.0 and _obs(obs, "failed1") == 0.0
        if term:
            break
    # the FLC cannot fly on three rotors: it tumbles or falls
    S = slung.SimStatus
    assert term and info["status"] in (S.ATTITUDE_LIMIT, S.LOAD_GROUND_STRIKE, S.CRASHED)
    assert info["t"] > 0.5
    env.reset(seed=0, options={"rotor_failure": False})
    assert not any(env.step(np.zeros(4))[2] for _ in range(200))


@pytest.mark.parametrize(
    ("options", "match"),
    [({"mass": 1.0}, "unknown reset option 'mass'"), ({"load_mass": -1.0}, "load_mass must be > 0"),
     ({"rotor_failure": 5}, "rotor number 1..4"), ({"goal": [1.0, 0.0, 5.0]}, "waypoint task"),
     ({"cable_length": 6.0}, "leaves the load on the ground"), ({"wind": "strong"}, "wind must be")],
)  # fmt: skip
def test_bad_reset_options_are_refused_in_one_line(options, match):
    env = SlungLoadEnv(task="hover")
    with pytest.raises(ValueError, match=match) as exc:
        env.reset(seed=0, options=options)
    assert "\n" not in str(exc.value)


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [({"task": "land"}, "task"), ({"control_rate": 30.0}, "whole number of plant steps"),
     ({"goal_distance": (1.0, 40.0)}, "inside the arena"),
     ({"task": "waypoint", "randomize": {"cable_length": (1.0, 4.5)}}, "leaves the load on the ground"),
     ({"randomize": {"load_mass": (2.0, 1.0)}}, "low <= high"),
     ({"control_rate": "50"}, "control_rate: Input should be a valid number"),
     ({"randomize": {"wind_speed": "3"}}, "randomize.wind_speed")],
)  # fmt: skip
def test_bad_configurations_are_refused_in_one_line(kwargs, match):
    with pytest.raises(ValueError, match=match) as exc:
        gym.make("slung/SlungLoad-v0", **kwargs)
    assert "\n" not in str(exc.value)


def test_a_number_in_randomize_fixes_the_value():
    env = gym.make("slung/SlungLoad-v0", randomize={"load_mass": 1.2, "cable_length": 1.5})
    draws = env.unwrapped.config.randomize
    assert draws.load_mass == (1.2, 1.2) and draws.cable_length == (1.5, 1.5)
    assert env.unwrapped.config.randomize.wind_speed is None


def test_a_non_finite_or_misshapen_action_is_refused():
    env = SlungLoadEnv()
    env.reset(seed=0)
    with pytest.raises(ValueError, match="not finite"):
        env.step(np.array([0.0, np.nan, 0.0, 0.0]))
    with pytest.raises(ValueError, match="4 numbers"):
        env.step(np.zeros(3))


def test_the_vector_env_equals_gymnasiums_sync_vector_env_of_single_envs():
    """Row j seeded s is the single env seeded s + j, step for step, autoresets included."""
    kw = {"task": "waypoint", "action": "residual", "episode_time": 0.6,
          "randomize": {"load_mass": (0.5, 1.5), "wind_speed": (0.0, 3.0)}}  # fmt: skip
    ours = gym.make_vec("slung/SlungLoad-v0", num_envs=4, **kw)
    ref = gym.make_vec("slung/SlungLoad-v0", num_envs=4, vectorization_mode="sync", **kw)
    assert isinstance(ours, SlungLoadVectorEnv)
    o1, _ = ours.reset(seed=11)
    o2, _ = ref.reset(seed=11)
    assert np.array_equal(o1, o2)
    rng = np.random.default_rng(0)
    resets = 0
    for _ in range(70):  # episodes of 30 steps: two autoresets per row
        a = rng.uniform(-0.3, 0.3, (4, 4)).astype(np.float32)
        s1, s2 = ours.step(a), ref.step(a)
        for v1, v2 in zip(s1[:4], s2[:4], strict=True):
            np.testing.assert_allclose(v1, v2, rtol=0, atol=1e-9)
        resets += int(s1[3].sum())
    assert resets == 8


def test_without_gymnasium_the_env_says_what_to_install():
    code = "import sys; sys.modules['gymnasium'] = None\nimport slung.envs"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert out.returncode != 0 and "pip install 'slung[gym]'" in out.stderr.splitlines()[-1]
