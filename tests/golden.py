"""Golden results of the bundled scenarios, each compared within its own measured sensitivity.

Some bundled runs are chaotic (a spinning vehicle, learning in turbulence): they amplify the
last bits in which two CPUs, libms or compilers differ, so one fixed tolerance either fails on
another machine or misses real changes on the calm runs. ``python tests/golden.py`` therefore
stores, beside each run's status, final state and headline metrics, the run's **spread**: the
largest change of each figure under perturbations at the level of rounding — the initial roll
and pitch moved by 1e-15 rad, the vehicle's mass by 2e-16 relative, and the whole run repeated
in a subprocess on another maths library and code generator (:data:`OTHER_CPU_ENV`: glibc's
libm without its FMA/AVX2 variants, numba for a generic x86-64, numpy without AVX-512). A figure
then passes when it is within ``max(floor, FACTOR × spread, the worst relative spread of its
group × |value|)`` of the golden value (groups: the final state, each quarter's RMS, the
metrics); the floor (1e-9) is what a calm run is held to.
``tests/test_scenarios_figures.py`` also checks that a 1e-6 change of one gain fails this
comparison on every bundled run that the gain acts on.

Rewrite ``tests/data/golden.json`` only when a change is meant to change results, and say
which and why in the commit.
"""

from __future__ import annotations

import copy
import json
import math
import os
import subprocess
import sys
from pathlib import Path

GOLDEN = Path(__file__).parent / "data" / "golden.json"
KEYS = ("t_end", "rms_error", "max_error", "swing_rms", "excess_swing_rms", "time_at_thrust_limit")
FACTOR = 100.0
"""Margin over the measured spread (the emulated CPU's deviation is within 3.1x the
rounding-level perturbations' on the most sensitive run, square-nnflc-load-turbulence)."""
STATE_FLOOR = (1e-9, 1e-9)
"""(relative, absolute) tolerance of a final-state entry on a run that is not sensitive."""
METRIC_FLOOR = (1e-9, 1e-12)
"""(relative, absolute) tolerance of a metric on a run that is not sensitive."""
PERTURBATIONS = ("phi", "theta", "mass")
OTHER_CPU_ENV = {
    "GLIBC_TUNABLES": "glibc.cpu.hwcaps=-AVX2,-FMA",
    "NUMBA_CPU_NAME": "generic",
    "NPY_DISABLE_CPU_FEATURES": "AVX512F AVX512CD AVX512_SKX AVX512_CLX AVX512_CNL AVX512_ICL AVX512_SPR",
}
"""Environment of the run that stands in for another machine (another libm and code generator)."""


QUARTERS = 4


def snapshot(result) -> dict:
    """Status, final state, each state's RMS over each quarter of the run (so that a change in
    a transient or in a calm stretch before a chaotic one shows) and headline metrics."""
    import numpy as np

    from slung.plant import STATE_NAMES

    m = result.metrics()
    t = np.asarray(result.time)
    part = np.minimum((QUARTERS * t / t[-1]).astype(int), QUARTERS - 1)
    rms = [
        [float(np.sqrt(np.mean(np.asarray(result[n])[part == q] ** 2))) for n in STATE_NAMES]
        for q in range(QUARTERS)
    ]
    return {
        "status": result.status.name,
        "final_state": [float(result[n][-1]) for n in STATE_NAMES],
        "quarter_rms": rms,
        "metrics": {k: m[k] for k in KEYS if k in m},
    }


def figures(snap: dict) -> dict[str, float]:
    """A snapshot's numbers by name: ``final_state.x`` …, ``q2_rms.x`` …, ``metrics.rms_error`` …"""
    from slung.plant import STATE_NAMES

    out = {f"final_state.{n}": v for n, v in zip(STATE_NAMES, snap["final_state"], strict=True)}
    for q, row in enumerate(snap["quarter_rms"]):
        out.update({f"q{q + 1}_rms.{n}": v for n, v in zip(STATE_NAMES, row, strict=True)})
    out.update({f"metrics.{k}": v for k, v in snap["metrics"].items()})
    return out


def _unflatten(values: dict[str, float], like: dict) -> dict:
    """Figures (by name, in :func:`figures` order) back into a snapshot's layout."""
    v = list(values.values())
    n = len(like["final_state"])
    quarters = [v[n * (q + 1) : n * (q + 2)] for q in range(QUARTERS)]
    return {"final_state": v[:n], "quarter_rms": quarters,
            "metrics": dict(zip(like["metrics"], v[n * (QUARTERS + 1) :], strict=True))}  # fmt: skip


def perturbed(data: dict, kind: str, rel: float = 1e-6) -> dict:
    """A scenario's tables with one small change: ``phi`` / ``theta`` (initial attitude
    ±1e-15 rad), ``mass`` (m × (1 + 2e-16)) or a gain × (1 + rel), named by its dotted path
    (``controller.gains.Kp_o``, ``controller.gains.K_v[3]``)."""
    from slung.params import Params

    d = copy.deepcopy(data)
    if kind in ("phi", "theta"):
        ini = d.setdefault("initial", {})
        att = list(ini.get("attitude", (0.0, 0.0, 0.0)))
        att[0 if kind == "phi" else 1] += 1e-15 if kind == "phi" else -1e-15
        ini["attitude"] = att
    elif kind == "mass":
        p = d.setdefault("params", {})
        p["m"] = p.get("m", Params().m) * (1.0 + 2e-16)
    elif kind.startswith("controller."):
        from slung.scenarios.schema import Scenario

        _, table, field = kind.split(".")
        field, _, index = field.rstrip("]").partition("[")
        value = getattr(getattr(Scenario.from_dict(data).controller, table), field)
        c = d.setdefault("controller", {}).setdefault(table, {})
        if index:  # one entry of a tuple gain
            i = int(index)
            c[field] = [v * (1.0 + rel) if j == i else v for j, v in enumerate(value)]
        else:
            c[field] = value * (1.0 + rel)
    else:
        raise ValueError(f"unknown perturbation {kind!r}")
    return d


def gains_of(sc) -> list[str]:
    """The controller gains a regression test may change, most telling first: the relaxed
    hover's position and altitude gains (after a rotor failure it flies most of the run), the
    outer position gain, the altitude and yaw gains, the command filter's bandwidth."""
    c = sc.controller
    names = ["controller.relaxed.kp_xy", "controller.relaxed.kp_z"] if c.kind == "relaxed" else []
    if hasattr(c.gains, "K_v"):  # the FLC family: K_v = (phi, theta, psi, z)
        names += ["controller.gains.Kp_o", "controller.gains.K_v[3]", "controller.gains.K_v[2]",
                  "controller.gains.filter_omega"]  # fmt: skip
    else:
        names += ["controller.gains.kp_xy", "controller.gains.kp_z", "controller.gains.kp_yaw"]
    return names


def tolerances(expected: dict) -> dict[str, float]:
    """Each figure's allowed absolute deviation from the golden ``expected`` entry."""
    values = figures(expected)
    spread = figures(expected["spread"])
    worst: dict[str, float] = {}  # per group (final_state, q1_rms ..., metrics)
    for k, v in values.items():
        group = k.partition(".")[0]
        worst[group] = max(worst.get(group, 0.0), spread[k] / max(1.0, abs(v)))
    out = {}
    for k, v in values.items():
        rel, abs_ = METRIC_FLOOR if k.startswith("metrics") else STATE_FLOOR
        out[k] = max(rel * abs(v), abs_, FACTOR * spread[k], worst[k.partition(".")[0]] * max(1.0, abs(v)))
    return out


def mismatches(got: dict, expected: dict) -> list[str]:
    """What in ``got`` differs from the golden ``expected`` beyond its tolerance (empty: equal)."""
    if got["status"] != expected["status"]:
        return [f"status {got['status']} != {expected['status']}"]
    tol, want, have = tolerances(expected), figures(expected), figures(got)
    if set(want) != set(have):
        return [f"figures {sorted(set(have) ^ set(want))} present in one only"]
    return [
        f"{k} = {have[k]!r}, golden {want[k]!r} ± {tol[k]:.2g}"
        for k in want
        if not abs(have[k] - want[k]) <= tol[k]
    ]


def _snapshots(data_of: dict[str, dict]) -> dict[str, dict]:
    import slung
    from slung.scenarios.schema import Scenario
    from slung.simulation.loop import general_only

    general_only()  # every kind of run: one loop (the same numbers as a variant's)
    return {name: snapshot(slung.simulate(Scenario.from_dict(d))) for name, d in data_of.items()}


def _other_cpu() -> dict[str, dict]:
    """Every bundled run's snapshot in a subprocess under :data:`OTHER_CPU_ENV`."""
    import tempfile

    with tempfile.TemporaryDirectory() as cache:  # its own compiled code, not this machine's
        env = {**os.environ, **OTHER_CPU_ENV, "NUMBA_CACHE_DIR": cache}
        done = subprocess.run([sys.executable, __file__, "--snapshots"], env=env, check=True,
                              capture_output=True, text=True)  # fmt: skip
    return json.loads(done.stdout)


def main(argv: list[str]) -> None:
    from slung.scenarios.schema import bundled, read_bundled

    sys.path.insert(0, str(Path(__file__).parent))
    data_of = {name: read_bundled(name) for name in bundled()}
    if argv == ["--snapshots"]:
        print(json.dumps(_snapshots(data_of)))
        return
    base = _snapshots(data_of)
    runs = [_snapshots({n: perturbed(d, kind) for n, d in data_of.items()}) for kind in PERTURBATIONS]
    runs.append(_other_cpu())
    out = {}
    for name, snap in base.items():
        ref = figures(snap)
        spread = dict.fromkeys(ref, 0.0)
        for run in runs:
            other = run[name]
            if other["status"] != snap["status"]:
                raise SystemExit(f"{name}: the status changes under a rounding-level perturbation")
            for k, v in figures(other).items():
                spread[k] = max(spread[k], abs(v - ref[k]))
        snap["spread"] = _unflatten(spread, snap)
        out[name] = snap
    GOLDEN.write_text(json.dumps(out, indent=1) + "\n")
    sensitive = sorted(out, key=lambda n: -max(out[n]["spread"]["metrics"].values(), default=0.0))[:5]
    print(
        f"wrote {GOLDEN} ({len(out)} scenarios); most sensitive: "
        + ", ".join(
            f"{n} ({max(out[n]['spread']['metrics'].values(), default=math.nan):.1e})" for n in sensitive
        )
    )


if __name__ == "__main__":
    main(sys.argv[1:])
