"""The viewer's pure parts: the results panel's grading, the screen layout, the script
format, and the map picture of maps larger than the screen."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from mlb_nav_env.viewer import (
    ClickCell,
    ClickWorld,
    FrameDrawer,
    Grade,
    KeyPress,
    LoadMap,
    MapSource,
    PointerDown,
    PointerMove,
    PointerUp,
    ScreenLayout,
    Screenshot,
    SetRadius,
    Viewer,
    parse_script,
    results_panel,
)
from mlb_nav_env.viewer.results import PlannerRun
from planners import PlanResult


def fake(planner: str, seconds: float, length: float) -> PlanResult:
    path = np.array([[0, 0], [0, 1]])
    return PlanResult(planner, path, path, 10.0, length, 3, 100, seconds, 0.0, 0.0, 0.05,
                      (0.0, 0.0))


def test_grades_and_recommendation():
    runs = [PlannerRun("mlb_astar", "MLB A*", fake("mlb_astar", 0.010, 30.0)),
            PlannerRun("astar", "A*", fake("astar", 0.050, 30.0)),
            PlannerRun("dijkstra", "Dijkstra", fake("dijkstra", 0.100, 30.0)),
            PlannerRun("mlb_astar[thesis]", "MLB A* (thesis)",
                       fake("mlb_astar[thesis]", 0.005, 33.0)),
            PlannerRun("bidirectional_astar", "Bidirectional A*", error="no path")]
    p = results_panel(runs)
    grades = {r.key: (r.time_grade, r.length_grade) for r in p.rows}
    assert grades["mlb_astar"] == (Grade.GOOD, Grade.GOOD)
    assert grades["astar"] == (Grade.MEDIUM, Grade.GOOD)  # (50 - 5) / 95 = 0.47
    assert grades["dijkstra"] == (Grade.POOR, Grade.GOOD)
    assert grades["mlb_astar[thesis]"] == (Grade.GOOD, Grade.POOR)
    # Scores 0.5 n_time + 0.5 n_length: MLB A* 0.026, thesis variant 0.5.
    assert p.recommended == "mlb_astar"
    assert p.row("mlb_astar").score == pytest.approx(0.5 * 5 / 95)
    assert p.row("bidirectional_astar").cells == ("-",) * 5
    assert p.row("astar").cells == ("50.0", "30.00", "10.0", "100", "3")
    one = results_panel(runs[:1])
    assert one.recommended == "mlb_astar" and one.rows[0].time_grade is Grade.GOOD
    assert results_panel(runs[4:]).recommended is None


@pytest.mark.parametrize(("shape", "scale", "step"), [
    ((600, 1000), 1, 1), ((300, 400), 2, 1), ((40, 30), 17, 1), ((2000, 1500), 1, 3),
])
def test_layout_scales(shape, scale, step):
    lay = ScreenLayout.for_map(shape)
    assert (lay.scale, lay.step) == (scale, step)
    m = lay.map_rect
    assert m.w <= 1000 and m.h <= 680 and lay.size == (m.w + 460, max(m.h, 680))
    assert lay.hit(m.x + 1, m.y + 1) == "map" and lay.hit(lay.left + 1, lay.size[1] - 2) is None


@given(st.integers(1, 3000), st.integers(1, 3000), st.data())
def test_cells_and_pixels_round_trip(h, w, data):
    lay = ScreenLayout.for_map((h, w))
    r = data.draw(st.integers(0, h - 1))
    c = data.draw(st.integers(0, w - 1))
    px, py = lay.pixel_of((r, c))
    assert lay.map_rect.contains(px, py)
    back = lay.cell_at(px, py)
    assert back is not None
    if lay.step == 1:
        assert back == (r, c)
    else:  # the cell picked for a pixel is in the same block
        assert (back[0] // lay.step, back[1] // lay.step) == (r // lay.step, c // lay.step)


def test_slider_positions():
    lay = ScreenLayout.for_map((600, 1000))
    assert [lay.slider_value(lay.slider_x(v)) for v in range(21)] == list(range(21))
    assert lay.slider_value(-50) == 0 and lay.slider_value(10**5) == 20
    assert lay.hit(lay.slider_x(7), lay.slider.y + 3) == "slider"
    for i in range(5):
        r = lay.planner_row(i)
        assert lay.hit(r.x + 1, r.y + 1) == f"planner:{i}"


def test_script_format(tmp_path):
    text = """
    # comments and blank lines are skipped
    {"click": [1, 2.5]}
    {"click_cell": [3, 4]}
    {"press": [10, 20]}
    {"key": "]"}
    {"radius": 7}
    {"load": "maps/a.yaml"}
    {"screenshot": "/tmp/x.png"}
    """
    events = parse_script(text, base=tmp_path)
    assert events == [ClickWorld(1.0, 2.5), ClickCell(3, 4), PointerMove(10, 20),
                      PointerDown(10, 20), PointerUp(10, 20), KeyPress("]", "]"), SetRadius(7),
                      LoadMap(str(tmp_path / "maps/a.yaml")), Screenshot("/tmp/x.png")]
    for bad, why in [('{"click": [1]}', "pair"), ('{"click_cell": [1.5, 2]}', "integer"),
                     ('{"radius": "5"}', "cannot read"), ("click 1 2", "not JSON"),
                     ('{"key": "p", "plan": true}', "one key")]:
        with pytest.raises(ValueError, match=why):
            parse_script("\n" + bad)


def test_viewer_rejects_bad_arguments(open_source):
    with pytest.raises(ValueError, match="unknown planner"):
        Viewer(open_source, chosen=["astar", "rrt"])
    with pytest.raises(ValueError, match=r"0\.\.20"):
        Viewer(open_source, radius=25)


def test_large_map_is_max_pooled_so_walls_show():
    occ = np.zeros((1500, 2400), bool)
    occ[700, :] = True  # a one-cell wall
    v = Viewer(MapSource("big", occ, np.zeros_like(occ)), radius=0, chosen=["astar"])
    v.finish()
    lay = v.layout
    assert lay.step == 3
    img, _ = FrameDrawer().draw(v)
    px, py = lay.pixel_of((700, 1200))
    assert tuple(img[py, px]) == (70, 70, 80)  # the lethal colour of the one palette
    v.handle(ClickCell(100, 100))
    v.handle(ClickCell(1400, 2300))
    v.handle(KeyPress("p"))
    v.finish()
    assert v.state.panel.rows[0].error is not None  # the wall splits the floor


def test_rebuild_shows_progress(open_source):
    v = Viewer(open_source, chosen=["mlb_astar", "mlb_astar[thesis]"])
    v.finish()
    v.handle(SetRadius(9))
    seen = []
    while v.step():
        seen.append(v.state.progress[1])
        labels = [label.text for label in FrameDrawer().draw(v)[1]]
        assert seen[-1] + " ..." in labels
    assert seen == ["Inflating the costmap: radius 9 cells",
                    "Building landmark tables for MLB A*",
                    "Building landmark tables for MLB A* (thesis)"]
    assert v.state.progress is None and v.state.message == "Inflation radius: 9 cells"
