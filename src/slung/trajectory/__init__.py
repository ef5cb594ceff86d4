"""Reference trajectories: position, velocity, acceleration and yaw as functions of time."""

from slung.trajectory.reference import Reference, hold, route
from slung.trajectory.segments import REF_NAMES

__all__ = ["REF_NAMES", "Reference", "hold", "route"]
