"""Wind: the ``[wind]`` schema (``spec``), turbulence spectra and their exact discretization
(``turbulence``), and the field a run flies in, at the vehicle and at the load (``field``).

Contract: :class:`WindField` turns a validated spec into a parameter array and a table, and
``field.write_wind`` (compiled) writes the air velocity at the vehicle and at the load into the
plant array's disturbance slots each step. Imports only the plant layout."""

from slung.wind.field import WindField
from slung.wind.spec import GustSpec, TurbulenceSpec, WindSpec

__all__ = ["GustSpec", "TurbulenceSpec", "WindField", "WindSpec"]
