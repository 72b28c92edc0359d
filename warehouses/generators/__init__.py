"""Layout generators: ``generate(name, seed, **params)`` over a registry of pure functions."""

from __future__ import annotations

import inspect
from collections.abc import Callable

import numpy as np

from ..layout import Layout
from .environments import corridors, open_floor
from .procedural import random_layout
from .thesis import thesis

__all__ = ["LAYOUT_NAMES", "generate"]

Generator = Callable[..., Layout]

_GENERATORS: dict[str, Generator] = {
    "thesis": thesis,
    "open": open_floor,
    "corridors": corridors,
    "random": random_layout,
}

LAYOUT_NAMES: tuple[str, ...] = tuple(_GENERATORS)
"""The names :func:`generate` knows."""


def generate(
    name: str, seed: int | np.random.Generator | None = None, **params: object
) -> Layout:
    """Make a warehouse layout by name. A pure function of its arguments.

    Parameters
    ----------
    name : str
        ``"thesis"`` (the thesis's 30 m x 50 m warehouse, Environment 1, deterministic),
        ``"open"`` (Environment 2: a smaller, open floor), ``"corridors"`` (Environment 3:
        narrow passages and several turns) or ``"random"`` (seeded variations on the
        warehouse theme, always connected).
    seed : int, numpy.random.Generator or None
        Seed of the random layouts; a Generator is used (and advanced) as given, None
        draws fresh entropy. The fixed layouts ignore it.
    **params
        Keyword parameters of the generator; ``"random"`` takes ``width`` and ``height``
        [m] and ``aisle_range`` ((min, max) aisle width [m], default (1.2, 3.0)).

    Returns
    -------
    Layout

    Raises
    ------
    ValueError
        Unknown name (the message lists the names) or unknown or invalid parameters.

    Examples
    --------
    >>> lay = generate("thesis")
    >>> (lay.width, lay.height), sorted(lay.queries)
    ((50.0, 30.0), ['long', 'medium', 'short'])
    >>> generate("random", seed=7) == generate("random", seed=7)
    True
    """
    try:
        fn = _GENERATORS[name]
    except (KeyError, TypeError):
        raise ValueError(
            f"unknown layout {name!r}; known layouts: {', '.join(LAYOUT_NAMES)}"
        ) from None
    accepted = [
        p.name for p in inspect.signature(fn).parameters.values() if p.kind is p.KEYWORD_ONLY
    ]
    unknown = sorted(set(params) - set(accepted))
    if unknown:
        takes = ", ".join(accepted) if accepted else "no parameters"
        raise ValueError(f"layout {name!r} got unknown parameter(s) {unknown}; it takes {takes}")
    if isinstance(seed, bool) or not (
        seed is None or isinstance(seed, (int, np.integer, np.random.Generator))
    ):
        raise ValueError(f"seed must be an int, a numpy Generator or None, got {seed!r}")
    if isinstance(seed, (int, np.integer)) and seed < 0:
        raise ValueError(f"seed must be >= 0, got {seed}")
    rng = seed if isinstance(seed, np.random.Generator) else np.random.default_rng(seed)
    return fn(rng, **params)
