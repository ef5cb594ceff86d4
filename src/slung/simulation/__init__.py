"""The simulation layer: the compiled loop, ``simulate`` (prepare -> run -> collect), results,
statuses' verdicts and metrics.

Contract: :func:`prepare` turns a validated scenario into the flat arrays of one run
(:class:`~slung.simulation.run.Prepared`), :func:`run` advances them in the compiled loop
(``loop.py``), :func:`collect` builds the :class:`~slung.simulation.result.Result`;
:func:`simulate` is the three in a row. Nothing below this layer imports it.
"""

from slung.simulation.result import Result, load_result
from slung.simulation.run import (
    build_controller,
    build_reference,
    initial_state,
    simulate,
    task_verdict,
)

__all__ = [
    "Result",
    "build_controller",
    "build_reference",
    "initial_state",
    "load_result",
    "simulate",
    "task_verdict",
]
