"""Rotor geometry and mixer (U5/U6), and the hook-frame load-angle conversion (L5)."""

from __future__ import annotations

import numpy as np
import pytest

from conftest import random_state
from slung import Params
from slung.plant import (
    SPIN,
    dynamics,
    from_hook_angles,
    mix,
    mixer_matrix,
    rotor_positions,
    rotor_speeds,
    to_hook_angles,
    unmix,
)


def test_mixer_reproduces_sum_of_rotor_moments():
    l, d = 0.205, 0.011
    rng = np.random.default_rng(0)
    for _ in range(10):
        thrusts = rng.uniform(0, 15, 4)
        force = np.zeros(3)
        moment = np.zeros(3)
        for r_i, t_i, s_i in zip(rotor_positions(l), thrusts, SPIN, strict=True):
            f_i = np.array([0.0, 0.0, t_i])
            force += f_i
            moment += np.cross(r_i, f_i) + np.array([0.0, 0.0, -s_i * d * t_i])  # reaction torque
        assert np.allclose(mix(thrusts, l, d), [force[2], *moment], rtol=1e-14, atol=1e-14)


def test_mixer_sign_rules_of_the_thesis():
    """More left thrust -> +roll, more rear -> +pitch, more on rotors 1 and 3 -> +yaw (U6)."""
    gamma = mixer_matrix(0.205, 0.011)
    # rotors: 1 rear, 2 right, 3 front, 4 left
    assert gamma[1, 3] > 0 > gamma[1, 1]
    assert gamma[2, 0] > 0 > gamma[2, 2]
    assert gamma[3, 0] > 0 and gamma[3, 2] > 0 and gamma[3, 1] < 0 and gamma[3, 3] < 0
    # eq. 4.12 (rows tau_p, tau_q, tau_r, u; columns thrusts)
    l, d = 0.205, 0.011
    thesis = np.array([[0, -l, 0, l], [l, 0, -l, 0], [d, -d, d, -d], [1, 1, 1, 1]])
    assert np.allclose(gamma[[1, 2, 3, 0]], thesis)


def test_unmix_inverts_and_clips():
    l, d = 0.205, 0.011
    thrusts = np.array([3.0, 7.0, 5.0, 11.0])
    assert np.allclose(unmix(mix(thrusts, l, d), l, d), thrusts)
    clipped = unmix(np.array([80.0, 0.0, 0.0, 0.0]), l, d, thrust_max=15.0)
    assert np.all(clipped == 15.0)
    assert np.all(unmix(np.array([0.0, 2.0, 0.0, 0.0]), l, d, 15.0) >= 0.0)
    dead = unmix(mix(thrusts, l, d), l, d, 15.0, failed=[False, True, False, False])
    assert dead[1] == 0.0 and np.allclose(dead[[0, 2, 3]], thrusts[[0, 2, 3]])
    assert rotor_speeds(np.array([7.5, -7.5]), 3e-5) == pytest.approx([500.0, -500.0])  # T = b W|W|
    reversed4 = unmix(np.array([0.0, -3.0, 0.0, 0.0]), l, d, 15.0, thrust_min=[0, 0, 0, -2.0])
    assert reversed4[1] > 0.0 and reversed4[3] == -2.0  # rotor 4 reverses down to its limit


def test_hook_angles_round_trip():
    rng = np.random.default_rng(2)
    xs = np.array([random_state(rng) for _ in range(50)])
    back = from_hook_angles(np.concatenate([xs[:, :6], to_hook_angles(xs)[:, :2], xs[:, 8:14],
                                            to_hook_angles(xs)[:, 2:]], axis=1))  # fmt: skip
    assert np.allclose(back, xs, atol=1e-12)


def test_hook_angles_include_vehicle_tilt():
    """A load straight below a pitched vehicle reads phiL_H = theta (L5, psi = 0)."""
    x = np.zeros(16)
    x[4] = 0.2
    assert to_hook_angles(x)[0] == pytest.approx(0.2, abs=1e-14)
    x = np.zeros(16)
    x[3] = 0.1
    assert to_hook_angles(x)[1] == pytest.approx(-0.1, abs=1e-14)


def test_hook_frame_rates_are_exact_derivatives():
    """d/dt of the hook angles along the flow equals the converted rates."""
    params = Params()
    rng = np.random.default_rng(4)
    x = random_state(rng)
    xdot = dynamics(0.0, x, np.array([30.0, 0.1, 0.0, 0.0]), params)
    h = 1e-6
    num = (to_hook_angles(x + h * xdot)[:2] - to_hook_angles(x - h * xdot)[:2]) / (2 * h)
    assert np.allclose(num, to_hook_angles(x)[2:], atol=1e-7)
