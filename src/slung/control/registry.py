"""The one list of the built-in controllers. Its order is their ``kind`` integer, which the
compiled loop's dispatch (``control/dispatch.py``) switches on; a test checks the two agree.

To add a built-in: a module with its kernel step, gains, spec (``ControllerSpec`` subclass with
``build``), parameter builder and ``signals`` (see ``flc.py``); one entry here; one branch in
``dispatch.py``. A controller of one's own needs none of this: docs/controllers.md.
"""

from __future__ import annotations

from slung.control.base import EXTERNAL
from slung.control.fault_tolerant import FaultTolerantController, FTCSpec
from slung.control.flc import FLCController, FLCSpec
from slung.control.hover import HoverController, HoverSpec
from slung.control.nnflc import NNFLCController, NNFLCSpec
from slung.control.relaxed_hover import RelaxedHoverController, RelaxedSpec

__all__ = ["BUILTINS", "SPECS", "kind_of"]

BUILTINS = (
    (HoverSpec, HoverController),
    (FLCSpec, FLCController),
    (NNFLCSpec, NNFLCController),
    (FTCSpec, FaultTolerantController),
    (RelaxedSpec, RelaxedHoverController),
)
"""(scenario spec, controller class) of each built-in, in ``kind`` order."""

SPECS = tuple(spec for spec, _ in BUILTINS)
"""The ``[controller]`` table types, for the scenario schema's union."""


def kind_of(controller: object) -> int:
    """The dispatch integer of a built-in controller; ``EXTERNAL`` for any other object."""
    for i, (_, cls) in enumerate(BUILTINS):
        if type(controller) is cls:
            return i
    return EXTERNAL
