"""The hybrid cable (plant.cable, simulation.hybrid): slack, snaps, the load on the ground, the
tasks that need them. Checked against closed forms, conservation laws, and an independent
implementation written for these tests (tests/slack_reference.py, solve_ivp with event
location, maximal coordinates, no code shared with the package)."""

from __future__ import annotations

import itertools
import math
from importlib import resources

import numpy as np
import pytest

import slung
from slack_reference import simulate_pair_detailed
from slung.plant import layout as ix
from slung.plant.cable import CABLE_STATE, SLACK, TAUT, TETHER
from slung.plant.coupled import load_kinematics, rotation_entries
from slung.scenarios.schema import Scenario, ScenarioError, load
from slung.simulation.loop import ES_DONE, run_loop
from slung.simulation.run import prepare

M, ML, L, G = 2.0, 1.0, 2.0, 9.81
I_BODY = (0.0159, 0.0159, 0.03)
HOOK = (0.03, -0.02, -0.1)


def _params(**over):
    base = dict(m=M, Ixx=I_BODY[0], Iyy=I_BODY[1], Izz=I_BODY[2], g=G, m_L=ML, L=L, I_r=0.0, k_t=0.0,
                k_r=0.0, hook_offset=HOOK, load_drag=False)  # fmt: skip
    base.update(over)
    return base


def _drop(initial, cable=None, duration=2.0, dt=1e-3, params=None, ground=False):
    """A scenario flown by a constant command (the tests' controller), ground off by default."""
    return Scenario.from_dict(
        dict(
            name="drop",
            duration=duration,
            dt=dt,
            control_period=dt,
            log_period=dt,
            params=params or _params(),
            initial=initial,
            trajectory=dict(kind="hold", start=tuple(initial["position"])),
            limits=dict(ground=ground),
            cable=cable or {},
        )
    )


class Constant:
    """A Python controller that holds one command (u [N], tau [N m])."""

    def __init__(self, cmd):
        self.cmd = np.array(cmd, dtype=float)

    def init(self, params):
        return np.zeros(1)

    def step(self, state, t, x, ref):
        return state, self.cmd


THROWN = dict(
    position=(0.0, 0.0, 5.0), attitude=(0.05, -0.03, 0.2), rates=(0.1, -0.2, 0.05), velocity=(0.2, 0.0, 0.1),
    load_angles=(0.3, -0.2), load_rates=(0.5, 0.2), load_slack=0.5,
)  # fmt: skip
CMD = (29.43 * 1.02, 0.0005, -0.0003, 0.0002)


class Stepper:
    """A prepared run advanced one step at a time under a constant command."""

    def __init__(self, sc, cmd):
        self.prep = prepare(sc, controller=Constant(cmd))
        self.cmd = np.array(cmd, dtype=float)

    @property
    def k(self):
        return int(self.prep.state.es[0])

    def step(self):
        m, tm, st, s, logs = (self.prep.model, self.prep.timing, self.prep.state, self.prep.scratch,
                              self.prep.logs)  # fmt: skip
        st.cmd[:] = self.cmd
        k = self.k
        run_loop(m, tm, st, s, logs, k, k + 1)
        assert st.es[ES_DONE] == 0.0

    def cable(self, name):
        return self.prep.state.cs[CABLE_STATE[name]]

    def load(self):
        """Load position and velocity [m, m/s]: the cable's (taut) or the free body's."""
        p, x, cs = self.prep.model.p, self.prep.state.x, self.prep.state.cs
        if p[ix.P_LOAD] != 0.0:
            kin = np.zeros(6)
            load_kinematics(x, p, kin)
            return kin[:3], kin[3:]
        return cs[CABLE_STATE["rL"]].copy(), cs[CABLE_STATE["vL"]].copy()

    def rotation(self):
        x = self.prep.state.x
        return np.array(rotation_entries(x[ix.PHI], x[ix.THETA], x[ix.PSI])).reshape(3, 3)

    def energy(self):
        x = self.prep.state.x
        rL, vL = self.load()
        w = x[ix.P : ix.R + 1]
        kin = 0.5 * M * x[ix.VX : ix.VZ + 1] @ x[ix.VX : ix.VZ + 1] + 0.5 * np.sum(np.array(I_BODY) * w * w)
        return kin + 0.5 * ML * vL @ vL + G * (M * x[ix.Z] + ML * rL[2])

    def momentum(self):
        x = self.prep.state.x
        return M * x[ix.VX : ix.VZ + 1] + ML * self.load()[1]

    def angular_momentum(self):
        """About the pair's centre of mass (the rotors still: no thrust)."""
        x = self.prep.state.x
        rL, vL = self.load()
        xi, v = x[ix.X : ix.Z + 1], x[ix.VX : ix.VZ + 1]
        rc = (M * xi + ML * rL) / (M + ML)
        body = self.rotation() @ (np.array(I_BODY) * x[ix.P : ix.R + 1])
        return M * np.cross(xi - rc, v) + body + ML * np.cross(rL - rc, vL)


def _value(v):
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, str):
        return '"' + v + '"'
    if isinstance(v, dict):
        return "{ " + ", ".join(f"{k} = {_value(x)}" for k, x in v.items()) + " }"
    if isinstance(v, list | tuple):
        return "[" + ", ".join(_value(x) for x in v) + "]"
    return repr(v)


def _toml(data):
    """A scenario's tables as TOML (the few types scenarios use)."""
    top = [f"{k} = {_value(v)}" for k, v in data.items() if not isinstance(v, dict)]
    tables = [f"[{k}]\n" + "\n".join(f"{a} = {_value(b)}" for a, b in v.items())
              for k, v in data.items() if isinstance(v, dict)]  # fmt: skip
    return "\n".join(top) + "\n\n" + "\n\n".join(tables) + "\n"


def _reference(sc, cmd, e, times, zeno=1e-3):
    prep = prepare(sc, controller=Constant(cmd))
    x, cs = prep.state.x, prep.state.cs
    p = dict(m=M, Ixx=I_BODY[0], Iyy=I_BODY[1], Izz=I_BODY[2], g=G, k_t=0.0, k_r=0.0, m_L=ML, L=L, hook=HOOK)
    v0 = dict(position=x[0:3], velocity=x[8:11], attitude=x[3:6], rates=x[11:14])
    l0 = dict(position=cs[CABLE_STATE["rL"]].copy(), velocity=cs[CABLE_STATE["vL"]].copy())
    return simulate_pair_detailed(p, v0, l0, cmd, e, times, zeno_speed=zeno)


@pytest.mark.parametrize("e", [0.0, 0.5])
def test_drop_snap_agrees_with_an_independent_implementation(e):
    """A thrown load on a slack cable under a tilted, spinning vehicle with an off-axis hook: the
    engine (RK4 at 1 ms, events located in the step) and the reference (DOP853 at 1e-12 with
    event location) agree on every state through the snap(s) and the taut swing after, to 1e-9 m
    (measured about 2e-11); with e = 0.5 through the whole chain of bounces."""
    sc = _drop(THROWN, cable=dict(restitution=e), duration=1.15)
    r = slung.simulate(sc, controller=Constant(CMD))
    assert r.status is slung.SimStatus.COMPLETED
    ref = _reference(sc, CMD, e, r.time)
    pos = np.column_stack([r["x"], r["y"], r["z"]])
    load_pos = np.column_stack([r["xL"], r["yL"], r["zL"]])
    att = np.column_stack([r["phi"], r["theta"], r["psi"]])
    assert np.abs(pos - ref["position"]).max() < 1e-9
    assert np.abs(load_pos - ref["load_position"]).max() < 1e-9
    assert np.abs(att - ref["attitude"]).max() < 1e-8
    snaps = [ev for ev in ref["events"] if ev[1] == "taut" and ev[2] > 0.0]
    assert r.metrics()["snaps"] == len(snaps) >= (1 if e == 0.0 else 10)
    assert r.metrics()["snap_impulse_max"] == pytest.approx(max(ev[2] for ev in snaps), rel=1e-8)
    taut = r["cable_state"] == TAUT
    assert np.array_equal(taut[1:-1], ref["taut"][1:-1])


def _free_fall(e):
    """Both bodies falling freely (no thrust, no drag), the load 0.3 m slack and moving away from
    the hook sideways and down: the gap closes at a constant rate until the snap."""
    initial = dict(position=(0.0, 0.0, 50.0), load_angles=(0.2, 0.1), load_rates=(0.9, -0.4), load_slack=0.3)
    return Stepper(_drop(initial, cable=dict(restitution=e), duration=3.0), (0.0, 0.0, 0.0, 0.0))


def _step_over_snap(st):
    """Advance to the step holding the first snap: (energy, momentum, angular momentum) before and
    after it, and the state before (for the closed form)."""
    while st.cable("snaps")[0] == 0:
        before = (st.energy(), st.momentum(), st.angular_momentum(), st.prep.state.x.copy(), *st.load())
        st.step()
    return before, (st.energy(), st.momentum(), st.angular_momentum())


def test_an_elastic_snap_conserves_energy_and_momenta():
    """e = 1, no drag, no thrust: the step holding the slack -> taut -> slack bounce keeps the total
    energy to 1e-6 relative (measured ~1e-14), the linear momentum changes by gravity's impulse
    only and the angular momentum about the common centre of mass not at all (1e-9)."""
    st = _free_fall(1.0)
    (e0, p0, h0, *_), (e1, p1, h1) = _step_over_snap(st)
    assert st.cable("mode")[0] == SLACK  # it bounced
    assert abs(e1 - e0) <= 1e-6 * abs(e0)
    assert np.allclose(p1 - p0, [0.0, 0.0, -(M + ML) * G * 1e-3], rtol=0, atol=1e-9)
    assert np.allclose(h1, h0, rtol=0, atol=1e-9)


def test_an_inelastic_snap_loses_exactly_the_closed_form_energy():
    """e = 0: the energy lost across the snap is 1/2 mu v_rel^2, with v_rel the relative speed along
    the cable and 1/mu = 1/m_L + 1/m + (R_H x n)^T I^-1 (R_H x n), both computed here in closed
    form from the state before (free fall: the gap closes uniformly), to 1e-6 relative; momenta
    as above; the cable is then taut."""
    st = _free_fall(0.0)
    (e0, p0, h0, x0, rL, vL), (e1, p1, h1) = _step_over_snap(st)
    assert st.cable("mode")[0] == TAUT
    R = np.array(rotation_entries(x0[ix.PHI], x0[ix.THETA], x0[ix.PSI])).reshape(3, 3)
    hook = x0[ix.X : ix.Z + 1] + R @ np.array(HOOK)
    assert np.allclose(x0[ix.P : ix.R + 1], 0.0)  # no rotation: the hook moves with the CG
    d0, dd = rL - hook, vL - x0[ix.VX : ix.VZ + 1]  # same gravity: the gap changes uniformly
    a, b, c = dd @ dd, 2 * d0 @ dd, d0 @ d0 - L * L
    s = (-b + math.sqrt(b * b - 4 * a * c)) / (2 * a)
    n = (d0 + s * dd) / L
    v_rel = dd @ n
    cn = np.cross(HOOK, R.T @ n)
    mu = 1.0 / (1.0 / ML + 1.0 / M + np.sum(cn * cn / np.array(I_BODY)))
    assert st.cable("snap_vrel")[0] == pytest.approx(v_rel, rel=1e-9)
    assert e0 - e1 == pytest.approx(0.5 * mu * v_rel**2, rel=1e-6)
    assert np.allclose(p1 - p0, [0.0, 0.0, -(M + ML) * G * 1e-3], rtol=0, atol=1e-9)
    assert np.allclose(h1, h0, rtol=0, atol=1e-9)


def test_the_slack_phase_is_ballistic():
    """Slack, no drag: the load follows r0 + v0 t - g t^2 / 2 e3 to 1e-9, while the vehicle, on
    exactly its own weight, hovers still."""
    initial = dict(position=(0.0, 0.0, 5.0), load_angles=(0.1, 0.0), load_rates=(0.0, 0.5), load_slack=1.0)
    st = Stepper(_drop(initial, params=_params(hook_offset=(0.0, 0.0, -0.1))), (M * G, 0.0, 0.0, 0.0))
    r0, v0 = st.load()
    z0 = st.prep.state.x[ix.Z]
    for _ in range(200):
        st.step()
    assert st.cable("snaps")[0] == 0
    t = 0.2
    rL, vL = st.load()
    assert np.allclose(rL, r0 + v0 * t - [0, 0, 0.5 * G * t * t], rtol=0, atol=1e-9)
    assert np.allclose(vL, v0 - [0, 0, G * t], rtol=0, atol=1e-9)
    assert abs(st.prep.state.x[ix.Z] - z0) < 1e-12


def test_event_times_and_states_converge_with_the_step():
    """The snap's time and the state after it at dt = 1, 0.5, 0.25 ms against 0.125 ms: the events
    are located inside the step, so the errors shrink at least first order (here they are at the
    level of RK4's error, below 1e-9 s and 1e-8 m, where rounding to the step would be ~dt)."""
    errs = []
    runs = {}
    for dt in (1e-3, 5e-4, 2.5e-4, 1.25e-4):
        sc = _drop(THROWN, duration=0.6, dt=dt)
        r = slung.simulate(sc, controller=Constant(CMD))
        prep = prepare(sc, controller=Constant(CMD))
        runs[dt] = (r["z"][-1], r["zL"][-1], r.metrics()["snap_impulse_max"])
        del prep
    fine = runs[1.25e-4]
    for dt in (1e-3, 5e-4, 2.5e-4):
        errs.append(max(abs(a - b) for a, b in zip(runs[dt], fine, strict=True)))
    assert errs[0] < 1e-8
    for coarse, finer in itertools.pairwise(errs):
        assert finer <= max(coarse / 1.9, 1e-11)


def test_the_rod_pushes_where_the_cable_goes_slack():
    """fast-descent: a dive accelerating down faster than g. The hybrid cable goes slack (no
    negative tension at any step) and snaps taut as the vehicle brakes; the legacy rod flies the
    same dive pushing the load down (tension < 0) for hundreds of steps."""
    r = slung.simulate("fast-descent")
    m = r.metrics()
    assert r.status.ok and m["slack_time"] > 0.5 and m["snaps"] >= 1 and m["tension_min"] >= 0.0
    assert m["rod_push_steps"] == 0.0
    data = load("fast-descent").model_dump()
    data["cable"] = {"model": "rod"}
    rod = slung.simulate(Scenario.from_dict(data)).metrics()
    assert rod["rod_push_steps"] > 100 and rod["tension_min"] < -1.0 and rod["slack_time"] == 0.0


def test_pickup_deliver_meets_its_targets():
    """pickup-deliver-flc: lifted off without a snap above 1.5 m_L g, carried 10 m, set down within
    0.1 m of the spot at <= 0.3 m/s, left on a slack cable, the vehicle landed beside it."""
    r = slung.simulate("pickup-deliver-flc")
    m = r.metrics()
    assert r.status is slung.SimStatus.DELIVERED, r.message
    assert m["set_down_error"] <= 0.1 and 0.0 < m["set_down_vz"] <= 0.3
    assert 0.0 < m["lift_off_time"] and m["lift_off_tension_max"] <= 1.5 * ML * G
    assert m["tension_min"] >= 0.0
    assert r["cable_state"][-1] == SLACK and abs(r["x"][-1] - 10.8) < 0.2 and r["z"][-1] <= 0.0
    assert np.all(r["zL"] >= -1e-12)


def test_a_sliding_load_stops_where_coulomb_says():
    """A load thrown onto the ground on a slack cable: it touches down (its sink stopped), slides
    against friction mu m_L g and stops v_h^2 / (2 mu g) from where it landed (1e-9), its
    touchdown point the closed form of its ballistic fall."""
    initial = dict(position=(0.0, 0.0, 1.5), load_angles=(0.0, 0.0), load_rates=(0.4, 0.0), load_slack=0.61)
    sc = _drop(initial, params=_params(hook_offset=(0.0, 0.0, -0.1)), duration=1.5, ground=True,
               cable=dict(friction=0.4))  # fmt: skip
    st = Stepper(sc, (M * G, 0.0, 0.0, 0.0))
    r0, v0 = st.load()
    t_hit = (v0[2] + math.sqrt(v0[2] ** 2 + 2 * G * r0[2])) / G
    hit = r0 + v0 * t_hit
    vh = math.hypot(v0[0], v0[1])
    stop = hit[:2] + v0[:2] / vh * vh**2 / (2 * 0.4 * G)
    for _ in range(1400):
        st.step()
    assert st.cable("snaps")[0] == 0 and st.cable("grounded")[0] == 1.0
    assert st.cable("touch_time")[0] == pytest.approx(t_hit, abs=1e-9)
    rL, vL = st.load()
    assert np.allclose(rL[:2], stop, rtol=0, atol=1e-9) and rL[2] == 0.0 and np.all(vL == 0.0)


def test_a_tethered_vehicle_pulls_its_weight_off_the_ground():
    """The vehicle over its load on the ground, pulling with 2 N more than its own weight (less
    than the load's): it climbs, the cable snaps, the load hops and falls back, the hops die out
    and the vehicle hangs tethered, the cable's tension u - m g = 2 N, the load still on the
    ground; with 15 N more (above the load's weight) the load is lifted off."""
    hook = _params(hook_offset=(0.0, 0.0, -0.1))
    route = dict(kind="route", start=(0.0, 0.0, 1.95), waypoints=[(0.0, 0.0, 3.0)], leg_durations=[5.0],
                 dwells=[10.0], pickup=dict(climb_speed=0.1))  # fmt: skip
    data = dict(
        name="tether", duration=6.0, params=hook, initial=dict(position=(0.0, 0.0, 1.95)), trajectory=route
    )
    for extra, lifted in ((2.0, False), (15.0, True)):
        st = Stepper(Scenario.from_dict({**data, "duration": 6.0}), (M * G + extra, 0.0, 0.0, 0.0))
        for _ in range(5000):
            st.step()
        if lifted:
            assert st.cable("grounded")[0] == 0.0 and st.cable("lift_time")[0] > 0.0
        else:
            assert st.cable("mode")[0] == TETHER and st.cable("grounded")[0] == 1.0
            assert st.cable("T")[0] == pytest.approx(extra, rel=1e-6)


def test_an_elastic_cable_converges_to_the_inextensible_one():
    """An undamped tension-only spring is an elastic snap in the limit: the drop flown with
    k = 1e4, 1e5, 1e6 N/m approaches the inextensible cable with e = 1, each decade closer."""

    def final(cable, dt):
        r = slung.simulate(_drop(THROWN, cable=cable, duration=0.6, dt=dt), controller=Constant(CMD))
        return np.array([r["z"][-1], r["x"][-1], r["zL"][-1], r["xL"][-1]])

    exact = final(dict(restitution=1.0), 1e-4)
    errs = [np.abs(final(dict(model="elastic", stiffness=k), 1e-4) - exact).max() for k in (1e4, 1e5, 1e6)]
    assert errs[0] > errs[1] > errs[2] and errs[2] < 0.2 * errs[0] and errs[2] < 5e-3


@pytest.mark.parametrize(
    ("table", "field"),
    [
        ({"cable": {"restitution": 1.5}}, "cable.restitution"),
        ({"cable": {"model": "elastic", "stiffness": -3.0}}, "cable.stiffness"),
        ({"cable": {"model": "elastic"}}, "cable"),
        ({"trajectory": {"pickup": {"position": [2.0, 0.0]}}}, "trajectory.pickup.position"),
        ({"trajectory": {"waypoints": [[0.0, 0.0, 4.0], [10.0, 0.0, 2.0]]}}, "trajectory.set_down"),
        ({"cable": {"model": "rod"}}, "trajectory.pickup"),
    ],
)
def test_bad_cable_and_task_input_is_one_line_naming_the_field(table, field, tmp_path):
    """Bad input through the CLI: exit 2 and one line that names the field."""
    import tomllib

    from typer.testing import CliRunner

    from slung.interface.cli import app

    text = (resources.files("slung.scenarios") / "bundled" / "pickup-deliver-flc.toml").read_text()
    data = tomllib.loads(text)
    for key, value in table.items():
        data[key] = {**data.get(key, {}), **value}
    path = tmp_path / "bad.toml"
    path.write_text(_toml(data))
    out = CliRunner().invoke(app, ["run", str(path), "--out", str(tmp_path / "o")])
    assert out.exit_code == 2, out.output
    lines = [ln for ln in out.output.strip().splitlines() if ln.strip()]
    assert len(lines) == 1 and field in lines[0], out.output
    with pytest.raises(ScenarioError, match=field.split(".")[0]):
        slung.scenarios.load(path)


def test_the_bundled_slack_sweep_never_pushes_and_snaps_as_mu_sqrt_2gh(tmp_path):
    """The bundled sweep slack-drop (drop height x restitution): no run has a negative tension; the
    inelastic snaps' impulses follow mu sqrt(2 g h) of the drop height h to 2 % (the vehicle
    hovers under the FLC, so the fall is nearly free), and the elastic ones snap harder and more
    often."""
    from slung.sweep import load_sweep_spec, run_sweep

    spec = load_sweep_spec(resources.files("slung.scenarios") / "sweeps" / "slack-drop.toml")
    ds = run_sweep(spec, tmp_path / "s", threads=2)
    assert np.all(ds["tension_min"].values >= 0.0)
    mu = M * ML / (M + ML)
    heights = ds["initial.load_slack"].values
    e = ds["cable.restitution"].values
    J = ds["snap_impulse_max"].values
    inelastic = e == 0.0
    assert np.allclose(J[inelastic], mu * np.sqrt(2 * G * heights[inelastic]), rtol=0.02)
    for h in np.unique(heights):
        assert J[(e == 0.5) & (heights == h)] > J[inelastic & (heights == h)]
        assert ds["snaps"].values[(e == 0.5) & (heights == h)] > 1


def test_a_set_down_that_climbs_away_lets_the_cable_go():
    """set_down with then = "climb": after the release hover the hook lets go, the vehicle climbs
    back and the load stays on its spot (DELIVERED); the cable is not re-tautened."""
    data = load("pickup-deliver-flc").model_dump()
    data["trajectory"]["set_down"]["then"] = "climb"
    data["duration"] = 90.0
    sc = Scenario.from_dict(data)
    r = slung.simulate(sc)
    assert r.status is slung.SimStatus.DELIVERED, r.message
    assert r["cable_state"][-1] == 3.0 and r["z"][-1] > 3.9 and r["zL"][-1] == 0.0
    assert r.metrics()["set_down_error"] < 0.01 and r.metrics()["snaps"] == 1


def test_pickup_deliver_on_an_elastic_cable():
    """The same task on a stretchy cable (k = 2e4 N/m, c = 100 N s/m): the tension rises through
    the lift-off instead of an impulse (no snaps), its peak within 1.5 m_L g; the load slides to
    rest on its spot (friction alone once the cable is unstretched) and is DELIVERED."""
    data = load("pickup-deliver-flc").model_dump()
    data["cable"] = {"model": "elastic", "stiffness": 2e4, "damping": 100.0}
    r = slung.simulate(Scenario.from_dict(data))
    m = r.metrics()
    assert r.status is slung.SimStatus.DELIVERED, r.message
    assert m["snaps"] == 0 and ML * G < m["lift_off_tension_max"] <= 1.5 * ML * G
    assert m["set_down_error"] <= 0.1 and m["tension_min"] >= 0.0
