"""The registry of coordination modes: one frozen :class:`CoordinatorSpec` each."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

from .errors import CoordinationError
from .interface import Coordinator

__all__ = ["COORDINATORS", "CoordinatorSpec", "make_coordinator", "register_coordinator"]


@dataclass(frozen=True)
class CoordinatorSpec:
    """A coordination mode.

    Attributes
    ----------
    name : str
        Registry key.
    factory : callable
        ``factory(**options) -> Coordinator``.
    description : str
    """

    name: str
    factory: Callable[..., Coordinator]
    description: str = ""


#: Name -> spec. ``"mapf"`` is registered by :mod:`.mapf`'s package import.
COORDINATORS: dict[str, CoordinatorSpec] = {}


def register_coordinator(spec: CoordinatorSpec) -> CoordinatorSpec:
    """Add ``spec`` (replacing one of the same name) and return it."""
    if not isinstance(spec, CoordinatorSpec):
        raise CoordinationError(f"expected a CoordinatorSpec, got {type(spec).__name__}")
    if not isinstance(spec.name, str) or not spec.name:
        raise CoordinationError(f"a coordinator needs a non-empty name, got {spec.name!r}")
    COORDINATORS[spec.name] = spec
    return spec


def make_coordinator(name: str, **options: object) -> Coordinator:
    """A new coordinator of mode ``name`` with ``options``.

    Raises
    ------
    CoordinationError
        An unknown name (the message lists the known ones) or a bad option.

    Examples
    --------
    >>> c = make_coordinator("mapf", cell_size=0.9)
    >>> c.name, c.options.cell_size
    ('mapf', 0.9)
    """
    spec = COORDINATORS.get(name) if isinstance(name, str) else None
    if spec is None:
        raise CoordinationError(f"unknown coordinator {name!r}; known: "
                                f"{', '.join(sorted(COORDINATORS))}")
    return spec.factory(**options)
