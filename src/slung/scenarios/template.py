"""A scenario as a commented TOML file (``slung show``), and the field reference of
docs/scenarios.md, both generated from the schema so that they cannot drift from it."""

from __future__ import annotations

import json
from typing import Any

from pydantic import BaseModel

from slung.params import Params
from slung.plant.cable import CableSpec
from slung.scenarios.schema import (
    EightSpec,
    HoldSpec,
    InitialState,
    Limits,
    PickupSpec,
    RouteSpec,
    Scenario,
    SetDownSpec,
    SquareSpec,
)

__all__ = ["REFERENCE_BEGIN", "REFERENCE_END", "coop_toml", "reference_tables", "scenario_toml", "toml_value"]

REFERENCE_BEGIN = "<!-- fields: generated from the schema by slung.scenarios.template.reference_tables() -->"
REFERENCE_END = "<!-- end of the generated fields -->"


def toml_value(value: Any) -> str:
    """A JSON-like value as a TOML value (inline tables for dicts)."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, dict):
        inner = ", ".join(f"{_key(k)} = {toml_value(v)}" for k, v in value.items() if v is not None)
        return "{ " + inner + " }" if inner else "{}"
    if isinstance(value, list | tuple):
        return "[" + ", ".join(toml_value(v) for v in value) + "]"
    if isinstance(value, float):
        return repr(value)
    return json.dumps(value)


def _key(name: str) -> str:
    return name if name.replace("_", "").isalnum() else json.dumps(name)


def _descriptions(model: BaseModel) -> dict[str, str]:
    return {k: f.description or "" for k, f in type(model).model_fields.items()}


def _table(lines: list[str], header: str, model: BaseModel, data: dict[str, Any]) -> None:
    """``[header]`` with a line per field, its description as the comment; nested models
    become sub-tables, unset optional fields commented out."""
    lines.append(f"\n[{header}]")
    notes = _descriptions(model)
    nested = []
    data = {**({"kind": data["kind"]} if "kind" in data else {}), **data}  # the kind first
    for key, value in data.items():
        sub = getattr(model, key, None)
        if isinstance(sub, BaseModel):
            nested.append((key, sub, value))
            continue
        note = f"  # {notes.get(key)}" if notes.get(key) else ""
        if value is None:
            lines.append(f"# {key} = (unset){note}")
        else:
            lines.append(f"{_key(key)} = {toml_value(value)}{note}")
    for key, sub, value in nested:
        _table(lines, f"{header}.{key}", sub, value)


def scenario_toml(sc: Scenario) -> str:
    """Every field of ``sc`` (defaults included) as TOML, each commented with its description
    and unit; reading it back gives the same scenario."""
    data = sc.model_dump(mode="json")
    notes = _descriptions(sc)
    lines = [f"# scenario {sc.name}: every field, defaults included (SI units, angles in rad)"]
    for key, value in data.items():
        if not isinstance(value, dict) and value is not None:
            lines.append(f"{key} = {toml_value(value)}  # {notes[key]}")
    for key, value in data.items():
        if isinstance(value, dict):
            _table(lines, key, getattr(sc, key), value)
        elif value is None:
            lines.append(f"\n# [{key}]  (none)  # {notes[key]}")
    return "\n".join(lines) + "\n"


def _rows(model: type[BaseModel], skip: tuple[str, ...] = ()) -> list[str]:
    rows = []
    for name, field in model.model_fields.items():
        if name in skip:
            continue
        default = field.get_default(call_default_factory=True)
        shown = "required" if field.is_required() else toml_value(default)
        rows.append(f"| `{name}` | `{shown}` | {(field.description or '').replace('|', '/')} |")
    return rows


def reference_tables() -> str:
    """The field reference of docs/scenarios.md: ``[params]``, ``[initial]``, each
    ``[trajectory]`` kind (a route's ``pickup`` and ``set_down``), ``[cable]`` and ``[limits]``,
    with defaults and the descriptions (which carry the units)."""
    head = ["| field | default | meaning [unit] |", "| --- | --- | --- |"]
    parts = ["### `[params]` (slung.Params)", "", *head, *_rows(Params), ""]
    parts += ["### `[initial]`", "", *head, *_rows(InitialState), ""]
    for spec in (HoldSpec, RouteSpec, SquareSpec, EightSpec):
        kind = spec.model_fields["kind"].default
        summary = (spec.__doc__ or "").strip().splitlines()[0]
        parts += [f'### `[trajectory]` kind = "{kind}"', "", summary, ""]
        parts += [*head, *_rows(spec, skip=("kind",)), ""]
    for name, spec in (("pickup", PickupSpec), ("set_down", SetDownSpec)):
        summary = (spec.__doc__ or "").strip().splitlines()[0]
        parts += [f'### `[trajectory.{name}]` (kind = "route")', "", summary, "", *head, *_rows(spec), ""]
    parts += ["### `[cable]`", "", *head, *_rows(CableSpec), ""]
    parts += ["### `[limits]`", "", *head, *_rows(Limits)]
    return "\n".join(parts) + "\n"


def coop_toml(sc: Any) -> str:
    """A cooperative scenario (``slung.coop.CoopScenario``) as a TOML file with every field,
    defaults included; each vehicle a ``[[vehicles]]`` entry (its params, cables inline)."""
    data = sc.model_dump(mode="json")
    lines = [f"# cooperative scenario {sc.name}: every field (docs/cooperative.md)"]
    for key, value in data.items():
        if not isinstance(value, dict | list) and value is not None:
            lines.append(f"{_key(key)} = {toml_value(value)}")
    for key, value in data.items():
        if isinstance(value, dict):
            lines.append(f"\n[{key}]")
            for k, v in value.items():
                if v is not None:
                    lines.append(f"{_key(k)} = {toml_value(v)}")
    for v in data["vehicles"]:
        lines.append("\n[[vehicles]]")
        for k, val in v.items():
            if val is not None:
                lines.append(f"{_key(k)} = {toml_value(val)}")
    return "\n".join(lines) + "\n"
