"""The bundled scenarios (TOML files in this folder) and how to load them."""

from slung.scenario import Scenario, ScenarioError, bundled, describe_bundled, load

__all__ = ["Scenario", "ScenarioError", "bundled", "describe_bundled", "load"]
