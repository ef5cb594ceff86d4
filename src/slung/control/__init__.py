"""Controllers: the contract, the built-in kernels and their Python wrappers."""

from slung.control.base import Controller
from slung.control.flc import FLCController, FLCGains
from slung.control.hover import HoverController, HoverGains
from slung.control.nnflc import NNFLCController, NNFLCGains, NNGains

__all__ = [
    "Controller",
    "FLCController",
    "FLCGains",
    "HoverController",
    "HoverGains",
    "NNFLCController",
    "NNFLCGains",
    "NNGains",
]
