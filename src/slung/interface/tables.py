"""Tables for the report: one list of rows as markdown (docs/results.md) and as HTML."""

from __future__ import annotations

import html

__all__ = ["html_table", "md_table"]


def md_table(head: list[str], body: list[list[str]]) -> str:
    """A markdown table, one line a row, ending with a newline."""
    lines = ["| " + " | ".join(head) + " |", "|---" * len(head) + "|"]
    return "\n".join(lines + ["| " + " | ".join(r) + " |" for r in body]) + "\n"


def html_table(head: list[str], body: list[list[str]]) -> str:
    """The same table as HTML (cells escaped)."""
    th = "".join(f"<th>{html.escape(h)}</th>" for h in head)
    rows = "".join("<tr>" + "".join(f"<td>{html.escape(c)}</td>" for c in r) + "</tr>" for r in body)
    return f"<table><tr>{th}</tr>{rows}</table>"
