"""The project's one check of a number given by a user (config fields, layout sizes, map
YAML values, sampling distances): a real number, finite, optionally bounded below.

>>> number("dt", 0.1, low=0, strict=True)
0.1
>>> number("dt", True)
Traceback (most recent call last):
...
ValueError: dt must be a number, got True
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np

__all__ = ["number"]


def number(name: str, value: object, *, low: float | None = None, strict: bool = False,
           kind: str = "a number", unit: str = "",
           error: type[Exception] = ValueError,
           show: Callable[[object], str] = repr) -> float:
    """``value`` as a float, or ``error`` with a message that says what was wrong.

    Parameters
    ----------
    name : str
        How the message names the value (``"dt"``, ``"map.yaml: 'resolution'"``).
    value : object
        Any real number (numpy scalars too); not a bool.
    low : float, optional
        The bound below: ``value >= low`` (``value > low`` with ``strict``).
    kind, unit : str
        How the message calls a number (``"a number of metres"``) and the bound's unit
        (``" m"``).
    error : exception class
        What to raise (default ValueError).
    show : callable
        How the message shows the value (default ``repr``).
    """
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise error(f"{name} must be {kind}, got {show(value)}")
    try:
        f = float(value)
    except OverflowError:
        raise error(f"{name} must be finite, got {show(value)}") from None
    if not math.isfinite(f):
        raise error(f"{name} must be finite, got {show(value)}")
    if low is not None and (f <= low if strict else f < low):
        raise error(f"{name} must be {'>' if strict else '>='} {low:g}{unit}, got {show(value)}")
    return f
