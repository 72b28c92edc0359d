"""The results panel's data: per planner time, length, cost, expansions, highest cost; the
thesis's good / medium / poor colouring and its "Recommended" planner.

Grading (per column, time and length): a value's min-max normalised position among the
planners that found a path, ``n = (v - min) / (max - min)`` (0 when all are equal), is
good for n <= 1/3, medium for n <= 2/3, poor above. The recommended planner has the
lowest score ``0.5 n_time + 0.5 n_length`` (ties: the first in the panel's order).
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import Enum

import numpy as np

from planners import PlanResult

__all__ = ["Grade", "Panel", "PanelRow", "PlannerRun", "results_panel"]


class Grade(Enum):
    """The thesis's colouring of a time or length."""

    GOOD = "good"
    MEDIUM = "medium"
    POOR = "poor"


@dataclass(frozen=True)
class PlannerRun:
    """One planner's outcome: its result, or why it found none."""

    key: str
    label: str
    result: PlanResult | None = None
    error: str | None = None


@dataclass(frozen=True)
class PanelRow:
    """One line of the results table (numbers as shown, and their values).

    ``time_ms`` [ms] is the query time (``PlanResult.seconds``), ``length_m`` [m] the
    raw path's length, ``smoothed_m`` [m] the smoothed polyline's.
    """

    key: str
    label: str
    time_ms: float
    length_m: float
    smoothed_m: float
    cost: float
    expansions: int
    max_cost: int
    time_grade: Grade
    length_grade: Grade
    score: float
    error: str | None = None

    @property
    def cells(self) -> tuple[str, str, str, str, str]:
        """Time [ms], length [m], cost, nodes expanded and highest cost, as displayed."""
        if self.error is not None:
            return ("-", "-", "-", "-", "-")
        return (f"{self.time_ms:.1f}", f"{self.length_m:.2f}", f"{self.cost:.1f}",
                f"{self.expansions}", f"{self.max_cost}")


@dataclass(frozen=True)
class Panel:
    """The results table and the recommended planner (None before any path is found)."""

    rows: tuple[PanelRow, ...]
    recommended: str | None

    def row(self, key: str) -> PanelRow:
        """The row of planner ``key``."""
        for r in self.rows:
            if r.key == key:
                return r
        raise KeyError(key)


COLUMNS = ("Time ms", "Length m", "Cost", "Nodes", "Max")


def _normalised(values: np.ndarray) -> np.ndarray:
    lo, hi = float(values.min()), float(values.max())
    if hi - lo <= 1e-12 * max(abs(hi), 1.0):
        return np.zeros_like(values)
    return (values - lo) / (hi - lo)


def _grade(n: float) -> Grade:
    if n <= 1 / 3:
        return Grade.GOOD
    return Grade.MEDIUM if n <= 2 / 3 else Grade.POOR


def results_panel(runs: tuple[PlannerRun, ...] | list[PlannerRun]) -> Panel:
    """The panel of a plan's runs.

    Examples
    --------
    >>> results_panel([]).recommended is None
    True
    """
    found = [r for r in runs if r.result is not None]
    if found:
        t = _normalised(np.array([r.result.seconds for r in found]))  # type: ignore[union-attr]
        n = _normalised(np.array([r.result.length for r in found]))  # type: ignore[union-attr]
        norm = {r.key: (float(a), float(b)) for r, a, b in zip(found, t, n, strict=True)}
    rows = []
    for run in runs:
        res = run.result
        if res is None:
            rows.append(PanelRow(run.key, run.label, np.nan, np.nan, np.nan, np.nan, 0, 0,
                                 Grade.POOR, Grade.POOR, np.inf, run.error or "no path"))
            continue
        nt, nl = norm[run.key]
        rows.append(PanelRow(
            run.key, run.label, res.seconds * 1e3, res.length, res.waypoints_length,
            res.cost, res.expansions, res.max_cost, _grade(nt), _grade(nl), 0.5 * nt + 0.5 * nl,
        ))
    best = min((r for r in rows if r.error is None), key=lambda r: r.score, default=None)
    return Panel(tuple(rows), None if best is None else best.key)


def console_table(panel: Panel) -> str:
    """The thesis's console table: cost, length, time and highest cost per planner."""
    head = f"{'planner':<18}{'time ms':>9}{'length m':>10}{'smooth m':>10}{'cost':>10}" \
           f"{'nodes':>9}{'max':>5}"
    lines = [head]
    for r in panel.rows:
        if r.error is not None:
            lines.append(f"{r.label:<18}  {r.error}")
            continue
        lines.append(f"{r.label:<18}{r.time_ms:>9.2f}{r.length_m:>10.2f}{r.smoothed_m:>10.2f}"
                     f"{r.cost:>10.1f}{r.expansions:>9d}{r.max_cost:>5d}")
    if panel.recommended is not None:
        lines.append(f"Recommended: {panel.row(panel.recommended).label}")
    return "\n".join(lines)
