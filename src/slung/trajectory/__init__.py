"""Reference trajectories: position, velocity, acceleration and yaw as functions of time.

Contract: a :class:`Reference` is a table of C2 segments (``segments.py``, evaluated inside the
compiled loop into the 12 entries of ``REF_NAMES``) plus its hover windows; the builders
(``hold``, ``route``, ``square``, ``eight``) make one. Depends on nothing but numpy and numba."""

from slung.trajectory.reference import LAND_DEPTH, Reference, eight, hold, route, square
from slung.trajectory.segments import REF_NAMES

__all__ = ["LAND_DEPTH", "REF_NAMES", "Reference", "eight", "hold", "route", "square"]
