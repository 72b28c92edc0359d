"""A full viewer session driven by a script, headless: the panel's numbers, refused clicks,
the paths' colours in the screenshot, the hover readout and the inflation slider."""

from __future__ import annotations

import json

import numpy as np
import pytest
from PIL import Image

import planners
from mlb_nav_env.cli import main
from mlb_nav_env.viewer import (
    PLANNERS,
    ClickCell,
    HoverWorld,
    KeyPress,
    MapSource,
    Plan,
    SetPlanners,
    Viewer,
    ViewerApp,
    parse_script,
)
from planners.pictures import PLANNER_COLOURS

START, GOAL = (1.2, 1.3), (18.6, 13.4)  # [m] corners of the open layout


def script(*lines: dict) -> str:
    return "\n".join(json.dumps(line) for line in lines)


def session(source, text: str, **kw) -> ViewerApp:
    app = ViewerApp(Viewer(source, **kw), visible=False)
    app.run(parse_script(text))
    return app


def texts(app: ViewerApp) -> list[str]:
    return [label.text for label in app.drawer.draw(app.viewer)[1]]


def test_panel_numbers_equal_planners_plan(open_source):
    app = session(open_source, script({"click": START}, {"click": GOAL}, {"key": "p"}))
    s = app.viewer.state
    cm = s.costmap
    start = tuple(int(v) for v in cm.world_to_cell(START))
    goal = tuple(int(v) for v in cm.world_to_cell(GOAL))
    assert (s.start, s.goal) == (start, goal)
    assert [r.key for r in s.panel.rows] == [p.key for p in PLANNERS]
    shown = texts(app)
    for p in PLANNERS:
        opts = {"variant": "thesis"} if p.key == "mlb_astar[thesis]" else {}
        ref = planners.plan(cm, start, goal, p.planner, **opts)
        row = s.panel.row(p.key)
        assert row.error is None
        assert row.cost == ref.cost and row.length_m == ref.length
        assert row.expansions == ref.expansions and row.max_cost == ref.max_cost
        assert row.smoothed_m == ref.waypoints_length
        _, length, cost, nodes, top = row.cells
        assert (length, cost, nodes, top) == (f"{ref.length:.2f}", f"{ref.cost:.1f}",
                                              str(ref.expansions), str(ref.max_cost))
        for cell in row.cells:
            assert cell in shown
    # The exact planners agree on the optimal cost; the thesis variant is never cheaper.
    exact = [s.panel.row(k).cost for k in ("mlb_astar", "astar", "dijkstra",
                                           "bidirectional_astar")]
    assert max(exact) - min(exact) <= 1e-9 * max(exact)
    assert s.panel.row("mlb_astar[thesis]").cost >= min(exact) * (1 - 1e-9)
    rec = s.panel.recommended
    assert rec is not None and f"Recommended: {s.panel.row(rec).label}" in shown


def test_refused_click_leaves_the_state_unchanged(open_source):
    app = session(open_source, script({"click": START}))
    before = app.viewer.state
    wall = (0, 0)  # the outer wall
    assert int(before.costmap.costs[wall]) == planners.LETHAL
    app.feed(ClickCell(*wall))
    after = app.viewer.state
    for name in ("start", "goal", "runs", "costmap", "radius", "chosen", "view"):
        assert getattr(after, name) is getattr(before, name) or \
            getattr(after, name) == getattr(before, name), name
    assert after.error and after.message.startswith("Refused goal")
    assert "cost 254 (lethal)" in after.message and "impassable" in after.message
    assert any(after.message.startswith(t) for t in texts(app))
    # Off the map: refused too.
    app.feed(ClickCell(-1, 5))
    assert app.viewer.state.start == before.start and "outside" in app.viewer.state.message


def test_each_chosen_planner_draws_its_colour(open_source, tmp_path):
    chosen = ["mlb_astar", "astar", "dijkstra", "mlb_astar[thesis]"]
    f = tmp_path / "s.jsonl"
    f.write_text(script({"planners": chosen}, {"view": "costmap"}, {"click": START},
                        {"click": GOAL}, {"plan": True}, {"hover": [10.0, 7.5]}))
    png = tmp_path / "shot.png"
    assert main(["view", "--layout", "open", "--script", str(f), "--screenshot", str(png)]) == 0
    img = np.asarray(Image.open(png).convert("RGB"))
    lay = Viewer(MapSource.from_layout("open")).layout
    assert img.shape == (lay.size[1], lay.size[0], 3)
    on_map = img[lay.map_rect.slices]
    for key, colour in PLANNER_COLOURS.items():
        n = int(np.all(on_map == colour, axis=-1).sum())
        assert (n > 0) == (key in chosen), (key, n)


def test_hover_readout(open_source):
    app = session(open_source, script({"hover": [3.33, 2.71]}))
    s = app.viewer.state
    assert s.hover == (54, 66)  # floor(2.71 / 0.05), floor(3.33 / 0.05)
    x, y = s.costmap.cell_to_world(s.hover)
    cost = int(s.costmap.costs[s.hover])
    shown = texts(app)
    assert f"Mouse: x = {x:.2f} m, y = {y:.2f} m" in shown
    assert any(t.startswith("cell (row 54, col 66), cost " + str(cost)) for t in shown)
    # The mouse on the screen: the cell under the pixel where that cell is drawn.
    lay = app.viewer.layout
    px, py = lay.pixel_of((120, 230))
    app.run(parse_script(script({"press": [px, lay.size[1] - 1]})))  # below the map: nothing
    app.viewer.handle(HoverWorld(-5.0, 1.0))
    assert app.viewer.state.hover is None and "Mouse: off the map" in texts(app)
    from mlb_nav_env.viewer import PointerMove
    app.feed(PointerMove(px, py))
    assert app.viewer.state.hover == (120, 230)


def test_slider_and_keys_rebuild_the_costmap(open_source):
    app = session(open_source, script({"click": START}))
    s0 = app.viewer.state
    lay = app.viewer.layout
    sl = lay.slider
    app.run(parse_script(script({"press": [lay.slider_x(12), sl.y + sl.h // 2]})))
    s1 = app.viewer.state
    assert s1.radius == 12 and s1.costmap is not s0.costmap
    np.testing.assert_array_equal(s1.costmap.costs, open_source.costmap(12).costs)
    graded = lambda cm: int(((cm.costs > 0) & (cm.costs < 253)).sum())  # noqa: E731
    assert graded(s1.costmap) > graded(s0.costmap)
    assert s1.start == s0.start  # still passable: kept
    assert "12" in texts(app)
    app.feed(KeyPress("]"))
    app.feed(KeyPress("]"))
    app.feed(KeyPress("["))
    assert app.viewer.state.radius == 13
    app.run(parse_script(script({"radius": 0})))
    assert app.viewer.state.radius == 0
    assert int(((app.viewer.state.costmap.costs > 0) & (app.viewer.state.costmap.costs < 253))
               .sum()) == 0
    app.feed(KeyPress("["))  # clipped at 0
    assert app.viewer.state.radius == 0
    app.run(parse_script(script({"radius": 21})))
    assert app.viewer.state.radius == 0 and app.viewer.state.error


def test_dragging_the_slider_rebuilds_once_on_release(open_source):
    from mlb_nav_env.viewer import PointerDown, PointerMove, PointerUp

    v = Viewer(open_source)
    v.finish()
    lay, sl = v.layout, v.layout.slider
    y = sl.y + sl.h // 2
    cm = v.state.costmap
    v.handle(PointerDown(lay.slider_x(5), y))
    for r in (6, 9, 15):
        v.handle(PointerMove(lay.slider_x(r), y, held=True))
        assert v.state.slider_drag == r and v.state.costmap is cm
    v.handle(PointerUp(lay.slider_x(15), y))
    v.finish()
    assert v.state.radius == 15 and v.state.slider_drag is None and v.state.costmap is not cm


def test_tick_boxes_buttons_and_keys(open_source):
    from mlb_nav_env.viewer import PointerDown

    v = Viewer(open_source)
    v.finish()
    lay = v.layout

    row = lay.planner_row(1)  # A*
    v.handle(PointerDown(row.x + 5, row.y + 5))
    assert "astar" not in v.state.chosen
    v.handle(KeyPress("2"))
    assert "astar" in v.state.chosen
    b = lay.button("view")
    v.handle(PointerDown(b.x + 3, b.y + 3))
    assert v.state.view == "costmap"
    v.handle(KeyPress("tab"))
    assert v.state.view == "map"
    v.handle(Plan())
    assert v.state.error and "start" in v.state.message
    v.handle(SetPlanners(()))
    v.handle(ClickCell(20, 20))
    v.handle(ClickCell(250, 350))
    v.handle(KeyPress("return"))
    assert v.state.error and "planner" in v.state.message and not v.busy
    v.handle(KeyPress("c"))
    assert v.state.start is None and v.state.goal is None
    v.handle(KeyPress("q"))
    assert not v.state.running


def test_clicks_cycle_start_goal_start(open_source):
    v = Viewer(open_source, chosen=["astar"])
    v.handle(ClickCell(20, 20))
    v.handle(ClickCell(250, 350))
    v.handle(Plan())
    v.finish()
    assert v.state.runs and v.state.goal == (250, 350)
    v.handle(ClickCell(30, 30))  # a third click starts over
    assert v.state.start == (30, 30) and v.state.goal is None and v.state.runs == ()


def test_no_path_is_a_row_not_a_crash():
    occ = np.zeros((60, 80), bool)
    occ[:, 40] = True  # two rooms, no door
    v = Viewer(MapSource("split", occ, np.zeros_like(occ), 0.05, (0.0, 0.0)),
               chosen=["astar", "mlb_astar"])
    v.finish()
    v.handle(ClickCell(30, 10))
    v.handle(ClickCell(30, 70))
    v.handle(Plan())
    v.finish()
    assert [r.error is not None for r in v.state.panel.rows] == [True, True]
    assert v.state.panel.recommended is None and v.state.error
    app = ViewerApp(v, visible=False)
    assert "no path" in texts(app)


def test_screenshot_key_and_load_map(tmp_path, open_source, monkeypatch):
    from viewer_helpers import ros_map_yaml

    monkeypatch.chdir(tmp_path)
    app = session(open_source, script({"key": "s"}, {"screenshot": "b.png"}))
    pngs = sorted(p.name for p in tmp_path.glob("*.png"))
    assert len(pngs) == 2 and "b.png" in pngs and app.viewer.state.screenshots == ()
    assert app.viewer.state.message == "Saved b.png"
    # Load a map by path: typed after L, then Enter.
    yaml = ros_map_yaml()
    before = app.viewer.state
    app.run(parse_script(script({"load": "/no/such/map.yaml"})))
    assert app.viewer.state.source is before.source and app.viewer.state.error
    app.feed(KeyPress("l"))
    for ch in str(yaml):
        app.feed(KeyPress(ch, ch))
    app.feed(KeyPress("return"))
    s = app.viewer.state
    assert s.source.name == yaml.name and s.costmap.shape == s.source.shape
    assert app.frame().shape[:2] == (app.viewer.layout.size[1], app.viewer.layout.size[0])


def test_cli_errors(tmp_path, capsys):
    bad = tmp_path / "bad.jsonl"
    bad.write_text('{"click": [1, 2]}\n{"jump": 3}\n')
    with pytest.raises(SystemExit) as e:
        main(["view", "--layout", "open", "--script", str(bad)])
    assert e.value.code == 2 and "script line 2" in capsys.readouterr().err
    with pytest.raises(SystemExit):
        main(["view", "m.yaml", "--layout", "open"])
    with pytest.raises(SystemExit):
        main(["view", "--layout", "open", "--planners", "astar,nope", "--script", str(bad)])


def test_docs_command_and_keys(tmp_path):
    from viewer_helpers import ROOT

    from mlb_nav_env.viewer.state import KEYS

    doc = (ROOT / "docs" / "viewer.md").read_text()
    command = ("mlb-nav view --layout thesis --script docs/viewer_demo.jsonl "
               "--screenshot docs/img/viewer.png")
    assert command in doc and (ROOT / "docs" / "img" / "viewer.png").is_file()
    demo = (ROOT / "docs" / "viewer_demo.jsonl").read_text()
    assert "\n".join(line for line in demo.splitlines() if not line.startswith("#")) in doc
    for key in ("`P`", "`C`", "`V`", "`[`", "`]`", "`1`", "`S`", "`L`", "`Q`"):
        assert key in doc
    assert len(KEYS) == 9
    # The docs' script runs (at 0.1 m/cell here, to be quick: it clicks in metres).
    png = tmp_path / "v.png"
    assert main(["view", "--layout", "thesis", "--resolution", "0.1", "--script",
                 str(ROOT / "docs" / "viewer_demo.jsonl"), "--screenshot", str(png)]) == 0
    assert Image.open(png).size == (1000 + 460, 680)


def test_interactive_loop_in_a_dummy_window(open_source):
    import pygame

    app = ViewerApp(Viewer(open_source, chosen=["astar"]), visible=True)
    try:
        lay = app.viewer.layout
        x, y = lay.pixel_of((20, 20))
        gx, gy = lay.pixel_of((250, 350))
        for kind, attrs in [
            (pygame.MOUSEMOTION, {"pos": (x, y), "rel": (0, 0), "buttons": (0, 0, 0)}),
            (pygame.MOUSEBUTTONDOWN, {"pos": (x, y), "button": 1}),
            (pygame.MOUSEBUTTONUP, {"pos": (x, y), "button": 1}),
            (pygame.MOUSEBUTTONDOWN, {"pos": (gx, gy), "button": 1}),
            (pygame.KEYDOWN, {"key": pygame.K_p, "unicode": "p", "mod": 0, "scancode": 0}),
            (pygame.KEYDOWN, {"key": pygame.K_q, "unicode": "q", "mod": 0, "scancode": 0}),
        ]:
            pygame.event.post(pygame.event.Event(kind, attrs))
        app.loop()  # returns on Q
        s = app.viewer.state
        assert not s.running and s.start == (20, 20) and s.goal == (250, 350)
        assert s.panel.row("astar").error is None
        assert pygame.display.get_surface().get_size() == lay.size
    finally:
        app.close()
        app.close()
