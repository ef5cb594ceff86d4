"""Several vehicles carrying one point payload (plant.cooperative): µs per 1 ms RK4 step of the
open-loop model for n = 1, 3, 6 vehicles in a symmetric hover (the cables' tensions solved
together every derivative evaluation).

Run:  python benchmarks/bench_cooperative.py   (open loop, then the bundled scenarios closed loop)
Prints figures only (speed lives in benchmarks, not in tests).
"""

from __future__ import annotations

import math
import time

import numpy as np

STEPS = 100_000


def formation(n: int, m_P: float = 1.5, alpha: float = 0.5, L: float = 2.0):
    """n vehicles evenly around the payload, each tilted and torqued into equilibrium."""
    import slung
    from slung.plant import layout as ix
    from slung.plant.coupled import rotation_entries
    from slung.plant.model import params_array

    g = 9.81
    T = m_P * g / (n * math.cos(alpha))
    hook = np.array([0.0, 0.0, -0.1])
    from slung.plant.cooperative import C_L, C_ON, C_VEH, NC, NPAY, NPP, PP_G, PP_J, PP_M, S_Q

    P, U, Z = [], [], np.zeros(n * ix.NX + NPAY)
    Z[n * ix.NX + S_Q] = 1.0
    C = np.zeros((n, NC))
    for i in range(n):
        beta = 2 * math.pi * i / n
        sa, ca = math.sin(alpha), math.cos(alpha)
        nv = np.array([-sa * math.cos(beta), -sa * math.sin(beta), -ca])
        p = params_array(slung.Params(L=L, hook_offset=tuple(hook)))
        p[ix.P_LOAD] = 0.0
        f = p[ix.P_M] * g * np.array([0.0, 0.0, 1.0]) - T * nv
        b3 = f / np.linalg.norm(f)
        phi, theta = math.asin(-b3[1]), math.atan2(b3[0], b3[2])
        R = np.array(rotation_entries(phi, theta, 0.0)).reshape(3, 3)
        Z[i * ix.NX : i * ix.NX + 3] = -L * nv - R @ hook
        Z[i * ix.NX + ix.PHI], Z[i * ix.NX + ix.THETA] = phi, theta
        P.append(p)
        C[i, C_VEH], C[i, C_L], C[i, C_ON] = i, L, 1.0
        U.append([np.linalg.norm(f), *(-np.cross(hook, R.T @ (T * nv)))])
    pp = np.zeros(NPP)
    pp[PP_M], pp[PP_G], pp[PP_J : PP_J + 3] = m_P, g, 1.0
    return Z, np.array(U), np.array(P), C, pp


def main() -> None:
    from slung.plant.cooperative import coop_rk4, scratch_size

    print("slung cooperative-transport model benchmark (dt = 1 ms, open loop, one-sided cables)")
    for n in (1, 3, 6):
        Z, U, P, C, pp = formation(n)
        T, w = np.zeros(n), np.zeros(scratch_size(n, n))
        coop_rk4(Z, U, np.zeros(n), P, C, pp, False, 1e-3, 10, T, w)  # compile
        best = math.inf
        for _ in range(3):
            t0 = time.perf_counter()
            coop_rk4(Z, U, np.zeros(n), P, C, pp, False, 1e-3, STEPS, T, w)
            best = min(best, (time.perf_counter() - t0) / STEPS * 1e6)
        print(f"  {n} vehicle(s) + payload: {best:6.3f} us/step ({best / n:5.3f} per vehicle, "
              f"{1e3 / best:,.0f}x real time)")  # fmt: skip


def closed_loop() -> None:
    """The bundled cooperative scenarios end to end (controllers, mixer, RK4, events, log): µs per
    1 ms step, per vehicle, and the real-time factor."""
    from slung.coop import bundled_coop, load_coop, simulate_coop
    from slung.coop.schema import CoopScenario

    print("closed loop, the bundled scenarios (cooperative controller / decentralized baseline):")
    for name in bundled_coop():
        sc = load_coop(name)
        for kind in ("cooperative", "decentralized"):
            data = sc.model_dump()
            data["controller"]["kind"] = kind
            s = CoopScenario.from_dict(data)
            simulate_coop(s)  # compile, warm
            best = math.inf
            for _ in range(3):
                t0 = time.perf_counter()
                r = simulate_coop(s)
                best = min(best, time.perf_counter() - t0)
            steps = r.counters["t_end"] / s.dt
            us = best / steps * 1e6
            n = len(s.vehicles)
            print(f"  {name:22s} {kind:13s} n={n}: {us:6.3f} us/step ({us / n:5.3f} per vehicle, "
                  f"{r.counters['t_end'] / best:,.0f}x real time, {r.status.name})")  # fmt: skip


if __name__ == "__main__":
    main()
    closed_loop()
