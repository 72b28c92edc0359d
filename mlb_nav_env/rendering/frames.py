"""Drawing the env's world with pygame (imported lazily, as everywhere in :mod:`.rendering`).

A frame shows the costmap with its inflated band, the shelves coloured by kind, the
reference path and its waypoints, the look-ahead points, the lidar rays, the robot with
its heading, the goal and a text line; in the dynamic env also the pallets, the moving
agents (people as discs, forklifts as rectangles), the obstacles the robot discovered
and that it does not know from its map (magenta), and its earlier plans (pale red).
The static part (map, shelves) is drawn once per scene and the reference path once per
plan; a frame blits those and draws the rest.
The canvas is a 24-bit RGB surface, so a frame is one contiguous copy of its pixels.
"""

from __future__ import annotations

import math
import weakref
from typing import Any

import numpy as np
from numpy.typing import NDArray

import planners
from planners.pictures import costmap_rgb
from warehouses import SHELF_COLORS, ShelfKind

from ..world import World
from ._pygame import import_pygame, rgb_surface, surface_rgb

__all__ = ["COLOURS", "Renderer"]

COLOURS: dict[str, tuple[int, int, int]] = {
    "letterbox": (40, 40, 46),
    "large_shelf": SHELF_COLORS[ShelfKind.LARGE_SHELF],  # as in warehouses previews
    "small_shelf": SHELF_COLORS[ShelfKind.SMALL_SHELF],
    "object_area": SHELF_COLORS[ShelfKind.OBJECT_AREA],
    "path": (214, 40, 40),  # MLB A* is red in the thesis's GUI
    "waypoint": (150, 20, 20),
    "lookahead": (250, 200, 30),
    "lidar": (60, 170, 230),
    "lidar_hit": (20, 110, 200),
    "robot": (30, 30, 34),
    "heading": (255, 255, 255),
    "goal": (30, 160, 60),
    "text": (20, 20, 20),
    "text_bg": (255, 255, 255),
    "person": (235, 120, 30),
    "forklift": (240, 190, 20),
    "agent_edge": (60, 40, 10),
    "pallet": (150, 100, 50),
    "discovered": (200, 40, 160),  # obstacles the robot found with its lidar
    "old_plan": (240, 160, 160),
    # Recovery behaviours: a ring where each started (for 3 s), and round the robot
    # while one runs.
    "recovery_clear": (0, 170, 170),
    "recovery_rotate": (120, 60, 200),
    "recovery_backup": (220, 60, 60),
    "recovery_wait": (110, 110, 110),
}

_EVENT_SECONDS = 3.0  # [s] a recovery's ring stays where it started this long
_SHELF_COLOUR = {"LARGE_SHELF": "large_shelf", "SMALL_SHELF": "small_shelf",
                 "OBJECT_AREA": "object_area"}


class Renderer:
    """Draws :class:`World` frames into numpy arrays, and shows them in a window.

    Parameters
    ----------
    size : tuple of int
        Frame (width, height) [px]; the map is letterboxed into it, y pointing up.
    fps : float
        Frames per second of the window (``show``).
    """

    def __init__(self, size: tuple[int, int] = (1000, 600), fps: float = 10.0) -> None:
        self.size = (int(size[0]), int(size[1]))
        self.fps = float(fps)
        self._pg: Any = None
        self._canvas: Any = None
        self._font: Any = None
        self._scene_layers: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()
        self._episode_key: tuple[Any, Any] | None = None
        self._episode_layer: Any = None
        self._window: Any = None
        self._clock: Any = None
        self._transform = (1.0, 0.0, 0.0, 0.0)  # scale [px/m], x0, y0 [px], height [px]

    # -- pygame, lazily ---------------------------------------------------------------
    def _pygame(self) -> Any:
        if self._pg is None:
            pygame = import_pygame()
            self._pg = pygame
            self._canvas = rgb_surface(self.size)
            self._font = pygame.font.Font(None, 20)
        return self._pg

    # -- coordinates --------------------------------------------------------------------
    def _fit(self, world: World) -> None:
        scene = world.scene
        wm, hm = scene.size_m
        ox, oy = scene.origin
        w, h = self.size
        scale = min(w / wm, h / hm)
        x0 = (w - wm * scale) / 2.0 - ox * scale
        top = (h - hm * scale) / 2.0 + (oy + hm) * scale  # pixel row of y = 0
        self._transform = (scale, x0, top, hm)

    def to_px(self, xy: NDArray[np.float64]) -> NDArray[np.float64]:
        """World points (..., 2) [m] to pixel coordinates (..., 2) of the last drawn scene."""
        scale, x0, top, _ = self._transform
        p = np.asarray(xy, dtype=np.float64)
        return np.stack([x0 + p[..., 0] * scale, top - p[..., 1] * scale], axis=-1)

    # -- layers -------------------------------------------------------------------------
    def _scene_layer(self, world: World) -> Any:
        scene = world.scene
        layer = self._scene_layers.get(scene)
        if layer is not None:
            return layer
        pg = self._pygame()
        scale, x0, top, hm = self._transform
        layer = pg.Surface(self.size, 0, self._canvas)
        layer.fill(COLOURS["letterbox"])
        rgb = costmap_rgb(scene.costmap)  # north up: first row = top of the map
        small = pg.surfarray.make_surface(np.ascontiguousarray(rgb.transpose(1, 0, 2)))
        wm, _ = scene.size_m
        w_px = max(1, round(wm * scale))
        h_px = max(1, round(hm * scale))
        ox, oy = scene.origin
        left = round(x0 + ox * scale)
        upper = round(top - (oy + hm) * scale)
        layer.blit(pg.transform.scale(small, (w_px, h_px)), (left, upper))
        for shelf in scene.shelves:
            name = _SHELF_COLOUR.get(getattr(shelf.kind, "name", ""), "lethal")
            (px, py), = self.to_px(np.array([[shelf.x, shelf.y + shelf.h]]))
            rect = pg.Rect(round(px), round(py), max(1, round(shelf.w * scale)),
                           max(1, round(shelf.h * scale)))
            pg.draw.rect(layer, COLOURS[name], rect)
        self._scene_layers[scene] = layer
        return layer

    def _path_layer(self, world: World) -> Any:
        key = (world.scene, world.path)
        if self._episode_key is not None and all(
            a is b for a, b in zip(key, self._episode_key, strict=True)
        ):
            return self._episode_layer
        pg = self._pygame()
        layer = self._scene_layer(world).copy()
        pts = self.to_px(world.path.points)
        if len(pts) >= 2:
            pg.draw.lines(layer, COLOURS["path"], False, pts.tolist(), 2)
        for x, y in pts.tolist():
            pg.draw.circle(layer, COLOURS["waypoint"], (round(x), round(y)), 2)
        gx, gy = pts[-1]
        scale = self._transform[0]
        rad = max(3, round(world.config.goal_tolerance * scale))
        pg.draw.circle(layer, COLOURS["goal"], (round(gx), round(gy)), rad, 2)
        pg.draw.line(layer, COLOURS["goal"], (gx - rad, gy), (gx + rad, gy), 2)
        pg.draw.line(layer, COLOURS["goal"], (gx, gy - rad), (gx, gy + rad), 2)
        self._episode_key = key
        self._episode_layer = layer
        return layer

    # -- frames -------------------------------------------------------------------------
    def _dynamic(self, canvas: Any, world: World, navigator: Any) -> None:
        """Pallets, discovered obstacles, earlier plans and the moving agents."""
        pg = self._pg
        scale = self._transform[0]
        for x, y, w, h in world.pallets:
            (px, py), = self.to_px(np.array([[x, y + h]]))
            pg.draw.rect(canvas, COLOURS["pallet"], pg.Rect(round(px), round(py),
                                                            max(1, round(w * scale)),
                                                            max(1, round(h * scale))))
        if navigator is not None and navigator.local is not None:
            lc = navigator.local
            cells = np.argwhere(lc.occupancy & ~lc.known)
            if len(cells):
                xy = planners.cell_to_world(cells, lc.resolution, lc.origin)
                side = max(1, round(lc.resolution * scale))
                for px, py in self.to_px(xy).tolist():
                    canvas.fill(COLOURS["discovered"],
                                (round(px - side / 2), round(py - side / 2), side, side))
            for pts in navigator.plans[:-1]:
                if len(pts) >= 2:
                    pg.draw.lines(canvas, COLOURS["old_plan"], False,
                                  self.to_px(pts).tolist(), 1)
            for t, name, ex, ey in navigator.events:
                if navigator.time - t <= _EVENT_SECONDS:
                    (px, py), = self.to_px(np.array([[ex, ey]]))
                    pg.draw.circle(canvas, COLOURS[f"recovery_{name}"], (round(px), round(py)),
                                   max(4, round(0.8 * scale)), 3)
        agents = world.agents
        rows = zip(agents.kinds, agents.xy, agents.heading, agents.half_length,
                   agents.half_width, agents.is_disc, strict=True)
        for kind, centre, heading, hl, hw, disc in rows:
            colour = COLOURS.get(kind, COLOURS["person"])
            (cx, cy), = self.to_px(centre[None])
            c, s = math.cos(heading), math.sin(heading)
            if disc:
                rad = max(2, round(hl * scale))
                pg.draw.circle(canvas, colour, (round(cx), round(cy)), rad)
                pg.draw.circle(canvas, COLOURS["agent_edge"], (round(cx), round(cy)), rad, 1)
            else:
                corners = np.array([[hl, hw], [-hl, hw], [-hl, -hw], [hl, -hw]])
                xy = centre + corners @ np.array([[c, s], [-s, c]])
                poly = self.to_px(xy).tolist()
                pg.draw.polygon(canvas, colour, poly)
                pg.draw.polygon(canvas, COLOURS["agent_edge"], poly, 1)
            pg.draw.line(canvas, COLOURS["agent_edge"], (cx, cy),
                         (cx + c * hl * scale, cy - s * hl * scale), 2)

    def draw(self, world: World, text: str = "", navigator: Any = None) -> Any:
        """Draw the world onto the canvas (a pygame Surface) and return it; with the
        env's ``navigator`` (:class:`~mlb_nav_env.navigation.Navigator`) also what the
        robot discovered and its earlier plans."""
        if world.scene is None or world.path is None:
            raise RuntimeError("nothing to draw before the first reset")
        pg = self._pygame()
        self._fit(world)
        canvas = self._canvas
        canvas.blit(self._path_layer(world), (0, 0))
        self._dynamic(canvas, world, navigator)
        scale = self._transform[0]
        x, y, th = world.pose
        (rx, ry), = self.to_px(np.array([[x, y]]))
        # Look-ahead points the agent observes.
        lay = world.observation_layout
        wp = world.obs[lay.waypoints].reshape(-1, 2).astype(np.float64) * world.waypoint_scale
        c, s = math.cos(th), math.sin(th)
        world_wp = np.stack([x + c * wp[:, 0] - s * wp[:, 1], y + s * wp[:, 0] + c * wp[:, 1]], 1)
        for px, py in self.to_px(world_wp).tolist():
            pg.draw.circle(canvas, COLOURS["lookahead"], (round(px), round(py)), 3)
        # Lidar rays.
        ang = th + world.ray_angles
        hx = x + world.ranges * np.cos(ang)
        hy = y + world.ranges * np.sin(ang)
        hits = self.to_px(np.stack([hx, hy], axis=1)).tolist()
        hit = world.ranges < world.config.lidar_range - 1e-9
        for (px, py), is_hit in zip(hits, hit.tolist(), strict=True):
            pg.draw.line(canvas, COLOURS["lidar"], (rx, ry), (px, py), 1)
            if is_hit:
                pg.draw.circle(canvas, COLOURS["lidar_hit"], (round(px), round(py)), 2)
        # Robot and heading.
        rad = max(2, round(world.config.robot_radius * scale))
        centre = (round(rx), round(ry))
        pg.draw.circle(canvas, COLOURS["robot"], centre, rad)
        running = getattr(navigator, "recovery", "")
        if running:
            pg.draw.circle(canvas, COLOURS[f"recovery_{running}"], centre, rad + 4, 3)
        pg.draw.line(canvas, COLOURS["heading"], centre,
                     (rx + c * rad, ry - s * rad), max(1, rad // 4))
        if text:
            label = self._font.render(text, True, COLOURS["text"], COLOURS["text_bg"])
            canvas.blit(label, (6, 6))
        return canvas

    def frame(self, world: World, text: str = "", navigator: Any = None) -> NDArray[np.uint8]:
        """The world as a new (H, W, 3) uint8 RGB array."""
        return surface_rgb(self.draw(world, text, navigator))

    def show(self, world: World, text: str = "", navigator: Any = None) -> None:
        """Draw the world into a window and wait to keep ``fps``."""
        pg = self._pygame()
        if self._window is None:
            pg.display.init()
            self._window = pg.display.set_mode(self.size)
            pg.display.set_caption("MLBWarehouse-v0")
            self._clock = pg.time.Clock()
        canvas = self.draw(world, text, navigator)
        pg.event.pump()
        self._window.blit(canvas, (0, 0))
        pg.display.flip()
        self._clock.tick(self.fps)

    def close(self) -> None:
        """Close the window, if any. Safe to call more than once."""
        if self._window is not None and self._pg is not None:
            self._pg.display.quit()
        self._window = None
        self._clock = None
        self._episode_key = None
        self._episode_layer = None
