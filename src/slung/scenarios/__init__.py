"""Scenarios: the TOML schema (``schema``, pydantic, unknown keys rejected) and the bundled
files (``bundled/*.toml``); ``load(name_or_path)`` reads one. Sits above the controllers and
trajectories (whose specs it assembles) and below the simulation layer that runs it."""

from slung.scenarios.schema import Scenario, ScenarioError, bundled, describe_bundled, load

__all__ = ["Scenario", "ScenarioError", "bundled", "describe_bundled", "load"]
