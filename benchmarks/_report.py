"""Shared output helpers of the benchmark scripts: markdown tables and target checks."""

from __future__ import annotations


def markdown(header: list[str], rows: list[list[str]]) -> str:
    """A markdown table."""
    out = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    out += ["| " + " | ".join(r) + " |" for r in rows]
    return "\n".join(out)


def check(label: str, ok: bool, detail: str) -> str:
    """A checklist line: ``- [x] label: detail`` when the target is met."""
    return f"- [{'x' if ok else ' '}] {label}: {detail}"
