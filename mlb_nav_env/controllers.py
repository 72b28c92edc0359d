"""A scripted controller: regulated pure pursuit on the observation's look-ahead points."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from .config import EnvConfig
from .observation import ObservationLayout

__all__ = ["PurePursuit"]

_JUMP = 0.5  # [m] a range change per step beyond this is a different object, not motion
_NOISE = 0.3  # [m/s] approach rates below this are taken as none (turning, ray spacing)
_FASTEST = 1.6  # [m/s] the fastest an agent drives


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
    stop_distance : float
        Gap [m] to an obstacle in the robot's way (a lidar hit in the corridor of its width
        and 5 cm each side, straight ahead or towards the look-ahead point) at which it
        stops and turns on the spot only; before, it drives at most the speed from which
        it can brake to a stop by then. 0 (the default) turns this off; :meth:`for_env`
        sets 0.4 m in the dynamic env (``config.navigated``).
    safe : bool
        Check each command before giving it (on in the dynamic env): the motion it
        starts, one period at the command and then braking to a stop at full deceleration
        while still turning, must keep the robot's disc ``safety_margin`` clear of every
        lidar hit, or at least not bring it closer to one than it is. A hit counts as a
        disc of half the gap between two rays at its range (an outline may reach between
        rays), growing over the whole motion at the speed the ray's range shrank since the
        last scan beyond what the robot's own motion explains (an agent driving closer,
        head-on too: it is checked from as far as it can come within a stop).
        Else it tries slower speeds, then straighter and opposite turns, then
        stopping (braking straight, or turning on the spot); of none is safe, the one that
        keeps the most clearance.
    safety_margin : float
        [m] clearance kept between the robot's disc and the lidar hits by ``safe``.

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
    stop_distance: float = 0.0
    safe: bool = False
    safety_margin: float = 0.05
    # Derived in __post_init__ (not arguments).
    _rays: NDArray[np.float64] = field(init=False, repr=False, compare=False)
    _ray_gap: float = field(init=False, repr=False, compare=False)
    _angles: NDArray[np.float64] = field(init=False, repr=False, compare=False)
    _order: NDArray[np.int64] = field(init=False, repr=False, compare=False)
    _angles_sorted: NDArray[np.float64] = field(init=False, repr=False, compare=False)
    _memory: dict[str, Any] = field(init=False, repr=False, compare=False)
    _parts: tuple[int, int, int, int, int] = field(init=False, repr=False, compare=False)

    @classmethod
    def for_env(cls, env: Any, **params: Any) -> PurePursuit:
        """A controller for ``env`` (wrapped or not), with ``params`` overriding defaults
        (``stop_distance`` 0.4 m in the dynamic env: moving agents, pallets, replanning)."""
        cfg = env.unwrapped.config
        if cfg.navigated:
            params.setdefault("stop_distance", 0.4)
            params.setdefault("safe", True)
        return cls(cfg, **params)

    def __post_init__(self) -> None:
        from .world import ray_directions

        object.__setattr__(self, "_rays", ray_directions(self.config.n_rays,
                                                         self.config.lidar_fov))
        gap = (self.config.lidar_fov / max(self.config.n_rays - 1, 1)
               if self.config.lidar_fov < 2 * math.pi - 1e-9
               else 2 * math.pi / self.config.n_rays)
        object.__setattr__(self, "_ray_gap", gap)  # [rad] between neighbouring rays
        angles = np.arctan2(self._rays[:, 1], self._rays[:, 0])
        order = np.argsort(angles)
        object.__setattr__(self, "_angles", angles)  # [rad] of each ray from the heading
        object.__setattr__(self, "_order", order)
        object.__setattr__(self, "_angles_sorted", angles[order])
        object.__setattr__(self, "_memory", {})  # the last scan and speed (approach rates)
        parts = ObservationLayout.of(self.config)  # the flat observation's parts, as bounds
        object.__setattr__(self, "_parts", (parts.waypoints.stop, parts.lidar.start,
                                            parts.lidar.stop, parts.velocity.start,
                                            parts.goal.start))

    def _gap_ahead(self, lidar: NDArray[np.float64], angle: float = 0.0) -> float:
        """Distance [m] from the robot's front to the nearest lidar hit in the corridor of
        its width (plus 0.05 m each side) towards ``angle`` [rad] from the heading; inf
        when there is none."""
        cfg = self.config
        r = lidar * cfg.lidar_range
        c, s = math.cos(angle), math.sin(angle)
        x = r * (c * self._rays[:, 0] + s * self._rays[:, 1])
        y = r * (-s * self._rays[:, 0] + c * self._rays[:, 1])
        inside = (x > 0.0) & (np.abs(y) < cfg.robot_radius + 0.05) & (lidar < 1.0)
        return float((x[inside] - cfg.robot_radius).min()) if inside.any() else math.inf

    def __call__(self, obs: NDArray[np.float32] | dict[str, NDArray[np.float32]]) -> NDArray:
        """The action (float32, shape (2,)) for one observation, flat or Dict."""
        cfg = self.config
        k = cfg.n_waypoints
        if isinstance(obs, dict):
            wp = np.asarray(obs["waypoints"], dtype=np.float64).reshape(k, 2)
            lidar = np.asarray(obs["lidar"], dtype=np.float64)
            speed, turn = (float(u) for u in obs["velocity"][:2])
            goal = np.asarray(obs["goal"], dtype=np.float64)
        else:
            o = np.asarray(obs, dtype=np.float64)
            w1, l0, l1, v0, g0 = self._parts
            wp = o[:w1].reshape(k, 2)
            lidar = o[l0:l1]
            speed, turn = o[v0], o[v0 + 1]
            goal = o[g0 : g0 + 2]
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
        ahead = math.inf
        if self.stop_distance > 0.0:  # straight on, and where it steers
            ahead = min(self._gap_ahead(lidar), self._gap_ahead(lidar, alpha))
        if (abs(alpha) > self.rotate_threshold or ahead < self.stop_distance) and (
            goal_dist > cfg.goal_tolerance
        ):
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
            if ahead < math.inf:  # something in the way: brake to stop short of it
                room = ahead - self.stop_distance - v_now * cfg.dt
                v = min(v, math.sqrt(2.0 * cfg.max_acceleration * max(room, 0.0)))
            w = v * curvature
            if abs(w) > cfg.max_turn_rate:
                w = math.copysign(cfg.max_turn_rate, w)
                v = cfg.max_turn_rate / abs(curvature)
        if self.safe:
            if speed == 0.0 and turn == 0.0:  # at rest (as at a reset): start afresh, so
                self._memory.clear()  # that an episode never depends on the one before
            v, w = self._safe_command(v, w, v_now, turn * cfg.max_turn_rate, lidar,
                                      self._approach(lidar, v_now, turn * cfg.max_turn_rate))
        action = np.array([2.0 * v / cfg.max_speed - 1.0, w / cfg.max_turn_rate], np.float32)
        return np.clip(action, -1.0, 1.0)

    def _approach(self, lidar: NDArray[np.float64], v_now: float,
                  w_now: float = 0.0) -> NDArray[np.float64]:
        """Speed [m/s] at which what each ray sees comes closer, beyond what the robot's
        own motion explains (0 for the first scan and for changes too large to be one
        object's motion). ``w_now``: the robot's turn rate [rad/s]; the last scan is
        compared in the directions the rays point now (turning, the rays sweep along
        a wall, whose range then changed as though it came closer: at 0.6 rad/s beside a
        shelf corner that sent the robot the other way, into it; seed 888050, 10 agents)."""
        cfg = self.config
        mem = self._memory
        r = lidar * cfg.lidar_range
        last, v_last = mem.get("lidar"), mem.get("speed", 0.0)
        w_last = mem.get("turn", 0.0)
        mem["lidar"], mem["speed"], mem["turn"] = r, v_now, w_now
        if last is None or len(last) != len(r):
            return np.zeros(len(r))
        hit_last = last < cfg.lidar_range
        turned = 0.5 * (w_last + w_now) * cfg.dt  # [rad] since the last scan
        if abs(turned) > 1e-12:
            at = self._angles + turned  # the rays' directions now, in the last scan's frame
            if self.config.lidar_fov >= 2 * math.pi - 1e-9:
                last = np.interp(at, self._angles_sorted, last[self._order], period=2 * math.pi)
                hit_last = np.interp(at, self._angles_sorted, hit_last[self._order].astype(
                    np.float64), period=2 * math.pi) > 1.0 - 1e-9
            else:
                inside = (at >= self._angles_sorted[0]) & (at <= self._angles_sorted[-1])
                last = np.interp(at, self._angles_sorted, last[self._order])
                hit_last = inside & (np.interp(at, self._angles_sorted, hit_last[
                    self._order].astype(np.float64)) > 1.0 - 1e-9)
        own = v_last * self._rays[:, 0]  # a standing point comes closer at v cos(angle)
        rate = (last - r) / cfg.dt - own
        ok = (lidar < 1.0) & hit_last & (np.abs(last - r) < _JUMP)
        rate = np.where(ok & (rate > _NOISE), np.minimum(rate, _FASTEST), 0.0)
        return rate

    def _clearance(self, v: float, w: float, v_now: float, w_now: float,
                   pts: NDArray[np.float64], spread: NDArray[np.float64],
                   approach: NDArray[np.float64] | None = None) -> NDArray[np.float64]:
        """Distance [m] between the robot's disc and the nearest of the discs of radius
        ``spread`` (growing by ``approach`` [m/s] for up to a second: what comes closer)
        around the points ``pts`` (robot frame) at every half period of the motion the
        command (v, w) starts: one period at the command, then braking to a stop while
        turning at the same rate (within the limits)."""
        cfg = self.config
        dt = cfg.dt
        x = y = th = 0.0
        speed, rate = v_now, w_now
        poses = []
        target = v
        dv = cfg.max_acceleration * dt
        dw = cfg.max_angular_acceleration * dt
        for _ in range(math.ceil(cfg.max_speed / dv) + 2):
            speed += min(max(target - speed, -dv), dv)
            rate += min(max(w - rate, -dw), dw)
            for f in (0.5, 1.0):  # the middle and the end of each period
                t1 = th + rate * dt * f
                if abs(rate) > 1e-9:
                    px = x + speed / rate * (math.sin(t1) - math.sin(th))
                    py = y - speed / rate * (math.cos(t1) - math.cos(th))
                else:
                    px = x + speed * dt * f * math.cos(th)
                    py = y + speed * dt * f * math.sin(th)
                poses.append((px, py))
            x, y, th = px, py, t1
            target = 0.0
            if speed <= 1e-9:
                break
        p = np.asarray(poses)
        d = np.sqrt(((p[:, None, :] - pts[None, :, :]) ** 2).sum(axis=2)) - spread[None, :]
        if approach is not None:  # what comes closer keeps coming until the robot stops
            tau = 0.5 * dt * np.arange(1, len(p) + 1)
            d -= tau[:, None] * approach[None, :]
        return d.min(axis=1) - cfg.robot_radius

    def _safe_command(self, v: float, w: float, v_now: float, w_now: float,
                      lidar: NDArray[np.float64],
                      approach: NDArray[np.float64] | None = None) -> tuple[float, float]:
        """(v, w), or the first safer command (see ``safe``); when none is safe, the one
        that reaches the margin last (then: that cuts into it least)."""
        cfg = self.config
        hit = lidar < 1.0
        if not hit.any():
            return v, w
        r = lidar[hit] * cfg.lidar_range
        # Within reach of the motion to a stop, or coming into it: what drives closer is
        # where it will be when the robot has stopped (at most a full stop from top speed).
        reach = cfg.robot_radius + cfg.max_speed ** 2 / (2 * cfg.max_acceleration) + 0.5
        stop = cfg.max_speed / cfg.max_acceleration + 2 * cfg.dt
        near = r - (0.0 if approach is None else approach[hit] * stop) < reach
        if not near.any():
            return v, w
        pts = self._rays[hit][near] * r[near, None]
        coming = None if approach is None else approach[hit][near]
        # An outline may reach between two rays: each hit counts as a disc of half the
        # gap to the next ray (at its range), which the robot's disc must keep clear of.
        spread = r[near] * math.tan(0.5 * self._ray_gap)
        now = float((r[near] - spread).min()) - cfg.robot_radius
        need = min(self.safety_margin, now - 1e-3)
        best, best_key = (0.0, 0.0), (-1, -math.inf)
        for cand in ((v, w), (0.5 * v, w), (0.25 * v, w), (v, 0.5 * w), (v, 0.0),
                     (0.5 * v, 0.0), (v, -w), (0.0, w), (0.0, 0.0), (0.0, -w)):
            c = self._clearance(cand[0], cand[1], v_now, w_now, pts, spread, coming)
            bad = np.flatnonzero(c < need)
            if len(bad) == 0:
                return cand
            key = (int(bad[0]), -float(np.maximum(need - c, 0.0).sum()))
            if key > best_key:
                best, best_key = cand, key
        return best

    def predict(self, obs: Any, state: Any = None, episode_start: Any = None,
                deterministic: bool = True) -> tuple[NDArray[np.float32], None]:
        """Stable-Baselines3's policy interface: ``(action, None)``; batches of flat
        observations (2-D arrays) give batches of actions."""
        if isinstance(obs, np.ndarray) and obs.ndim == 2:
            out = []
            for o in obs:  # scans of different envs: no approach rates between them
                self._memory.clear()
                out.append(self(o))
            self._memory.clear()
            return np.stack(out), None
        return self(obs), None
