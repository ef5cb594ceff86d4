"""The "Real rotors and sensors" section of ``slung reproduce``: every controller and anti-swing
method flown on ideal and on real rotors and sensors (the same route), and the bundled sweep of
rotor lag x sensor noise that finds what each controller tolerates, with its chart."""

from __future__ import annotations

import html
import math
import os
import shutil
from collections.abc import Callable, Mapping
from pathlib import Path

import numpy as np
import xarray as xr

from slung._threads import thread_map
from slung.interface.tables import html_table, md_table
from slung.scenarios.schema import Scenario, load
from slung.status import SimStatus

__all__ = ["METHODS", "REAL_SWEEP", "real_section"]

REAL_SWEEP = "real-tolerance"
METHODS = (
    ("none", {"enabled": False}),
    ("feedback", {"enabled": True, "preset": "default"}),
    ("ZV", {"enabled": True, "method": "zv"}),
    ("ZVD", {"enabled": True, "method": "zvd"}),
    ("EI", {"enabled": True, "method": "ei"}),
)
"""The anti-swing methods compared (label, ``[antiswing]`` table)."""
CONTROLLERS = (("FLC", "flc"), ("NN-FLC", "nnflc"))
OK_STATUSES = tuple(s.name for s in SimStatus if s.ok)
INTRO = (
    "The square with the load (square-flc-load) flown by each controller with each anti-swing "
    "method, on ideal rotors and perfect state feedback and on real rotors and sensors "
    "(square-flc-load-real: 30 ms rotor lag; IMU at 1 kHz with the published noise densities, "
    "bias walks and switch-on biases; motion capture at 100 Hz; a hook encoder at 100 Hz, "
    "0.5°; the EKF feeding the controller and the anti-swing). Tracking error RMS [m], excess "
    "swing RMS [°] (swing beyond the quasi-static angle), peak swing [°]; estimate errors are "
    "the RMS of estimate minus truth over the flight. Model and sources: docs/sensing.md."
)

START_ERROR = {
    "position": (0.01, -0.01, 3.01), "attitude": (0.017, -0.017, 0.017), "rates": (0.05, -0.05, 0.05),
    "load_angles": (0.017, -0.017), "load_rates": (0.05, -0.05),
}  # fmt: skip
"""A start off by about the EKF's initial error (1 cm, 1 deg, 0.05 rad/s): a control run."""


def _controls() -> dict[str, dict]:
    """The two control runs of the NN-FLC: true-state feedback from a start off by the EKF's
    initial error, and the EKF with the network's learning off."""
    from slung.simulation import simulate

    real = load("square-nnflc-load-real").model_dump()
    truth = {k: v for k, v in real.items() if k not in ("sensors", "estimator")}
    truth.update(name="nnflc-truth-perturbed", initial=START_ERROR)
    truth["estimator"] = {"kind": "truth"}
    frozen = {**real, "name": "nnflc-real-learning-off"}
    frozen["controller"] = {"kind": "nnflc", "gains": {"nn": {"learning": "off"}}}
    out = {}
    for key, data in (("truth_perturbed", truth), ("learning_off", frozen)):
        r = simulate(Scenario.from_dict(data))
        out[key] = {"status": r.status.name, **r.metrics()}
    return out


ESTIMATED = ("x", "y", "z", "vx", "vy", "vz", "phi", "theta", "psi", "p", "q", "r",
             "phiL", "thetaL", "dphiL", "dthetaL")  # fmt: skip


def estimate_errors(flown: Mapping | None = None) -> tuple[list[str], list[list[str]]]:
    """(head, rows): the RMS of estimate minus truth of every state over the flight, for the
    bundled square on real sensors with and without the hook encoder (angles in degrees);
    ``flown``: results already simulated, by name (``slung reproduce`` has flown both)."""
    from slung.plant import layout as ix
    from slung.simulation import simulate

    head = ["scenario"] + [f"{n} [{_unit(ix.STATE.units[n])}]" for n in ESTIMATED]
    rows = []
    for name in ("square-flc-load-real", "square-flc-load-real-noencoder"):
        ds = (flown[name] if flown and name in flown else simulate(load(name))).dataset
        row = [name]
        for n in ESTIMATED:
            e = float(np.sqrt(np.mean((ds[f"{n}_est"] - ds[n]).values ** 2)))
            row.append(f"{math.degrees(e):.3g}" if "rad" in ix.STATE.units[n] else f"{e:.3g}")
        rows.append(row)
    return head, rows


def _unit(unit: str) -> str:
    return unit.replace("rad", "°")


def findings(rows: list[dict], controls: dict[str, dict], tol: dict) -> str:
    """What survives and what does not, in words, from the runs."""

    def verdict(label: str, kind: str) -> str:
        mine = [r for r in rows if r["controller"] == label]
        sweep = tol.get(f"kind={kind}", {}).values()
        if all(SimStatus[r["real"]["status"]].ok for r in mine):
            worst = max(r["real"]["excess_swing_rms"] / r["ideal"]["excess_swing_rms"] for r in mine)
            text = (
                f"{label}: every anti-swing method survives real rotors and sensors, the excess swing "
                f"at most {worst:.2f} times the ideal run's; "
            )
        else:
            lost = [r["real"] for r in mine if not SimStatus[r["real"]["status"]].ok]
            ends = ", ".join(sorted({r["status"] for r in lost}))
            t_end = max(r.get("t_end", math.nan) for r in lost)
            text = f"{label}: with the EKF it ends {ends} within {t_end:.1f} s ({len(lost)} of {len(mine)}); "
        if all(t is not None and t >= 0.08 for t in sweep):
            return text + (
                "it flies every point of the sweep (up to 80 ms of rotor lag, 4 times the published noise). "
            )
        if all(t is None for t in sweep):
            return text + "it fails at every point of the sweep, noiseless sensors included. "
        return text + "the sweep below says where it fails. "

    tp, lo = controls["truth_perturbed"], controls["learning_off"]
    return (
        verdict("FLC", "flc")
        + verdict("NN-FLC", "nnflc")
        + "Controls for the NN-FLC: on true-state feedback from a start off by the EKF's initial "
        f"error (1 cm, 1°, 0.05 rad/s) it ends {tp['status']}; with the EKF and its network's "
        f"learning off it ends {lo['status']} (RMS error {lo.get('rms_error', math.nan):.3f} m)."
    )  # fmt: skip


def _scenario(real: Scenario, ideal: Scenario, kind: str, antiswing: dict, is_real: bool) -> Scenario:
    data = (real if is_real else ideal).model_dump()
    data["controller"] = {"kind": kind}
    data["antiswing"] = antiswing
    data["name"] = f"{kind}-{antiswing.get('method', antiswing.get('preset', 'none'))}-{int(is_real)}"
    return Scenario.from_dict(data)


def _comparison() -> list[dict]:
    """One row per controller x method: ideal and real metrics, the estimate's errors."""
    from slung.simulation import simulate

    real, ideal = load("square-flc-load-real"), load("square-flc-load")
    cases = [(c, m, r) for c in CONTROLLERS for m in METHODS for r in (False, True)]

    def fly(case: tuple) -> dict:
        (_label, kind), (_method, table), is_real = case
        res = simulate(_scenario(real, ideal, kind, table, is_real))
        out = {"status": res.status.name, **res.metrics()}
        if is_real:
            ds = res.dataset
            for name in ("x", "y", "z", "phiL", "thetaL"):
                out[f"err_{name}"] = float(np.sqrt(np.mean((ds[f"{name}_est"] - ds[name]).values ** 2)))
        return out

    done = thread_map(fly, cases, os.cpu_count() or 1)
    rows = []
    for j in range(0, len(cases), 2):
        (label, _), (method, _), _ = cases[j]
        rows.append({"controller": label, "method": method, "ideal": done[j], "real": done[j + 1]})
    return rows


def _fmt(v: float | None, deg: bool = False) -> str:
    if v is None or not math.isfinite(v):
        return "—"
    return f"{math.degrees(v):.3f}" if deg else f"{v:.3f}"


def _comparison_table(rows: list[dict]) -> tuple[list[str], list[list[str]]]:
    head = ["controller", "anti-swing", "ideal: status", "RMS error", "excess swing", "peak swing",
            "real: status", "RMS error", "excess swing", "peak swing", "excess real / ideal (both ok)",
            "position est. error [m]", "swing est. error [°]"]  # fmt: skip
    body = []
    for r in rows:
        i, e = r["ideal"], r["real"]
        both_ok = e["status"] in OK_STATUSES and i["status"] in OK_STATUSES
        ratio = (
            e.get("excess_swing_rms", math.nan) / i.get("excess_swing_rms", math.nan) if both_ok else math.nan
        )
        pos = max(e.get(f"err_{n}", math.nan) for n in "xyz")
        sw = max(e.get("err_phiL", math.nan), e.get("err_thetaL", math.nan))
        body.append([
            r["controller"], r["method"], i["status"], _fmt(i.get("rms_error")),
            _fmt(i.get("excess_swing_rms"), True), _fmt(i.get("swing_peak"), True), e["status"],
            _fmt(e.get("rms_error")), _fmt(e.get("excess_swing_rms"), True), _fmt(e.get("swing_peak"), True),
            f"{ratio:.2f}" if math.isfinite(ratio) else "—", f"{pos:.4f}" if math.isfinite(pos) else "—",
            _fmt(sw, True),
        ])  # fmt: skip
    return head, body


def tolerance(ds: xr.Dataset) -> dict[str, dict[float, float | None]]:
    """Per controller and noise scale: the largest rotor time constant [s] up to which every run
    of the sweep ended ok (None: not even the ideal rotor)."""
    from slung.sweep.spec import setting_label

    out: dict[str, dict[float, float | None]] = {}
    ctrl = np.array([setting_label(v) for v in ds["controller"].values])
    taus = ds["actuators.tau_motor"].values
    noise = ds["sensors.noise_scale"].values
    ok = ds["ok"].values
    for c in dict.fromkeys(ctrl):
        out[c] = {}
        for n in sorted(set(noise.tolist())):
            best = None
            for tau in sorted(set(taus.tolist())):
                sel = (ctrl == c) & (noise == n) & (taus == tau)
                if not bool(ok[sel].all()):
                    break
                best = tau
            out[c][n] = best
    return out


def _chart(ds: xr.Dataset, path: Path) -> Path:
    """One panel per controller: ok (green) or the ending, over rotor lag x noise scale."""
    from slung.interface.plots import _plt, save_png
    from slung.sweep.spec import setting_label

    plt = _plt()
    ctrl = np.array([setting_label(v) for v in ds["controller"].values])
    names = list(dict.fromkeys(ctrl))
    taus = sorted(set(ds["actuators.tau_motor"].values.tolist()))
    noise = sorted(set(ds["sensors.noise_scale"].values.tolist()))
    fig, axes = plt.subplots(1, len(names), figsize=(4.2 * len(names), 3.6), squeeze=False)
    for ax, c in zip(axes[0], names, strict=True):
        grid = np.zeros((len(noise), len(taus)))
        for i, n in enumerate(noise):
            for j, tau in enumerate(taus):
                sel = (
                    (ctrl == c)
                    & (ds["sensors.noise_scale"].values == n)
                    & (ds["actuators.tau_motor"].values == tau)
                )
                grid[i, j] = float(ds["ok"].values[sel].mean())
        ax.imshow(grid, origin="lower", cmap="RdYlGn", vmin=0.0, vmax=1.0, aspect="auto")
        ax.set_xticks(range(len(taus)), [f"{1000 * t:.0f}" for t in taus])
        ax.set_yticks(range(len(noise)), [f"{n:g}" for n in noise])
        ax.set_xlabel("rotor time constant τ_motor [ms]")
        ax.set_ylabel("sensor noise / published")
        ax.set_title(f"{c}: status ok (green)", fontsize=10)
        for i in range(len(noise)):
            for j in range(len(taus)):
                ax.text(j, i, "ok" if grid[i, j] == 1.0 else "✗", ha="center", va="center", fontsize=8)
    fig.tight_layout()
    return save_png(fig, path, dpi=100)


def real_section(
    out: Path, progress: Callable[[int, int], None] | None = None, flown: Mapping | None = None
) -> tuple[str, str, list[Path]]:
    """Run the comparison and the tolerance sweep into ``out``; (markdown, html, figures).
    ``flown``: bundled results already simulated, by name (reused, not flown again)."""
    from slung.sweep import load_sweep_spec, run_sweep

    rows = _comparison()
    head, body = _comparison_table(rows)
    spec = load_sweep_spec(REAL_SWEEP)
    store = out / REAL_SWEEP
    if store.exists():
        shutil.rmtree(store)
    ds = run_sweep(spec, store, progress=(lambda d, f, n: progress(d, n)) if progress else None)
    chart = _chart(ds, out / "figures" / "real_tolerance.png")
    tol = tolerance(ds)
    noise = sorted({n for t in tol.values() for n in t})
    t_head = ["controller"] + [f"noise x {n:g}" for n in noise]
    names = {f"kind={k}": label for label, k in CONTROLLERS}
    t_body = [
        [names.get(c, c)] + [("—" if t[n] is None else f"{1000 * t[n]:.0f} ms") for n in noise]
        for c, t in tol.items()
    ]
    text = findings(rows, _controls(), tol)
    md = INTRO + "\n\n" + md_table(head, body) + "\n" + text + "\n"
    md += (
        f"\n### What each controller tolerates ({REAL_SWEEP})\n\nThe largest rotor time constant up to "
        "which every run ended ok, per sensor-noise scale (0, 40 and 80 ms; — : not even "
        "with ideal rotors):\n\n" + md_table(t_head, t_body)
    )
    e_head, e_rows = estimate_errors(flown)
    md += "\n### The estimate's error per state\n\nRMS of estimate minus truth over the whole flight:\n\n"
    md += md_table(e_head, e_rows)
    doc = f"<p>{html.escape(INTRO)}</p>{html_table(head, body)}<p>{html.escape(text)}</p>"
    doc += f"<h3>The estimate's error per state</h3>{html_table(e_head, e_rows)}"
    doc += f"<h3>What each controller tolerates</h3>{html_table(t_head, t_body)}"
    return md, doc, [chart]
