"""Lockstep lanes, a prototype: L runs of the coupled plant advanced together by RK4 in a
structure-of-arrays layout (state X[i, lane]), so that the compiler may vectorize across runs,
against the per-run kernel (``plant.integrate.rk4_step``) flying the same L runs one by one.

Run:  python benchmarks/bench_lanes.py
Prints figures only; nothing here is asserted. The lane kernel is generated from the plant's
own derivative (``plant.coupled.deriv_h``: its body inside a loop over the lanes, x[i] read as
X[i, lane]), so both compute the same model in the same order of operations; the benchmark
checks that they agree and reports whether LLVM emitted packed (SIMD) double arithmetic.
"""

from __future__ import annotations

import inspect
import re
import textwrap

import numba
import numpy as np
from bench_engine import _best  # the best of five wall times (this folder's own helper)
from numba import njit

from slung.params import Params
from slung.plant import coupled
from slung.plant import layout as ix
from slung.plant.integrate import rk4_step
from slung.plant.model import hover_input, params_array
from slung.plant.rotors import net_rotor_momentum

STEPS = 5_000
DT = 1e-3


def _lane_deriv_source() -> str:
    """deriv_h's body run for each lane: x[i] -> X[i, l], u[i] -> U[i, l], out[i] -> OUT[i, l]."""
    src = textwrap.dedent(inspect.getsource(coupled.deriv_h.py_func))
    body = src.split('"""', 2)[2]  # after the docstring
    body = re.sub(r"\bx\[([^\]]+)\]", r"X[\1, l]", body)
    body = re.sub(r"\bu\[([^\]]+)\]", r"U[\1, l]", body)
    body = re.sub(r"\bout\[([^\]]+)\]", r"OUT[\1, l]", body)
    body = body.replace("h_rot", "H[l]")
    body = re.sub(r"return 0\.0\n", "T[l] = 0.0\n        continue\n", body)
    body = re.sub(r"return (n0 \* .*)\n", r"T[l] = \1\n", body)
    lines = "\n".join("    " + line if line.strip() else line for line in body.splitlines())
    return f"def deriv_lanes(X, U, H, p, OUT, T):\n    for l in range(X.shape[1]):\n{lines}\n"


def _compile_lanes():
    ns = dict(vars(coupled))
    exec(_lane_deriv_source(), ns)  # the plant's own source, transformed above
    deriv_lanes = njit(error_model="numpy")(ns["deriv_lanes"])

    @njit(error_model="numpy")
    def rk4_lanes(X, U, H, p, dt, n, K1, K2, K3, K4, XT, T):
        nx, nl = X.shape
        for _ in range(n):
            deriv_lanes(X, U, H, p, K1, T)
            for i in range(nx):
                for l in range(nl):
                    XT[i, l] = X[i, l] + 0.5 * dt * K1[i, l]
            deriv_lanes(XT, U, H, p, K2, T)
            for i in range(nx):
                for l in range(nl):
                    XT[i, l] = X[i, l] + 0.5 * dt * K2[i, l]
            deriv_lanes(XT, U, H, p, K3, T)
            for i in range(nx):
                for l in range(nl):
                    XT[i, l] = X[i, l] + dt * K3[i, l]
            deriv_lanes(XT, U, H, p, K4, T)
            for i in range(nx):
                for l in range(nl):
                    X[i, l] = X[i, l] + dt / 6.0 * (K1[i, l] + 2.0 * K2[i, l] + 2.0 * K3[i, l] + K4[i, l])

    return rk4_lanes


@njit(error_model="numpy")
def _per_run(X, U, H, p, dt, n, xn, k1, k2, k3, k4, xt):
    """The same L runs, each advanced alone by the engine's rk4_step."""
    nx, nl = X.shape
    x = np.empty(nx)
    u = np.empty(4)
    for l in range(nl):
        for i in range(nx):
            x[i] = X[i, l]
        for i in range(4):
            u[i] = U[i, l]
        for _ in range(n):
            rk4_step(x, u, H[l], p, dt, xn, k1, k2, k3, k4, xt)
            for i in range(nx):
                x[i] = xn[i]
        for i in range(nx):
            X[i, l] = x[i]


def _states(lanes: int) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    pr = Params()
    p = params_array(pr)
    rng = np.random.default_rng(1)
    X = np.zeros((ix.NX, lanes))
    X[ix.Z] = 5.0
    for i in (ix.PHI, ix.THETA, ix.PHIL, ix.THETAL):
        X[i] = rng.uniform(-0.2, 0.2, lanes)
    U = np.repeat(hover_input(pr)[:, None], lanes, axis=1) * rng.uniform(0.98, 1.02, (4, lanes))
    H = np.array([net_rotor_momentum(p, *U[:, l]) for l in range(lanes)])
    return p, X, np.ascontiguousarray(U), H


def _measure(rk4_lanes, lanes: int) -> tuple[float, float, float]:
    """(s in lanes, s one by one, max |difference|) of ``lanes`` runs of STEPS steps."""
    p, X0, U, H = _states(lanes)
    T = np.zeros(lanes)

    def lanes_run(n: int) -> np.ndarray:
        X = X0.copy()
        rk4_lanes(X, U, H, p, DT, n, *(np.zeros((ix.NX, lanes)) for _ in range(5)), T)
        return X

    def alone(n: int) -> np.ndarray:
        X = X0.copy()
        _per_run(X, U, H, p, DT, n, *(np.zeros(ix.NX) for _ in range(6)))
        return X

    lanes_run(2), alone(2)  # compile
    diff = float(np.max(np.abs(lanes_run(STEPS) - alone(STEPS))))
    return _best(lambda: lanes_run(STEPS)), _best(lambda: alone(STEPS)), diff


def main() -> None:
    rk4_lanes = _compile_lanes()
    print("lockstep lanes prototype: coupled plant with load, open loop, RK4 at 1 ms")
    print(f"  numba {numba.__version__}, SVML (vector sin/cos): {numba.config.USING_SVML}")
    for lanes in (4, 8, 16):
        t_lanes, t_run, diff = _measure(rk4_lanes, lanes)
        per = lanes * STEPS
        print(
            f"  {lanes:2d} lanes: {t_lanes / per * 1e9:6.1f} ns per run-step in lanes, "
            f"{t_run / per * 1e9:6.1f} ns per run alone ({t_run / t_lanes:.2f}x); "
            f"max |difference| after {STEPS} steps {diff:.1e}"
        )
    asm = rk4_lanes.inspect_asm(rk4_lanes.signatures[0])
    packed = len(re.findall(r"\b(vmulpd|vaddpd|vsubpd|vdivpd|vfmadd\w*pd|mulpd|addpd|subpd|divpd)\b", asm))
    scalar = len(re.findall(r"\b(vmulsd|vaddsd|vsubsd|vdivsd|mulsd|addsd|subsd|divsd)\b", asm))
    print(f"  lane kernel's machine code: {packed} packed double ops, {scalar} scalar double ops")


if __name__ == "__main__":
    main()
