"""ROS map_server maps: Nav2's loading rules, the TurtleBot3 maps, round trips, bad files,
atomic saves, and Moving AI grids in the same type."""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import pytest
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays
from PIL import Image
from warehouse_reference import map_server_values

import planners
from warehouses import (
    MapFormatError,
    RosMap,
    generate,
    load_map,
    load_movingai,
    read_movingai_map,
    read_scenarios,
    save_map,
)
from warehouses import rosmap as rosmap_module

# -- the TurtleBot3 maps: size and counts as map_server gives them ---------------------------
# Their pixels are 0, 205 and 254 only (asserted below); with occupied_thresh 0.65 and
# free_thresh 0.196, map_server makes 0 occupied (occ = 1 > 0.65), 254 free
# (occ = 1/255 < 0.196) and 205 unknown (occ = 50/255 = 0.19608, neither).
TURTLEBOT = {
    "turtlebot3_world": {"shape": (384, 384), "occupied": 870, "free": 7903, "unknown": 138683},
    "turtlebot3_navigation2_map": {
        "shape": (384, 384), "occupied": 795, "free": 7939, "unknown": 138722,
    },
}


@pytest.mark.parametrize("name", sorted(TURTLEBOT))
def test_turtlebot_maps_load_as_map_server_does(shared_data: Path, name: str) -> None:
    want = TURTLEBOT[name]
    path = shared_data / "ros_maps" / f"{name}.yaml"
    m = load_map(path)
    assert m.shape == want["shape"]
    assert m.resolution == 0.05 and m.origin == (-10.0, -10.0, 0.0)
    assert int(m.occupancy.sum()) == want["occupied"]
    assert int(m.unknown.sum()) == want["unknown"]
    assert int(m.free.sum()) == want["free"]
    # the counts follow from the pixel histogram, and rows are flipped
    pixels = np.asarray(Image.open(path.with_suffix(".pgm")))
    values, counts = np.unique(pixels, return_counts=True)
    assert dict(zip(values.tolist(), counts.tolist(), strict=True)) == {
        0: want["occupied"], 205: want["unknown"], 254: want["free"]
    }
    assert np.array_equal(m.occupancy, np.flipud(pixels == 0))
    crop = pixels[128:256, 128:256]  # the mapped part, through the slow transcription
    want = map_server_values(crop, mode="trinary", negate=False, occupied_thresh=0.65,
                             free_thresh=0.196)
    assert np.array_equal(m.values[384 - 256 : 384 - 128, 128:256], want)
    cm = m.to_costmap(inflation_cells=5, inscribed_radius=0.1)
    assert cm.origin == (-10.0, -10.0) and cm.shape == (384, 384)
    slow = planners.Costmap.from_occupancy(
        m.occupancy, resolution=0.05, origin=(-10.0, -10.0), unknown=m.unknown,
        inflation=planners.ThesisInflation(5, 0.1),
    )
    assert np.array_equal(cm.costs, slow.costs)
    assert (cm.costs[m.unknown] == planners.UNKNOWN).all()
    assert (cm.costs[m.occupancy] == planners.LETHAL).all()


def _write_map(tmp: Path, pixels: np.ndarray, *, mode: str | None = "trinary",
               negate: object = 0, occ: float = 0.65, free: float = 0.196,
               fmt: str = "png", extra: dict | None = None) -> Path:
    img = tmp / f"m.{fmt}"
    Image.fromarray(pixels).save(img)
    doc = {"image": img.name, "resolution": 0.1, "origin": [1.0, 2.0, 0.5], "negate": negate,
           "occupied_thresh": occ, "free_thresh": free}
    if mode is not None:
        doc["mode"] = mode
    doc.update(extra or {})
    y = tmp / "m.yaml"
    y.write_text(yaml.safe_dump(doc))
    return y


GREYS = np.array([[0, 1, 50, 89, 90, 128], [160, 204, 205, 206, 254, 255]], dtype=np.uint8)


@pytest.mark.parametrize("mode", ["trinary", "scale", "raw"])
@pytest.mark.parametrize("negate", [0, 1, True])
def test_modes_against_the_map_io_transcription(tmp_path: Path, mode: str, negate: object) -> None:
    rng = np.random.default_rng(0)
    pixels = np.concatenate([GREYS, rng.integers(0, 256, (4, 6), dtype=np.uint8)])
    m = load_map(_write_map(tmp_path, pixels, mode=mode, negate=negate, occ=0.6, free=0.25))
    want = map_server_values(pixels, mode=mode, negate=bool(negate), occupied_thresh=0.6,
                             free_thresh=0.25)
    assert np.array_equal(m.values, want)
    assert np.array_equal(m.occupancy, want == 100)
    assert np.array_equal(m.unknown, want == -1)
    assert m.origin == (1.0, 2.0, 0.5) and m.resolution == 0.1


@pytest.mark.parametrize("mode", ["trinary", "scale", "raw"])
def test_colour_and_alpha_images(tmp_path: Path, mode: str) -> None:
    rng = np.random.default_rng(1)
    rgba = rng.integers(0, 256, (5, 7, 4), dtype=np.uint8)
    rgba[0, :, 3] = 255
    m = load_map(_write_map(tmp_path, rgba, mode=mode))
    want = map_server_values(rgba, mode=mode, negate=False, occupied_thresh=0.65,
                             free_thresh=0.196)
    assert np.array_equal(m.values, want)
    la = rng.integers(0, 256, (4, 3, 2), dtype=np.uint8)
    m = load_map(_write_map(tmp_path, la, mode=mode))
    assert np.array_equal(m.values, map_server_values(
        la, mode=mode, negate=False, occupied_thresh=0.65, free_thresh=0.196))
    rgb = rng.integers(0, 256, (4, 3, 3), dtype=np.uint8)
    m = load_map(_write_map(tmp_path, rgb, mode=mode))
    assert np.array_equal(m.values, map_server_values(
        rgb, mode=mode, negate=False, occupied_thresh=0.65, free_thresh=0.196))


def test_mode_defaults_to_trinary_and_image_paths(tmp_path: Path) -> None:
    m = load_map(_write_map(tmp_path, GREYS, mode=None, fmt="pgm"))
    assert np.array_equal(m.values, map_server_values(
        GREYS, mode="trinary", negate=False, occupied_thresh=0.65, free_thresh=0.196))
    # an absolute image path, and a YAML in another directory than the working one
    sub = tmp_path / "maps"
    sub.mkdir()
    y = _write_map(sub, GREYS, extra={"image": str(sub / "m.png")})
    assert load_map(y).shape == (2, 6)
    cwd = os.getcwd()
    try:
        os.chdir(tmp_path)
        assert load_map("maps/m.yaml").shape == (2, 6)
    finally:
        os.chdir(cwd)


def test_16_bit_and_ascii_pgm(tmp_path: Path) -> None:
    (tmp_path / "a.pgm").write_bytes(b"P2\n# comment\n3 2\n100\n0 50 100\n100 20 80\n")
    doc = {"image": "a.pgm", "resolution": 0.05, "origin": [0, 0, 0], "negate": 0,
           "occupied_thresh": 0.65, "free_thresh": 0.196}
    (tmp_path / "a.yaml").write_text(yaml.safe_dump(doc))
    m = load_map(tmp_path / "a.yaml")
    px = np.array([[0, 50, 100], [100, 20, 80]])
    assert np.array_equal(m.values, map_server_values(
        px, mode="trinary", negate=False, occupied_thresh=0.65, free_thresh=0.196, maxval=100))
    big = np.array([[0, 30000, 65535]], dtype=">u2")
    (tmp_path / "b.pgm").write_bytes(b"P5 3 1 65535\n" + big.tobytes())
    doc["image"] = "b.pgm"
    (tmp_path / "b.yaml").write_text(yaml.safe_dump(doc))
    assert load_map(tmp_path / "b.yaml").values.tolist() == [[100, -1, 0]]


# -- round trips ---------------------------------------------------------------------------


def test_save_then_load_gives_back_grid_resolution_origin(tmp_path: Path) -> None:
    lay = generate("thesis")
    occ = lay.to_occupancy(0.05)
    p = tmp_path / "thesis.yaml"
    save_map(occ, p, resolution=0.05, origin=(0.0, 0.0, 0.0))
    m = load_map(p)
    assert np.array_equal(m.occupancy, occ) and not m.unknown.any()
    assert m.resolution == 0.05 and m.origin == (0.0, 0.0, 0.0)
    assert np.array_equal(m.to_costmap().costs, lay.to_costmap().costs)
    # the written image is a P5 PGM whose first row is the top of the map
    img = np.asarray(Image.open(tmp_path / "thesis.pgm"))
    assert img.shape == (600, 1000) and set(np.unique(img)) <= {0, 205, 254}
    assert np.array_equal(img == 0, np.flipud(occ))
    doc = yaml.safe_load(p.read_text())
    assert doc["image"] == "thesis.pgm" and doc["mode"] == "trinary" and doc["negate"] == 0


def test_save_a_costmap_a_rosmap_and_a_layout(tmp_path: Path, shared_data: Path) -> None:
    tb = load_map(shared_data / "ros_maps" / "turtlebot3_world.yaml")
    save_map(tb, tmp_path / "tb.yaml")
    again = load_map(tmp_path / "tb.yaml")
    assert np.array_equal(again.occupancy, tb.occupancy)
    assert np.array_equal(again.unknown, tb.unknown)
    assert again.origin == tb.origin and again.resolution == tb.resolution
    cm = tb.to_costmap(inflation_cells=3)
    save_map(cm, tmp_path / "cm.yaml", image_format="png")
    from_cm = load_map(tmp_path / "cm.yaml")
    assert (tmp_path / "cm.png").is_file()
    assert np.array_equal(from_cm.occupancy, tb.occupancy)
    assert np.array_equal(from_cm.unknown, tb.unknown)
    assert from_cm.origin == (-10.0, -10.0, 0.0)
    save_map(generate("open"), tmp_path / "open.yaml", resolution=0.1)
    assert np.array_equal(load_map(tmp_path / "open.yaml").occupancy,
                          generate("open").to_occupancy(0.1))


@settings(max_examples=30, deadline=None,
          suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(
    occ=arrays(np.bool_, st.tuples(st.integers(1, 17), st.integers(1, 23))),
    unk_seed=st.integers(0, 2**32 - 1),
    res=st.floats(1e-3, 10.0, allow_nan=False),
    origin=st.tuples(*[st.floats(-1e4, 1e4, allow_nan=False)] * 3),
    fmt=st.sampled_from(["pgm", "png"]),
)
def test_round_trip_property(tmp_path: Path, occ: np.ndarray, unk_seed: int, res: float,
                             origin: tuple[float, float, float], fmt: str) -> None:
    unknown = (np.random.default_rng(unk_seed).random(occ.shape) < 0.3) & ~occ
    m = RosMap(occ, unknown, res, origin)
    p = tmp_path / "rt.yaml"
    save_map(m, p, image_format=fmt)
    back = load_map(p)
    assert np.array_equal(back.occupancy, occ) and np.array_equal(back.unknown, unknown)
    assert back.resolution == res and back.origin == origin


# -- bad files -----------------------------------------------------------------------------


def _good(tmp: Path) -> dict:
    Image.fromarray(GREYS).save(tmp / "g.png")
    return {"image": "g.png", "resolution": 0.05, "origin": [0, 0, 0], "negate": 0,
            "occupied_thresh": 0.65, "free_thresh": 0.196}


@pytest.mark.parametrize(
    "change,match",
    [
        ({"occupied_thresh": 1.5}, "occupied_thresh' must lie in \\[0, 1\\]"),
        ({"free_thresh": -0.1}, "free_thresh' must lie in \\[0, 1\\]"),
        ({"free_thresh": 0.7}, "must be below occupied_thresh"),
        ({"free_thresh": 0.65}, "must be below occupied_thresh"),
        ({"mode": "ternary"}, "unknown mode 'ternary'"),
        ({"resolution": 0}, "'resolution' must be > 0"),
        ({"resolution": "fine"}, "'resolution' must be a number"),
        ({"origin": [0, 0]}, "'origin' must be \\[x, y, yaw\\]"),
        ({"origin": [0, "a", 0]}, "'origin' must be 3 finite numbers"),
        ({"negate": "yes"}, "'negate' must be"),
        ({"image": ""}, "'image' must be a non-empty"),
        ({"image": "missing.pgm"}, "does not exist"),
    ],
)
def test_bad_yaml_values(tmp_path: Path, change: dict, match: str) -> None:
    doc = _good(tmp_path) | change
    p = tmp_path / "bad.yaml"
    p.write_text(yaml.safe_dump(doc))
    with pytest.raises(MapFormatError, match=match) as e:
        load_map(p)
    assert str(p) in str(e.value) or "missing.pgm" in str(e.value)


@pytest.mark.parametrize("key", ["image", "resolution", "origin", "negate", "occupied_thresh",
                                 "free_thresh"])
def test_missing_keys(tmp_path: Path, key: str) -> None:
    doc = _good(tmp_path)
    del doc[key]
    p = tmp_path / "bad.yaml"
    p.write_text(yaml.safe_dump(doc))
    with pytest.raises(MapFormatError, match=f"{p}: missing key\\(s\\) {key}"):
        load_map(p)


def test_malformed_yaml_and_unreadable_files(tmp_path: Path) -> None:
    p = tmp_path / "bad.yaml"
    p.write_text("image: [unclosed\nresolution: 0.05\n")
    with pytest.raises(MapFormatError, match=f"{p}: malformed YAML"):
        load_map(p)
    p.write_text("- just\n- a list\n")
    with pytest.raises(MapFormatError, match="mapping"):
        load_map(p)
    with pytest.raises(MapFormatError, match="cannot read"):
        load_map(tmp_path / "nope.yaml")


def test_corrupt_and_wrongly_sized_images(tmp_path: Path) -> None:
    doc = _good(tmp_path)
    p = tmp_path / "m.yaml"
    (tmp_path / "g.png").write_bytes(b"\x89PNG\r\n\x1a\nnot really a png")
    p.write_text(yaml.safe_dump(doc))
    with pytest.raises(MapFormatError, match=r"g\.png: corrupt or unreadable image"):
        load_map(p)
    (tmp_path / "t.pgm").write_bytes(b"P5\n10 10\n255\n" + bytes(50))
    p.write_text(yaml.safe_dump(doc | {"image": "t.pgm"}))
    with pytest.raises(MapFormatError, match=r"t\.pgm: image of the wrong size.*10 x 10"):
        load_map(p)
    (tmp_path / "t.pgm").write_bytes(b"P2\n3 3\n255\n0 1 2 3\n")
    with pytest.raises(MapFormatError, match="wrong size"):
        load_map(p)
    (tmp_path / "t.pgm").write_bytes(b"P5\n3 x\n255\n")
    with pytest.raises(MapFormatError, match="corrupt PGM header"):
        load_map(p)
    (tmp_path / "t.pgm").write_bytes(b"P5\n3 3")
    with pytest.raises(MapFormatError, match="corrupt PGM header"):
        load_map(p)
    (tmp_path / "t.pgm").write_bytes(b"P2\n2 1\n10\n0 11\n")
    with pytest.raises(MapFormatError, match="above maxval"):
        load_map(p)


def test_save_is_atomic(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    p = tmp_path / "m.yaml"
    save_map(np.zeros((3, 4), bool), p)
    before = {f.name: f.read_bytes() for f in tmp_path.iterdir()}

    real_replace = os.replace
    calls = []

    def fail_second(src: str, dst: str) -> None:
        calls.append(dst)
        if len(calls) == 2:
            raise OSError("disk full")
        real_replace(src, dst)

    monkeypatch.setattr(rosmap_module.os, "replace", fail_second)
    with pytest.raises(OSError, match="disk full"):
        save_map(np.ones((3, 4), bool), p)
    # no temporary files are left; the YAML is the old one
    names = sorted(f.name for f in tmp_path.iterdir())
    assert names == ["m.pgm", "m.yaml"]
    assert (tmp_path / "m.yaml").read_bytes() == before["m.yaml"]
    assert (tmp_path / "m.pgm").read_bytes() == before["m.pgm"]
    assert load_map(p).occupancy.sum() == 0
    monkeypatch.setattr(rosmap_module.os, "replace", real_replace)

    def bad_write(target: Path, write: object) -> Path:
        raise OSError("disk full")

    monkeypatch.setattr(rosmap_module, "write_temp", bad_write)
    with pytest.raises(OSError):
        save_map(np.ones((3, 4), bool), tmp_path / "other.yaml")
    assert not (tmp_path / "other.yaml").exists() and not (tmp_path / "other.pgm").exists()


def test_save_rejects_bad_input(tmp_path: Path) -> None:
    with pytest.raises(ValueError, match="bool"):
        save_map(np.full((3, 3), 0.5), tmp_path / "a.yaml")
    with pytest.raises(ValueError, match="2-D"):
        save_map(np.zeros(3, bool), tmp_path / "a.yaml")
    with pytest.raises(ValueError, match="image_format"):
        save_map(np.zeros((3, 3), bool), tmp_path / "a.yaml", image_format="jpg")
    with pytest.raises(FileNotFoundError):
        save_map(np.zeros((3, 3), bool), tmp_path / "no" / "a.yaml")
    with pytest.raises(ValueError, match="must not end"):
        save_map(np.zeros((3, 3), bool), tmp_path / "a.pgm")
    with pytest.raises(ValueError, match="resolution"):
        RosMap(np.zeros((2, 2), bool), np.zeros((2, 2), bool), 0.0)
    with pytest.raises(ValueError, match="unknown"):
        RosMap(np.zeros((2, 2), bool), np.zeros((3, 2), bool), 0.05)


# -- Moving AI -----------------------------------------------------------------------------


def test_movingai_maps_load_flipped(movingai_dir: Path) -> None:
    path = movingai_dir / "warehouse-10-20-10-2-1.map"
    m = load_movingai(path, resolution=0.5)
    grid = read_movingai_map(path)
    assert m.shape == (63, 161) == grid.shape
    assert np.array_equal(m.occupancy, np.flipud(grid)) and not m.unknown.any()
    assert m.resolution == 0.5 and m.origin == (0.0, 0.0, 0.0)
    # a scenario cell (row from the top) is (rows - 1 - row, col) here
    sc = read_scenarios(movingai_dir / "warehouse-10-20-10-2-1-random-1.scen")[0]
    r, c = sc.start
    assert not m.occupancy[m.shape[0] - 1 - r, c]
    cm = m.to_costmap(inflation_cells=0)
    assert cm.resolution == 0.5 and (cm.costs[m.occupancy] == planners.LETHAL).all()


def test_movingai_errors_are_map_format_errors(tmp_path: Path) -> None:
    p = tmp_path / "bad.map"
    p.write_text("type octile\nheight 2\nwidth 3\nmap\n.@\n...\n")
    with pytest.raises(MapFormatError, match=r"bad\.map"):
        load_movingai(p)
