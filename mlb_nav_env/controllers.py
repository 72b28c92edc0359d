"""A scripted controller: regulated pure pursuit on the observation's look-ahead points."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from .config import EnvConfig

__all__ = ["PurePursuit"]


@dataclass(frozen=True)
class PurePursuit:
    """Regulated pure pursuit (in the spirit of Nav2's RPP controller) that reads only the
    observation, so it runs wherever an agent would.

    It steers towards the look-ahead point at distance ``L = clip(lookahead_time * v,
    min_lookahead, max_lookahead)`` along the observed waypoints with curvature
    ``2 sin(alpha) / L``, turns on the spot when that point lies more than
    ``rotate_threshold`` off the heading, and slows down on tight curves, near obstacles
    (from the lidar) and near the goal.

    Parameters
    ----------
    config : EnvConfig
        The environment's configuration (scales of the observation, robot limits).
    min_lookahead, max_lookahead : float
        Look-ahead distance bounds [m].
    lookahead_time : float
        Look-ahead distance per speed [s].
    rotate_threshold : float
        Heading error [rad] above which the robot turns on the spot.
    rotate_gain : float
        Turn rate per heading error when turning on the spot [1/s].
    min_turn_radius : float
        Curves tighter than this radius [m] are driven proportionally slower.
    approach_distance : float
        Gap [m] between the robot's edge and the nearest lidar hit below which it slows.
    goal_gain : float
        Speed limit per metre to the goal [1/s].
    min_speed : float
        Slowest forward speed [m/s] when driving (not turning on the spot).

    Examples
    --------
    >>> import gymnasium as gym, mlb_nav_env
    >>> env = gym.make("MLBWarehouse-v0", layout="open")
    >>> policy = PurePursuit.for_env(env)
    >>> obs, _ = env.reset(seed=1)
    >>> action = policy(obs)
    >>> action.shape, action.dtype
    ((2,), dtype('float32'))
    """

    config: EnvConfig
    min_lookahead: float = 0.6
    max_lookahead: float = 1.2
    lookahead_time: float = 0.8
    rotate_threshold: float = 0.9
    rotate_gain: float = 2.5
    min_turn_radius: float = 0.9
    approach_distance: float = 0.5
    goal_gain: float = 1.2
    min_speed: float = 0.15

    @classmethod
    def for_env(cls, env: Any, **params: Any) -> PurePursuit:
        """A controller for ``env`` (wrapped or not), with ``params`` overriding defaults."""
        return cls(env.unwrapped.config, **params)

    def __call__(self, obs: NDArray[np.float32] | dict[str, NDArray[np.float32]]) -> NDArray:
        """The action (float32, shape (2,)) for one observation, flat or Dict."""
        cfg = self.config
        k = cfg.n_waypoints
        if isinstance(obs, dict):
            wp = np.asarray(obs["waypoints"], dtype=np.float64).reshape(k, 2)
            lidar = np.asarray(obs["lidar"], dtype=np.float64)
            speed = float(obs["velocity"][0])
            goal = np.asarray(obs["goal"], dtype=np.float64)
        else:
            o = np.asarray(obs, dtype=np.float64)
            wp = o[: 2 * k].reshape(k, 2)
            lidar = o[2 * k : 2 * k + cfg.n_rays]
            base = 2 * k + cfg.n_rays
            speed = o[base]
            goal = o[base + 2 : base + 4]
        wp = wp * (k * cfg.waypoint_spacing + cfg.cross_track_range)
        v_now = speed * cfg.max_speed
        goal_dist = math.hypot(goal[0], goal[1]) * cfg.goal_range
        # Look-ahead point: the first waypoint at least L away (else the last one).
        lookahead = min(max(self.lookahead_time * v_now, self.min_lookahead), self.max_lookahead)
        dist = np.hypot(wp[:, 0], wp[:, 1])
        far = np.flatnonzero(dist >= lookahead)
        i = int(far[0]) if far.size else k - 1
        x, y = float(wp[i, 0]), float(wp[i, 1])
        d = max(float(dist[i]), 1e-6)
        alpha = math.atan2(y, x)
        if abs(alpha) > self.rotate_threshold and goal_dist > cfg.goal_tolerance:
            v = 0.0
            w = max(-cfg.max_turn_rate, min(cfg.max_turn_rate, self.rotate_gain * alpha))
        else:
            curvature = 2.0 * math.sin(alpha) / d
            v = cfg.max_speed
            if abs(curvature) * self.min_turn_radius > 1.0:
                v /= abs(curvature) * self.min_turn_radius
            gap = float(lidar.min()) * cfg.lidar_range - cfg.robot_radius
            if gap < self.approach_distance:
                v *= max(gap, 0.0) / self.approach_distance
            v = min(v, self.goal_gain * goal_dist)
            v = max(v, self.min_speed)
            w = v * curvature
            if abs(w) > cfg.max_turn_rate:
                w = math.copysign(cfg.max_turn_rate, w)
                v = cfg.max_turn_rate / abs(curvature)
        action = np.array([2.0 * v / cfg.max_speed - 1.0, w / cfg.max_turn_rate], np.float32)
        return np.clip(action, -1.0, 1.0)

    def predict(self, obs: Any, state: Any = None, episode_start: Any = None,
                deterministic: bool = True) -> tuple[NDArray[np.float32], None]:
        """Stable-Baselines3's policy interface: ``(action, None)``; batches of flat
        observations (2-D arrays) give batches of actions."""
        if isinstance(obs, np.ndarray) and obs.ndim == 2:
            return np.stack([self(o) for o in obs]), None
        return self(obs), None
