"""The planner registry: one frozen :class:`PlannerSpec` per planner, read by every layer.

A name is looked up once, at the boundary (:func:`planner_spec`); deeper code holds the
spec and asks it (``needs_landmarks``, ``incremental``, ``colour``), never compares names.
The built-in planners register themselves when :mod:`planners` is imported; a user's own
planner registers the same way and then works by name everywhere (``planners.plan``,
``plan_many``, a :class:`~planners.Replanner`, the env's ``planner=``).

Examples
--------
>>> import numpy as np, planners
>>> def straight(costmap, start, goal, **options):
...     return planners.dijkstra(costmap, start, goal, **options)
>>> spec = planners.register_planner(planners.PlannerSpec("straight", straight))
>>> cm = planners.Costmap.from_occupancy(np.zeros((10, 10), bool))
>>> planners.plan(cm, (0, 0), (9, 9), "straight").cost == planners.dijkstra(cm, (0, 0), (9, 9)).cost
True
>>> planners.unregister_planner("straight")
"""

from __future__ import annotations

from collections.abc import Callable, Iterator, Mapping
from dataclasses import dataclass
from enum import Enum

from .result import PlanResult

__all__ = [
    "DEFAULT_PLANNER",
    "PLANNERS",
    "Heuristic",
    "PlannerSpec",
    "Search",
    "planner_names",
    "planner_spec",
    "planner_specs",
    "register_planner",
    "unregister_planner",
]

Colour = tuple[int, int, int]

#: The planner every layer uses when none is named: MLB A*.
DEFAULT_PLANNER = "mlb_astar"


class Search(str, Enum):
    """Which compiled search a built-in planner runs."""

    UNIDIRECTIONAL = "unidirectional"
    BIDIRECTIONAL = "bidirectional"


class Heuristic(str, Enum):
    """The heuristic of a compiled search."""

    NONE = "none"  # Dijkstra
    OCTILE = "octile"
    LANDMARKS = "landmarks"  # max(landmark lower bound, octile)


@dataclass(frozen=True)
class PlannerSpec:
    """A planner and what the other layers need to know of it.

    Parameters
    ----------
    name : str
        The name it is called by (``plan(..., planner=name)``, ``EnvConfig(planner=name)``).
    function : callable
        ``function(costmap, start, goal, **options) -> PlanResult``, raising
        :class:`~planners.NoPathError` when there is no path. Options it may be given:
        ``cost_model``, ``frame``, ``smoothing_threshold``, ``record_search`` and, when
        ``needs_landmarks``, ``landmarks``.
    search, heuristic : Search, Heuristic, optional
        The compiled search of a built-in planner. ``search=None`` (a user's planner): a
        :class:`~planners.Replanner` calls ``function`` on the map as it is now.
    needs_landmarks : bool
        It reads landmark tables (``landmarks=``): callers build or share
        :func:`~planners.default_landmarks` for it.
    incremental : type, optional
        The class that keeps a search over a changing map (``DStarLite``): constructed
        as ``incremental(costmap, start, goal, smoothing_threshold=...)``, with
        ``move_start``, ``plan`` and ``update_cells``. Incremental planners are not in
        :data:`PLANNERS` (they plan through the env's navigation stack).
    colour : (int, int, int)
        RGB of its paths in pictures and the viewer.
    label : str
        Its display name (default: ``name``).
    """

    name: str
    function: Callable[..., PlanResult]
    search: Search | None = None
    heuristic: Heuristic = Heuristic.NONE
    needs_landmarks: bool = False
    incremental: type | None = None
    colour: Colour = (90, 90, 90)
    label: str = ""

    def __post_init__(self) -> None:
        if not isinstance(self.name, str) or not self.name.isidentifier():
            raise ValueError(f"a planner name must be an identifier, got {self.name!r}")
        if not callable(self.function):
            raise TypeError(f"planner {self.name!r}: function must be callable, "
                            f"got {type(self.function).__name__}")
        if self.search is not None:
            object.__setattr__(self, "search", Search(self.search))
        object.__setattr__(self, "heuristic", Heuristic(self.heuristic))
        colour = tuple(self.colour)
        if len(colour) != 3 or not all(isinstance(v, int) and 0 <= v <= 255 for v in colour):
            raise ValueError(f"planner {self.name!r}: colour must be (r, g, b) ints in 0..255, "
                             f"got {self.colour!r}")
        object.__setattr__(self, "colour", colour)
        if not self.label:
            object.__setattr__(self, "label", self.name)

    @property
    def weighted(self) -> bool:
        """True when its search reads a heuristic (``heuristic_weight`` applies)."""
        return self.heuristic is not Heuristic.NONE


_REGISTRY: dict[str, PlannerSpec] = {}


def register_planner(spec: PlannerSpec, *, replace: bool = False) -> PlannerSpec:
    """Add ``spec`` to the registry (``replace=True`` to overwrite a name); returns it."""
    if not isinstance(spec, PlannerSpec):
        raise TypeError(f"register a planners.PlannerSpec, got {type(spec).__name__}")
    if spec.name in _REGISTRY and not replace:
        raise ValueError(f"planner {spec.name!r} is registered already (replace=True to "
                         "overwrite it)")
    _REGISTRY[spec.name] = spec
    return spec


def unregister_planner(name: str) -> None:
    """Remove a planner from the registry."""
    if name not in _REGISTRY:
        raise ValueError(f"planner {name!r} is not registered")
    del _REGISTRY[name]


def planner_spec(planner: str | PlannerSpec, *, incremental: bool = True) -> PlannerSpec:
    """The spec of ``planner`` (a name, or a spec, returned as is).

    ``incremental=False`` refuses incremental planners (for callers that plan once).

    Raises
    ------
    ValueError
        An unknown name, with the names to choose from.
    """
    if isinstance(planner, PlannerSpec):
        spec = planner
    else:
        found = _REGISTRY.get(planner) if isinstance(planner, str) else None
        if found is None:
            names = planner_names(incremental=incremental)
            raise ValueError(f"unknown planner {planner!r}; choose one of {sorted(names)}")
        spec = found
    if not incremental and spec.incremental is not None:
        names = planner_names(incremental=False)
        raise ValueError(f"unknown planner {spec.name!r}; choose one of {sorted(names)}")
    return spec


def planner_specs(*, incremental: bool = True) -> tuple[PlannerSpec, ...]:
    """Every registered spec, in registration order (``incremental=False``: only the
    planners that plan once)."""
    return tuple(s for s in _REGISTRY.values() if incremental or s.incremental is None)


def planner_names(*, incremental: bool = True) -> tuple[str, ...]:
    """The names of :func:`planner_specs`."""
    return tuple(s.name for s in planner_specs(incremental=incremental))


class _PlannerFunctions(Mapping[str, Callable[..., PlanResult]]):
    """Name -> function of every registered planner that plans once (live)."""

    def __getitem__(self, name: str) -> Callable[..., PlanResult]:
        spec = _REGISTRY.get(name)
        if spec is None or spec.incremental is not None:
            raise KeyError(name)
        return spec.function

    def __iter__(self) -> Iterator[str]:
        return iter(planner_names(incremental=False))

    def __len__(self) -> int:
        return len(planner_names(incremental=False))

    def __repr__(self) -> str:
        return f"PLANNERS({', '.join(self)})"


#: Name -> function of the planners that plan once: ``mlb_astar``, ``astar``,
#: ``bidirectional_astar``, ``dijkstra`` and any registered by a user.
PLANNERS: Mapping[str, Callable[..., PlanResult]] = _PlannerFunctions()

