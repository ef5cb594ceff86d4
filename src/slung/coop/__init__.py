"""Cooperative transport: several vehicles and cables carrying one payload (docs/cooperative.md).

Public API: :class:`CoopScenario` and :func:`load_coop` (scenarios), :func:`simulate_coop` and
:class:`CoopResult` (runs), :func:`bundled_coop` (the bundled scenarios)."""

from slung.coop.run import CoopResult, simulate_coop
from slung.coop.schema import CoopScenario, bundled_coop, is_cooperative, load_coop

__all__ = ["CoopResult", "CoopScenario", "bundled_coop", "is_cooperative", "load_coop", "simulate_coop"]
