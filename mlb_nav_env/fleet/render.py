"""Drawing the fleet with pygame (imported lazily): every robot in its own colour with its
path, its task's pick (square) and drop (diamond), a red ring while it holds, and a line
to the robot it waits for; the moving agents; a text line with the counters."""

from __future__ import annotations

import colorsys
import math
from typing import Any

import numpy as np
from numpy.typing import NDArray

from mlb_nav_env import _agent_kernels as AK

from ..rendering._pygame import surface_rgb
from ..rendering.frames import COLOURS, Renderer

__all__ = ["FleetRenderer", "robot_colours"]


def robot_colours(n: int) -> list[tuple[int, int, int]]:
    """``n`` distinct colours (hues spread by the golden ratio, alternating brightness)."""
    out = []
    for i in range(n):
        h = (i * 0.618033988749895) % 1.0
        r, g, b = colorsys.hsv_to_rgb(h, 0.85, 0.95 if i % 2 == 0 else 0.7)
        out.append((round(255 * r), round(255 * g), round(255 * b)))
    return out


class FleetRenderer:
    """Frames of a :class:`~mlb_nav_env.fleet.env.FleetEnv` as (H, W, 3) uint8 arrays.

    Parameters
    ----------
    size : tuple of int
        Frame (width, height) [px].
    """

    def __init__(self, size: tuple[int, int] = (1000, 600)) -> None:
        self.base = Renderer(size)
        self._colours: list[tuple[int, int, int]] = []

    def frame(self, env: Any) -> NDArray[np.uint8]:
        """Draw the env's current state."""
        base = self.base
        pg = base._pygame()
        w = env.world
        base._fit(w)
        canvas = base._canvas
        canvas.blit(base._scene_layer(w), (0, 0))
        n = w.n
        if len(self._colours) != n:
            self._colours = robot_colours(n)
        scale = base._transform[0]
        rad = max(2, round(env.config.env.robot_radius * scale))
        d = env.directives
        waiting = d.waiting_for if d is not None else np.full(n, -1)
        pos = base.to_px(w.positions)
        for i in range(n):  # paths, picks and drops under the robots
            col = self._colours[i]
            pts = base.to_px(w.path(i))
            if len(pts) >= 2:
                pg.draw.lines(canvas, col, False, pts.tolist(), 2)
            task = env.tasks[i]
            if task is not None:
                # on the way to the drop or dropping: the slot it chose (env.targets)
                drop = env.targets[i] if w.phase[i] in (3, 4) else task.drop
                (px, py), (qx, qy) = base.to_px(np.array([task.pick, drop])).tolist()
                s = max(3, rad)
                if w.phase[i] <= 2:  # the pick still to do
                    pg.draw.rect(canvas, col, pg.Rect(round(px - s), round(py - s), 2 * s, 2 * s),
                                 2)
                pg.draw.polygon(canvas, col, [(qx, qy - s - 1), (qx + s + 1, qy),
                                              (qx, qy + s + 1), (qx - s - 1, qy)], 2)
        self._agents(pg, canvas, env)
        for i in range(n):
            col = self._colours[i]
            x, y = pos[i].tolist()
            j = int(waiting[i])
            if 0 <= j < n and j != i:
                pg.draw.line(canvas, (20, 20, 20), (x, y), tuple(pos[j].tolist()), 1)
            pg.draw.circle(canvas, col, (round(x), round(y)), rad)
            th = float(w.headings[i])
            pg.draw.line(canvas, COLOURS["heading"], (x, y),
                         (x + rad * math.cos(th), y - rad * math.sin(th)), 2)
            if w.hold[i]:
                pg.draw.circle(canvas, (220, 30, 30), (round(x), round(y)), rad + 2, 2)
            if w.contact[i]:
                pg.draw.circle(canvas, (0, 0, 0), (round(x), round(y)), rad + 4, 2)
        c = env.counts
        text = (f"t {env.time:6.1f} s   {env.config.coordination.name}   robots {n}   "
                f"tasks {int(c['tasks_done'].sum())}   robot-robot {env.robot_pairs}"
                f"   robot-shelf {int(c['collisions_shelf'].sum())}   deadlocks "
                f"{env.stats.deadlocks}")
        label = base._font.render(text, True, COLOURS["text"], COLOURS["text_bg"])
        canvas.blit(label, (6, 6))
        return surface_rgb(canvas)

    def _agents(self, pg: Any, canvas: Any, env: Any) -> None:
        base = self.base
        a = env.world.agents.state
        scale = base._transform[0]
        for row in a:
            (x, y), = base.to_px(row[None, AK.A_X:AK.A_Y + 1]).tolist()
            if row[AK.A_SHAPE] == AK.SHAPE_DISC:
                pg.draw.circle(canvas, COLOURS["person"], (round(x), round(y)),
                               max(2, round(row[AK.A_HALF_LENGTH] * scale)))
                continue
            c, s = math.cos(row[AK.A_THETA]), math.sin(row[AK.A_THETA])
            hl, hw = row[AK.A_HALF_LENGTH] * scale, row[AK.A_HALF_WIDTH] * scale
            corners = [(x + c * u - s * v, y - (s * u + c * v))
                       for u, v in ((hl, hw), (-hl, hw), (-hl, -hw), (hl, -hw))]
            pg.draw.polygon(canvas, COLOURS["forklift"], corners)
            pg.draw.polygon(canvas, COLOURS["agent_edge"], corners, 1)
