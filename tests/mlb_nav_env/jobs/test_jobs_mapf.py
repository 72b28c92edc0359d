"""``mlb-nav mapf``: the table, paths.json in the scen file's [x, y], the PNG and the GIF."""

from __future__ import annotations

import json

import numpy as np
import pytest
from PIL import Image

from mlb_nav_env.cli import main
from planners import mapf
from warehouses import read_movingai_map, read_scenarios


@pytest.fixture(scope="module")
def instance(shared_data):
    d = shared_data / "movingai"
    return d / "random-32-32-20.map", d / "random-32-32-20-random-1.scen"


def test_mapf_writes_paths_picture_and_gif(instance, tmp_path, capsys):
    m, s = instance
    code = main(["mapf", str(m), str(s), "--agents", "20", "--solver", "lacam",
                 "--time-limit", "5", "--seed", "3", "--out", str(tmp_path)])
    assert code == 0
    out = capsys.readouterr().out
    assert "| random-32-32-20 | 20 | lacam | True | yes |" in out
    doc = json.loads((tmp_path / "paths.json").read_text())
    for key in ("solved", "sum_of_costs", "makespan", "lower_bound", "seconds", "solver",
                "seed", "history", "paths"):
        assert key in doc
    assert doc["solver"] == "lacam" and doc["seed"] == 3 and doc["solved"]
    # [x, y] per step, starting and ending where the scen file says
    scen = read_scenarios(s)[:20]
    xy = np.array(doc["paths"])
    assert xy.shape == (20, doc["makespan"] + 1, 2)
    sx = np.array([(sc.start[1], sc.start[0]) for sc in scen])
    gx = np.array([(sc.goal[1], sc.goal[0]) for sc in scen])
    assert (xy[:, 0] == sx).all() and (xy[:, -1] == gx).all()
    grid = read_movingai_map(m)
    mapf.validate(grid, sx[:, ::-1], gx[:, ::-1], xy[:, :, ::-1])
    png = Image.open(tmp_path / "paths.png")
    assert png.size[0] >= 32 and png.size[1] >= 32
    gif = Image.open(tmp_path / "agents.gif")
    assert gif.n_frames == doc["makespan"] + 1


@pytest.mark.parametrize(("args", "match"), [
    (["--agents", "0"], "--agents must be a positive integer"),
    (["--agents", "100000"], "fewer than --agents"),
    (["--solver", "astar"], "unknown MAPF solver"),
])
def test_mapf_bad_input(instance, tmp_path, capsys, args, match):
    m, s = instance
    with pytest.raises(SystemExit) as e:
        main(["mapf", str(m), str(s), "--out", str(tmp_path), "--no-gif", *args])
    assert e.value.code == 2
    assert match in capsys.readouterr().err
