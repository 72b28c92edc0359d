"""``MLBWarehouse-v0``: a warehouse robot follows MLB A* waypoints (a thin gymnasium.Env)."""

from __future__ import annotations

import math
from collections.abc import Mapping
from contextlib import AbstractContextManager, nullcontext
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import logger, spaces
from gymnasium.error import ResetNeeded
from numpy.typing import NDArray

import planners

from . import knowledge
from .agents import warm_routes
from .config import EnvConfig, ObservationMode
from .navigation import Navigator
from .reference import ReferencePath
from .scenes import Scene, SceneSource
from .trips import SAMPLE_TRIES, Trip, dynamic_setup, random_heading, sample_trip, short
from .world import ARRIVED, COLLIDED, RUNNING, StepTerms, World

__all__ = ["MLBWarehouseEnv"]

_RESET_OPTIONS = frozenset({"start", "goal", "heading", "query", "layout_index"})


class MLBWarehouseEnv(gym.Env[Any, NDArray[np.float32]]):
    """
    ## Description

    A differential-drive warehouse robot (a unicycle disc) drives from a start to a goal
    through a warehouse. At each reset a planner (MLB A*, Multi-Landmark Bidirectional
    A*, by default) plans a reference path on the layout's costmap; the agent follows
    it, observing the next look-ahead points of that path, a lidar and its own speed,
    and is rewarded for the arc length it gains along the path. The reference path is
    the polyline of the planner's waypoints (its path after line-of-sight smoothing with
    ``smoothing_threshold``), from the exact start to the exact goal.

    The costmap marks every cell whose centre lies within ``robot_radius + path_margin``
    of an obstacle cell's centre impassable (Nav2's inscribed cost, 253), with the
    thesis's graded band (``253 exp(-d / (r / 3))``) out to ``inflation_radius``. The
    margin (default two cells) covers the grid's discretisation: an obstacle cell's
    square reaches half a diagonal beyond its centre and a smoothed segment passes up to
    about a cell from the cell centres it was checked on. The reference path is then
    collision-free for the robot's disc.

    ## Action Space

    ``Box(-1, 1, (2,), float32)``:

    | Num | Action     | Rescaled to                                     | Unit  |
    |-----|------------|-------------------------------------------------|-------|
    | 0   | speed      | ``(a + 1) / 2 * max_speed``, in [0, max_speed]  | m/s   |
    | 1   | turn rate  | ``a * max_turn_rate`` (counter-clockwise > 0)   | rad/s |

    Actions outside [-1, 1] are clipped. A non-finite action (NaN, inf) or one of the
    wrong shape raises ``ValueError``. The robot's speed and turn rate follow the command
    within ``max_acceleration`` and ``max_angular_acceleration``; the pose is integrated
    exactly over ``dt`` at constant speed and turn rate.

    ## Observation Space

    ``Box(low, high, (2K + N + 5,), float32)``, K = ``n_waypoints``, N = ``n_rays``; every
    element in [-1, 1]. ``observation="dict"`` gives the same parts as a ``Dict`` of 1-D
    ``Box`` spaces: ``waypoints`` (2K,), ``lidar`` (N,), ``velocity`` (2,), ``goal`` (2,)
    and ``cross_track`` (1,).

    | Index            | Observation                                      | Range   |
    |------------------|--------------------------------------------------|---------|
    | 2i, 2i+1 (i < K) | look-ahead point i: the reference path at arc    | [-1, 1] |
    |                  | length s + (i+1) * waypoint_spacing, s being the |         |
    |                  | robot's projection (the goal once beyond it); x  |         |
    |                  | forward, y left, / (K * waypoint_spacing +       |         |
    |                  | cross_track_range), the norm clipped to 1        |         |
    | 2K + j (j < N)   | lidar range j / lidar_range; ray j at angle      | [0, 1]  |
    |                  | j * 2 pi / N from the heading (or spread evenly  |         |
    |                  | over [-fov/2, fov/2]), cast from the centre on   |         |
    |                  | the occupancy grid (cells as closed squares)     |         |
    | 2K + N           | speed / max_speed                                | [0, 1]  |
    | 2K + N + 1       | turn rate / max_turn_rate                        | [-1, 1] |
    | 2K + N + 2, + 3  | goal (x forward, y left) / goal_range, norm      | [-1, 1] |
    |                  | clipped to 1                                     |         |
    | 2K + N + 4       | signed cross-track error / cross_track_range     | [-1, 1] |
    |                  | (positive: robot left of the path), clipped      |         |

    ## Rewards

    The reward of a step is the sum of five terms, each reported in ``info``:

    - ``reward_progress``: ``progress_reward`` x arc length gained along the reference
      path [m] (negative when moving back). Over an episode these sum to the arc length
      reached, so they cannot be farmed.
    - ``reward_cross_track``: ``-cross_track_penalty`` x min(|cross-track error|,
      ``cross_track_range``) [m]. The cap keeps a robot that strayed far from preferring
      a collision to the penalties still ahead.
    - ``reward_time``: ``-time_penalty``.
    - ``reward_goal``: ``goal_reward`` on arrival.
    - ``reward_collision``: ``-collision_penalty`` on collision.

    ## Starting State

    A layout is drawn (uniformly from the pool of ``layout_pool_size`` random layouts by
    default), then a start and a goal on free (cost 0) cells at least
    ``min_goal_distance`` apart and connected, and a heading uniform in [-pi, pi), all with
    ``self.np_random``. The robot starts at rest. ``reset(options=...)`` may set
    ``"start"`` and ``"goal"`` ((x, y) [m]), ``"heading"`` [rad], ``"query"`` (a named
    query of the layout, e.g. ``"long"``) or ``"layout_index"`` (a pool member).

    ## Episode End

    - Termination: the robot's centre comes within ``goal_tolerance`` of the goal
      (``info["is_success"]``), or its disc overlaps an occupied cell or leaves the grid
      (a collision).
    - Truncation: the time limit, ``max_episode_steps`` (2000 steps = 200 s by default),
      applied by ``gymnasium.make``'s ``TimeLimit``; the environment never truncates
      by itself.

    After termination ``step`` raises ``ResetNeeded``, as it does before the first reset.

    ## Info

    Every step: ``is_success`` (bool), ``distance_to_goal`` [m], ``path_length`` (of the
    reference polyline) [m], ``planner`` (name), ``expansions`` (nodes the planner
    expanded), ``collision`` (bool), ``cross_track_error`` [m] and the five
    ``reward_*`` terms. ``reset`` adds ``planning_time`` and ``preprocessing_time`` [s]
    (wall clock, the only entries that differ between identical runs, hence only in the
    reset info), ``layout`` (its name), ``start`` and ``goal`` ((x, y) [m]).

    ## Arguments

    ```python
    import gymnasium as gym
    import mlb_nav_env
    env = gym.make("MLBWarehouse-v0", render_mode="rgb_array", layout="thesis")
    ```

    ``render_mode``: ``None``, ``"rgb_array"`` (uint8 H x W x 3 frames) or ``"human"`` (a
    window at ``metadata["render_fps"]`` = 1 / dt). ``config``: an ``EnvConfig``; any of
    its fields can also be passed by name, overriding it:

    - ``layout="random"``: a name of ``warehouses`` (``"thesis"``, ``"open"``,
      ``"corridors"``, ``"random"``), a ``warehouses.Layout``, a ``planners.Costmap`` (its
      cells >= 254 are obstacles; its bands are used as given) or a path to a ROS
      map_server YAML.
    - ``layout_seed=0``, ``layout_pool_size=8``: the pool of random layouts (seeded once
      from ``layout_seed``; each reset draws a member). ``layout_params=None``: keyword
      arguments of ``warehouses.generate``.
    - ``resolution=0.1`` [m/cell], ``inflation_radius=0.75`` [m], ``path_margin=None``
      [m] (two cells), ``planner="mlb_astar"`` (any of ``planners.PLANNERS``),
      ``smoothing_threshold=0`` (theta of the planner's line-of-sight smoothing),
      ``min_goal_distance=5`` [m].
    - Robot: ``dt=0.1`` [s], ``robot_radius=0.3`` [m], ``max_speed=1.2`` [m/s],
      ``max_turn_rate=1.5`` [rad/s], ``max_acceleration=1.0`` [m/s^2],
      ``max_angular_acceleration=4.0`` [rad/s^2], ``goal_tolerance=0.3`` [m].
    - Observation: ``n_waypoints=8``, ``waypoint_spacing=0.5`` [m], ``n_rays=16``,
      ``lidar_range=4.0`` [m], ``lidar_fov=2 pi`` [rad], ``goal_range=60`` [m],
      ``cross_track_range=2`` [m], ``observation="flat"`` or ``"dict"``.
    - Reward: ``progress_reward=1.0`` [1/m], ``cross_track_penalty=0.1`` [1/m per step],
      ``time_penalty=0.01`` [per step], ``goal_reward=10``, ``collision_penalty=10``.
    - ``render_size=(1000, 600)`` [px].
    - ``max_episode_steps`` (an argument of ``gymnasium.make``): 2000 by default.
    - Dynamic, partially known warehouses (all off by default; ``MLBWarehouseDynamic-v0``
      turns them on: 10 agents, 4 pallets, ``static_only``, replanning, 32 rays):
      ``dynamic_obstacles=0`` moving agents (people: 0.3 m discs at 0.3-1.2 m/s;
      forklifts: 1.8 m x 0.9 m at 0.5-1.5 m/s) on seeded closed routes through the
      aisles; they turn on the spot, pause at their destinations, stop while the robot is
      in their way and turn back after 2 s; the lidar sees them and touching one ends
      the episode (``info["collided_with_agent"]``). ``pallets=0`` pallets (1.2 m x
      0.8 m) placed at reset, half on the robot's first plan, never cutting the goal
      off. ``map_knowledge="full"`` (the robot's planner knows the whole map and the
      agents), ``"static_only"`` (the static map and the pallets, not the agents) or
      ``"partial"`` (neither the layout's object areas nor the pallets nor the agents,
      until the lidar sees them). ``replanning=False``; ``replan_period=1.0`` [s] (0:
      only when the path is blocked); ``replan_horizon=5.0`` [m] of path checked for new
      obstacles; ``replan_check=False`` (True: a periodic replan only when the rest of
      the path is blocked or a cell that opened since the last plan could make a path
      1 % cheaper; False: whenever the map changed); ``obstacle_margin=0.2`` [m] kept beyond the
      inscribed radius from what the robot adds to its map. With any of these (or
      ``planner="dstar_lite"``) the plans come from ``env.unwrapped.navigator``
      (:class:`~mlb_nav_env.navigation.Navigator`): a local costmap the lidar keeps up to
      date and, with ``replanning``, new plans that replace the reference path (the
      look-ahead points follow; progress counts along the new path).
      ``mark_persistence=5`` [s]: a lidar mark not seen again for this long is cleared
      (0: never; the known map never is). ``recovery=True``,
      ``recovery_timeout=5`` [s]: with replanning, a robot that made no progress for that
      long, or whose replans fail, runs recovery behaviours in turn (clear the marks
      beyond 2 m, rotate, back up, wait; see the Navigator), which drive it instead of
      the action while they run. Step infos add ``replans``, ``collided_with_agent``,
      ``recovery`` (the running behaviour, or "") and ``recovery_clear``,
      ``recovery_rotate``, ``recovery_backup``, ``recovery_wait`` (how many times each ran),
      the reset info ``agents`` and ``pallets``; replanning times are in
      ``navigator.stats``.

    Scenes (costmaps, grids, landmark tables) are cached per process, so resets on a
    layout already seen do no preprocessing; ``env.unwrapped.preload()`` builds them all.

    ## Version History

    - v0: initial version; the dynamic options are off by default and leave it as it was.
    """

    metadata: dict[str, Any] = {"render_modes": ["human", "rgb_array"],  # noqa: RUF012
                                "render_fps": 10}

    def __init__(self, render_mode: str | None = None, config: EnvConfig | None = None,
                 **kwargs: Any) -> None:
        cfg = EnvConfig.from_kwargs(config, **kwargs)
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(
                f"render_mode must be None or one of {self.metadata['render_modes']}, "
                f"got {render_mode!r}"
            )
        self.config = cfg
        self.render_mode = render_mode
        self.metadata = {**type(self).metadata, "render_fps": 1.0 / cfg.dt}
        self.scenes = SceneSource(cfg)
        self.world = World(cfg)
        self.observation_layout = self.world.observation_layout
        self.action_space = spaces.Box(-1.0, 1.0, shape=(2,), dtype=np.float32)
        self.observation_space = self.observation_layout.space(ObservationMode(cfg.observation))
        self._dict_obs = cfg.observation is ObservationMode.DICT
        self._status: int | None = None
        self._steps = 0
        self._return = 0.0
        self._static_info: dict[str, Any] = {}
        self._renderer: Any = None
        #: The navigation stack (its local costmap, plans and replanning statistics) when
        #: ``config.navigated``, else None.
        self.navigator: Navigator | None = Navigator(cfg) if cfg.navigated else None
        self._tables_seconds = 0.0

    # -- gymnasium API ------------------------------------------------------------------
    def _tables_default(self) -> AbstractContextManager[None]:
        """The navigated (dynamic) env plans with the tables of maps rebuilt often (16
        sectors, :func:`planners.landmark_default`); the static env with the planner's."""
        return planners.landmark_default() if self.config.navigated else nullcontext()

    def reset(self, *, seed: int | None = None,
              options: dict[str, Any] | None = None) -> tuple[Any, dict[str, Any]]:
        with self._tables_default():
            return self._reset(seed=seed, options=options)

    def _reset(self, *, seed: int | None,
               options: dict[str, Any] | None) -> tuple[Any, dict[str, Any]]:
        super().reset(seed=seed)
        opts = _reset_options(options)
        rng = self.np_random
        scene = self._scene_for(opts, rng)
        heading = opts.get("heading")
        if self.navigator is None:
            trip = sample_trip(self.config, scene, rng, opts, self.config.planner)
            path = trip.path
            if heading is None:
                heading = random_heading(rng)
            status = self.world.begin(scene, path, float(heading), position=trip.start)
        else:
            trip, path, heading, status = self._navigated_reset(scene, opts, rng, heading)
        if status == COLLIDED:
            raise ValueError(f"the start {tuple(trip.start.tolist())} m overlaps an obstacle")
        self._status = RUNNING
        self._steps = 0
        self._return = 0.0
        self._static_info = {"path_length": path.length, "planner": path.planner,
                             "expansions": path.expansions}
        if self.navigator is not None:
            self._static_info.update(replans=0, collided_with_agent=False, recovery="",
                                     **_recovery_counts(self.navigator))
            self._sense()
        info = self._info(RUNNING, self.world.step_terms)
        info.update(self._reset_info(scene, trip, path))
        if self.render_mode == "human":
            self.render()
        return self._observation(), info

    def step(self, action: Any) -> tuple[Any, float, bool, bool, dict[str, Any]]:
        with self._tables_default():
            return self._step(action)

    def _step(self, action: Any) -> tuple[Any, float, bool, bool, dict[str, Any]]:
        if self._status != RUNNING:
            if self._status is None:
                raise ResetNeeded("call reset() before step()")
            raise ResetNeeded("the episode has terminated; call reset() before step()")
        world = self.world
        kind = np.asarray(action).dtype.kind if not isinstance(action, Mapping) else "O"
        if kind not in "iuf":  # complex, text, bool, objects (a dict): not an action
            raise ValueError(
                "the action must be real numbers of shape (2,) (speed, turn rate) in [-1, 1], got "
                f"{type(action).__name__} {short(action)}"
            )
        if self.navigator is not None:
            world.override = self.navigator.command  # a recovery behaviour drives
        status = world.step(action)
        self._status = status
        self._steps += 1
        if self.navigator is not None:
            if status == RUNNING:
                self._sense()
            self._static_info["collided_with_agent"] = world.agent_hit >= 0
        t = world.step_terms
        reward = t.reward
        self._return += reward
        info = self._info(status, t)
        if self.render_mode == "human":
            self.render()
        return self._observation(), reward, status != RUNNING, False, info

    def render(self) -> NDArray[np.uint8] | None:
        if self.render_mode is None:
            logger.warn(
                "You are calling render method without specifying any render mode. "
                'You can specify the render_mode at initialization, e.g. gym.make("'
                'MLBWarehouse-v0", render_mode="rgb_array")'
            )
            return None
        if self._status is None:
            raise ResetNeeded("call reset() before render()")
        renderer = self._get_renderer()
        text = (f"step {self._steps}   reward {self.world.reward:+.3f}   "
                f"return {self._return:+.2f}   speed {self.world.speed:.2f} m/s   "
                f"{self.world.path.planner}")
        if self.navigator is not None:
            text += f"   replans {self.navigator.stats.replans}"
            if self.navigator.recovery:
                text += f"   recovery: {self.navigator.recovery}"
        if self.render_mode == "human":
            renderer.show(self.world, text, self.navigator)
            return None
        return renderer.frame(self.world, text, self.navigator)

    def __getstate__(self) -> dict[str, Any]:
        # The scene source holds builders (closures) and a window cannot travel: both are
        # rebuilt from the config (scenes come back from the per-process cache or anew).
        state = self.__dict__.copy()
        state.update(scenes=None, _renderer=None)
        return state

    def __setstate__(self, state: dict[str, Any]) -> None:
        self.__dict__.update(state)
        self.scenes = SceneSource(self.config)

    def close(self) -> None:
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None

    # -- helpers ------------------------------------------------------------------------
    def _scene_for(self, opts: dict[str, Any], rng: np.random.Generator) -> Scene:
        """The scene of a reset: ``opts["layout_index"]``, or one drawn with ``rng``."""
        if "layout_index" not in opts:
            return self.scenes.pick(rng)
        index = opts["layout_index"]
        if not isinstance(index, (int, np.integer)) or not 0 <= index < len(self.scenes):
            raise ValueError(
                f"layout_index must be an int in [0, {len(self.scenes)}), got {index!r}"
            )
        return self.scenes.scene(int(index))

    def _reset_info(self, scene: Scene, trip: Trip, path: ReferencePath) -> dict[str, Any]:
        """What only the reset info has: timings, the layout, the trip, the dynamic counts."""
        start, goal = trip.ends
        info: dict[str, Any] = {
            "planning_time": path.planning_time, "preprocessing_time": path.preprocessing_time,
            "layout": scene.name, "start": start, "goal": goal}
        if self.navigator is not None:
            info.update(agents=len(self.world.agents), pallets=len(self.world.pallets))
            info["preprocessing_time"] += self._tables_seconds
        return info

    def preload(self) -> None:
        """Build every scene of the layout pool now, with the planner's landmark tables
        (and in the dynamic env the agents' route maps and the partial floor maps), so
        that no reset pays for preprocessing but the per-episode tables of known pallets."""
        with self._tables_default():
            self._preload()

    def _preload(self) -> None:
        cfg = self.config
        spec = cfg.planner_spec
        scenes = self.scenes.preload(spec if spec.incremental is None else None)
        if self.navigator is None:
            return
        for scene in scenes:
            if cfg.dynamic_obstacles:
                warm_routes(scene)
            floor = knowledge.floor_map(scene, cfg.map_knowledge, cfg)
            if spec.needs_landmarks:
                planners.default_landmarks(floor)

    @property
    def scene(self) -> Scene | None:
        """The scene of the current episode."""
        return self.world.scene

    @property
    def reference_path(self) -> ReferencePath | None:
        """The reference path of the current episode."""
        return self.world.path

    def _get_renderer(self) -> Any:
        if self._renderer is None:
            from .rendering import Renderer

            self._renderer = Renderer(self.config.render_size, fps=self.metadata["render_fps"])
        return self._renderer

    def _observation(self) -> Any:
        if self._dict_obs:
            return self.observation_layout.to_dict(self.world.obs)
        return self.world.obs.copy()

    def _info(self, status: int, t: StepTerms) -> dict[str, Any]:
        return {
            "is_success": status == ARRIVED,
            "collision": status == COLLIDED,
            "distance_to_goal": t.distance_to_goal,
            "cross_track_error": t.cross_track_error,
            **self._static_info,
            "reward_progress": t.progress,
            "reward_cross_track": t.cross_track,
            "reward_time": t.time,
            "reward_goal": t.goal,
            "reward_collision": t.collision,
        }

    def _sense(self) -> None:
        """Hand the navigator this step's sensing; follow its new plan, if it made one."""
        world = self.world
        nav = self.navigator
        if nav is None:  # the static env has no navigation stack
            return
        path = nav.update(self._steps * self.config.dt, world.pose, world.ranges,
                          world.ray_angles, world.arc_length, world.agents,
                          world.cross_track_error)
        info = self._static_info
        if (info["recovery"] != nav.recovery
                or info["recovery_clear"] != nav.stats.recoveries["clear"]):
            info.update(recovery=nav.recovery, **_recovery_counts(nav))
        if path is None:
            return
        world.follow(path)
        self._static_info.update(path_length=path.length, expansions=path.expansions,
                                 replans=self.navigator.stats.replans)

    def _navigated_reset(self, scene: Scene, opts: dict[str, Any], rng: np.random.Generator,
                         heading: float | None) -> tuple[Trip, ReferencePath, float, int]:
        """A reset through the navigation stack: the trip and the dynamic set-up (world
        side), the navigator's first plan on the robot's map; begins the world."""
        cfg = self.config
        spec = cfg.planner_spec
        # An incremental planner's trip is sampled with MLB A*'s plan on the scene.
        sampling = spec.name if spec.incremental is None else "mlb_astar"
        for _ in range(SAMPLE_TRIES):
            trip = sample_trip(cfg, scene, rng, opts, sampling)
            setup = dynamic_setup(cfg, scene, rng, trip)
            self._tables_seconds = setup.tables_seconds
            try:
                path = self.navigator.reset(scene, setup.floor, setup.tables, trip.start,
                                            trip.goal, setup.known_cells)
            except planners.NoPathError:
                if "start" in opts or "query" in opts:
                    raise
                continue
            if heading is None:
                heading = random_heading(rng)
            status = self.world.begin(scene, path, float(heading), position=trip.start,
                                      grids=setup.grids, agents=setup.agents,
                                      pallets=setup.pallets)
            return trip, path, float(heading), status
        raise RuntimeError(
            f"no connected start and goal found on {scene.name!r} in {SAMPLE_TRIES} tries"
        )


def _reset_options(options: Any) -> dict[str, Any]:
    """The reset options, checked: a mapping of known names, a finite heading."""
    if options is not None and not isinstance(options, Mapping):
        raise TypeError(
            f"options must be a dict of reset options ({', '.join(sorted(_RESET_OPTIONS))}), "
            f"got {type(options).__name__} {short(options)}"
        )
    opts = dict(options or {})
    unknown = sorted(set(opts) - _RESET_OPTIONS)
    if unknown:
        raise ValueError(f"unknown reset option(s) {unknown}; valid: {sorted(_RESET_OPTIONS)}")
    heading = opts.get("heading")
    if heading is not None and (
        not isinstance(heading, (int, float, np.integer, np.floating))
        or not math.isfinite(heading)
    ):
        raise ValueError(f"heading must be a finite number [rad], got {heading!r}")
    return opts


def _recovery_counts(nav: Navigator) -> dict[str, int]:
    """``recovery_<name>``: how many times each recovery behaviour ran so far."""
    return {f"recovery_{k}": v for k, v in nav.stats.recoveries.items()}
