"""The PettingZoo ``ParallelEnv`` of the fleet: N robots, lifelong pick-and-deliver tasks."""

from __future__ import annotations

import math
import time
from typing import Any, ClassVar

import numpy as np
from gymnasium import spaces
from numpy.typing import NDArray
from pettingzoo import ParallelEnv

import planners

from .. import knowledge
from ..agents import Agents, spawn_agents
from ..navigation import Navigator
from ..reference import plan_reference, reference_from_result
from ..scenes import Scene, SceneSource
from . import _kernels as FK
from .config import FleetConfig
from .metrics import FleetStats
from .tasks import Task, TaskSpots, TaskStream, assign, pick_costs, task_spots
from .world import PHASES, FleetWorld

__all__ = ["FleetEnv"]

IDLE, TO_PICK, PICKING, TO_DROP, DROPPING, TO_CHARGER, CHARGING = range(len(PHASES))
_TRAVEL = (TO_PICK, TO_DROP, TO_CHARGER)
_IS_TRAVEL = np.isin(np.arange(len(PHASES)), _TRAVEL)
_IS_DWELL = np.isin(np.arange(len(PHASES)), (PICKING, DROPPING, CHARGING))
_COUNTS = ("tasks_done", "picks_done", "collisions_robot", "collisions_shelf",
           "collisions_agent", "charges")
_SPAWN_TRIES = 20000
_SPAWN_GAP = 1.2  # [m] between robot centres at reset
#: [m] beyond a person's or forklift's front along its route where "mapf" plans no robot
#: (its stop gap, 0.8 m, and some room to pass)
KEEP_AHEAD = 1.5
_STILL = 0.02  # [m/s], [rad/s] a robot slower than this (and turning slower) stands still
_AT_REST = 1.0  # [s] of standing still before its released visits into a keep-out go back
_CONTACTS = {FK.NO_CONTACT: "", FK.SHELF: "shelf", FK.AGENT: "agent", FK.ROBOT: "robot"}


class FleetEnv(ParallelEnv):
    """A fleet of warehouse robots sharing aisles (PettingZoo ``ParallelEnv``).

    Agents are ``"robot_0"`` ... ``"robot_{N-1}"``; every one is live for the whole
    episode (lifelong tasks), which truncates at ``time_limit`` (default 600 s).

    Action Space
        Per robot, as ``MLBWarehouse-v0``: ``Box(-1, 1, (2,))`` (speed, turn rate).

    Observation Space
        Per robot, float32 in [-1, 1]: the single robot's observation (look-ahead points
        of its current path, lidar that also sees the other robots and the moving agents,
        speed and turn rate, the path's end, cross-track error), then for each of the
        ``neighbours`` nearest robots (present flag, relative position / neighbour_range,
        relative velocity / 2 max_speed, robot frame), then the task phase one-hot
        (:data:`PHASES`) and the hold flag (the coordinator says wait).

    Rewards
        Per robot and step: ``progress_reward`` per metre gained along its path,
        ``-cross_track_penalty`` per metre off it, ``-time_penalty``, ``-collision_penalty``
        on a contact, ``pick_reward`` when a pick's dwell ends, ``task_reward`` when a
        delivery's dwell ends. ``infos`` holds each term and the task counters.

    Contacts
        A move into a shelf, a moving agent or another robot is not made: the robot
        stays where it was, at rest, and stops for ``collision_pause`` seconds; the
        contact is counted (``collisions_robot``, ``collisions_shelf``,
        ``collisions_agent``). Robots are never removed.

    Tasks
        A seeded stream (:class:`~mlb_nav_env.fleet.tasks.TaskStream`) keeps ``robots + 4``
        tasks open; idle robots get them nearest first by MLB A* cost (``plan_many``), or
        by the Hungarian assignment. A robot drives to the pick, dwells ``pick_dwell``,
        drives to the drop, dwells ``drop_dwell``. With ``chargers``, an idle robot whose
        battery is below ``battery_low`` drives to the nearest charger instead.

    Coordination
        ``"none"``: each robot follows its own MLB A* path; ``"reactive"``: each robot runs
        the dynamic env's navigation stack; ``"mapf"``: the coordinator of
        :mod:`mlb_nav_env.fleet.coordination` releases waypoints and holds.

    Arguments
        ``robots``, ``coordination`` and the other fields of
        :class:`~mlb_nav_env.fleet.config.FleetConfig`, plus any argument of
        ``MLBWarehouse-v0`` (``layout`` defaults to ``"thesis"``; ``dynamic_obstacles``
        adds people and forklifts; pallets are not supported).
    """

    metadata: ClassVar[dict[str, Any]] = {
        "name": "mlb_fleet_v0", "render_modes": ["human", "rgb_array"], "render_fps": 10,
        "is_parallelizable": True}

    def __init__(self, render_mode: str | None = None, config: FleetConfig | None = None,
                 **kwargs: Any) -> None:
        if config is not None and kwargs:
            raise TypeError("give either config or keyword arguments, not both")
        cfg = config if config is not None else FleetConfig.from_kwargs(**kwargs)
        if not isinstance(cfg, FleetConfig):
            raise TypeError(f"config must be a FleetConfig, got {type(cfg).__name__}")
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode must be None or one of "
                             f"{self.metadata['render_modes']}, got {render_mode!r}")
        self.config = cfg
        self.render_mode = render_mode
        # per instance: the frame rate follows this env's dt
        self.metadata = {**type(self).metadata, "render_fps": 1.0 / cfg.env.dt}  # type: ignore[misc]
        self.possible_agents = [f"robot_{i}" for i in range(cfg.robots)]
        self.agents: list[str] = []
        self.world = FleetWorld(cfg)
        self.scenes = SceneSource(cfg.env)
        low, high = self._bounds()
        self.observation_spaces = {a: spaces.Box(low, high, dtype=np.float32)
                                   for a in self.possible_agents}
        self.action_spaces = {a: spaces.Box(-1.0, 1.0, shape=(2,), dtype=np.float32)
                              for a in self.possible_agents}
        self.spec_ = cfg.coordination
        self.coordinator: Any = None
        self.navigators: list[Navigator] = []
        self._rng: np.random.Generator | None = None
        self._spots: dict[int, TaskSpots] = {}
        self._renderer: Any = None
        self._window: Any = None
        self._steps = 0
        self.stats = FleetStats(cfg.robots, cfg.env.dt)
        self.directives: Any = None

    # -- spaces -------------------------------------------------------------------------
    def _bounds(self) -> tuple[NDArray[np.float32], NDArray[np.float32]]:
        w = self.world
        low = -np.ones(w.obs_size, dtype=np.float32)
        high = np.ones(w.obs_size, dtype=np.float32)
        lay = w.base_layout
        low[lay.lidar] = 0.0
        low[lay.velocity.start] = 0.0
        b = lay.size
        for q in range(self.config.neighbours):
            low[b + q * FK.NEIGHBOUR_WIDTH] = 0.0
        low[b + FK.NEIGHBOUR_WIDTH * self.config.neighbours:] = 0.0
        return low, high

    def observation_space(self, agent: str) -> spaces.Box:
        return self.observation_spaces[agent]

    def action_space(self, agent: str) -> spaces.Box:
        return self.action_spaces[agent]

    # -- PettingZoo API -----------------------------------------------------------------
    def reset(self, seed: int | None = None, options: dict[str, Any] | None = None
              ) -> tuple[dict[str, NDArray[np.float32]], dict[str, dict[str, Any]]]:
        # the fleet plans with the tables of maps rebuilt often (16 sectors), as before
        # the planner's default became 48 tables
        with planners.landmark_default():
            return self._reset(seed, options)

    def _reset(self, seed: int | None, options: dict[str, Any] | None
               ) -> tuple[dict[str, NDArray[np.float32]], dict[str, dict[str, Any]]]:
        if seed is not None or self._rng is None:
            self._rng = np.random.default_rng(seed)
        if options is not None and not isinstance(options, dict):
            raise TypeError(f"options must be a dict, got {type(options).__name__}")
        # No reset option is read (PettingZoo's API test passes arbitrary ones).
        rng = self._rng
        cfg = self.config
        scene = self.scenes.pick(rng)
        self.scene = scene
        spec = self.spec_
        self.coordinator = None
        self._released: list[NDArray[np.float64]] | None = None
        self.directives = None
        self._arrive = cfg.env.goal_tolerance  # [m] to a task spot that counts as there
        if spec.coordinator is not None:
            self.coordinator = self._make_coordinator(scene, rng)
            self._arrive = min(self._arrive, float(self.coordinator.tolerance))
        spots = self._spots_of(scene)
        agents = (spawn_agents(scene, cfg.env.dynamic_obstacles, rng)
                  if cfg.env.dynamic_obstacles else Agents.none())
        positions = self._spawn(scene, rng, agents)
        headings = rng.uniform(-math.pi, math.pi, cfg.robots)
        if self.coordinator is not None:  # face along a grid axis
            headings = np.round(headings / (math.pi / 2)) * (math.pi / 2)
        self.world.begin(scene, positions, headings, agents)
        self._caps = np.zeros((6 * len(agents), 5))  # where the agents drive next
        self._bodies = np.zeros((len(agents), 5))  # where they are
        self._still = np.zeros(cfg.robots)  # [s] each robot has stood still
        if self.coordinator is not None:
            self.coordinator.reset(self._fleet_map, positions.copy(), rng)
        if spec.navigated:
            ncfg = cfg.env.from_kwargs(cfg.env, replanning=True, map_knowledge="static_only")
            self._floor = knowledge.floor_map(scene, "static_only", ncfg)
            self._tables = planners.default_landmarks(self._floor)
            self.navigators = [Navigator(ncfg) for _ in range(cfg.robots)]
        self.stream = TaskStream(spots, seed=int(rng.integers(2**63)))
        self.open: list[Task] = [self.stream.next() for _ in range(cfg.pool)]
        n = cfg.robots
        self.tasks: list[Task | None] = [None] * n
        self.targets = np.full((n, 2), np.nan)
        self.dwell = np.zeros(n)
        self.battery = (rng.uniform(0.3, 1.0, n) if cfg.chargers else np.ones(n))
        self.counts = {k: np.zeros(n, dtype=np.int64) for k in _COUNTS}
        self.robot_pairs = 0
        self._task_terms = np.zeros(n)
        self._steps = 0
        self.time = 0.0
        self.stats = FleetStats(n, cfg.env.dt)
        self.agents = list(self.possible_agents)
        t0 = time.perf_counter()
        self._dispatch()
        self._coordinate()
        self.stats.planning_ms.append((time.perf_counter() - t0) * 1e3)
        self.world.observe()
        all_obs = self.world.obs.copy()
        obs = {a: all_obs[i] for i, a in enumerate(self.agents)}
        return obs, self._infos(self.agents)

    def step(self, actions: dict[str, Any]) -> tuple[dict, dict, dict, dict, dict]:
        if not self.agents:
            raise RuntimeError("the episode is over (or never began); call reset()")
        if not isinstance(actions, dict):
            raise TypeError(f"actions must be a dict keyed by agent, got {type(actions).__name__}")
        try:
            rows = [actions[a] for a in self.possible_agents]
        except KeyError as e:
            raise ValueError(f"no action for {e.args[0]!r}; every live agent acts each step"
                             ) from None
        try:
            act = np.array(rows, dtype=np.float64)
        except (TypeError, ValueError):
            act = np.zeros(0)
        if act.shape != (self.config.robots, 2):
            bad = [a for a, r in zip(self.possible_agents, rows, strict=True)
                   if np.shape(r) != (2,)]
            raise ValueError(f"every action must have shape (2,) (speed, turn rate); "
                             f"{', '.join(bad[:3]) or 'some'} do not")
        act = np.hstack([act, np.zeros((len(act), 1))])
        for nav_i, nav in enumerate(self.navigators):
            if nav.command is not None and _IS_TRAVEL[self.world.phase[nav_i]]:
                act[nav_i] = nav.command
        return self.step_array(act)

    def step_array(self, act: NDArray[np.float64]) -> tuple[dict, dict, dict, dict, dict]:
        """:meth:`step` with the actions as an (N, 2) or (N, 3) array (robot order)."""
        with planners.landmark_default():
            return self._step_array(act)

    def _step_array(self, act: NDArray[np.float64]) -> tuple[dict, dict, dict, dict, dict]:
        w = self.world
        cfg = self.config
        self.robot_pairs += w.step(act)
        self._steps += 1
        self.time = self._steps * cfg.env.dt
        self._count_contacts()
        t0 = time.perf_counter()
        self._task_terms[:] = 0.0
        self._advance()
        self._dispatch()
        self._coordinate()
        self.stats.planning_ms.append((time.perf_counter() - t0) * 1e3)
        w.observe()
        self.stats.update(self.time, w.positions, _IS_TRAVEL[w.phase],
                          None if self.directives is None else self.directives.waiting_for)
        trunc = self._steps >= cfg.steps
        agents = self.agents
        all_obs = w.obs.copy()
        obs = {a: all_obs[i] for i, a in enumerate(agents)}
        total = (w.terms[:, K_TOTAL] + self._task_terms).tolist()
        rewards = dict(zip(agents, total, strict=False))
        terms = dict.fromkeys(agents, False)
        truncs = dict.fromkeys(agents, trunc)
        infos = self._infos(agents)
        if trunc:
            self.agents = []
        return obs, rewards, terms, truncs, infos

    def render(self) -> NDArray[np.uint8] | None:
        if self.render_mode is None:
            import gymnasium

            gymnasium.logger.warn("render() called without a render_mode; use "
                                  "render_mode='rgb_array'")
            return None
        if self.world.scene is None:
            raise RuntimeError("call reset() before render()")
        if self._renderer is None:
            from .render import FleetRenderer

            self._renderer = FleetRenderer(self.config.env.render_size)
        frame = self._renderer.frame(self)
        if self.render_mode == "human":
            if self._window is None:
                from ..rendering.window import Window

                self._window = Window(self.config.env.render_size, "mlb-nav fleet")
            self._window.show(frame)
            return None
        return frame

    def close(self) -> None:
        self._renderer = None
        if self._window is not None:
            self._window.close()
            self._window = None

    def state(self) -> NDArray[np.float64]:
        """The global state: every robot's (x, y, heading, speed, phase)."""
        w = self.world
        return np.column_stack([w.positions, w.headings, w.speeds, w.phase]).astype(np.float64)

    # -- tasks --------------------------------------------------------------------------
    def _spots_of(self, scene: Scene) -> TaskSpots:
        key = id(scene)
        if key not in self._spots:
            spots = task_spots(scene.costmap, scene.layout,
                               drop_slots=self.config.drop_slots)
            if self.coordinator is not None:
                spots = spots.map(self.coordinator.snap)
            self._spots[key] = spots
            self._scene_refs = [*getattr(self, "_scene_refs", []), scene]  # ids stay valid
        return self._spots[key]

    def _count_contacts(self) -> None:
        c = self.world.contact
        for code, key in ((FK.ROBOT, "collisions_robot"), (FK.SHELF, "collisions_shelf"),
                          (FK.AGENT, "collisions_agent")):
            self.counts[key] += c == code
        if self.config.chargers:
            self.battery -= self.config.battery_drain * self.config.env.dt * (
                np.abs(self.world.speeds) > 1e-3)
            np.clip(self.battery, 0.0, 1.0, out=self.battery)

    def _advance(self) -> None:
        """Arrivals start dwells; ended dwells start the next leg or free the robot."""
        w = self.world
        cfg = self.config
        dt = cfg.env.dt
        ph = w.phase
        travel = _IS_TRAVEL[ph]
        if travel.any():
            d = np.hypot(*(w.positions - self.targets).T)
            for i in np.flatnonzero(travel & (d <= self._arrive)).tolist():
                ph[i] += 1
                self.dwell[i] = (cfg.pick_dwell if ph[i] == PICKING else
                                 cfg.drop_dwell if ph[i] == DROPPING else 0.0)
                self._stay(i)
        for i in np.flatnonzero(_IS_DWELL[ph]).tolist():
            if ph[i] == CHARGING:
                self.battery[i] = min(1.0, self.battery[i] + cfg.charge_rate * dt)
                if self.battery[i] >= 1.0:
                    ph[i] = IDLE
                    self.counts["charges"][i] += 1
                continue
            self.dwell[i] -= dt
            if self.dwell[i] > 1e-9:
                continue
            task = self.tasks[i]
            if ph[i] == PICKING:
                self.counts["picks_done"][i] += 1
                self._task_terms[i] += cfg.pick_reward
                self._go(i, TO_DROP, self._drop_slot(i, task))
            else:
                self.counts["tasks_done"][i] += 1
                self._task_terms[i] += cfg.task_reward
                self.tasks[i] = None
                ph[i] = IDLE

    def _dispatch(self) -> None:
        """Give every idle robot a task (or, low on battery, a charger)."""
        w = self.world
        cfg = self.config
        idle = np.flatnonzero(w.phase == IDLE)
        if len(idle) == 0:
            return
        spots = self._spots_of(self.scene)
        if cfg.chargers and len(spots.chargers):
            low = [i for i in idle if self.battery[i] < cfg.battery_low]
            for i in low:
                d = np.hypot(*(spots.chargers - w.positions[i]).T)
                self._go(int(i), TO_CHARGER, spots.chargers[int(np.argmin(d))])
            idle = np.array([i for i in idle if i not in low], dtype=np.int64)
            if len(idle) == 0:
                return
        picks = np.array([t.pick for t in self.open])
        costs, plans = pick_costs(self.scene.costmap, w.positions[idle], picks,
                                  candidates=cfg.candidates)
        choice = assign(costs, cfg.assignment)
        taken = []
        for row, i in enumerate(idle):
            k = int(choice[row])
            if k < 0:
                continue
            task = self.open[k]
            taken.append(k)
            self.tasks[i] = task
            self._go(int(i), TO_PICK, task.pick, plans.get((row, k)))
        for k in sorted(taken, reverse=True):
            self.open.pop(k)
        while len(self.open) < cfg.pool:
            self.open.append(self.stream.next())

    def _drop_slot(self, i: int, task: Task) -> NDArray[np.float64]:
        """Where robot ``i`` delivers ``task``: the slot of the task's station or dock
        that the fewest other robots are driving to or dropping at, the task's own slot
        on ties, then the nearest (a robot no longer waits beside a slot another robot
        holds while the slot next to it is free)."""
        spots = self._spots_of(self.scene)
        slots = spots.slots_of(task.drop_index)
        if len(slots) == 1:
            return task.drop
        w = self.world
        busy = (w.phase == TO_DROP) | (w.phase == DROPPING)
        busy[i] = False
        held = self.targets[busy]
        pts = spots.drops[slots]
        load = (np.hypot(pts[:, None, 0] - held[None, :, 0],
                         pts[:, None, 1] - held[None, :, 1]) < 1e-6).sum(axis=1)
        dist = np.hypot(*(pts - w.positions[i]).T)
        k = int(np.lexsort((dist, np.arange(len(slots)) > 0, load))[0])
        return pts[k].copy()

    def _go(self, i: int, phase: int, goal: NDArray[np.float64], plan: Any = None) -> None:
        w = self.world
        w.phase[i] = phase
        self.targets[i] = goal
        start = w.positions[i].copy()
        if self.coordinator is not None:
            self.coordinator.set_goal(i, np.asarray(goal, dtype=np.float64).copy())
            return  # it drives what the coordinator releases
        if self.navigators:
            try:
                path = self.navigators[i].reset(self.scene, self._floor, self._tables, start,
                                                np.asarray(goal, dtype=np.float64))
                w.set_path(i, path.points)
                return
            except (planners.NoPathError, planners.InvalidCellError):
                pass
        w.set_path(i, self._plan(start, goal, plan))

    def _plan(self, start: NDArray[np.float64], goal: NDArray[np.float64],
              plan: Any = None) -> NDArray[np.float64]:
        """An MLB A* path's points from ``start`` to ``goal``; a straight line when none is
        found (a robot pushed into the inscribed band)."""
        goal = np.asarray(goal, dtype=np.float64)
        if plan is not None:
            return reference_from_result(plan, start, goal).points
        try:
            return plan_reference(self.scene, start, goal,
                                  planner=self.config.env.planner).points
        except (planners.NoPathError, planners.InvalidCellError):
            return np.array([start, goal])

    def _stay(self, i: int) -> None:
        if self.coordinator is not None:  # its released path ends here
            self.coordinator.set_goal(i, None)
        else:
            self.world.set_path(i, self.world.positions[i].copy())

    # -- coordination -------------------------------------------------------------------
    def _coordinate(self) -> None:
        w = self.world
        if self.coordinator is not None:
            ag = w.agents
            if len(ag) and hasattr(self.coordinator, "keep_out"):
                caps = self._caps
                k = FK.agent_keepout(ag.state, ag.route_points, KEEP_AHEAD, caps)
                still = (np.abs(w.speeds) < _STILL) & (np.abs(w.state[:, FK.K.S_W]) < _STILL)
                self._still = np.where(still, self._still + self.config.env.dt, 0.0)
                m = FK.agent_bodies(ag.state, self._bodies)
                self.coordinator.keep_out(caps[:k], self._still >= _AT_REST - 1e-9,
                                          self._bodies[:m])
            d = self.coordinator.update(w.positions.copy(), self.time)
            self.directives = d
            w.hold[:] = d.hold
            last = self._released
            for i, pts in enumerate(d.waypoints):
                if last is not None and (last[i] is pts or (
                        last[i].shape == pts.shape and last[i].tobytes() == pts.tobytes())):
                    continue
                pts = np.asarray(pts, dtype=np.float64).reshape(-1, 2)
                # Two or more: the released polyline itself (the first is the centre of
                # the robot's cell); one: drive to it; none: stay.
                w.set_path(i, pts if len(pts) > 1 else
                           np.vstack([w.positions[i], pts]) if len(pts) else
                           w.positions[i].copy())
            self._released = list(d.waypoints)  # the coordinator never edits them
            return
        if not self.navigators:
            return
        t = self.time
        for i, nav in enumerate(self.navigators):
            if not _IS_TRAVEL[w.phase[i]] or nav.local is None:
                continue
            st = w.state[i]
            path = nav.update(t, (st[0], st[1], st[2]), w.ranges[i], w.ray_angles,
                              float(st[FK.K.S_ARC]), w.agents, float(st[FK.K.S_CROSS]))
            if path is not None:
                w.set_path(i, path.points)

    def _make_coordinator(self, scene: Scene, rng: np.random.Generator) -> Any:
        from .coordination import FleetMap, make_coordinator

        cfg = self.config
        self._fleet_map = FleetMap(blocked=scene.occupancy.astype(bool),
                                   resolution=scene.resolution,
                                   origin=(float(scene.origin[0]), float(scene.origin[1])),
                                   robot_radius=cfg.env.robot_radius, costmap=scene.costmap)
        coord = make_coordinator(self.spec_.coordinator, **dict(cfg.coordination_options or {}))
        coord.prepare(self._fleet_map)  # the coarse grid, for snapping spawns and spots
        return coord

    def _spawn(self, scene: Scene, rng: np.random.Generator, agents: Agents
               ) -> NDArray[np.float64]:
        """N start positions: passable, apart, clear of the agents (snapped to distinct
        coarse cells with a coordinator)."""
        cfg = self.config
        cm = scene.costmap
        free = np.argwhere(cm.costs < planners.INSCRIBED)
        out: list[NDArray[np.float64]] = []
        cells: set = set()
        r = cfg.env.robot_radius
        from mlb_nav_env import _agent_kernels as AK

        for _ in range(_SPAWN_TRIES):
            rc = free[int(rng.integers(len(free)))]
            p = np.asarray(cm.cell_to_world((int(rc[0]), int(rc[1]))), dtype=np.float64)
            if self.coordinator is not None:
                p = np.asarray(self.coordinator.snap(p), dtype=np.float64)
                key = self.coordinator.cell_of(p)
                if key is None or key in cells:
                    continue
            if any(math.hypot(*(p - q)) < _SPAWN_GAP for q in out):
                continue
            if len(agents) and AK.hits_agent(float(p[0]), float(p[1]), r + 1.0,
                                             agents.state) >= 0:
                continue
            if self.coordinator is not None:
                cells.add(key)
            out.append(p)
            if len(out) == cfg.robots:
                return np.array(out)
        raise RuntimeError(f"could not place {cfg.robots} robots apart on {scene.name!r}")

    def _infos(self, agents: list[str]) -> dict[str, dict[str, Any]]:
        """Per robot: phase, hold, contact, each reward term, the task counters."""
        w = self.world
        t = w.terms
        cols = zip(
            [PHASES[p] for p in w.phase.tolist()], w.hold.tolist(),
            [_CONTACTS[c] for c in w.contact.tolist()], t[:, 0].tolist(), t[:, 1].tolist(),
            t[:, 2].tolist(), t[:, 4].tolist(), self._task_terms.tolist(),
            *[self.counts[k].tolist() for k in _COUNTS], self.battery.tolist(),
            [-1 if task is None else task.id for task in self.tasks], strict=False,
        )
        keys = ("phase", "hold", "contact", "reward_progress", "reward_cross_track",
                "reward_time", "reward_collision", "reward_task", *_COUNTS, "battery", "task")
        return {a: dict(zip(keys, row, strict=False)) for a, row in zip(agents, cols, strict=False)}


K_TOTAL = FK.K.T_TOTAL
