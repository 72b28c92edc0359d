"""Pictures (costmap, shelves by kind, places) and ``mlb-nav map export``."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from PIL import Image

import planners
import warehouses
from mlb_nav_env.cli import build_parser, main
from planners.pictures import PALETTE, costmap_rgb
from warehouses import PlaceKind, ShelfKind, generate, load_map, render
from warehouses.preview import PLACE_COLORS, SHELF_COLORS


def _pixel(img: np.ndarray, xy: tuple[float, float], res: float) -> list[int]:
    """The picture's pixel over the world point (the first picture row is north)."""
    r, c = planners.world_to_cell(xy, res)
    return img[img.shape[0] - 1 - int(r), int(c)].tolist()


def test_render_colours_shelves_by_kind_and_marks_places() -> None:
    lay = generate("thesis")
    img = render(lay, legend=False)
    assert img.shape == (600, 1000, 3) and img.dtype == np.uint8
    for kind in ShelfKind:
        s = lay.shelves_of(kind)[0]
        assert _pixel(img, s.center, 0.05) == list(SHELF_COLORS[kind])
    for kind in PlaceKind:
        p = lay.places_of(kind)[0]
        assert _pixel(img, p.xy, 0.05) == list(PLACE_COLORS[kind])
    assert img[0, 0].tolist() == list(PALETTE.lethal)  # the wall
    with_legend = render(lay)
    assert with_legend.shape[0] > 600 and with_legend.shape[1] == 1000
    assert render(lay, legend=False, scale=2).shape == (1200, 2000, 3)
    assert not np.array_equal(render(lay, legend=False, show_queries=True), img)
    with pytest.raises(ValueError, match="scale"):
        render(lay, scale=0)


def test_render_maps_and_costmaps(shared_data: Path) -> None:
    m = load_map(shared_data / "ros_maps" / "turtlebot3_world.yaml")
    img = render(m)
    assert img.shape[1] == 384 and img.shape[0] > 384
    cm = m.to_costmap()
    assert np.array_equal(render(cm, legend=False), costmap_rgb(cm))
    rgb = costmap_rgb(cm)
    assert rgb[::-1][cm.costs == planners.UNKNOWN].std(axis=0).max() == 0  # one grey
    with pytest.raises(TypeError, match="Layout"):
        render(np.zeros((3, 3)))  # type: ignore[arg-type]


def test_save_preview_writes_a_png(tmp_path: Path) -> None:
    p = warehouses.save_preview(generate("corridors"), tmp_path / "c.png", scale=2)
    with Image.open(p) as im:
        assert im.format == "PNG" and im.width == 880
    assert [f.name for f in tmp_path.iterdir()] == ["c.png"]


def test_cli_map_export(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "out"
    assert main(["map", "export", "--layout", "thesis", "--resolution", "0.05",
                 "--out", str(out)]) == 0
    printed = capsys.readouterr().out
    assert "600 x 1000 cells" in printed and "thesis.yaml" in printed
    names = sorted(f.name for f in out.iterdir())
    assert names == ["thesis.pgm", "thesis.yaml", "thesis_preview.png"]
    m = load_map(out / "thesis.yaml")
    assert np.array_equal(m.occupancy, generate("thesis").to_occupancy(0.05))
    with Image.open(out / "thesis_preview.png") as im:
        assert im.width == 1000 and im.height > 600
    assert main(["map", "export", "--layout", "random", "--seed", "3", "--resolution", "0.1",
                 "--name", "r3", "--out", str(out)]) == 0
    assert np.array_equal(load_map(out / "r3.yaml").occupancy,
                          generate("random", seed=3).to_occupancy(0.1))
    with Image.open(out / "r3_preview.png") as im:
        assert im.width >= 800  # small grids are drawn with more pixels per cell


def test_cli_errors(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit) as e:
        main(["map", "export", "--layout", "nowhere", "--out", str(tmp_path)])
    assert e.value.code == 2 and "known layouts: thesis" in capsys.readouterr().err
    with pytest.raises(SystemExit) as e:
        main(["map", "export", "--resolution", "0", "--out", str(tmp_path)])
    assert e.value.code == 2 and "resolution" in capsys.readouterr().err
    with pytest.raises(SystemExit) as e:
        main(["map", "export"])  # --out is required
    assert e.value.code == 2
    with pytest.raises(SystemExit) as e:
        main([])
    assert e.value.code == 2
    assert "map" in build_parser().format_help()
