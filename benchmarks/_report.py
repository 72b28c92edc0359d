"""Shared output helpers of the benchmark scripts: markdown tables and target checks."""

from __future__ import annotations

from mlb_nav_env.jobs import markdown

__all__ = ["check", "markdown"]


def check(label: str, ok: bool, detail: str) -> str:
    """A checklist line: ``- [x] label: detail`` when the target is met."""
    return f"- [{'x' if ok else ' '}] {label}: {detail}"
