"""Hostile and careless map files (issue 13): every one a MapFormatError that names the
file and quotes at most a short prefix of a value; memory bounded before it is spent;
map_server's number syntax accepted; saves that leave nothing behind."""

from __future__ import annotations

import os
import tracemalloc
from pathlib import Path

import numpy as np
import pytest
from image_headers import png_header

from warehouses import MapFormatError, RosMap, load_map, save_map
from warehouses.raster import MAX_GRID_CELLS

YAML = ("image: m.pgm\nresolution: {res}\norigin: {origin}\nnegate: 0\n"
        "occupied_thresh: 0.65\nfree_thresh: 0.196\n")


def _pgm(tmp_path: Path, body: bytes = b"P5\n3 2\n255\n" + bytes([0, 254, 205] * 2)) -> None:
    (tmp_path / "m.pgm").write_bytes(body)


def _yaml(tmp_path: Path, text: str | bytes) -> Path:
    p = tmp_path / "m.yaml"
    if isinstance(text, str):
        p.write_text(text, encoding="utf-8")
    else:
        p.write_bytes(text)
    return p


def _alias_bomb() -> str:
    """Nine levels of anchors, each a list of nine aliases of the one before: 9^9
    (387 million) strings if expanded. The issue's 435-byte file."""
    lines = ["a0: &a0 [x, x, x, x, x, x, x, x, x]"]
    for k in range(1, 9):
        lines.append(f"a{k}: &a{k} [" + ", ".join([f"*a{k - 1}"] * 9) + "]")
    lines.append("image: *a8\nresolution: 0.05\norigin: [0, 0, 0]\nnegate: 0\n"
                 "occupied_thresh: 0.65\nfree_thresh: 0.196")
    return "\n".join(lines) + "\n"


def test_alias_bomb_is_refused_quickly_with_a_short_message(tmp_path: Path) -> None:
    _pgm(tmp_path)
    text = _alias_bomb()
    assert len(text) < 600
    p = _yaml(tmp_path, text)
    tracemalloc.start()
    try:
        with pytest.raises(MapFormatError, match="aliases") as e:
            load_map(p)
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert str(p) in str(e.value)
    assert len(str(e.value)) < 600
    assert peak < 5 * 2**20  # was 312 MB of message, or 2.2 GB


def test_values_are_quoted_as_a_short_prefix(tmp_path: Path) -> None:
    _pgm(tmp_path)
    big = "[" + ", ".join(["[" + ", ".join(["12345"] * 40) + "]"] * 40) + "]"  # 11 kB
    for key, value in (("image", big), ("origin", big), ("resolution", big),
                       ("negate", big), ("mode", big), ("image", "x" * 100_000 + ".pgm"),
                       ("image", "x" * 300 + ".pgm")):
        text = YAML.format(res=0.05, origin="[0, 0, 0]").replace(
            f"{key}: " + ("m.pgm" if key == "image" else ""), f"{key}: {value}  # ", 1)
        if key == "mode":
            text += f"mode: {value}\n"
        with pytest.raises(MapFormatError) as e:
            load_map(_yaml(tmp_path, text))
        assert len(str(e.value)) < 500, (key, len(str(e.value)))


def test_a_huge_yaml_is_refused_before_parsing(tmp_path: Path) -> None:
    _pgm(tmp_path)
    p = _yaml(tmp_path, YAML.format(res=0.05, origin="[0, 0, 0]") + "#" * (2 << 20) + "\n")
    with pytest.raises(MapFormatError, match="larger than the limit of 1,048,576 bytes"):
        load_map(p)


@pytest.mark.parametrize("res, origin, want_res, want_origin", [
    ("5e-2", "[-1e-05, 0, 0]", 0.05, (-1e-05, 0.0, 0.0)),  # PyYAML's YAML 1.1 refused these
    ("5E-2", "[1e3, -2.5e+1, 0]", 0.05, (1000.0, -25.0, 0.0)),
    ("0.050000", "[-10.000000, -10.000000, 0.000000]", 0.05, (-10.0, -10.0, 0.0)),
    ('"0.05"', "['1.5', 0, 0]", 0.05, (1.5, 0.0, 0.0)),  # yaml-cpp's as<double> reads text
    ("1", "[0, 0, 0]", 1.0, (0.0, 0.0, 0.0)),
])
def test_numbers_as_map_server_reads_them(tmp_path: Path, res: str, origin: str,
                                          want_res: float, want_origin: tuple) -> None:
    _pgm(tmp_path)
    m = load_map(_yaml(tmp_path, YAML.format(res=res, origin=origin)))
    assert m.resolution == pytest.approx(want_res)
    assert m.origin == pytest.approx(want_origin)


@pytest.mark.parametrize("res", ["abc", "1e", ".inf", "1e999", "[1]"])
def test_non_numbers_stay_refused(tmp_path: Path, res: str) -> None:
    _pgm(tmp_path)
    with pytest.raises(MapFormatError, match="'resolution' must be"):
        load_map(_yaml(tmp_path, YAML.format(res=res, origin="[0, 0, 0]")))


def test_text_encodings(tmp_path: Path) -> None:
    _pgm(tmp_path)
    good = YAML.format(res=0.05, origin="[0, 0, 0]")
    latin = good.replace("negate: 0", "negate: 0\ncomment: caf\xe9").encode("latin-1")
    p = _yaml(tmp_path, latin)  # byte \xe9 is not UTF-8
    with pytest.raises(MapFormatError, match=r"not valid UTF-8 text.*offset") as e:
        load_map(p)
    assert str(p) in str(e.value)
    # With a byte-order mark, UTF-16 (and UTF-8) are YAML and load.
    for codec in ("utf-16", "utf-8-sig", "utf-32"):
        assert load_map(_yaml(tmp_path, good.encode(codec))).shape == (2, 3)
    with pytest.raises(MapFormatError, match=r"m\.yaml: malformed YAML"):
        load_map(_yaml(tmp_path, good.encode("utf-16-le")))  # no BOM: NUL characters


@pytest.mark.parametrize("pixels, match", [
    (b"0 99999999999999999999999 0 0 0 0", "above maxval"),
    (b"0 -5 0 0 0 0", "negative pixel"),
    (b"0 1.5 0 0 0 0", "corrupt P2 pixel data"),
    (b"0 0x1 0 0 0 0", "corrupt P2 pixel data"),
    (b"0 256 0 0 0 0", "above maxval"),
])
def test_p2_pixels_out_of_range(tmp_path: Path, pixels: bytes, match: str) -> None:
    _pgm(tmp_path, b"P2\n3 2\n255\n" + pixels + b"\n")
    p = _yaml(tmp_path, YAML.format(res=0.05, origin="[0, 0, 0]"))
    with pytest.raises(MapFormatError, match=match) as e:
        load_map(p)
    assert "m.pgm" in str(e.value)


@pytest.mark.parametrize("image, body", [
    ("m.png", png_header(100_000, 100_000)),  # 10^10 pixels: PIL's DecompressionBombError
    ("m.pgm", b"P5\n100000 100000\n255\n"),
    ("m.pgm", b"P2\n100000 100000\n255\n0 0 0\n"),
])
def test_images_declaring_too_many_pixels(tmp_path: Path, image: str, body: bytes) -> None:
    (tmp_path / image).write_bytes(body)
    p = _yaml(tmp_path, YAML.format(res=0.05, origin="[0, 0, 0]").replace("m.pgm", image))
    with pytest.raises(MapFormatError, match=r"10,000,000,000 pixels, above the limit") as e:
        load_map(p)
    assert f"{MAX_GRID_CELLS:,}" in str(e.value) and image in str(e.value)


def test_pgm_loading_memory_is_about_the_map_itself(tmp_path: Path) -> None:
    """3 bytes per pixel at the peak: the loaded map's own three arrays (occupancy,
    unknown, values); it was about 45-50 bytes per pixel."""
    rng = np.random.default_rng(0)
    n = 1500
    occ = rng.random((n, n)) < 0.2
    save_map(RosMap(occ, (rng.random((n, n)) < 0.1) & ~occ, 0.05), tmp_path / "big.yaml")
    tracemalloc.start()
    try:
        m = load_map(tmp_path / "big.yaml")
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert np.array_equal(m.occupancy, occ)
    assert peak / n**2 < 3.5, peak / n**2


def test_save_map_into_a_directory_names_it_and_leaves_nothing(tmp_path: Path) -> None:
    d = tmp_path / "d"
    d.mkdir()
    with pytest.raises(IsADirectoryError) as e:
        save_map(np.zeros((3, 3), bool), d)
    assert str(d) in str(e.value) and ".tmp" not in str(e.value)
    assert sorted(os.listdir(tmp_path)) == ["d"] and os.listdir(d) == []
    (tmp_path / "e.pgm").mkdir()  # the image's name is a directory
    with pytest.raises(IsADirectoryError, match=r"e\.pgm"):
        save_map(np.zeros((3, 3), bool), tmp_path / "e.yaml")
    assert sorted(os.listdir(tmp_path)) == ["d", "e.pgm"]


def test_a_failed_second_rename_leaves_no_orphan_image(tmp_path: Path,
                                                       monkeypatch: pytest.MonkeyPatch) -> None:
    real = os.replace

    def fail_yaml(src, dst):
        if str(dst).endswith(".yaml"):
            raise PermissionError(13, "Permission denied", str(src))
        return real(src, dst)

    monkeypatch.setattr(os, "replace", fail_yaml)
    with pytest.raises(PermissionError) as e:
        save_map(np.zeros((3, 3), bool), tmp_path / "m.yaml")
    assert str(tmp_path / "m.yaml") in str(e.value) and ".tmp" not in str(e.value)
    assert os.listdir(tmp_path) == []
