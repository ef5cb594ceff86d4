"""Golden results of the bundled scenarios: a refactor must keep them to 1e-9.

``python tests/golden.py`` rewrites ``tests/data/golden.json``; do that only when a change is
meant to change results, and say which and why in the commit.
"""

from __future__ import annotations

import json
from pathlib import Path

GOLDEN = Path(__file__).parent / "data" / "golden.json"
KEYS = ("t_end", "rms_error", "max_error", "swing_rms", "excess_swing_rms", "time_at_thrust_limit")


def snapshot(result) -> dict:
    """Status, final state and headline metrics of a run."""
    from slung.plant import STATE_NAMES

    m = result.metrics()
    return {
        "status": result.status.name,
        "final_state": [float(result[n][-1]) for n in STATE_NAMES],
        "metrics": {k: m[k] for k in KEYS if k in m},
    }


def main() -> None:
    import slung
    from slung.scenarios.schema import bundled

    data = {name: snapshot(slung.simulate(name)) for name in bundled()}
    GOLDEN.write_text(json.dumps(data, indent=1) + "\n")
    print(f"wrote {GOLDEN} ({len(data)} scenarios)")


if __name__ == "__main__":
    main()
