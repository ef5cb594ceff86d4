"""Analysis on top of the controllers and results: the anti-swing's linear closed-loop analysis
(``antiswing``) and the NN-FLC's true inner-loop terms along a run (``nn``)."""

from slung.analysis.antiswing import (
    closed_loop_response,
    closed_loop_root,
    closed_loop_roots,
    decay_rate,
    pendulum_response,
    pendulum_root,
    stability_map,
)
from slung.analysis.nn import inner_dynamics, learning_metrics, learning_target

__all__ = [
    "closed_loop_response",
    "closed_loop_root",
    "closed_loop_roots",
    "decay_rate",
    "inner_dynamics",
    "learning_metrics",
    "learning_target",
    "pendulum_response",
    "pendulum_root",
    "stability_map",
]
