"""The hybrid cable's cost: µs per 1 ms step while taut (the price of watching for slack), while
slack or on the ground (free bodies), and through the bundled slack-cable tasks.

Run:  python benchmarks/bench_cable.py
Prints figures only (speed lives in benchmarks, not in tests). The taut figure is the FLC on the
square with the load, 60 s, once on the default inextensible cable (tension checked at every RK4
stage) and once on the legacy rod (no check): alternated runs, best of 5 each.
"""

from __future__ import annotations

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))

from bench_engine import flc_scenario, marginal_us_per_step


def with_cable(sc, **cable):
    from slung.scenarios.schema import Scenario

    data = sc.model_dump()
    data["cable"] = cable
    return Scenario.from_dict(data)


def with_log(sc, period):
    from slung.scenarios.schema import Scenario

    return Scenario.from_dict({**sc.model_dump(), "log_period": period})


def main() -> None:
    import slung
    from slung.scenarios.schema import load

    flc = flc_scenario()
    rod, cable = with_cable(flc, model="rod"), with_cable(flc, model="inextensible")
    print("slung hybrid-cable benchmark (dt = 1 ms, FLC, thesis vehicle, 1 kg load on 2 m)")
    best = {"rod": float("inf"), "inextensible": float("inf")}
    for _ in range(5):  # alternated, so that both see the same machine state
        for label, sc in (("rod", rod), ("inextensible", cable)):
            best[label] = min(best[label], marginal_us_per_step(slung, sc)[1])
    for label, us in best.items():
        rate = f"{1e3 / us:,.0f}x real time"
        print(f"  square with load, taut all the way, {label:<13}: {us:6.3f} us/step  ({rate})")
    extra = 100 * (best["inextensible"] / best["rod"] - 1)
    print(f"  taut-step overhead of watching for slack      : {extra:+5.1f} %")
    print("  the bundled slack-cable tasks, logged every 10 ms (end to end, result included):")
    for name in ("pickup-deliver-flc", "drop-snap", "fast-descent"):
        sc = with_log(load(name), 0.01)
        total = marginal_us_per_step(slung, sc)[0]
        print(f"    {name:<24}: {total:6.3f} us/step")


if __name__ == "__main__":
    main()
