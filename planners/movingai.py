"""Deprecated: the Moving AI readers moved to :mod:`warehouses.movingai` (beside the ROS map
I/O). This alias stays for one release; import ``warehouses.read_movingai_map``,
``warehouses.read_scenarios``, ``warehouses.Scenario`` and ``warehouses.MovingAIFormatError``.
"""

from __future__ import annotations

import warnings
from typing import Any

__all__: list[str] = []  # nothing new is to come from here

_NEW = {"MovingAIFormatError": "MovingAIFormatError", "Scenario": "Scenario",
        "read_map": "read_movingai_map", "read_scenarios": "read_scenarios"}


def __getattr__(name: str) -> Any:
    if name not in _NEW:
        raise AttributeError(f"module 'planners.movingai' has no attribute {name!r}")
    warnings.warn(f"planners.movingai.{name} is deprecated; use warehouses.{_NEW[name]}",
                  DeprecationWarning, stacklevel=2)
    from warehouses import movingai

    return getattr(movingai, _NEW[name])
