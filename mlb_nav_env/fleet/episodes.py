"""One fleet episode with the scripted controller, and its figures."""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from .controller import FleetController

__all__ = ["FleetEpisode", "run_fleet_episode"]


@dataclass(frozen=True)
class FleetEpisode:
    """The figures of one episode.

    Attributes
    ----------
    robots : int
    seconds : float
        Simulated time [s].
    tasks : int
        Deliveries completed.
    collisions_robot, collisions_shelf, collisions_agent : int
        Contacts (a robot-robot contact counts for each of the two robots).
    robot_pairs : int
        Robot-robot contacts counted once per pair.
    deadlocks : int
        Groups that stood still 30 s with work to do (:class:`.metrics.FleetStats`).
    planning_ms : (float, float)
        Median and 95th percentile of the planning and coordination time per tick [ms].
    wall : float
        Wall time [s] of the steps (the reset excluded).
    frames : list of ndarray
        Rendered frames, if asked for.
    """

    robots: int
    seconds: float
    tasks: int
    collisions_robot: int
    collisions_shelf: int
    collisions_agent: int
    robot_pairs: int
    deadlocks: int
    planning_ms: tuple[float, float]
    wall: float
    steps: int
    frames: list[NDArray[np.uint8]] = field(default_factory=list, repr=False)

    @property
    def tasks_per_robot_hour(self) -> float:
        return self.tasks / (self.robots * self.seconds / 3600.0) if self.seconds else 0.0

    @property
    def robot_steps_per_second(self) -> float:
        return self.robots * self.steps / self.wall if self.wall else 0.0


def run_fleet_episode(env: Any, seed: int, *, frame_every: int | None = None,
                      controller: Any = None,
                      on_step: Callable[[int], None] | None = None) -> FleetEpisode:
    """Run ``env`` (a :class:`~mlb_nav_env.fleet.env.FleetEnv`) from ``reset(seed)`` to
    its time limit with the scripted :class:`FleetController` (or ``controller``: a
    callable env -> actions dict); every ``frame_every`` steps a frame is rendered
    (``render_mode="rgb_array"``). ``on_step(k)`` is called after step k."""
    env.reset(seed=seed)
    ctrl: Any = controller if controller is not None else FleetController(env)
    fast = isinstance(ctrl, FleetController)
    frames = []
    steps = 0
    wall = 0.0
    while env.agents:
        t0 = time.perf_counter()
        if fast:
            env.step_array(ctrl.array())
        else:
            env.step(ctrl(env))
        wall += time.perf_counter() - t0
        steps += 1
        if frame_every and steps % frame_every == 0:
            frames.append(env.render())
        if on_step is not None:
            on_step(steps)
    c = env.counts
    return FleetEpisode(
        robots=env.config.robots, seconds=env.time, tasks=int(c["tasks_done"].sum()),
        collisions_robot=int(c["collisions_robot"].sum()),
        collisions_shelf=int(c["collisions_shelf"].sum()),
        collisions_agent=int(c["collisions_agent"].sum()), robot_pairs=int(env.robot_pairs),
        deadlocks=int(env.stats.deadlocks), planning_ms=env.stats.planning_summary(),
        wall=wall, steps=steps, frames=frames)
