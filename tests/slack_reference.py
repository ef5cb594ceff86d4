"""Independent reference model: rigid-body vehicle + point load on a slack-able cable.

Written from the physics description only (no code from the package under test).

Conventions (z up, SI):
  * Vehicle CG position ``xi`` and velocity ``v`` in world axes, ZYX Euler angles
    ``(phi, theta, psi)`` with ``R = Rz(psi) Ry(theta) Rx(phi)`` (body -> world),
    body rates ``w = (p, q, r)``.
  * Hook at ``R_H`` (body frame, from the CG), world position ``h = xi + R R_H``.
  * Load: point mass at ``r_L``; ``d = r_L - h``, ``n = d/|d|``.
  * Cable slack while ``|d| < L`` (no force), taut while ``|d| = L`` with tension
    ``T >= 0`` (on the load ``-T n``, on the vehicle ``+T n`` at the hook).

Taut phase: maximal coordinates.  Every acceleration is affine in ``T``:
      v_dot  = a_v0 + T n / m
      w_dot  = alpha0 + T I^-1 c,          c = R_H x n_B, n_B = R^T n
      vL_dot = -g e3 - T n / m_L
  so with ``a_rel0 = a_L0 - a_v0 - R(alpha0 x R_H) - R(w x (w x R_H))`` and
  ``d_dot = vL - h_dot`` the constraint d^2|d|/dt^2 = 0, i.e.
      n . d_ddot + (|d_dot|^2 - (n . d_dot)^2)/|d| = 0,
  gives  T = mu * (n . a_rel0 + (|d_dot|^2 - (n . d_dot)^2)/|d|),
  1/mu = 1/m_L + 1/m + c^T I^-1 c   (n . R((I^-1 c) x R_H) = c . I^-1 c).
  (On the constraint manifold n . d_dot = 0 and this is the same as
  d . d_ddot + |d_dot|^2 = 0.)

Events (solve_ivp event location, DOP853, rtol 1e-12 / atol 1e-13 by default):
  * slack -> taut:  |d| - L crosses 0 upward.  Impulse J = (1+e) mu v_rel,
    v_rel = (vL - h_dot) . n > 0; afterwards taut if e == 0 (or the post-impact
    approach speed is below ``zeno_speed``) and the tension needed is >= 0,
    otherwise slack.
  * taut -> slack:  T crosses 0 downward (recorded with impulse 0).

Sampling: a sample at exactly an event time reports the state *after* the event
(right-continuous).  ``taut`` is the mode of the phase the sample lies in.
"""

from __future__ import annotations

import numpy as np
from scipy.integrate import solve_ivp

E3 = np.array([0.0, 0.0, 1.0])

# state layout
_XI = slice(0, 3)
_V = slice(3, 6)
_EUL = slice(6, 9)
_W = slice(9, 12)
_RL = slice(12, 15)
_VL = slice(15, 18)


# ---------------------------------------------------------------------------
# kinematics helpers
# ---------------------------------------------------------------------------
def rot_zyx(phi: float, theta: float, psi: float) -> np.ndarray:
    """R = Rz(psi) @ Ry(theta) @ Rx(phi), body -> world."""
    cf, sf = np.cos(phi), np.sin(phi)
    ct, st = np.cos(theta), np.sin(theta)
    cp, sp = np.cos(psi), np.sin(psi)
    rz = np.array([[cp, -sp, 0.0], [sp, cp, 0.0], [0.0, 0.0, 1.0]])
    ry = np.array([[ct, 0.0, st], [0.0, 1.0, 0.0], [-st, 0.0, ct]])
    rx = np.array([[1.0, 0.0, 0.0], [0.0, cf, -sf], [0.0, sf, cf]])
    return rz @ ry @ rx


def euler_rates(phi: float, theta: float, w: np.ndarray) -> np.ndarray:
    """ZYX Euler angle rates from body rates (p, q, r)."""
    p, q, r = w
    cf, sf = np.cos(phi), np.sin(phi)
    ct, tt = np.cos(theta), np.tan(theta)
    return np.array(
        [
            p + sf * tt * q + cf * tt * r,
            cf * q - sf * r,
            (sf * q + cf * r) / ct,
        ]
    )


class _Model:
    def __init__(self, params: dict, inputs, restitution: float):
        self.m = float(params["m"])
        self.I = np.diag([float(params["Ixx"]), float(params["Iyy"]), float(params["Izz"])])
        self.Iinv = np.diag(1.0 / np.diag(self.I))
        self.g = float(params["g"])
        self.k_t = float(params.get("k_t", 0.0))
        self.k_r = float(params.get("k_r", 0.0))
        self.m_L = float(params["m_L"])
        self.L = float(params["L"])
        self.RH = np.asarray(params["hook"], dtype=float).reshape(3)
        u, tp, tq, tr = (float(x) for x in inputs)
        self.u = u
        self.tau = np.array([tp, tq, tr])
        self.e = float(restitution)
        if not 0.0 <= self.e <= 1.0:
            raise ValueError("restitution must be in [0, 1]")

    # -- geometry ---------------------------------------------------------
    def geometry(self, y):
        R = rot_zyx(*y[_EUL])
        w = y[_W]
        h = y[_XI] + R @ self.RH
        h_dot = y[_V] + R @ np.cross(w, self.RH)
        d = y[_RL] - h
        dist = np.linalg.norm(d)
        n = d / dist
        d_dot = y[_VL] - h_dot
        return R, h, h_dot, d, dist, n, d_dot

    def inv_mu(self, R, n):
        nB = R.T @ n
        c = np.cross(self.RH, nB)
        return 1.0 / self.m_L + 1.0 / self.m + c @ self.Iinv @ c, c

    # -- free (cable-less) accelerations -----------------------------------
    def free_acc(self, y, R):
        v, w = y[_V], y[_W]
        a_v0 = (-self.m * self.g * E3 + self.u * (R @ E3) - self.k_t * v) / self.m
        alpha0 = self.Iinv @ (self.tau - self.k_r * w - np.cross(w, self.I @ w))
        a_L0 = -self.g * E3
        return a_v0, alpha0, a_L0

    def tension(self, y):
        """Tension that keeps |d| = L at state y (may be negative)."""
        R, h, h_dot, d, dist, n, d_dot = self.geometry(y)
        w = y[_W]
        a_v0, alpha0, a_L0 = self.free_acc(y, R)
        a_rel0 = a_L0 - a_v0 - R @ np.cross(alpha0, self.RH) - R @ np.cross(w, np.cross(w, self.RH))
        nd = n @ d_dot
        centripetal = (d_dot @ d_dot - nd * nd) / dist
        imu, _ = self.inv_mu(R, n)
        return (n @ a_rel0 + centripetal) / imu

    # -- right-hand side -----------------------------------------------------
    def rhs(self, t, y, taut: bool):
        R = rot_zyx(*y[_EUL])
        w = y[_W]
        a_v, alpha, a_L = self.free_acc(y, R)
        if taut:
            T = self.tension(y)
            _, _, _, _, _, n, _ = self.geometry(y)
            nB = R.T @ n
            a_v = a_v + T * n / self.m
            alpha = alpha + self.Iinv @ np.cross(self.RH, T * nB)
            a_L = a_L - T * n / self.m_L
        dy = np.empty(18)
        dy[_XI] = y[_V]
        dy[_V] = a_v
        dy[_EUL] = euler_rates(y[6], y[7], w)
        dy[_W] = alpha
        dy[_RL] = y[_VL]
        dy[_VL] = a_L
        return dy

    # -- impulse ---------------------------------------------------------------
    def apply_impulse(self, y, J):
        R, _, _, _, _, n, _ = self.geometry(y)
        y = y.copy()
        y[_VL] -= J * n / self.m_L
        y[_V] += J * n / self.m
        y[_W] += self.Iinv @ np.cross(self.RH, J * (R.T @ n))
        return y

    def v_rel(self, y):
        _, _, _, _, _, n, d_dot = self.geometry(y)
        return float(n @ d_dot)


def _energy_y(model: _Model, y) -> float:
    v, w, vL = y[_V], y[_W], y[_VL]
    ke = 0.5 * model.m * v @ v + 0.5 * w @ model.I @ w + 0.5 * model.m_L * vL @ vL
    pe = model.m * model.g * y[2] + model.m_L * model.g * y[14]
    return float(ke + pe)


def _pack(vehicle0: dict, load0: dict) -> np.ndarray:
    y = np.empty(18)
    y[_XI] = vehicle0["position"]
    y[_V] = vehicle0["velocity"]
    y[_EUL] = vehicle0["attitude"]
    y[_W] = vehicle0["rates"]
    y[_RL] = load0["position"]
    y[_VL] = load0["velocity"]
    return y


# ---------------------------------------------------------------------------
# main simulation
# ---------------------------------------------------------------------------
def simulate_pair_detailed(
    params: dict,
    vehicle0: dict,
    load0: dict,
    inputs,
    restitution: float,
    times,
    *,
    rtol: float = 1e-12,
    atol: float = 1e-13,
    max_step: float = 0.01,
    zeno_speed: float = 1e-9,
    max_events: int = 10000,
) -> dict:
    """As :func:`simulate_pair`, plus ``event_details``: a list of dicts with
    ``time, kind, impulse, v_rel, mu, state_before, state_after`` (18-vectors:
    xi, v, euler, w, r_L, v_L) and ``tension_after`` for each event."""
    model = _Model(params, inputs, restitution)
    times = np.asarray(times, dtype=float)
    if times.ndim != 1 or times.size == 0:
        raise ValueError("times must be a non-empty 1-D array")
    if np.any(np.diff(times) < 0):
        raise ValueError("times must be increasing")
    t_end = float(times[-1])
    y = _pack(vehicle0, load0)

    _, _, _, _, dist0, _, _ = model.geometry(y)
    if dist0 > model.L * (1 + 1e-9):
        raise ValueError("initial cable length exceeds L")
    taut = False  # the brief: slack at the start

    events: list = []
    details: list = []
    segments: list = []  # (t0, t1, dense_sol, taut)

    v_gate = 1e-11  # m/s

    def ev_slack(t, yy):  # slack phase: |d| - L reaching 0 from below while separating
        _, _, _, _, dist, n_, d_dot = model.geometry(yy)
        # Gate on the separation speed: a phase that starts in contact (|d| = L right
        # after a bounce or a slack event, with n.d_dot <= 0) must not report the
        # rounding noise of |d| - L near its start as a root.  A real upward
        # crossing of |d| = L has n.d_dot > 0 around it, where this is continuous.
        if n_ @ d_dot <= v_gate:
            return -1.0
        return dist - model.L

    ev_slack.terminal = True
    ev_slack.direction = 1.0

    def ev_taut(t, yy):  # taut phase: tension reaching 0 from above
        return model.tension(yy)

    ev_taut.terminal = True
    ev_taut.direction = -1.0

    t = 0.0
    n_events = 0
    while t < t_end:
        ev = ev_taut if taut else ev_slack
        sol = solve_ivp(
            lambda tt, yy: model.rhs(tt, yy, taut),
            (t, t_end),
            y,
            method="DOP853",
            rtol=rtol,
            atol=atol,
            max_step=max_step,
            events=ev,
            dense_output=True,
        )
        if not sol.success:
            raise RuntimeError(sol.message)
        if sol.status == 1 and len(sol.t_events[0]) > 0:
            te = float(sol.t_events[0][0])
            ye = np.array(sol.y_events[0][0], dtype=float)
        else:
            te = t_end
            ye = sol.y[:, -1].copy()
        segments.append((t, te, sol.sol, taut))
        if te >= t_end:
            t = te
            y = ye
            break
        n_events += 1
        if n_events > max_events:
            raise RuntimeError("too many events (chattering?)")

        R, _, _, _, _, n, _ = model.geometry(ye)
        imu, _ = model.inv_mu(R, n)
        mu = 1.0 / imu
        if taut:
            # tension reached zero -> slack, no impulse
            events.append((te, "slack", 0.0))
            details.append(
                dict(
                    time=te,
                    kind="slack",
                    impulse=0.0,
                    v_rel=model.v_rel(ye),
                    mu=mu,
                    state_before=ye.copy(),
                    state_after=ye.copy(),
                    tension_after=model.tension(ye),
                )
            )
            taut = False
            # project the load onto |d| = L, n.d_dot = 0 (removes integration drift,
            # ~1e-14) so that the slack phase starts exactly in contact
            _, h_, _, _, _, n_, d_dot_ = model.geometry(ye)
            y = ye.copy()
            y[_RL] = h_ + model.L * n_
            y[_VL] = ye[_VL] - (n_ @ d_dot_) * n_
        else:
            vr = model.v_rel(ye)
            if vr > 0.0:
                e_eff = model.e
                if vr * model.e <= zeno_speed:
                    e_eff = 0.0  # cut off an infinite (Zeno) bounce sequence
                J = (1.0 + e_eff) * vr * mu
            else:
                if vr < -1e-9:  # cannot happen with the gated event function
                    raise RuntimeError(f"contact event while approaching (v_rel={vr}) at t={te}")
                e_eff = 0.0
                J = 0.0  # grazing contact
            y_after = model.apply_impulse(ye, J)
            T_after = model.tension(y_after)
            if e_eff == 0.0:
                taut = bool(T_after >= 0.0)
            else:
                taut = False
            if J > 0.0 or taut:
                events.append((te, "taut", float(J)))
                details.append(
                    dict(
                        time=te,
                        kind="taut",
                        impulse=float(J),
                        v_rel=vr,
                        mu=mu,
                        state_before=ye.copy(),
                        state_after=y_after.copy(),
                        tension_after=T_after,
                    )
                )
            y = y_after
        t = te

    # ---- sampling -----------------------------------------------------------
    n = times.size
    Y = np.empty((n, 18))
    taut_s = np.zeros(n, dtype=bool)
    k = 0
    for i, ti in enumerate(times):
        while k < len(segments) - 1 and ti >= segments[k][1]:
            k += 1
        t0, t1, dsol, tt = segments[k]
        Y[i] = dsol(min(max(ti, t0), t1))
        taut_s[i] = tt
    return dict(
        position=Y[:, _XI].copy(),
        velocity=Y[:, _V].copy(),
        attitude=Y[:, _EUL].copy(),
        rates=Y[:, _W].copy(),
        load_position=Y[:, _RL].copy(),
        load_velocity=Y[:, _VL].copy(),
        taut=taut_s,
        events=events,
        event_details=details,
        state=Y,
    )


def simulate_pair(
    params: dict,
    vehicle0: dict,
    load0: dict,
    inputs: tuple[float, float, float, float],
    restitution: float,
    times: np.ndarray,
) -> dict:
    """Reference simulation of the vehicle/load pair; see module docstring.

    Returns numpy arrays sampled at ``times``: position, velocity, attitude (ZYX),
    rates, load_position, load_velocity (all (n, 3)), taut ((n,) bool), and
    ``events``: list of (time, kind, impulse), kind in {"taut", "slack"}.
    """
    out = simulate_pair_detailed(params, vehicle0, load0, inputs, restitution, times)
    keys = ("position", "velocity", "attitude", "rates", "load_position", "load_velocity", "taut", "events")
    return {k: out[k] for k in keys}


# ---------------------------------------------------------------------------
# conserved quantities
# ---------------------------------------------------------------------------
def _state_from(state: dict, i=None) -> np.ndarray:
    """Accept an 18-vector, or a dict of per-sample arrays (with index i) or of single vectors."""
    if not isinstance(state, dict):
        return np.asarray(state, dtype=float).reshape(18)

    def g(k):
        a = np.asarray(state[k], dtype=float)
        return a[i] if (i is not None and a.ndim == 2) else a

    y = np.empty(18)
    y[_XI] = g("position")
    y[_V] = g("velocity")
    y[_EUL] = g("attitude")
    y[_W] = g("rates")
    y[_RL] = g("load_position")
    y[_VL] = g("load_velocity")
    return y


def energy(params: dict, state, i=None) -> float:
    """Total energy: vehicle translational + rotational + load kinetic + m g z + m_L g z_L.

    ``state`` is a result dict of :func:`simulate_pair` (pass the sample index ``i``),
    a dict of single vectors with the same keys, or an 18-vector."""
    model = _Model(params, (0, 0, 0, 0), 0.0)
    return _energy_y(model, _state_from(state, i))


def linear_momentum(params: dict, state, i=None) -> np.ndarray:
    y = _state_from(state, i)
    return float(params["m"]) * y[_V] + float(params["m_L"]) * y[_VL]


def angular_momentum(params: dict, state, i=None) -> np.ndarray:
    """About the pair's centre of mass, world axes."""
    y = _state_from(state, i)
    m, mL = float(params["m"]), float(params["m_L"])
    I = np.diag([float(params["Ixx"]), float(params["Iyy"]), float(params["Izz"])])
    rc = (m * y[_XI] + mL * y[_RL]) / (m + mL)
    R = rot_zyx(*y[_EUL])
    return m * np.cross(y[_XI] - rc, y[_V]) + R @ I @ y[_W] + mL * np.cross(y[_RL] - rc, y[_VL])


def cable_length(params: dict, state, i=None) -> float:
    y = _state_from(state, i)
    R = rot_zyx(*y[_EUL])
    h = y[_XI] + R @ np.asarray(params["hook"], dtype=float)
    return float(np.linalg.norm(y[_RL] - h))


def tension(params: dict, state, inputs, i=None) -> float:
    """Tension the constraint would need at this state (negative -> would slacken)."""
    return _Model(params, inputs, 0.0).tension(_state_from(state, i))


# ---------------------------------------------------------------------------
# self-checks
# ---------------------------------------------------------------------------
if __name__ == "__main__":
    np.set_printoptions(precision=6, suppress=False)
    base = dict(
        m=2.0,
        Ixx=0.0159,
        Iyy=0.0159,
        Izz=0.03,
        g=9.81,
        k_t=0.0,
        k_r=0.0,
        m_L=1.0,
        L=2.0,
        hook=(0.03, -0.02, -0.1),
    )

    def oblique_start():
        veh = dict(
            position=(0.0, 0.0, 5.0),
            velocity=(0.3, -0.2, 0.1),
            attitude=(0.1, -0.15, 0.4),
            rates=(0.5, -0.3, 0.8),
        )
        load = dict(position=(0.4, 0.3, 3.6), velocity=(1.5, 2.0, -1.0))
        return veh, load

    fails = []

    def check(name, val, tol):
        ok = abs(val) <= tol
        print(f"  {'OK ' if ok else 'BAD'} {name}: {val:.3e} (tol {tol:.0e})")
        if not ok:
            fails.append(name)

    # ---- 1. e = 1, elastic snap ------------------------------------------------
    for g in (0.0, 9.81):
        p = dict(base, g=g)
        veh, load = oblique_start()
        ts = np.linspace(0.0, 2.0, 401)
        out = simulate_pair_detailed(p, veh, load, (0, 0, 0, 0), 1.0, ts)
        print(f"[1] e=1, g={g}: events = {[(round(a, 9), b, round(c, 9)) for a, b, c in out['events']]}")
        snaps = [d for d in out["event_details"] if d["kind"] == "taut"]
        assert snaps, "expected a snap"
        for d in snaps:
            Eb, Ea = energy(p, d["state_before"]), energy(p, d["state_after"])
            check(
                f"energy rel change across snap at t={d['time']:.6f}",
                (Ea - Eb) / abs(Eb) if Eb else Ea - Eb,
                1e-12,
            )
            dP = linear_momentum(p, d["state_after"]) - linear_momentum(p, d["state_before"])
            check("linear momentum change across snap", np.linalg.norm(dP), 1e-12)
            dH = angular_momentum(p, d["state_after"]) - angular_momentum(p, d["state_before"])
            if g == 0.0:
                check("angular momentum change across snap", np.linalg.norm(dH), 1e-12)
            vb = _Model(p, (0, 0, 0, 0), 1.0).v_rel(d["state_before"])
            va = _Model(p, (0, 0, 0, 0), 1.0).v_rel(d["state_after"])
            check("v_rel_after + e v_rel_before", va + vb, 1e-12)
        E = np.array([energy(p, out, i) for i in range(ts.size)])
        check(
            "energy rel drift over 2 s (samples)", np.max(np.abs(E - E[0])) / abs(E[0] if E[0] else 1.0), 1e-9
        )
        P = np.array([linear_momentum(p, out, i) for i in range(ts.size)])
        grav = -(p["m"] + p["m_L"]) * g * ts[:, None] * E3[None, :]
        check("linear momentum vs gravity impulse over 2 s", np.max(np.abs(P - P[0] - grav)), 1e-9)
        if g == 0.0:
            H = np.array([angular_momentum(p, out, i) for i in range(ts.size)])
            check("angular momentum drift over 2 s", np.max(np.abs(H - H[0])), 1e-9)

    # ---- 2. e = 0, plastic snap ------------------------------------------------
    for g in (0.0, 9.81):
        p = dict(base, g=g)
        veh, load = oblique_start()
        ts = np.linspace(0.0, 2.0, 401)
        out = simulate_pair_detailed(p, veh, load, (0, 0, 0, 0), 0.0, ts)
        print(f"[2] e=0, g={g}: events = {[(round(a, 9), b, round(c, 9)) for a, b, c in out['events']]}")
        d = [x for x in out["event_details"] if x["kind"] == "taut"][0]
        Eb, Ea = energy(p, d["state_before"]), energy(p, d["state_after"])
        # mu from the brief's formula, computed independently of the model code
        yb = d["state_before"]
        R = rot_zyx(*yb[_EUL])
        RH = np.asarray(p["hook"])
        dd = yb[_RL] - (yb[_XI] + R @ RH)
        nn = dd / np.linalg.norm(dd)
        c = np.cross(RH, R.T @ nn)
        Iinv = np.diag(1 / np.array([p["Ixx"], p["Iyy"], p["Izz"]]))
        meff = 1.0 / (1.0 / p["m"] + c @ Iinv @ c)
        mu = 1.0 / (1.0 / p["m_L"] + 1.0 / meff)
        hdot = yb[_V] + R @ np.cross(yb[_W], RH)
        vr = (yb[_VL] - hdot) @ nn
        dE_expected = 0.5 * mu * vr**2
        print(
            f"    v_rel={vr:.9f}  m_eff={meff:.9f}  mu={mu:.9f}  J={d['impulse']:.9f}  "
            f"dE={Eb - Ea:.12f}  1/2 mu v^2={dE_expected:.12f}"
        )
        check("(dE - 1/2 mu v_rel^2)/dE", (Eb - Ea - dE_expected) / dE_expected, 1e-11)
        check("J - mu v_rel", d["impulse"] - mu * vr, 1e-12)
        # taut-phase checks: length held, energy conserved while taut
        i_t = np.where(out["taut"])[0]
        Ls = np.array([cable_length(p, out, i) for i in i_t])
        check("max | |d| - L | while taut", np.max(np.abs(Ls - p["L"])) if Ls.size else 0.0, 1e-9)
        # energy within one taut phase
        segs = []
        for i in i_t:
            if segs and i == segs[-1][-1] + 1:
                segs[-1].append(i)
            else:
                segs.append([i])
        for s in segs:
            E = np.array([energy(p, out, i) for i in s])
            check(
                f"energy drift within taut phase ({len(s)} samples)",
                np.max(np.abs(E - E[0])) / abs(E[0] if E[0] else 1),
                1e-9,
            )
        for x in out["event_details"]:
            if x["kind"] == "slack":
                check(f"tension at slack event t={x['time']:.6f}", x["tension_after"], 1e-8)

    # ---- 3. vertical drop -------------------------------------------------------
    p = dict(base, hook=(0.0, 0.0, -0.1))
    m, mL, g, L = p["m"], p["m_L"], p["g"], p["L"]
    veh = dict(position=(0.0, 0.0, 10.0), velocity=(0, 0, 0), attitude=(0, 0, 0), rates=(0, 0, 0))
    hang = np.array([0.0, 0.0, 10.0 - 0.1 - L])
    load = dict(position=tuple(hang + [0, 0, 0.5]), velocity=(0, 0, 0))
    u = (m + mL) * g
    ts = np.linspace(0.0, 1.5, 301)
    out = simulate_pair_detailed(p, veh, load, (u, 0, 0, 0), 0.0, ts)
    te, kind, J = out["events"][0]
    a_rel = g * (1.0 + mL / m)  # load falls at g, vehicle rises at mL g / m
    t_exp = np.sqrt(2 * 0.5 / a_rel)
    print(f"[3] vertical drop: events={out['events']}")
    print(
        f"    snap t = {te:.12f}; expected sqrt(2*0.5/(g(1+mL/m))) = {t_exp:.12f} "
        f"(pure free fall sqrt(2*0.5/g) = {np.sqrt(1 / g):.12f})"
    )
    check("snap time error", te - t_exp, 1e-10)
    J_exp = (m * mL / (m + mL)) * a_rel * t_exp
    check("J - mu v_rel (m_eff = m on the axis)", J - J_exp, 1e-9)
    d = out["event_details"][0]
    check("tension right after plastic snap - mL g", d["tension_after"] - mL * g, 1e-9)
    # afterwards: taut, both bodies at the common (COM) velocity, which is constant
    vc = (m * (mL * g / m) * t_exp + mL * (-g) * t_exp) / (m + mL)
    print(
        f"    after snap: taut={bool(out['taut'][-1])}, v={out['velocity'][-1]}, vL={out['load_velocity'][-1]}, vc={vc:.3e}"
    )
    check("vehicle vz after snap - COM velocity", out["velocity"][-1, 2] - vc, 1e-9)
    check("load vz after snap - COM velocity", out["load_velocity"][-1, 2] - vc, 1e-9)

    # ---- 4. restitution bounce sequence + slack events + drag / inputs (smoke) --
    p = dict(base, k_t=0.1, k_r=0.01)
    veh, load = oblique_start()
    ts = np.linspace(0.0, 3.0, 601)
    out = simulate_pair_detailed(p, veh, load, (25.0, 0.01, -0.02, 0.005), 0.5, ts)
    print(
        f"[4] e=0.5 with drag/inputs: {len(out['events'])} events; first few "
        f"{[(round(a, 6), b, round(c, 6)) for a, b, c in out['events'][:6]]}"
    )
    Ls = np.array([cable_length(p, out, i) for i in range(ts.size)])
    check("max(|d| - L) over run (never overstretched)", max(0.0, np.max(Ls - p["L"])), 1e-9)
    worst = 0.0
    for d in out["event_details"]:
        if d["kind"] != "taut":
            continue
        e_eff = 0.0 if d["v_rel"] * 0.5 <= 1e-9 else 0.5
        dE = energy(p, d["state_after"]) - energy(p, d["state_before"])
        worst = max(worst, abs(dE + 0.5 * (1 - e_eff**2) * d["mu"] * d["v_rel"] ** 2))
    check("max |dE + (1-e^2)/2 mu v_rel^2| over the bounces", worst, 1e-12)
    print(
        f"    taut at end: {bool(out['taut'][-1])}; kinds: "
        f"{sum(k == 'taut' for _, k, _ in out['events'])} taut, {sum(k == 'slack' for _, k, _ in out['events'])} slack"
    )

    # ---- 6. taut -> slack -> re-snap (pendulum swinging over the top) ----------
    p = dict(base, m_L=0.2, hook=(0.0, 0.0, 0.0))
    u = p["m"] * p["g"]
    veh = dict(position=(0.0, 0.0, 5.0), velocity=(0, 0, 0), attitude=(0, 0, 0), rates=(0, 0, 0))
    load = dict(position=(0.0, 0.0, 5.0 - 1.999), velocity=(7.0, 0.0, 0.0))
    ts = np.linspace(0.0, 2.0, 401)
    out = simulate_pair_detailed(p, veh, load, (u, 0, 0, 0), 0.0, ts)
    print(f"[6] swing-over: events = {[(round(a, 9), k, round(j, 9)) for a, k, j in out['events']]}")
    kinds = [k for _, k, _ in out["events"]]
    assert kinds == ["taut", "slack", "taut"], kinds
    sl = out["event_details"][1]
    check("tension at the slack event", sl["tension_after"], 1e-9)
    # vehicle stays level (hook at CG), thrust is vertical: E - u z is conserved between snaps
    W = np.array([energy(p, out, i) - u * out["position"][i, 2] for i in range(ts.size)])
    t1, t3 = out["events"][0][0], out["events"][2][0]
    mid = (ts > t1) & (ts < t3)
    check(
        "drift of E - u z between the two snaps (through the slack event)",
        np.max(np.abs(W[mid] - W[mid][0])),
        1e-9,
    )
    d3 = out["event_details"][2]
    dE = energy(p, d3["state_after"]) - energy(p, d3["state_before"])
    check(
        "second snap: dE + 1/2 mu v_rel^2 (m_eff = m)",
        dE + 0.5 * (1 / (1 / p["m_L"] + 1 / p["m"])) * d3["v_rel"] ** 2,
        1e-12,
    )
    i_t = np.where(out["taut"])[0]
    check("max | |d| - L | while taut", max(abs(cable_length(p, out, i) - p["L"]) for i in i_t), 1e-9)
    i_s = np.where(~out["taut"])[0]
    print(f"    max |d| while slack = {max(cable_length(p, out, i) for i in i_s):.12f}")

    # ---- 5. tolerance convergence (exactness ~1e-9) ----------------------------
    p = dict(base)
    veh, load = oblique_start()
    ts = np.linspace(0.0, 2.0, 201)
    ins = (20.0, 0.02, -0.01, 0.0)
    a = simulate_pair_detailed(p, veh, load, ins, 0.0, ts, rtol=1e-11, atol=1e-12)
    b = simulate_pair_detailed(p, veh, load, ins, 0.0, ts, rtol=1e-13, atol=1e-14, max_step=0.005)
    print(f"[5] events rtol 1e-11: {[(round(x, 9), k, round(j, 9)) for x, k, j in a['events']]}")
    dif = max(
        np.max(np.abs(a[k] - b[k]))
        for k in ("position", "velocity", "attitude", "rates", "load_position", "load_velocity")
    )
    check("max state difference rtol 1e-11 vs 1e-13", dif, 1e-8)
    check("event time difference", max(abs(x[0] - y[0]) for x, y in zip(a["events"], b["events"])), 1e-9)
    print("FAILED: " + ", ".join(fails) if fails else "ALL SELF-CHECKS PASSED")
