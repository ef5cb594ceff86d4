"""Independent reference implementation: n quadrotors + one rigid payload + m cables.

numpy only; no project imports.  Written from the equations below, not from project code.

Generalised velocity (per body, stacked vehicles 0..n-1 then the payload):
    nu_b = (v_b [world, 3], w_b [body axes, 3])
Mass matrix (block diagonal):  M_b = diag(m_b * I3, diag(I_b))
Free (cable-less) generalised force:
    vehicle : f_v = u R e3 - m g e3 ;          f_w = tau - w x (I w)
    payload : f_v = -m g e3 - kd|v-wind|(v-wind) ; f_w = -W x (J W) - k_W W

Cable k (vehicle i, payload P):
    h = x_i + R_i H_i ,  a = r_P + R_P s_k ,  d = a - h ,  n = d/|d|
    d_dot = v_P + R_P (W x s) - v_i - R_i (w_i x H)
    n.d_dot = G_k nu   with rows
        vehicle i : linear -n^T ,  angular (n_bi x H)^T     (n_bi = R_i^T n)
        payload   : linear +n^T ,  angular (s x n_bP)^T     (n_bP = R_P^T n)
    The cable force (+T n on the hook, -T n at a) equals the generalised force -G_k^T T_k
    (torques H x (R_i^T T n) and s x (R_P^T (-T n)) about the CGs, body axes).
    d_ddot = G_k nu_dot + R_P (W x (W x s)) - R_i (w_i x (w_i x H))
    Constraint acceleration (half of d^2|d|^2/dt^2 divided by |d|):
        acc_k = n.d_ddot + |d_dot|^2/|d| = G_k nu_dot + c_k,
        c_k   = n.(R_P(W x (W x s)) - R_i(w_i x (w_i x H))) + |d_dot|^2/|d|
    With nu_dot = M^-1 (f - G^T T):   acc = b - A T,  A = G M^-1 G^T (PSD),  b = G M^-1 f + c.

Unilateral (default): for taut cables (|d| >= L(1-1e-6), "on"):
    T >= 0,  acc <= 0,  T * acc = 0        (LCP  w = A T - b >= 0, T >= 0, w.T = 0)
    i.e. a tensioned cable keeps d^2|d|^2/dt^2 = 0; an untensioned one must not be
    stretching (acc <= 0, the distance decelerates towards slack).
    NOTE: the brief wrote ">= 0" for the T = 0 case; that sign would allow the cable to
    stretch with zero tension, so the physically meaningful "acc <= 0" is used here.
    Solved exactly by enumerating the active subsets of the taut cables (smallest first).
Bilateral: every "on" cable: acc = 0 (A T = b, least squares / pseudo-inverse), T any sign.
Slack or "off" cables: T = 0.

Kinematics: vehicle ZYX Euler rates, payload q_dot = 1/2 q (x) (0, W) using the normalised q.
"""

import itertools

import numpy as np

E3 = np.array([0.0, 0.0, 1.0])
TAUT_TOL = 1e-6
NV = 16
NP = 13


# ----------------------------------------------------------------------------- helpers
def euler_R(phi, theta, psi):
    """R = Rz(psi) Ry(theta) Rx(phi), body -> world."""
    cf, sf = np.cos(phi), np.sin(phi)
    ct, st = np.cos(theta), np.sin(theta)
    cp, sp = np.cos(psi), np.sin(psi)
    Rz = np.array([[cp, -sp, 0], [sp, cp, 0], [0, 0, 1.0]])
    Ry = np.array([[ct, 0, st], [0, 1.0, 0], [-st, 0, ct]])
    Rx = np.array([[1.0, 0, 0], [0, cf, -sf], [0, sf, cf]])
    return Rz @ Ry @ Rx


def quat_R(q):
    """Rotation matrix (body -> world) of the unit quaternion q = (w, x, y, z)."""
    w, x, y, z = q
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
            [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
            [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
        ]
    )


def quat_mul(a, b):
    """Hamilton product a (x) b."""
    a0, av = a[0], np.asarray(a[1:])
    b0, bv = b[0], np.asarray(b[1:])
    return np.concatenate([[a0 * b0 - av @ bv], a0 * bv + b0 * av + np.cross(av, bv)])


def _unpack(Z, vehicles):
    """Returns list of vehicle dicts (x, R, v, w, eul) and payload dict (r, R, v, W, q)."""
    Z = np.asarray(Z, dtype=float)
    n = len(vehicles)
    vs = []
    for i in range(n):
        s = Z[NV * i : NV * (i + 1)]
        vs.append(
            dict(x=s[0:3].copy(), eul=s[3:6].copy(), R=euler_R(*s[3:6]), v=s[8:11].copy(), w=s[11:14].copy())
        )
    p = Z[NV * n : NV * n + NP]
    q = p[6:10] / np.linalg.norm(p[6:10])
    pl = dict(r=p[0:3].copy(), v=p[3:6].copy(), q=q, R=quat_R(q), W=p[10:13].copy())
    return vs, pl


def _mass_inv(vehicles, payload):
    """Diagonal of M^-1, length 6(n+1)."""
    d = []
    for veh in vehicles:
        d += [1.0 / veh["m"]] * 3 + [1.0 / c for c in veh["I"]]
    d += [1.0 / payload["m"]] * 3 + [1.0 / c for c in payload["J"]]
    return np.array(d)


def _cable_geometry(vs, pl, vehicles, cables):
    """Per cable: dist, n, d_dot, G row (6(n+1),), bias c (without G nu_dot term)."""
    n = len(vehicles)
    N = 6 * (n + 1)
    out = []
    for cab in cables:
        i = cab["vehicle"]
        V = vs[i]
        H = np.asarray(vehicles[i]["hook"], float)
        s = np.asarray(cab["attach"], float)
        h = V["x"] + V["R"] @ H
        a = pl["r"] + pl["R"] @ s
        d = a - h
        dist = np.linalg.norm(d)
        nn = d / dist if dist > 0 else np.zeros(3)
        d_dot = pl["v"] + pl["R"] @ np.cross(pl["W"], s) - V["v"] - V["R"] @ np.cross(V["w"], H)
        G = np.zeros(N)
        G[6 * i : 6 * i + 3] = -nn
        G[6 * i + 3 : 6 * i + 6] = np.cross(V["R"].T @ nn, H)
        G[6 * n : 6 * n + 3] = nn
        G[6 * n + 3 : 6 * n + 6] = np.cross(s, pl["R"].T @ nn)
        cen = pl["R"] @ np.cross(pl["W"], np.cross(pl["W"], s)) - V["R"] @ np.cross(
            V["w"], np.cross(V["w"], H)
        )
        c = nn @ cen + (d_dot @ d_dot) / dist if dist > 0 else 0.0
        out.append(dict(dist=dist, n=nn, d_dot=d_dot, G=G, c=c, L=cab["L"], on=bool(cab.get("on", True))))
    return out


def _free_forces(vs, pl, U, vehicles, payload):
    g = payload["g"]
    f = []
    for i, veh in enumerate(vehicles):
        u, tau = U[i][0], np.asarray(U[i][1:4], float)
        I = np.asarray(veh["I"], float)
        w = vs[i]["w"]
        f.append(u * vs[i]["R"] @ E3 - veh["m"] * g * E3)
        f.append(tau - np.cross(w, I * w))
    J = np.asarray(payload["J"], float)
    W = pl["W"]
    vr = pl["v"] - np.asarray(payload.get("wind", (0, 0, 0)), float)
    f.append(-payload["m"] * g * E3 - payload["kd"] * np.linalg.norm(vr) * vr)
    f.append(-np.cross(W, J * W) - payload["k_W"] * W)
    return np.concatenate(f)


def _solve_eq(A, b):
    x, *_ = np.linalg.lstsq(A, b, rcond=None)
    return x


def _mixed_lcp(A, b, eq_idx, lcp_idx, tol=1e-9):
    """Find x with: (b - A x)_k = 0 for k in eq_idx (x free);
    for k in lcp_idx: x_k >= 0, (b - A x)_k <= 0, x_k (b - A x)_k = 0.
    Exact enumeration of active sets (smallest first). Returns x over eq_idx+lcp_idx (full m)."""
    m = len(b)
    eq_idx, lcp_idx = list(eq_idx), list(lcp_idx)
    scale = max(1.0, np.max(np.abs(b)) if m else 1.0, np.max(np.abs(A)) if m else 1.0)
    best, best_viol = None, np.inf
    for size in range(len(lcp_idx) + 1):
        for act in itertools.combinations(lcp_idx, size):
            S = eq_idx + list(act)
            x = np.zeros(m)
            if S:
                x[S] = _solve_eq(A[np.ix_(S, S)], b[S])
            r = b - A @ x  # residual accelerations/velocities
            viol = 0.0
            if S:
                viol = max(viol, np.max(np.abs(r[S])))  # solvability (singular A)
            if act:
                viol = max(viol, np.max(-x[list(act)]))  # x >= 0
            inact = [k for k in lcp_idx if k not in act]
            if inact:
                viol = max(viol, np.max(r[inact]))  # r <= 0
            if viol <= tol * scale:
                return x
            if viol < best_viol:
                best, best_viol = x, viol
    return best if best is not None else np.zeros(m)


# ----------------------------------------------------------------------------- API
def reference_deriv(Z, U, vehicles, cables, payload, bilateral=False):
    """Z: 1-D array, n*16 + 13. U: (n, 4) of (u, tau_x, tau_y, tau_z).
    Returns (dZ, T).  See the module docstring for the equations:
      m v_dot = u R e3 - m g e3 + sum_k T_k n_k ;  I w_dot = tau - w x I w + sum_k H x (R^T T_k n_k)
      m_P v_dot = -m_P g e3 - kd|v-wind|(v-wind) - sum_k T_k n_k
      J W_dot = -W x J W - k_W W + sum_k s_k x (R_P^T (-T_k n_k))
    T from the LCP (unilateral) or the equality system (bilateral)."""
    Z = np.asarray(Z, dtype=float)
    U = np.atleast_2d(np.asarray(U, dtype=float))
    n, m = len(vehicles), len(cables)
    g = payload["g"]
    vs, pl = _unpack(Z, vehicles)
    Minv = _mass_inv(vehicles, payload)
    f = _free_forces(vs, pl, U, vehicles, payload)
    geo = _cable_geometry(vs, pl, vehicles, cables)

    T = np.zeros(m)
    if bilateral:
        act = [k for k in range(m) if geo[k]["on"]]
    else:
        act = [k for k in range(m) if geo[k]["on"] and geo[k]["dist"] >= geo[k]["L"] * (1 - TAUT_TOL)]
    if act:
        G = np.array([geo[k]["G"] for k in act])
        c = np.array([geo[k]["c"] for k in act])
        A = G @ (Minv[:, None] * G.T)
        b = G @ (Minv * f) + c
        if bilateral:
            T[act] = _solve_eq(A, b)
        else:
            T[act] = _mixed_lcp(A, b, [], list(range(len(act))))

    # Newton-Euler with the tensions applied as explicit forces/torques.
    dZ = np.zeros_like(Z)
    Fv = [np.zeros(3) for _ in range(n)]
    Mv = [np.zeros(3) for _ in range(n)]
    FP, MP = np.zeros(3), np.zeros(3)
    for k, cab in enumerate(cables):
        if T[k] == 0.0:
            continue
        i = cab["vehicle"]
        F = T[k] * geo[k]["n"]
        H = np.asarray(vehicles[i]["hook"], float)
        s = np.asarray(cab["attach"], float)
        Fv[i] += F
        Mv[i] += np.cross(H, vs[i]["R"].T @ F)
        FP -= F
        MP += np.cross(s, pl["R"].T @ (-F))
    for i, veh in enumerate(vehicles):
        V = vs[i]
        phi, th, _ = V["eul"]
        p, q, r = V["w"]
        I = np.asarray(veh["I"], float)
        u, tau = U[i][0], U[i][1:4]
        o = NV * i
        dZ[o : o + 3] = V["v"]
        dZ[o + 3] = p + (q * np.sin(phi) + r * np.cos(phi)) * np.tan(th)
        dZ[o + 4] = q * np.cos(phi) - r * np.sin(phi)
        dZ[o + 5] = (q * np.sin(phi) + r * np.cos(phi)) / np.cos(th)
        dZ[o + 8 : o + 11] = (u * V["R"] @ E3 + Fv[i]) / veh["m"] - g * E3
        dZ[o + 11 : o + 14] = (tau - np.cross(V["w"], I * V["w"]) + Mv[i]) / I
    o = NV * n
    J = np.asarray(payload["J"], float)
    W = pl["W"]
    vr = pl["v"] - np.asarray(payload.get("wind", (0, 0, 0)), float)
    dZ[o : o + 3] = pl["v"]
    dZ[o + 3 : o + 6] = (FP - payload["kd"] * np.linalg.norm(vr) * vr) / payload["m"] - g * E3
    dZ[o + 6 : o + 10] = 0.5 * quat_mul(pl["q"], np.concatenate([[0.0], W]))
    dZ[o + 10 : o + 13] = (-np.cross(W, J * W) - payload["k_W"] * W + MP) / J
    return dZ, T


def reference_snap(Z, vehicles, cables, payload, snapping, e=0.0):
    """Impulsive snap.  nu+ = nu- - M^-1 G^T J ;  vel+ = G nu+ = vel- - A J, A = G M^-1 G^T.
      snapping ("on") cables : vel+_k = -e vel-_k            (equality, J_k from the solve)
      taut non-snapping      : J_k >= 0, vel+_k <= 0, J_k vel+_k = 0   (enumerated LCP)
      slack / off            : J_k = 0
    (vel = n.d_dot.)  Vehicle angular velocity updated in body axes with I^-1, payload with J^-1.
    Positions and attitudes unchanged.  Returns (Z_after, J)."""
    Z = np.asarray(Z, dtype=float)
    n, m = len(vehicles), len(cables)
    vs, pl = _unpack(Z, vehicles)
    Minv = _mass_inv(vehicles, payload)
    geo = _cable_geometry(vs, pl, vehicles, cables)
    snapping = [bool(x) for x in snapping]
    eq = [k for k in range(m) if geo[k]["on"] and snapping[k]]
    lcp = [
        k
        for k in range(m)
        if geo[k]["on"] and not snapping[k] and geo[k]["dist"] >= geo[k]["L"] * (1 - TAUT_TOL)
    ]
    idx = eq + lcp
    Jimp = np.zeros(m)
    Zout = Z.copy()
    if not idx:
        return Zout, Jimp
    G = np.array([geo[k]["G"] for k in idx])
    vel = np.array([geo[k]["n"] @ geo[k]["d_dot"] for k in idx])
    target = np.zeros(len(idx))
    target[: len(eq)] = -e * vel[: len(eq)]
    A = G @ (Minv[:, None] * G.T)
    b = vel - target  # vel+ - target = b - A J
    x = _mixed_lcp(A, b, list(range(len(eq))), list(range(len(eq), len(idx))))
    Jimp[idx] = x
    dnu = -Minv * (G.T @ x)
    for i in range(n):
        o = NV * i
        Zout[o + 8 : o + 11] += dnu[6 * i : 6 * i + 3]
        Zout[o + 11 : o + 14] += dnu[6 * i + 3 : 6 * i + 6]
    o = NV * n
    Zout[o + 3 : o + 6] += dnu[6 * n : 6 * n + 3]
    Zout[o + 10 : o + 13] += dnu[6 * n + 3 : 6 * n + 6]
    return Zout, Jimp


def reference_energy(Z, vehicles, payload):
    """E = sum_b [ 1/2 m |v|^2 + 1/2 w.(I w) + m g z ]  (vehicles: w body rates, I principal;
    payload: W body rates, J_P)."""
    vs, pl = _unpack(Z, vehicles)
    g = payload["g"]
    E = 0.0
    for V, veh in zip(vs, vehicles):
        I = np.asarray(veh["I"], float)
        E += 0.5 * veh["m"] * V["v"] @ V["v"] + 0.5 * V["w"] @ (I * V["w"]) + veh["m"] * g * V["x"][2]
    J = np.asarray(payload["J"], float)
    E += (
        0.5 * payload["m"] * pl["v"] @ pl["v"] + 0.5 * pl["W"] @ (J * pl["W"]) + payload["m"] * g * pl["r"][2]
    )
    return float(E)


# ----------------------------------------------------------------------------- self-check
def _make_Z(veh_states, pay_state):
    Z = []
    for x, eul, v, w in veh_states:
        Z += list(x) + list(eul) + [0, 0] + list(v) + list(w) + [0, 0]
    r, v, q, W = pay_state
    Z += list(r) + list(v) + list(q) + list(W)
    return np.array(Z, float)


def _rk4(Z, U, veh, cab, pay, dt, bil):
    f = lambda z: reference_deriv(z, U, veh, cab, pay, bilateral=bil)[0]
    k1 = f(Z)
    k2 = f(Z + dt / 2 * k1)
    k3 = f(Z + dt / 2 * k2)
    k4 = f(Z + dt * k3)
    return Z + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)


if __name__ == "__main__":
    np.set_printoptions(precision=6, suppress=True)
    g = 9.81
    pay = dict(m=0.5, J=(0.01, 0.012, 0.015), kd=0.0, k_W=0.0, wind=(0, 0, 0), g=g)
    q0 = (1.0, 0, 0, 0)

    # 1) single vehicle hover, load straight below
    veh1 = [dict(m=1.2, I=(0.02, 0.02, 0.04), hook=(0, 0, -0.1))]
    cab1 = [dict(vehicle=0, L=1.0, attach=(0, 0, 0.05), on=True)]
    Z1 = _make_Z([((0, 0, 0), (0, 0, 0), (0, 0, 0), (0, 0, 0))], ((0, 0, -1.15), (0, 0, 0), q0, (0, 0, 0)))
    U1 = np.array([[(1.2 + 0.5) * g, 0, 0, 0]])
    dZ, T = reference_deriv(Z1, U1, veh1, cab1, pay)
    print("[1] T =", T, " expected m_P g =", 0.5 * g, " max|dZ| =", np.abs(dZ).max())

    # 2) symmetric 3-vehicle hover, vehicles tilted to balance their cable exactly
    nveh, rho, rs, zh, L = 3, 0.8, 0.2, 1.0, None
    L = np.hypot(rho - rs, zh)
    cosA = zh / L
    Texp = pay["m"] * g / (nveh * cosA)
    vehs, cabs, states, U = [], [], [], []
    for k in range(nveh):
        th = 2 * np.pi * k / nveh
        mk, Ik, Hk = 1.0, np.array([0.02, 0.021, 0.04]), np.array([0, 0, -0.1])
        hpt = np.array([rho * np.cos(th), rho * np.sin(th), zh])
        s = np.array([rs * np.cos(th), rs * np.sin(th), 0.0])
        nk = (s - hpt) / np.linalg.norm(s - hpt)
        F = mk * g * E3 - Texp * nk  # thrust vector needed
        fh = F / np.linalg.norm(F)
        phi, theta = -np.arcsin(fh[1]), np.arctan2(fh[0], fh[2])  # psi = 0
        R = euler_R(phi, theta, 0.0)
        x = hpt - R @ Hk
        tau = -np.cross(Hk, R.T @ (Texp * nk))
        vehs.append(dict(m=mk, I=tuple(Ik), hook=tuple(Hk)))
        cabs.append(dict(vehicle=k, L=float(L), attach=tuple(s), on=True))
        states.append((x, (phi, theta, 0.0), (0, 0, 0), (0, 0, 0)))
        U.append([np.linalg.norm(F), *tau])
    Z3 = _make_Z(states, ((0, 0, 0), (0, 0, 0), q0, (0, 0, 0)))
    U3 = np.array(U)
    dZ, T = reference_deriv(Z3, U3, vehs, cabs, pay)
    print("[2] T =", T, " expected m_P g/(3 cos a) =", Texp, " max|dZ| =", np.abs(dZ).max())
    dZb, Tb = reference_deriv(Z3, U3, vehs, cabs, pay, bilateral=True)
    print("    bilateral T =", Tb)

    # 3) kinematic consistency: G nu vs finite difference of |d|, and acc vs FD of d^2|d|^2/dt^2
    rng = np.random.default_rng(0)
    Zr = Z3.copy()
    for i in range(3):
        Zr[16 * i + 8 : 16 * i + 14] = rng.normal(size=6) * 0.5
        Zr[16 * i + 3 : 16 * i + 6] += rng.normal(size=3) * 0.1
    Zr[48 + 3 : 48 + 6] = rng.normal(size=3) * 0.3
    Zr[48 + 10 : 48 + 13] = rng.normal(size=3)
    Zr[48 + 6 : 48 + 10] = np.array([0.98, 0.1, -0.1, 0.12]) / np.linalg.norm([0.98, 0.1, -0.1, 0.12])
    Ur = U3 + rng.normal(size=U3.shape) * 0.2
    dZ, T = reference_deriv(Zr, Ur, vehs, cabs, pay, bilateral=True)

    def sq(z):
        vs_, pl_ = _unpack(z, vehs)
        return np.array(
            [
                np.sum(
                    (
                        pl_["r"]
                        + pl_["R"] @ np.array(c["attach"])
                        - vs_[c["vehicle"]]["x"]
                        - vs_[c["vehicle"]]["R"] @ np.array(vehs[c["vehicle"]]["hook"])
                    )
                    ** 2
                )
                for c in cabs
            ]
        )

    h = 1e-3
    Zp, Zm = _rk4(Zr, Ur, vehs, cabs, pay, h, True), _rk4(Zr, Ur, vehs, cabs, pay, -h, True)
    d1 = (sq(Zp) - sq(Zm)) / (2 * h)
    d2 = (sq(Zp) - 2 * sq(Zr) + sq(Zm)) / h**2
    geo = _cable_geometry(*_unpack(Zr, vehs), vehs, cabs)
    d1a = np.array([2 * gk["d_dot"] @ (gk["dist"] * gk["n"]) for gk in geo])
    print("[3] d|d|^2/dt  analytic", d1a, " FD", d1)
    print("    d2|d|^2/dt2 with bilateral T (should be ~0):", d2, " T =", T)

    # 4) energy conservation of a spinning, free-falling pair (u = 0) with a taut cable
    Z4 = Z1.copy()
    Z4[16 + 3 : 16 + 6] = (1.5, 0.0, 0.0)  # payload moving sideways -> swings/spins
    U4 = np.array([[0.0, 0, 0, 0]])
    E0 = reference_energy(Z4, veh1, pay)
    z, Tmin = Z4.copy(), np.inf
    for _ in range(2000):
        z = _rk4(z, U4, veh1, cab1, pay, 1e-3, False)
        Tmin = min(Tmin, reference_deriv(z, U4, veh1, cab1, pay)[1][0])
    print("[4] energy E0 =", E0, " E(2 s) =", reference_energy(z, veh1, pay), " min T =", Tmin)

    # 5) snap: 1 vehicle, payload falling away (n.d_dot > 0); e=0 -> 0 after, e=1 energy kept
    Z5 = Z1.copy()
    Z5[16 + 3 : 16 + 6] = (0.3, 0.1, -2.0)
    Z5[16 + 10 : 16 + 13] = (0.5, -0.4, 0.2)
    for e in (0.0, 1.0):
        Za, Jk = reference_snap(Z5, veh1, cab1, pay, [True], e=e)
        gb = _cable_geometry(*_unpack(Z5, veh1), veh1, cab1)[0]
        ga = _cable_geometry(*_unpack(Za, veh1), veh1, cab1)[0]
        P0 = veh1[0]["m"] * Z5[8:11] + pay["m"] * Z5[19:22]
        P1 = veh1[0]["m"] * Za[8:11] + pay["m"] * Za[19:22]
        print(
            f"[5] e={e}: J={Jk}, n.d_dot before {gb['n'] @ gb['d_dot']:.6f} after {ga['n'] @ ga['d_dot']:.6f},"
            f" dE={reference_energy(Za, veh1, pay) - reference_energy(Z5, veh1, pay):.3e},"
            f" |dP|={np.linalg.norm(P1 - P0):.2e}"
        )
    # taut non-snapping cable moving apart -> gets impulse to stop; approaching -> J = 0
    Za, Jk = reference_snap(Z5, veh1, cab1, pay, [False])
    ga = _cable_geometry(*_unpack(Za, veh1), veh1, cab1)[0]
    print("    taut non-snapping, separating: J =", Jk, " after n.d_dot =", ga["n"] @ ga["d_dot"])
    Z6 = Z5.copy()
    Z6[16 + 5] = +2.0
    Z6[16 + 10 : 16 + 13] = 0
    Za, Jk = reference_snap(Z6, veh1, cab1, pay, [False])
    print("    taut non-snapping, approaching: J =", Jk)
