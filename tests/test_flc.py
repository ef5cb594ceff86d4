"""The feedback-linearization controller on the thesis trajectories, steps and the sign pin."""

from __future__ import annotations

import math

import numpy as np
import pytest

import slung
from conftest import variant
from slung import SimStatus


@pytest.fixture(scope="module")
def square():
    return slung.simulate("square-flc")


def test_square_without_load_tracks(square):
    m = square.metrics()
    assert square.status is SimStatus.COMPLETED
    assert m["rms_error"] < 0.10
    final = np.array([square[n][-1] for n in ("x", "y", "z")])
    last_ref = np.array([square[f"{n}_ref"][-1] for n in ("x", "y", "z")])
    assert np.linalg.norm(final - last_ref) < 0.05
    assert np.allclose(last_ref, [4.0, 4.0, 5.0])  # the diagonal ends at the far corner
    assert m["time_at_thrust_limit"] == 0.0


def test_outer_loop_commands_are_followed(square):
    """phi_d, theta_d come from the outer loop and the inner loop follows them."""
    assert np.max(np.abs(square["theta_d"])) > math.radians(2.0)
    assert np.max(np.abs(square["theta"] - square["theta_d"])) < math.radians(1.0)
    assert np.max(np.abs(square["psi"])) < 1e-3


def test_eight_without_load_tracks():
    r = slung.simulate("eight-flc")
    assert r.status is SimStatus.COMPLETED
    assert r.metrics()["rms_error"] < 0.15
    assert np.ptp(r["x"]) == pytest.approx(8.0, abs=0.1)  # the lemniscate is 2 size long
    assert np.ptp(r["y"]) == pytest.approx(4.0, abs=0.1)


def test_load_swings_after_stops_at_the_closed_loop_mode_without_antiswing():
    """After a stop the load oscillates at the coupled closed-loop swing mode that
    slung.analysis predicts (period 2.61 s, not the bare pendulum's 2.84 s) and decays at its
    rate (-0.46 1/s): the FLC damps the swing, it does not stop it."""
    from slung.analysis import closed_loop_root, decay_rate

    r = slung.simulate("square-flc-load")
    assert r.status is SimStatus.COMPLETED
    assert r.metrics()["rms_error"] < 0.10
    root = closed_loop_root(0.0, 0.0, False, r.params)
    t0, t1 = r.dwells[1]
    window = (r.time > t0) & (r.time < t1)
    t, swing = r.time[window], r["phiL"][window]
    crossings = t[np.nonzero(np.diff(np.sign(swing)) != 0)[0]]
    assert crossings.size >= 6
    period = 2.0 * float(np.mean(np.diff(crossings)))
    assert period == pytest.approx(2.0 * math.pi / root.imag, rel=0.04)
    assert abs(period - r.params.T_L) > 0.05 * r.params.T_L  # not the bare pendulum
    assert decay_rate(t, swing, t0) == pytest.approx(root.real, rel=0.1)


def _step(axis: str, size: float, load_attached: bool) -> tuple[slung.Result, float]:
    target = [0.0, 0.0, 6.0]
    target["xyz".index(axis)] += size
    sc = variant(
        "square-flc",
        duration=25.0,
        params={"load_attached": load_attached, "load_drag": False},
        initial={"position": (0.0, 0.0, 6.0)},
        trajectory={"kind": "hold", "start": tuple(target)},
        limits={"track_max": 2.0 * size},  # a step is a set-point change, not a path to track
    )
    return slung.simulate(sc), target["xyz".index(axis)]


@pytest.mark.parametrize(("axis", "size", "load_attached"),
                         [("x", 1.0, False), ("x", 5.0, False), ("x", 1.0, True), ("x", 5.0, True),
                          ("z", 1.0, False), ("z", 2.0, True)])  # fmt: skip
def test_steps_settle_without_overshoot(axis, size, load_attached):
    r, final = _step(axis, size, load_attached)
    assert r.status is SimStatus.COMPLETED
    y = r[axis]
    overshoot = (np.max(y) - final) / size
    assert overshoot < 0.10
    assert abs(y[-1] - final) < 0.02 * size


def test_literal_thesis_error_sign_diverges():
    """Eq. 4.18 as printed (e = x - x_d with +K_v gamma) is positive feedback (physics.md C1)."""
    flipped = variant("square-flc", duration=30.0,
                       controller={"kind": "flc", "gains": {"thesis_error_sign": True}})  # fmt: skip
    r = slung.simulate(flipped)
    assert not r.status.ok
    assert r.time[-1] < 30.0


def test_exact_tilt_form_also_tracks():
    sc = variant("square-flc", controller={"kind": "flc", "gains": {"exact_tilt": True}})
    assert slung.simulate(sc).metrics()["rms_error"] < 0.10


def test_nominal_parameters_are_the_controllers_own():
    """A controller that believes the vehicle is lighter hovers low (thesis 4.11 has no integrator)."""
    sc = variant("square-flc", duration=20.0, trajectory={"kind": "hold", "start": (0, 0, 5)},
                  initial={"position": (0.0, 0.0, 5.0)},
                  controller={"kind": "flc", "nominal": {"m": 1.8}})  # fmt: skip
    r = slung.simulate(sc)
    # steady state: K_v Lambda e = (m - m_nominal) g
    gains = sc.controller.gains
    expected = (2.0 - 1.8) * 9.81 / (gains.K_v[3] * gains.Lambda[3])
    assert 5.0 - r["z"][-1] == pytest.approx(expected, rel=0.02)
