"""An LQR designed in python-control on slung's linearized plant, flown in slung.simulate as a
user controller and compared with the FLC (docs/interop.md). Run: python examples/lqr_hover.py"""

from __future__ import annotations

import math

import numpy as np

import slung
from slung.bench.lqr import LQRController  # u = u_hover - K (x - x_ref), K from control.lqr
from slung.scenarios.schema import Scenario, load


def compare(duration: float = 20.0) -> dict[str, dict[str, float]]:
    """Hover at 5 m, released 0.5 m off with the load swung 0.2 rad: LQR against the FLC."""
    data = load("hover").model_dump()
    data.update(duration=duration)
    data["initial"].update(position=(0.5, 0.0, 5.0), load_angles=(0.2, 0.0))
    sc = Scenario.from_dict(data)
    out = {}
    for name, controller in (("LQR", LQRController(sc.params)), ("FLC", None)):
        scenario = sc if controller else Scenario.from_dict({**data, "controller": {"kind": "flc"}})
        r = slung.simulate(scenario, controller=controller)
        late = r.time > duration - 5.0
        out[name] = {
            "status_ok": float(r.status.ok),
            "final_error_m": float(r.metrics()["final_error"]),
            "swing_last5s_deg": math.degrees(float(np.max(np.hypot(r["phiL"][late], r["thetaL"][late])))),
            "swing_rms_deg": math.degrees(r.metrics()["swing_rms"]),
        }
    return out


if __name__ == "__main__":
    for name, m in compare().items():
        print(name, {k: round(v, 4) for k, v in m.items()})
