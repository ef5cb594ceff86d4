"""Wind: the turbulence's statistics at any step, steady wind on the load, gusts, replay."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.signal import welch

import slung
from conftest import variant
from slung import Params
from slung.analysis import closed_loop_response, decay_rate
from slung.wind import WindField, WindSpec
from slung.wind.turbulence import SEVERITY_W20, dryden_psd, scales, turbulence_series


def test_low_altitude_scales_and_intensities_follow_the_standard():
    """At h = 10 m: L_u = 67 m, L_w = 10 m; sigma_w / sigma_u = 0.77 / 1.46, 1.54 / 2.91,
    2.31 / 4.37 m/s (light, moderate, severe)."""
    expected = {"light": (0.77, 1.46), "moderate": (1.54, 2.91), "severe": (2.31, 4.37)}
    for severity, (sw, su) in expected.items():
        L, sigma = scales(10.0, SEVERITY_W20[severity])
        assert L[0] == pytest.approx(67.4, abs=0.1) and L[2] == pytest.approx(10.0)
        assert sigma[2] == pytest.approx(sw, abs=0.01) and sigma[0] == pytest.approx(su, abs=0.01)


@pytest.mark.parametrize("dt", [1e-3, 5e-3, 2e-2])
def test_dryden_rms_and_spectrum_do_not_depend_on_the_step(dt):
    """RMS within 10 % of sigma, and the power in two bands within 10 % of the Dryden spectrum,
    at 1, 5 and 20 ms (3000 s of moderate turbulence at V = 40 m/s: 1800 correlation times of
    u, so the estimates' own scatter, measured over seeds, stays below 3 % (RMS) and 8 % (bands))."""
    L, sigma = scales(10.0, SEVERITY_W20["moderate"])
    V = 40.0
    x = turbulence_series("dryden", sigma, L, V, dt, round(3000.0 / dt), np.random.default_rng(0))
    assert x.std(axis=0) == pytest.approx(sigma, rel=0.1)
    for c in range(3):
        f, P = welch(x[:, c], fs=1.0 / dt, nperseg=round(50.0 / dt))
        omega, P_omega = 2.0 * math.pi * f, P / (2.0 * math.pi)  # per rad/s, one-sided
        for lo, hi in ((0.1, 1.0), (1.0, 5.0)):  # Hz
            band = (f >= lo) & (f < hi)
            measured = np.trapezoid(P_omega[band], omega[band])
            model = np.trapezoid(dryden_psd(omega[band], sigma[c], L[c], V, c), omega[band])
            assert measured == pytest.approx(model, rel=0.1), (c, lo)


def test_von_karman_has_the_intensity_too():
    L, sigma = scales(10.0, SEVERITY_W20["light"])
    x = turbulence_series("von_karman", sigma, L, 20.0, 5e-3, 400_000, np.random.default_rng(1))
    assert x.std(axis=0) == pytest.approx(sigma, rel=0.1)


def test_the_same_seed_gives_the_same_wind_bit_for_bit():
    spec = {"seed": 3, "steady": [4.0, 0.0, 0.0], "turbulence": {"severity": "light"}}
    a = WindField(WindSpec(**spec), 30.0, 1e-3).table
    b = WindField(WindSpec(**spec), 30.0, 1e-3).table
    c = WindField(WindSpec(**{**spec, "seed": 4}), 30.0, 1e-3).table
    assert np.array_equal(a, b) and not np.array_equal(a, c)


def test_a_gust_is_one_minus_cosine_and_the_load_meets_it_later_downwind():
    spec = WindSpec(
        steady=(5.0, 0.0, 0.0), gust=[{"start": 2.0, "duration": 4.0, "amplitude": (0.0, 3.0, 0.0)}]
    )
    field = WindField(spec, 10.0, 1e-3)
    w = field.at(np.array([1.0, 3.0, 4.0, 7.0]))
    assert w[:, 0] == pytest.approx([5.0] * 4)
    assert w[:, 1] == pytest.approx([0.0, 1.5, 3.0, 0.0], abs=1e-9)
    # 2.5 m downwind the air arrives 2.5 / 5 = 0.5 s later
    assert field.at(4.5, 2.5)[0] == pytest.approx(field.at(4.0)[0], abs=1e-9)


def test_steady_wind_trails_the_load_at_the_drag_angle():
    """3 m/s on the thesis load: atan(1/2 rho S_L |w|^2 / (m_L g)) = 23.77 deg downwind."""
    r = slung.simulate("hover-wind-load")
    p = r.params
    expected = math.atan(0.5 * p.rho * p.S_L * 3.0**2 / (p.m_L * p.g))
    assert r.status is slung.SimStatus.COMPLETED
    assert r["phiL"][-1] == pytest.approx(expected, abs=1e-4)  # +phiL: toward +x, downwind
    assert abs(r["thetaL"][-1]) < 1e-6
    assert np.all(r["wind_L_x"] == 3.0) and r.dataset["wind_x"].attrs["units"] == "m/s"
    m = r.metrics()
    assert m["wind_mean"] == pytest.approx(3.0) and m["wind_rms"] == 0.0
    assert math.degrees(m["swing_qs_peak"]) == pytest.approx(
        math.degrees(expected), abs=0.01
    )  # with the wind


def test_integral_action_holds_position_in_a_steady_wind_and_pd_does_not():
    r = slung.simulate("hover-wind-steady")
    t = r.time
    err = np.sqrt((r["x"] - r["x_ref"]) ** 2 + (r["y"] - r["y_ref"]) ** 2 + (r["z"] - r["z_ref"]) ** 2)
    assert r.status is slung.SimStatus.COMPLETED
    assert np.max(err[t > 20.0]) <= 0.05
    pd = slung.simulate(variant("hover-wind-steady", controller={"kind": "flc"}))
    # without it the FLC settles where its PD balances the drag k_t w: M Kp_o e = k_t w
    p, g = pd.params, slung.scenarios.load("hover-wind-steady").controller.gains
    assert pd["x"][-1] == pytest.approx(p.k_t * 5.0 / (p.total_mass * g.Kp_o), rel=0.02)


def test_turbulence_is_logged_and_reaches_the_load():
    wind = {"seed": 1, "steady": [3.0, 0.0, 0.0], "turbulence": {"severity": "light"}}
    sc = variant("hover-wind-load", duration=10.0, wind=wind)
    r = slung.simulate(sc)
    assert r.metrics()["wind_rms"] > 0.3
    assert not np.array_equal(r["wind_x"], r["wind_L_x"])
    # the load trails 0.8 m downwind: it meets the vehicle's air about 0.27 s (27 samples) later
    lag = [np.corrcoef(r["wind_x"][: -k or None], r["wind_L_x"][k:])[0, 1] for k in range(60)]
    assert 20 <= int(np.argmax(lag)) <= 35 and max(lag) > 0.95


def test_integral_action_adds_a_slow_position_mode_and_leaves_the_swing_mode():
    """Model (b) with Ki = 0.3: a slow mode near -0.28 +- 0.36j appears; the swing pair (about
    2.4 rad/s) keeps its decay without (-0.46) and with the default anti-swing (-1.0)."""
    from slung.analysis import closed_loop_roots
    from slung.control.flc import FLCGains

    p = Params()

    def swing(roots):
        return max((r for r in roots if 1.5 < abs(r.imag) < 3.5), key=lambda r: r.real)

    for k, tau, vel in ((0.0, 0.0, False), (0.2, 0.1 * p.T_L, True)):
        pd, pid = closed_loop_roots(k, tau, vel, p), closed_loop_roots(k, tau, vel, p, FLCGains(Ki=0.3))
        assert swing(pid).real == pytest.approx(swing(pd).real, rel=0.1)
        assert pid[0].real == pytest.approx(-0.28, abs=0.02) and abs(pid[0].imag) == pytest.approx(
            0.36, abs=0.02
        )
    t, z = closed_loop_response(0.0, 0.0, False, p, FLCGains(Ki=0.3), t_end=25.0)
    assert decay_rate(t, z[:, 6], 5.0) == pytest.approx(
        swing(closed_loop_roots(0.0, 0.0, False, p)).real, rel=0.1
    )


def test_a_ramp_brings_the_whole_air_in_smoothly_then_leaves_it_as_it_was():
    spec = {"seed": 2, "steady": [5.0, 0.0, 0.0], "turbulence": {"severity": "moderate"}}
    plain = WindField(WindSpec(**spec), 30.0, 1e-3)
    ramped = WindField(WindSpec(**spec, ramp=10.0), 30.0, 1e-3)
    t = np.array([0.0, 5.0, 10.0, 20.0])
    w, w0 = ramped.at(t), plain.at(t)
    assert np.all(w[0] == 0.0)  # still air at t = 0, turbulence included
    assert w[1] == pytest.approx(0.5 * w0[1], abs=1e-12)  # (1 - cos(pi / 2)) / 2 = 1/2
    assert np.array_equal(w[2:], w0[2:])  # from the end of the ramp on, the same air
    still = WindField(WindSpec(steady=(5.0, 0.0, 0.0), ramp=4.0), 10.0, 1e-3)
    assert still.at(np.array([2.0, 4.0]))[:, 0] == pytest.approx([2.5, 5.0], abs=1e-12)


def test_the_integral_gain_must_keep_the_outer_loop_stable():
    from slung.control.flc import FLCGains

    FLCGains(Kp_o=4.0, Kd_o=4.0, Ki=15.9)
    with pytest.raises(ValueError, match="Ki >= Kp_o Kd_o = 16"):
        FLCGains(Kp_o=4.0, Kd_o=4.0, Ki=16.0)


def test_wind_gains_hold_the_square_in_moderate_turbulence_and_the_thesis_gains_do_not():
    """Moderate Dryden on 5 m/s plus a gust, the 1 kg package (S_L = 0.1 m^2): the FLC's wind
    gains keep the tracking RMS <= 0.3 m; the thesis's outer loop (with the same kind of
    integral) is blown off the route; the anti-swing does not cut the swing there."""
    wind = slung.simulate("square-flc-load-turbulence")
    thesis = slung.simulate("square-flc-load-turbulence-thesis-gains")
    antiswing = slung.simulate("square-flc-load-turbulence-antiswing")
    m, mt, ma = wind.metrics(), thesis.metrics(), antiswing.metrics()
    assert wind.status is slung.SimStatus.COMPLETED and m["rms_error"] <= 0.3
    assert m["max_attitude"] < math.radians(40.0) and m["wind_rms"] > 3.0  # the air was rough
    assert thesis.status is slung.SimStatus.TRACKING_LOST and mt["max_error"] > 5.0
    assert antiswing.status is slung.SimStatus.COMPLETED
    assert ma["excess_swing_rms"] > 0.9 * m["excess_swing_rms"]  # no real cut in the wind


def test_the_wind_authority_map_holds_the_closed_form_tilt_and_ends_inside_its_boundary():
    from slung.analysis.wind_authority import authority_limit, authority_map, steady_tilt

    ds = authority_map(speeds=(4.0, 10.0), areas=(0.1, 0.4))
    p = slung.Params(m_L=1.0, L=2.0, S_L=0.4)
    tilt, thrust = steady_tilt(p, 4.0)
    assert bool(ds["ok"].sel(speed=4.0, area=0.4))
    assert float(ds["tilt"].sel(speed=4.0, area=0.4)) == pytest.approx(tilt, abs=math.radians(0.3))
    assert thrust < 4 * p.thrust_max
    limit = authority_limit(slung.Params(m_L=1.0, L=2.0), [4.0, 10.0])
    assert limit[0] > 0.4 and 0.1 < limit[1] < 0.4
    assert not bool(ds["ok"].sel(speed=10.0, area=0.4))  # beyond the closed-form boundary: lost
    # at the boundary itself the steady tilt is tilt_max
    p10 = slung.Params(m_L=1.0, L=2.0, S_L=float(limit[1]))
    assert steady_tilt(p10, 10.0)[0] == pytest.approx(0.6981, abs=1e-9)


def test_compensating_the_swings_pull_leaves_exactly_the_vehicles_own_offset_in_a_steady_wind():
    """A held hover in 2 m/s on a 1 m^2 load without integral action: the outer loop settles
    where its force M a - k (m_L a + pull) balances the drag, pull = the load's drag F_L seen
    through the cable angle, so e = (k_t w + (1 - k) F_L) / ((M - k m_L) Kp_o): the load's drag
    wholly in the offset at k = 0, wholly compensated at k = 1 (hook at the centre of mass, no
    cable torque on the attitude loop)."""
    w, m_L, S_L = 2.0, 0.5, 1.0
    for k in (0.0, 0.5, 1.0):
        data = {
            "duration": 60.0, "params": {"m_L": m_L, "L": 1.0, "S_L": S_L, "load_drag": True,
                                         "hook_offset": [0.0, 0.0, 0.0]},
            "trajectory": {"kind": "hold", "start": [0.0, 0.0, 5.0]},
            "initial": {"position": [0.0, 0.0, 5.0]},
            "wind": {"steady": [w, 0.0, 0.0], "ramp": 5.0}, "limits": {"track_max": 5.0},
            "controller": {"kind": "flc", "gains": {"cable_ff": k, "exact_tilt": True}},
        }  # fmt: skip
        r = slung.simulate(slung.Scenario.from_dict(data, source="test"))
        p = r.params
        F_L = 0.5 * p.rho * S_L * w * w
        e = (p.k_t * w + (1.0 - k) * F_L) / ((p.total_mass - k * m_L) * 1.0)
        assert r.status is slung.SimStatus.COMPLETED
        assert r["x"][-1] == pytest.approx(e, abs=1e-6)


def test_the_swings_pull_compensated_and_a_shaper_fly_a_heavy_fast_leg_the_wind_gains_do_not():
    """Turbulence task 40 in still air (1.19 kg on 1.62 m, 9 m in 4.2 s): the wind gains pump
    the load past the cable limit; half its pull compensated, they complete it; the bench
    entrant (that and a ZVDD shaper) too, with a lower peak swing."""
    from slung.bench.entrants import ENTRANTS
    from slung.bench.families import FAMILIES, task_rng
    from slung.control.flc import WIND_GAINS

    data = FAMILIES["turbulence"].draw(task_rng("turbulence", 40))
    data.pop("wind")
    runs = {}
    for name, gains in (("wind", WIND_GAINS), ("wind+ff", {**WIND_GAINS, "cable_ff": 0.5})):
        runs[name] = slung.simulate(
            slung.Scenario.from_dict({**data, "controller": {"kind": "flc", "gains": gains}})
        )
    runs["entrant"] = slung.simulate(slung.Scenario.from_dict(ENTRANTS["flc-wind-zvdd"].scenario(data)))
    assert runs["wind"].status is slung.SimStatus.CABLE_LIMIT
    assert runs["wind+ff"].status.ok and runs["entrant"].status.ok
    assert runs["entrant"].metrics()["swing_peak"] < 0.5 * runs["wind+ff"].metrics()["swing_peak"]
    with pytest.raises(slung.ScenarioError, match="cable_ff"):
        slung.Scenario.from_dict({**data, "controller": {"kind": "flc", "gains": {"cable_ff": 1.5}}})
