"""Flat-array layouts, each declared once as an ordered list of ``(name, width, unit)`` fields.

The numba kernels index flat float64 arrays by integer constants. Those constants, the arrays'
sizes, the names of their entries and their units are all generated here from one declaration,
so that adding a field cannot leave an offset, a size or a name list behind::

    PLANT = Layout("plant", [("m", 1, "kg"), ("Gamma", 16, "-"), ...])
    P_M, P_GAMMA = PLANT.at("m", "Gamma")     # offsets, module constants the kernels read
    NP = PLANT.size

An array that extends another (the NN-FLC's parameters after the FLC's) is declared with
:meth:`Layout.extend`, so its fields start where the base ends. ``LAYOUTS`` lists every layout
declared, which is what the test that no two fields overlap walks.
"""

from __future__ import annotations

import itertools
from collections.abc import Iterable, Sequence
from dataclasses import dataclass

__all__ = ["LAYOUTS", "Field", "Layout"]


@dataclass(frozen=True)
class Field:
    """One field of a layout: ``width`` consecutive entries from ``offset``, in ``unit``."""

    name: str
    width: int
    unit: str
    offset: int

    @property
    def stop(self) -> int:
        """One past the field's last entry."""
        return self.offset + self.width


LAYOUTS: list[Layout] = []
"""Every layout declared so far (filled as modules are imported)."""


class Layout:
    """An ordered declaration of a flat array's fields; offsets are generated, never written."""

    def __init__(
        self, array: str, fields: Iterable[tuple[str, int] | tuple[str, int, str]], *, start: int = 0,
        base: Layout | None = None,
    ) -> None:  # fmt: skip
        self.array = array
        self.base = base
        self.fields: dict[str, Field] = dict(base.fields) if base is not None else {}
        offset = start if base is None else base.size
        self.start = start if base is None else base.start
        for spec in fields:
            name, width = spec[0], int(spec[1])
            unit = spec[2] if len(spec) > 2 else ""  # type: ignore[misc]
            if name in self.fields:
                raise ValueError(f"layout {array}: field {name!r} declared twice")
            if width < 1:
                raise ValueError(f"layout {array}: field {name!r} has width {width} < 1")
            self.fields[name] = Field(name, width, unit, offset)
            offset += width
        self.size = offset
        LAYOUTS.append(self)

    def extend(self, array: str, fields: Iterable[tuple[str, int] | tuple[str, int, str]]) -> Layout:
        """A layout holding this one's fields, then ``fields`` from this one's end."""
        return Layout(array, fields, base=self)

    def at(self, *names: str) -> tuple[int, ...] | int:
        """The offset of each named field (one int for one name)."""
        out = tuple(self.fields[n].offset for n in names)
        return out[0] if len(out) == 1 else out

    def __getitem__(self, name: str) -> slice:
        """The entries of field ``name`` as a slice."""
        f = self.fields[name]
        return slice(f.offset, f.stop)

    def __contains__(self, name: str) -> bool:
        return name in self.fields

    def __len__(self) -> int:
        return self.size - self.start

    @property
    def names(self) -> tuple[str, ...]:
        """One name per entry: the field's name, or ``name[i]`` for a field of width > 1."""
        out: list[str] = []
        for f in self.fields.values():
            out.extend([f.name] if f.width == 1 else [f"{f.name}[{i}]" for i in range(f.width)])
        return tuple(out)

    @property
    def field_names(self) -> tuple[str, ...]:
        """The fields' names in order."""
        return tuple(self.fields)

    @property
    def units(self) -> dict[str, str]:
        """Field name -> unit."""
        return {f.name: f.unit for f in self.fields.values()}

    def overlaps(self) -> list[tuple[str, str]]:
        """Pairs of fields whose entries overlap (none for a layout built by this class; the
        test calls it on every declared layout)."""
        fs: Sequence[Field] = sorted(self.fields.values(), key=lambda f: f.offset)
        return [(a.name, b.name) for a, b in itertools.pairwise(fs) if b.offset < a.stop]

    def __repr__(self) -> str:
        return f"Layout({self.array!r}, {len(self.fields)} fields, size {self.size})"
