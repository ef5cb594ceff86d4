"""Controllers: the contract (``base``), the built-ins (one module each, listed once in
``registry``), the compiled loop's dispatch (``dispatch``) and the anti-swing reference shaper.
Sits above the plant and below the scenario schema that assembles the built-ins' specs."""

from slung.control.base import Controller, ControllerSpec
from slung.control.compiled import CompiledController
from slung.control.flc import FLCController, FLCGains
from slung.control.hover import HoverController, HoverGains
from slung.control.nnflc import NNFLCController, NNFLCGains, NNGains

__all__ = [
    "CompiledController",
    "Controller",
    "ControllerSpec",
    "FLCController",
    "FLCGains",
    "HoverController",
    "HoverGains",
    "NNFLCController",
    "NNFLCGains",
    "NNGains",
]
