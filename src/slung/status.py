"""How a run ended: an enum whose members carry a sentence for the user."""

from __future__ import annotations

from enum import IntEnum

__all__ = ["SimStatus"]


class SimStatus(IntEnum):
    """Termination reason of a simulation. ``status.message`` explains it in one sentence."""

    COMPLETED = 0
    LANDED = 1
    CRASHED = 2
    LOAD_GROUND_STRIKE = 3
    DIVERGED = 4
    ATTITUDE_LIMIT = 5
    CABLE_LIMIT = 6
    GROUNDED = 7
    LOAD_SET_DOWN = 8
    FAULT_UNRECOVERABLE = 9
    LOST_BEFORE_DETECTION = 10
    THRUST_INFEASIBLE = 11
    TRACKING_LOST = 12
    SATURATED = 13
    DELIVERED = 14
    NOT_DELIVERED = 15

    def __str__(self) -> str:  # IntEnum would print the number
        return self.name

    @property
    def message(self) -> str:
        """One sentence for the user: what happened and, where it helps, what to try."""
        return _MESSAGES[self]

    @property
    def ok(self) -> bool:
        """True for a run whose task succeeded: it completed, landed or set its load down, and
        neither lost its reference (TRACKING_LOST) nor ran out of thrust authority (SATURATED); a
        set-down task succeeds when DELIVERED."""
        return self in (SimStatus.COMPLETED, SimStatus.LANDED, SimStatus.LOAD_SET_DOWN, SimStatus.DELIVERED)


_MESSAGES = {
    SimStatus.COMPLETED: "The run reached its end time with the vehicle airborne and in limits.",
    SimStatus.LANDED: "The vehicle touched down slowly and level: landed.",
    SimStatus.CRASHED: (
        "The vehicle hit the ground too fast or too tilted: crashed "
        "(see the touchdown limits in docs/engine.md)."
    ),
    SimStatus.LOAD_GROUND_STRIKE: (
        "The slung load hit the ground faster than limits.load_set_down_vz (with the legacy rod "
        "cable: reached the ground at all): struck."
    ),
    SimStatus.DIVERGED: (
        "The state became non-finite or unbounded: the simulation diverged "
        "(try a smaller step or gentler gains)."
    ),
    SimStatus.ATTITUDE_LIMIT: "Roll or pitch exceeded the attitude limit: the vehicle lost control.",
    SimStatus.CABLE_LIMIT: "A load angle exceeded the cable-angle limit: the load swung out of bounds.",
    SimStatus.LOAD_SET_DOWN: (
        "The slung load was set down on the ground gently (slower than limits.load_set_down_vz); "
        "the legacy rod cable cannot go slack, so the run stops here (cable.model = 'rod')."
    ),
    SimStatus.DELIVERED: (
        "The load was set down gently within the tolerance of its spot and left there on a slack "
        "cable: delivered."
    ),
    SimStatus.NOT_DELIVERED: (
        "The flight ended well, but the load was not left at rest on its set-down spot "
        "(see the status reason and the cable metrics)."
    ),
    SimStatus.FAULT_UNRECOVERABLE: (
        "After the rotor failure the fault-tolerant controller needed negative roll torque, "
        "which push-only rotors cannot give (the rotor opposite the dead one would have to "
        "reverse): the vehicle was lost. Declare that rotor reversible, or see docs/fault.md."
    ),
    SimStatus.LOST_BEFORE_DETECTION: (
        "The vehicle was lost before, or within 2 s after, the rotor failure was detected: "
        "the detection delay is longer than it can survive on three rotors."
    ),
    SimStatus.THRUST_INFEASIBLE: (
        "After the rotor failure the two rotors beside the dead one must carry the whole weight, "
        "and at thrust_max they cannot: the vehicle could not stay up (raise thrust_max)."
    ),
    SimStatus.TRACKING_LOST: (
        "The vehicle stayed farther from its reference than limits.track_max for longer than "
        "limits.track_time: it did not fly its task (the run went on to the end; see the "
        "metrics and the saturation figures for why)."
    ),
    SimStatus.SATURATED: (
        "The run ended as planned, but the mixer could not deliver the controller's command "
        "for longer than limits.saturation_time in a row (rotors at a thrust limit, yaw given "
        "up): the controller had no authority left. Raise thrust_max or use gentler gains."
    ),
    SimStatus.GROUNDED: (
        "The vehicle sank to the ground and touched down slowly while its reference was still "
        "in the air: it could not hold altitude."
    ),
}
