"""An LQR designed in python-control on slung's linearized plant, flown in slung.simulate as a
user controller and compared with the FLC (docs/interop.md). Run: python examples/lqr_hover.py"""

from __future__ import annotations

import math

import control as ct
import numpy as np

import slung
from slung.interop.control import hover_linearization, hover_state
from slung.plant import hover_input
from slung.scenarios.schema import Scenario, load


class LQR:
    """u = u_hover - K (x - x_ref), K from control.lqr on the hover linearization."""

    def __init__(self, params: slung.Params) -> None:
        lin = hover_linearization(params)
        # weights: position 1 /m^2, yaw 1, load angles 10 /rad^2, the rest small; inputs by their size
        q = np.array([1, 1, 1, 0.1, 0.1, 1, 10, 10, 0.1, 0.1, 0.1, 0.01, 0.01, 0.01, 0.1, 0.1])
        r = np.array([0.01, 1.0, 1.0, 1.0])
        self.K, _, _ = ct.lqr(lin.A, lin.B, np.diag(q), np.diag(r))
        self.u0 = hover_input(params)
        self.x0 = hover_state(params, 0.0)

    def init(self, params: slung.Params) -> np.ndarray:
        return np.zeros(0)

    def step(
        self, state: np.ndarray, t: float, x: np.ndarray, ref: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray]:
        want = self.x0.copy()
        want[0:3] = ref[0:3]  # x, y, z of the reference (state order: x, y, z, phi, theta, psi, ...)
        want[5] = ref[3]  # its yaw
        return state, self.u0 - self.K @ (x - want)


def compare(duration: float = 20.0) -> dict[str, dict[str, float]]:
    """Hover at 5 m, released 0.5 m off with the load swung 0.2 rad: LQR against the FLC."""
    data = load("hover").model_dump()
    data.update(duration=duration)
    data["initial"].update(position=(0.5, 0.0, 5.0), load_angles=(0.2, 0.0))
    sc = Scenario.from_dict(data)
    out = {}
    for name, controller in (("LQR", LQR(sc.params)), ("FLC", None)):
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
