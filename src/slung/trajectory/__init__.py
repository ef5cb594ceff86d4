"""Reference trajectories: position, velocity, acceleration and yaw as functions of time."""

from slung.trajectory.reference import LAND_DEPTH, Reference, eight, hold, route, square
from slung.trajectory.segments import REF_NAMES

__all__ = ["LAND_DEPTH", "REF_NAMES", "Reference", "eight", "hold", "route", "square"]
