"""Scenes: the maps the robot drives on, built once and cached.

A :class:`Scene` bundles the planner's costmap (its landmark tables are cached by
``planners`` on that very object, so keeping the scene alive keeps them), the occupancy
grid and clearance field of the world model, and the layout's shelves for drawing.
A :class:`SceneSource` turns the ``layout=`` argument into the scene of each reset: one
fixed scene, or a seeded pool of random layouts.
"""

from __future__ import annotations

import os
import threading
from collections import OrderedDict
from collections.abc import Callable, Hashable, Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray
from scipy import ndimage

import planners
import warehouses

from .config import EnvConfig

__all__ = ["Scene", "SceneSource", "clear_cache", "clearance_field", "scene_from_costmap"]

#: Most scenes kept by the process-wide cache (named layouts and pool members).
CACHE_SIZE = 16
_CACHE: OrderedDict[Hashable, Scene] = OrderedDict()
_CACHE_LOCK = threading.Lock()
_RANDOM = "random"


def clearance_field(blocked: NDArray[np.bool_], resolution: float) -> NDArray[np.float64]:
    """Distance [m] from each cell centre to the nearest blocked cell centre.

    Cells just outside the grid count as blocked, so the field also bounds the distance
    to the grid's edge. 0 on blocked cells.
    """
    padded = np.zeros((blocked.shape[0] + 2, blocked.shape[1] + 2), dtype=bool)
    padded[1:-1, 1:-1] = ~np.asarray(blocked, dtype=bool)
    d = ndimage.distance_transform_edt(padded)[1:-1, 1:-1]
    return np.ascontiguousarray(d * resolution, dtype=np.float64)


@dataclass(frozen=True, eq=False)
class Scene:
    """One map: the planner's costmap and the world model's grids.

    Attributes
    ----------
    name : str
        A label for info and pictures (``"thesis"``, ``"random#3"``, a file name...).
    costmap : planners.Costmap
        What the planner plans on.
    occupancy : ndarray of uint8, shape (H, W)
        1 where the robot cannot be (lethal or unknown cells), rows along y.
    clearance : ndarray of float64, shape (H, W)
        Distance [m] from each cell centre to the nearest blocked cell centre.
    layout : warehouses.Layout or None
        The layout the costmap was made from, if any (shelves and queries).
    """

    name: str
    costmap: planners.Costmap
    occupancy: NDArray[np.uint8]
    clearance: NDArray[np.float64]
    layout: warehouses.Layout | None = None

    @property
    def resolution(self) -> float:
        """Cell size [m]."""
        return self.costmap.resolution

    @property
    def origin(self) -> tuple[float, float]:
        """World position [m] of the lower-left corner of cell (0, 0)."""
        return self.costmap.origin

    @property
    def size_m(self) -> tuple[float, float]:
        """(width along x, height along y) [m]."""
        return self.costmap.size_m

    @property
    def shelves(self) -> tuple:
        """The layout's shelves (empty without a layout)."""
        return tuple(self.layout.shelves) if self.layout is not None else ()

    @property
    def queries(self) -> Mapping[str, Any]:
        """The layout's named start/goal queries (empty without a layout)."""
        return self.layout.queries if self.layout is not None else {}


def scene_from_costmap(costmap: planners.Costmap, name: str,
                       layout: warehouses.Layout | None = None) -> Scene:
    """Build a scene around ``costmap``; cells of cost >= 254 (lethal, unknown) are blocked."""
    if not isinstance(costmap, planners.Costmap):
        raise TypeError(f"expected a planners.Costmap, got {type(costmap).__name__}")
    blocked = costmap.costs >= planners.LETHAL
    occ = np.ascontiguousarray(blocked, dtype=np.uint8)
    occ.flags.writeable = False
    clr = clearance_field(blocked, costmap.resolution)
    clr.flags.writeable = False
    return Scene(name=name, costmap=costmap, occupancy=occ, clearance=clr, layout=layout)


def clear_cache() -> None:
    """Forget every cached scene (their costmaps, grids and landmark tables)."""
    with _CACHE_LOCK:
        _CACHE.clear()


def _cached(key: Hashable, build: Callable[[], Scene]) -> Scene:
    with _CACHE_LOCK:
        scene = _CACHE.get(key)
        if scene is not None:
            _CACHE.move_to_end(key)
            return scene
    scene = build()  # outside the lock: building takes a while
    with _CACHE_LOCK:
        scene = _CACHE.setdefault(key, scene)
        _CACHE.move_to_end(key)
        while len(_CACHE) > CACHE_SIZE:
            _CACHE.popitem(last=False)
    return scene


def _layout_names() -> tuple[str, ...]:
    return tuple(getattr(warehouses, "LAYOUT_NAMES", ("thesis", "open", "corridors", _RANDOM)))


def _is_map_file(value: str) -> bool:
    return value.lower().endswith((".yaml", ".yml")) or os.path.isfile(value)


class SceneSource:
    """The scenes a configuration resets into, and how one is chosen at each reset.

    Named layouts and the members of the random pool live in a process-wide cache
    (keyed by name, seed, resolution and bands), so several environments of one process
    share costmaps and landmark tables. Scenes are built the first time they are drawn;
    :meth:`preload` builds them all (and the planner's landmark tables) up front.

    Parameters
    ----------
    config : EnvConfig
        Uses ``layout``, ``layout_seed``, ``layout_pool_size``, ``layout_params``,
        ``resolution``, ``inflation_radius`` and the inscribed radius.
    """

    def __init__(self, config: EnvConfig) -> None:
        self._config = config
        layout = config.layout
        res = config.resolution
        cells = config.inflation_cells
        inscribed = config.inscribed_radius
        params = dict(config.layout_params or {})
        bands = (res, cells, round(inscribed, 9), repr(sorted(params.items())),
                 config.robot_radius, config.path_margin, config.inflation_radius)
        self._keys: list[Hashable] = []
        self._builders: list[Callable[[], Scene]] = []
        self._fixed: Scene | None = None
        names = _layout_names()
        if isinstance(layout, str) and (layout in names or not _is_map_file(layout)):
            if layout not in names:
                raise ValueError(
                    f"unknown layout {layout!r}; choose one of {sorted(names)}, or pass a "
                    "warehouses.Layout, a planners.Costmap or a path to a ROS map YAML"
                )
            if layout == _RANDOM:
                seeds = np.random.SeedSequence(config.layout_seed).generate_state(
                    config.layout_pool_size
                )
                for i, s in enumerate(seeds.tolist()):
                    self._add(("layout", layout, int(s), *bands),
                              self._layout_builder(layout, int(s), params, f"random#{i}"))
            else:
                self._add(("layout", layout, None, *bands),
                          self._layout_builder(layout, None, params, layout))
        elif isinstance(layout, str):
            path = os.path.abspath(layout)
            if not os.path.exists(path):
                raise FileNotFoundError(f"layout map file {layout!r} does not exist")
            key = ("map", path, os.path.getmtime(path), *bands)
            self._add(key, lambda: self._map_scene(path))
        elif isinstance(layout, planners.Costmap):
            self._fixed = scene_from_costmap(layout, "costmap")
        elif isinstance(layout, warehouses.Layout):
            self._fixed = self._layout_scene(layout, "layout")
        else:
            raise ValueError(
                "layout must be a layout name, a warehouses.Layout, a planners.Costmap or a "
                f"path to a ROS map YAML, got {type(layout).__name__}"
            )

    def _add(self, key: Hashable, build: Callable[[], Scene]) -> None:
        self._keys.append(key)
        self._builders.append(build)

    def _layout_scene(self, layout: warehouses.Layout, name: str) -> Scene:
        cfg = self._config
        cm = layout.to_costmap(resolution=cfg.resolution,
                               inflation=cfg.inflation_at(cfg.resolution))
        return scene_from_costmap(cm, name, layout)

    def _layout_builder(self, name: str, seed: int | None, params: dict[str, Any],
                        label: str) -> Callable[[], Scene]:
        def build() -> Scene:
            return self._layout_scene(warehouses.generate(name, seed=seed, **params), label)

        return build

    def _map_scene(self, path: str) -> Scene:
        cfg = self._config
        ros = warehouses.load_map(path)
        res = float(ros.resolution)  # the map's own grid, not cfg.resolution
        cm = ros.to_costmap(inflation=cfg.inflation_at(res))
        return scene_from_costmap(cm, os.path.basename(path))

    def __len__(self) -> int:
        return 1 if self._fixed is not None else len(self._keys)

    def scene(self, index: int) -> Scene:
        """Scene number ``index`` (built and cached on first use)."""
        if self._fixed is not None:
            return self._fixed
        return _cached(self._keys[index], self._builders[index])

    def pick(self, rng: np.random.Generator) -> Scene:
        """The scene of a reset: drawn uniformly with ``rng`` from a pool, else the fixed one.

        A single scene draws nothing from ``rng``.
        """
        n = len(self)
        return self.scene(int(rng.integers(n)) if n > 1 else 0)

    def preload(self, planner: planners.PlannerSpec | None = None) -> list[Scene]:
        """Build every scene now and, for a ``planner`` that needs landmark tables, its
        default tables (cached on the costmap object)."""
        scenes = [self.scene(i) for i in range(len(self))]
        if planner is not None and planner.needs_landmarks:
            for s in scenes:
                if np.count_nonzero(s.costmap.costs == 0) >= 2:
                    planners.default_landmarks(s.costmap)
        return scenes
